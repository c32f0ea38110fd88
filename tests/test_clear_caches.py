"""damperlab.clear_caches() (issue 24): one switch that empties every cache and forgets the registered types."""
from __future__ import annotations

import subprocess
import sys

# in a fresh interpreter: clearing inside the suite's workers would drop the types other test modules register
PROBE = """
import dataclasses
import damperlab
import damperlab.cli, damperlab.sweep.tasks  # noqa: F401  (every module that keeps a cache, imported)
from damperlab import models
from damperlab.params.schemas import SCHEMAS
from damperlab.params.stack import STACK_CACHE
from damperlab.solve import simulate
from damperlab.solve import codegen
from damperlab.excitation import Sine

p = damperlab.load_damper("tfx-baseline")
r1 = simulate(p, Sine(1.0, 0.02, cycles=0.2))
assert STACK_CACHE and codegen.render.cache_info().currsize > 0
toy = dataclasses.replace(models.MODELS["monotube-emulsion"], type="toy-copy")
models.register(toy)
assert "toy-copy" in models.MODELS and "toy-copy" in SCHEMAS
names = damperlab.clear_caches()
assert not STACK_CACHE and codegen.render.cache_info().currsize == 0
assert "toy-copy" not in models.MODELS and "toy-copy" not in SCHEMAS
assert set(models.MODELS) == {"monotube-emulsion", "monotube-ifp", "remote-reservoir", "twin-tube"}
# the caches refill on use, with the same result
r2 = simulate(damperlab.load_damper("tfx-baseline"), Sine(1.0, 0.02, cycles=0.2))
assert (r1.F == r2.F).all()
print(len(names))
"""


def test_clear_caches_empties_every_cache_and_forgets_registered_types():
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    assert int(done.stdout.split()[-1]) >= 6      # the stack, plate, contact, kernel, sweep and type registries
