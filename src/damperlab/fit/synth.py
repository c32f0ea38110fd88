"""A synthetic two-stage campaign (Section 5.2) measured on damperlab's synthetic rig.

:func:`standard_design` is the campaign damperlab proposes, and the one it
validates against a known truth:

- stage 1, bleed closed (n_c = 0): smoothed triangles at 8 speeds from 0.02 to
  0.30 m/s. The spread of shim lift (the area ratio a_v/a_t,v falls about
  sevenfold from 0.02 to 0.3 m/s) separates C2 from C1 of (4.39). The low speeds
  (Re of the valves below 200) are where the viscous k-term of (4.38) would show,
  but there the lift term is tens of times larger, so no rig speed identifies k
  of the valves (it stays at its input value). The top speed keeps the rebound
  force below the +-10 kN load cell (Section 3.1).
- stage 2, bleed open: n_c = 5, 10, 20, 30, 40 at 0.02, 0.06, 0.15, 0.30 m/s.
  The thesis' settings 10-40 span (a_b/a_t,b)^2 of only about 1 to 6 with the
  representative needle, so n_c = 5 (about 21) is added to pin C2 of (4.36);
  the speeds span Re of the bleed from about 300 to 3000 for its k.
- validation (held out): sines of 35 mm from 0.25 to 2 Hz and of 5 mm above
  (where 35 mm would pass 0.5 m/s, beyond the rig's speed), at n_c = 0, 15 and 35:
  settings and speeds the fit never saw. With the bleed closed only up to 1 Hz at
  35 mm, since faster strokes pass the load cell's 10 kN.

``quick=True`` thins every list (for tests and ``demo --quick``).
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from ..excitation import Sine, Triangle
from ..measurements import synthesize
from ..measurements.acquisition import DEFAULT_FORCE_NOISE_N, DEFAULT_POSITION_NOISE_M, DEFAULT_SAMPLE_RATE
from ..outputs import atomic_folder
from ..params.schema import N_C
from .campaign import write_manifest

#: a triangle's amplitude: long enough for about 0.3 s of constant speed per direction, at most 30 mm
TRIANGLE_MAX_AMPLITUDE = 0.030
TRIANGLE_PLATEAU_S = 0.3
#: full triangle cycles per run; more cycles average the load-cell noise (the thesis measured 30 cycles, 3.4.2)
TRIANGLE_CYCLES = 3.0
#: validation sines: 35 mm (most of the 78 mm stroke) while the peak speed stays below 0.5 m/s, under the rig's
#: 0.58 m/s ram limit (Section 3.1); 5 mm above that, as the thesis does above 4 Hz (Section 5.3)
SINE_FULL_AMPLITUDE = 0.035
SINE_SMALL_AMPLITUDE = 0.005
SINE_MAX_SPEED = 0.5
#: with the bleed closed the rebound force passes the 10 kN load cell near 0.4 m/s (stiffer tfx-modified damper)
SINE_MAX_SPEED_CLOSED = 0.25


@dataclasses.dataclass(frozen=True)
class RunSpec:
    """One run of a campaign design.

    Parameters
    ----------
    role : str
        Role of the run: "valve", "bleed", "friction" or "validation".
    n_c : int
        Bleed needle setting [clicks].
    kind : {"triangle", "sine"}
        The excitation.
    value : float
        Triangle: stroke speed [m/s]; sine: frequency [Hz].
    amplitude : float
        Position amplitude [m].
    cycles : float
        Number of cycles.
    """
    role: str
    n_c: int
    kind: str                     # triangle | sine
    value: float                  # triangle: speed [m/s]; sine: frequency [Hz]
    amplitude: float              # m
    cycles: float = 1.0

    @property
    def name(self) -> str:
        if self.kind == "triangle":
            return f"{self.role}_nc{self.n_c:02d}_v{self.value:.3f}"
        return f"{self.role}_nc{self.n_c:02d}_f{self.value:g}Hz"

    def excitation(self):
        if self.kind == "triangle":
            return Triangle(self.value, self.amplitude, cycles=self.cycles)
        return Sine(self.value, self.amplitude, cycles=self.cycles)


def triangle_amplitude(speed: float) -> float:
    """The amplitude [m] of a triangle run at *speed*: about 0.3 s of constant speed per direction, 6 to 30 mm.

    Parameters
    ----------
    speed : float
        Stroke speed [m/s].
    """
    return min(TRIANGLE_MAX_AMPLITUDE, max(0.006, 0.5 * speed * TRIANGLE_PLATEAU_S))


def sine_amplitude(freq: float, n_c: int = 1) -> float:
    """35 mm while the peak speed 2 pi f A stays within the limit (lower with the bleed closed), else 5 mm."""
    limit = SINE_MAX_SPEED_CLOSED if n_c == 0 else SINE_MAX_SPEED
    return SINE_FULL_AMPLITUDE if 2 * math.pi * freq * SINE_FULL_AMPLITUDE <= limit else SINE_SMALL_AMPLITUDE


#: stage 0 (friction, fit.friction): slow triangles with the bleed fully open, where the hydraulic force is small
FRICTION_SPEEDS = (0.002, 0.005, 0.01, 0.02, 0.05, 0.1)
FRICTION_N_C = N_C.max          # the bleed fully open: its adjuster's soft end


def friction_design() -> list[RunSpec]:
    """The low-speed runs of the friction stage: one triangle per speed of FRICTION_SPEEDS, bleed open."""
    return [RunSpec("friction", FRICTION_N_C, "triangle", v, min(TRIANGLE_MAX_AMPLITUDE, max(0.002, 0.6 * v)), 2.0)
            for v in FRICTION_SPEEDS]


def standard_design(*, quick: bool = False, validation: bool = True, friction: bool = False) -> list[RunSpec]:
    """The standard campaign (see the module docstring); *quick* keeps a thinned subset; *friction* adds stage 0.

    Parameters
    ----------
    quick : bool
        A thinned subset (fewer speeds, settings and sines).
    validation : bool
        Include the validation sines (Section 5.3).
    friction : bool
        Add the low-speed runs of the friction stage 0.
    """
    v1: tuple[float, ...]
    settings: tuple[int, ...]
    v2: tuple[float, ...]
    val: tuple[tuple[int, float], ...]
    if quick:
        v1 = (0.02, 0.05, 0.1, 0.2, 0.3)
        settings, v2 = (5, 15, 40), (0.03, 0.1, 0.3)
        val = ((0, 0.5), (15, 1.0), (35, 2.0))
    else:
        v1 = (0.02, 0.03, 0.05, 0.08, 0.12, 0.17, 0.23, 0.30)
        settings, v2 = (5, 10, 20, 30, 40), (0.02, 0.06, 0.15, 0.3)
        val = ((0, 0.25), (0, 0.5), (0, 1.0), (0, 3.0), (0, 6.0), (15, 0.5), (15, 1.0), (15, 2.0), (15, 6.0),
               (35, 0.5), (35, 1.0), (35, 2.0), (35, 4.0))
    runs = [RunSpec("valve", 0, "triangle", v, triangle_amplitude(v), TRIANGLE_CYCLES) for v in v1]
    runs += [RunSpec("bleed", n, "triangle", v, triangle_amplitude(v), TRIANGLE_CYCLES) for n in settings for v in v2]
    if validation:
        runs += [RunSpec("validation", n, "sine", f, sine_amplitude(f, n), 2.0) for n, f in val]
    if friction:
        runs = friction_design() + runs
    return runs


def validation_design(*, quick: bool = False, settings=(0, 15, 35)) -> list[RunSpec]:
    """Sines only (Section 5.3): a validation campaign for another damper or stack.

    Parameters
    ----------
    quick : bool
        Three frequencies instead of seven.
    settings : sequence of int
        Bleed needle settings [clicks].
    """
    freqs = (0.5, 1.0, 3.0) if quick else (0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 6.0)
    return [RunSpec("validation", n, "sine", f, sine_amplitude(f, n), 2.0) for n in settings for f in freqs]


def synthesize_run(params, spec: RunSpec, *, seed: int = 0, force_noise_N: float = DEFAULT_FORCE_NOISE_N,
                   position_noise_m: float = DEFAULT_POSITION_NOISE_M, sample_rate: float = DEFAULT_SAMPLE_RATE,
                   disturbance=None):
    """A rig-like measurement of *spec* on *params* (the run's n_c set), with role and speed in its metadata.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    spec : RunSpec
        The run.
    seed : int
        Seed of the noise.
    force_noise_N : float
        RMS of the load-cell noise [N].
    position_noise_m : float
        RMS of the LVDT noise [m].
    sample_rate : float
        Sampling rate [Hz].
    disturbance : None, bool, float or damperlab.measurements.Disturbance
        A sinusoidal force disturbance (:func:`damperlab.measurements.synthesize`).
    """
    # a type without the bleed needle (a remote reservoir's adjusters) is measured at its own settings
    p = params.replace(n_c=spec.n_c) if "n_c" in params.values else params
    m = synthesize(p, spec.excitation(), seed=seed, force_noise_N=force_noise_N,
                   position_noise_m=position_noise_m, sample_rate=sample_rate, disturbance=disturbance)
    meta = dict(m.metadata)
    meta.update({"role": spec.role, "run": spec.name})
    if spec.kind == "triangle":
        meta["velocity_mps"] = spec.value
    return m.replace(metadata=meta)


def write_campaign(params, outdir: str | Path, design: list[RunSpec] | None = None, *, seed: int = 0,
                   name: str | None = None, progress=None, **noise) -> Path:
    """Synthesize every run of *design* (default :func:`standard_design`) into *outdir* with a manifest.

    Run i gets noise seed ``seed + i``. Returns the manifest's path.

    Parameters
    ----------
    params : DamperParams
        The damper to synthesize the runs of.
    outdir : str or pathlib.Path
        The campaign folder to write.
    design : list of RunSpec, optional
        The runs (None: :func:`standard_design`).
    seed : int
        Noise seed of the first run; run i gets ``seed + i``.
    name : str, optional
        Name of the campaign (None: from the damper's name).
    progress : callable, optional
        Called with each run's name when it is written.
    noise : Any
        Options of the synthetic rig: ``force_noise_N`` [N], ``position_noise_m`` [m], ``sample_rate`` [Hz],
        ``disturbance``.
    """
    design = standard_design() if design is None else design
    with atomic_folder(outdir, "--out (campaign folder)", last=("campaign.toml",)) as tmp:
        entries = []
        for i, spec in enumerate(design):
            m = synthesize_run(params, spec, seed=seed + i, **noise)
            f = f"{spec.name}.csv"
            m.to_csv(tmp / f)
            entries.append({"file": f, "role": spec.role, "n_c": spec.n_c, "excitation": m.metadata["excitation"]})
            if progress:
                progress(spec.name)
        note = (f"synthetic campaign of damper {params.name} (damperlab synthetic rig, seed {seed}); "
                "the runs are model output plus sensor noise, not measurements")
        write_manifest(tmp / "campaign.toml", name or f"{params.name} synthetic campaign", params.name,
                       entries, note)
    return Path(outdir) / "campaign.toml"


__all__ = ["RunSpec", "standard_design", "friction_design", "validation_design", "synthesize_run", "write_campaign",
           "triangle_amplitude"]
