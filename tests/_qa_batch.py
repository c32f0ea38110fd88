"""A synthetic production batch for the qa tests: 8 parts of tfx-baseline (its stacks as stiffnesses) whose stack
stiffness and bleed diameter are scattered around the nominal, each tested at the OEM velocity set of issue 26."""
from __future__ import annotations

from pathlib import Path

from damperlab.params import load_damper
from damperlab.qa import synthetic as S
from damperlab.qa.spec import spec_from_pvp

VELOCITIES = (0.131, 0.262, 0.524, 1.047)
AMPLITUDE = 0.025
N_PARTS = 8
#: tight bands (6 % rebound, 15 % compression) with a 12 % stack scatter: the batch holds passing and failing parts
TOL_REBOUND, TOL_COMPRESSION = 0.06, 0.15


def nominal():
    return S.stiffness_form(load_damper("tfx-baseline"))


def make_batch(folder: Path, *, seed: int = 0):
    """(spec TOML path, batch folder, the parts' overrides): the spec from the nominal design's points."""
    p = nominal()
    overrides = S.scattered(p, N_PARTS, stack_sd=0.12, bleed_sd=0.05, seed=seed)
    batch = folder / "batch"
    S.write_batch(batch, p, VELOCITIES, AMPLITUDE, overrides=overrides, seed=seed)
    pts = S.design_points(p, VELOCITIES, AMPLITUDE)
    spec = spec_from_pvp("qa test batch", AMPLITUDE,
                         [(str(q.direction), v, q.F_N) for q, v in zip(pts, [v for v in VELOCITIES for _ in (0, 1)],
                                                                       strict=True)],
                         tol_rebound=TOL_REBOUND, tol_compression=TOL_COMPRESSION, temperature_C=(20.0, 40.0))
    path = folder / "spec.toml"
    path.write_text(spec.to_toml())
    return path, batch, overrides
