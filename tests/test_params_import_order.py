"""A damper set is the same set whatever was imported before it was loaded (issue 24: params sits below the
plate mechanics, which give a stack's k_s (B.6); the loader used to store k_s only when they were loaded)."""
from __future__ import annotations

import subprocess
import sys

PROBE = """
from damperlab.params import load_damper
before = load_damper("tfx-baseline")
import damperlab.physics.shimstack  # noqa: F401  (the plate mechanics)
after = load_damper("tfx-baseline")
assert before == after, "a set loaded before the plate mechanics differs from one loaded after"
assert before.values["k_s_c"] is None                 # not stored: derived from the stack when read
assert before.k_s_c == after.k_s_c > 0 and before.to_dict() == after.to_dict()
print("ok")
"""


def test_a_set_is_the_same_before_and_after_the_plate_mechanics_are_imported():
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr[-2000:]


def test_a_stacks_stiffness_without_the_plate_mechanics_is_refused_in_one_sentence():
    code = ("from damperlab.params import load_damper\n"
            "from damperlab.errors import DamperlabError\n"
            "p = load_damper('tfx-baseline')\n"
            "try:\n    p.k_s_c\nexcept DamperlabError as e:\n    print(e)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    line = done.stdout.strip()
    assert "\n" not in line and "k_s_c of tfx-baseline" in line and "import damperlab.physics.shimstack" in line
