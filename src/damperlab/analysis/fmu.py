"""An FMI 2.0 co-simulation FMU of the dynamic damper model (chapter 4), built with pythonfmu.

The FMU has one input, the rod position ``x`` [m] from full extension (positive in compression, as
``simulate --trajectory`` takes it), one output, the damper force ``F`` [N] in the thesis' convention ((4.5):
negative in compression), and the set's adjusters (clicks) and ``p_gas0`` [Pa] as tunable-at-start parameters.

Inside, :class:`ModelStepper` advances the model's states with the same compiled RK4 step as
:func:`damperlab.simulate` (:mod:`damperlab.solve.kernels`, Section 5.1; stiffness substeps as the solver takes
them) at the model's own step (1e-4 s for the thesis' damper) within each communication step. The rod's position
within a step is the parabola through the last three inputs (the input at the step's start and the two before),
carried on to the step's end, and its velocity is that parabola's slope: FMI 2.0 gives a co-simulation slave its
input at the start of a step only.

**A pythonfmu FMU runs Python**: the FMU holds the set (a TOML file and its stack files in its resources) and a
small Python slave that imports damperlab; the importing tool must find a Python (the one pythonfmu's binary
loads) with damperlab, numba and pythonfmu installed. It was tried with fmpy only.
"""
from __future__ import annotations

import hashlib
import math
import shutil
import tempfile
from pathlib import Path

from ..errors import DamperlabError
from ..extras import require
from ..models import model_of
from ..outputs import write_bytes
from ..params import load_damper
from ..params.export import export_set
from ..solve import default_dt
from ..solve.kernels import solver_kernels

#: the FMU's model name and the slave class pythonfmu builds
SLAVE_CLASS = "DamperlabDamper"
#: the set file inside the FMU's resources
SET_FILE = "damper.toml"


class ModelStepper:
    """The damper model advanced one communication step at a time from a position input (module docstring).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    dt : float, optional
        The model's RK4 step [s] (None: the model's default, 1e-4 s for the thesis' damper).
    """

    def __init__(self, params, dt: float | None = None):
        self.params = params
        self.model = model_of(params)
        self.const = self.model.constants(params)
        self.c = self.const.array
        self.kernels = solver_kernels(self.model)
        self.dt = default_dt(params) if dt is None else float(dt)
        self.y: tuple[float, ...] = ()
        self.history: list[tuple[float, float]] = []
        self.m_sub = 1
        self._fit = (0.0, 0.0, 0.0, 0.0)

    def start(self, t0: float, x0: float) -> None:
        """Rest at the model's static equilibrium at *x0* (as :func:`damperlab.simulate` starts).

        Parameters
        ----------
        t0 : float
            Start time [s].
        x0 : float
            Rod position [m] from full extension.
        """
        self._check_x(x0)
        self.y = tuple(float(v) for v in self.model.initial_state(self.const, max(x0, 0.0)))
        self.history = [(float(t0), float(x0))]
        self.m_sub = 1
        self._refit()

    def _check_x(self, x: float) -> None:
        if not (math.isfinite(x) and -1e-9 <= x <= self.params.x_max + 1e-9):
            raise DamperlabError(f"FMU input x = {x!r} m lies outside the stroke 0..{self.params.x_max:g} m of "
                                 f"{self.params.name}")

    def kinematics(self, t: float) -> tuple[float, float]:
        """(x [m], v [m/s]) at *t* from the parabola through the last three inputs (fewer at the start).

        Parameters
        ----------
        t : float
            Time [s], within or after the inputs.
        """
        t_last, c0, c1, c2 = self._fit
        s = t - t_last
        return c0 + s * (c1 + s * c2), c1 + 2.0 * c2 * s

    def _refit(self) -> None:
        """The parabola x = c0 + c1 s + c2 s^2, s = t - t_last, through the last (up to) three inputs."""
        pts = self.history[-3:]
        t2, x2 = pts[-1]
        if len(pts) == 1:
            self._fit = (t2, x2, 0.0, 0.0)
            return
        t1, x1 = pts[-2]
        d1 = (x2 - x1) / (t2 - t1)
        if len(pts) == 2:
            self._fit = (t2, x2, d1, 0.0)
            return
        t0, x0 = pts[0]
        c2 = (d1 - (x1 - x0) / (t1 - t0)) / (t2 - t0)           # divided differences (Newton's form)
        self._fit = (t2, x2, d1 + c2 * (t2 - t1), c2)

    def force(self, t: float) -> float:
        """The damper force [N] at *t* (negative in compression, (4.5)).

        Parameters
        ----------
        t : float
            Time [s] (the model's state is the one at the last step's end).
        """
        x, v = self.kinematics(t)
        return float(self.model.module.force(x, v, *self.y, self.c))

    def step(self, t: float, h: float, x: float) -> float:
        """Take the input *x* at *t* and advance the states to t + h; returns the force there.

        Parameters
        ----------
        t : float
            The step's start [s].
        h : float
            The communication step [s], > 0.
        x : float
            The rod position at *t* [m].
        """
        if not self.y:
            self.start(t, x)
        else:
            self._check_x(x)
            if t > self.history[-1][0] + 1e-12:
                self.history = [*self.history[-2:], (float(t), float(x))]
            else:                               # the input set again at the same instant: the latest holds
                self.history[-1] = (self.history[-1][0], float(x))
            self._refit()
        n = max(1, int(math.ceil(h / self.dt - 1e-9)))
        dt = h / n
        y = self.y
        k = self.kernels
        for i in range(n):
            ta = t + i * dt
            hs = dt / self.m_sub
            worst = 0.0
            for j in range(self.m_sub):
                a = ta + j * hs
                xa, va = self.kinematics(a)
                xb, vb = self.kinematics(a + 0.5 * hs)
                xc, vc = self.kinematics(a + hs)
                *ys, ratio = k.rk4_step(xa, va, xb, vb, xc, vc, hs, *y, self.c)
                worst = max(worst, ratio)
                *ys, _which = k.m_clamp(*ys, self.c)
                y = tuple(float(v) for v in ys)
                if not all(math.isfinite(v) for v in y):
                    raise DamperlabError(f"FMU of {self.params.name}: the model's state became non-finite at "
                                         f"t = {a + hs:g} s; give a smaller communication step or a slower motion")
            self.m_sub = int(k.substeps_next(self.m_sub, worst))
        self.y = y
        return self.force(t + h)


