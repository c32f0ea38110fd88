"""``python -m damperlab``: the same command line as the ``damperlab`` script."""
import sys

from .cli import main

sys.exit(main())
