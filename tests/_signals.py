"""What the tests that interrupt a real damperlab process share."""
from __future__ import annotations

import signal


def interruptible() -> None:
    """``preexec_fn`` of such a process: the default SIGINT (Ctrl-C) disposition, whatever the suite inherited.

    A shell script's background job (``bash .ci/run &``) starts with SIGINT ignored, every process it starts
    inherits that, and Python keeps an ignored SIGINT instead of raising KeyboardInterrupt: sent SIGINT, such a
    child ran on to the end and exited 0, and the tests of what an interrupt leaves behind failed.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