def adjusters(params) -> dict[str, int]:
    """The adjuster positions of *params* that become FMU parameters (its ``[settings]``, clicks).

    Parameters
    ----------
    params : DamperParams
        The damper set.
    """
    return {k: int(v) for k, v in dict(getattr(params, "settings", {}) or {}).items()}


_SLAVE = '''"""The FMU slave of damperlab (generated by damperlab.analysis.fmu.build_fmu): runs the Python model."""
from pathlib import Path

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

from damperlab.analysis.fmu import slave_model

ADJUSTERS = {adjusters!r}


class {name}(Fmi2Slave):
    author = "damperlab"
    description = {description!r}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.x = 0.0
        self.F = 0.0
        self.p_gas0 = {p_gas0!r}
        for key, value in ADJUSTERS.items():
            setattr(self, key, value)
        self.stepper = None
        self.register_variable(Real("x", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                                    description="rod position from full extension [m], positive in compression"))
        self.register_variable(Real("F", causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                                    description="damper force [N], negative in compression (thesis (4.5))"))
        self.register_variable(Real("p_gas0", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.tunable, description="gas pre-charge [Pa]"))
        for key in ADJUSTERS:
            self.register_variable(Integer(key, causality=Fmi2Causality.parameter,
                                           variability=Fmi2Variability.tunable, description="adjuster [clicks]"))

    def exit_initialization_mode(self):
        settings = {{key: int(getattr(self, key)) for key in ADJUSTERS}}
        self.stepper = slave_model(Path(self.resources) / {set_file!r}, settings, float(self.p_gas0))
        self.stepper.start(0.0, float(self.x))
        self.F = self.stepper.force(0.0)

    def do_step(self, current_time, step_size):
        self.F = self.stepper.step(float(current_time), float(step_size), float(self.x))
        return True
'''


def slave_model(set_file: str | Path, settings: dict[str, int], p_gas0: float) -> ModelStepper:
    """The stepper an FMU's slave runs: the set in its resources at the parameters the importer gave.

    Parameters
    ----------
    set_file : str or pathlib.Path
        The set's TOML file in the FMU's resources.
    settings : dict of str to int
        Adjuster positions [clicks].
    p_gas0 : float
        Gas pre-charge [Pa].
    """
    return ModelStepper(load_damper(str(set_file), {**settings, "p_gas0": p_gas0}))


def build_fmu(params, path: str | Path) -> Path:
    """Build the FMI 2.0 co-simulation FMU of *params* with pythonfmu (module docstring); returns the path.

    Parameters
    ----------
    params : DamperParams
        The damper set, overrides applied (its values are the FMU's defaults).
    path : str or pathlib.Path
        The .fmu file to write (atomically).
    """
    require("pythonfmu", "fmi", f"--format fmu ({path})")
    from pythonfmu import FmuBuilder
    path = Path(path)
    ModelStepper(params)                 # the model compiles here: a set it cannot run is refused before building
    with tempfile.TemporaryDirectory(prefix="damperlab-fmu-") as tmp:
        work = Path(tmp)
        res = work / "resources"
        files = export_set(params, res, name=Path(SET_FILE).stem,
                           description=f"{params.name}, exported by damperlab for an FMU")
        source = _SLAVE.format(name=SLAVE_CLASS, adjusters=adjusters(params), p_gas0=float(params.p_gas0),
                               set_file=SET_FILE, description=f"damperlab model of {params.name}: x [m] in, F [N] out")
        # the slave's module is named after its content: the importing Python caches a module by name, and two
        # damperlab FMUs of other sets in one process (a front and a rear damper) must not share one
        digest = hashlib.sha1((source + "".join(f.read_text(encoding="utf-8") for f in files)).encode()).hexdigest()
        script = work / f"damperlab_fmu_{digest[:12]}.py"
        script.write_text(source, encoding="utf-8")
        out = work / "out"
        out.mkdir()
        project = [str(f.parent if f.parent != res else f) for f in files]
        try:
            built = Path(FmuBuilder.build_FMU(script, dest=out, project_files=sorted(set(project))))
        except Exception as exc:                                  # pythonfmu's own errors name no type of theirs
            raise DamperlabError(f"--out {path}: pythonfmu could not build the FMU ({exc})") from None
        data = built.read_bytes()
        shutil.rmtree(out, ignore_errors=True)
    return write_bytes(path, data, "FMU")


__all__ = ["ModelStepper", "SLAVE_CLASS", "adjusters", "build_fmu", "slave_model"]
