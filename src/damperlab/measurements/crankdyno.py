"""A synthetic crank dyno: files in exactly the export format of issue 12, with a known truth.

The format, as a crank dyno's software writes it::

    Timestamp,Force (V),Force (N),Displacement (V),Displacement (mm),Temperature (V),Temperature (C)
    2025-11-14 20:09:00.563811,-0.018112,-1.8112,-4.401240,-44.0124,0.240633,24.0633
    ...

- wall-clock ISO time stamps (Python's ``str(datetime)``: microseconds, dropped
  on a whole second as Python does), every 1/300 s;
- force positive in compression; displacement increasing in compression, its
  zero nowhere near full extension (``zero_offset_mm``);
- a slider-crank excitation, crank radius r = 19 mm and connecting rod
  L = 152 mm: the compression from the crank's bottom dead centre is
  s(theta) = r (1 - cos theta) + L - sqrt(L^2 - r^2 sin^2 theta), so the motion
  holds a second harmonic of r / (4 L) = 3 % and is not a sine;
- a motor that spins up over the first few tenths of a second and whose
  speed then ripples a little (``ripple``: a slow wander plus a once-per-turn
  load ripple), so a period is a non-integer and varying number of samples;
- settings in the file name ``t<trial>_<HSC>_<HSR>_<LSC>_<LSR>_s<peak speed
  in/s>_n<cycles>_<gas psi>psi[_with_heat_gun].csv``.

The truth is damperlab's own damper model (:func:`damperlab.solve.simulate`)
driven by that motion (the gas charge from the file name; adjuster clicks
where the damper set has those keys), plus the static gas force's
rise with the housing temperature (ideal gas at constant volume:
dF = A_rod p_gas0 dT / T0), which makes the force-against-temperature figure
show something known. The temperature rises towards a steady value with the
heat the damper dissipates, faster with the heat gun. Channels in volts are
the engineering values through fixed gains, with their own offsets.
"""
from __future__ import annotations

import dataclasses
import datetime as _dt
import math
from pathlib import Path

import numpy as np

from ..errors import DamperlabError
from ..excitation import Trajectory
from ..outputs import check_sidecar, write_sidecar, write_text
from ..params import load_damper
from ..physics.temperature import params_at
from ..solve import default_dt, simulate
from .settings import param_keys

SAMPLE_RATE = 300.0                # Hz
CRANK_RADIUS = 0.019               # m
ROD_LENGTH = 0.152                 # m
HEADER = ("Timestamp,Force (V),Force (N),Displacement (V),Displacement (mm),Temperature (V),Temperature (C)")
FORCE_GAIN_N_PER_V = 100.0
DISP_GAIN_MM_PER_V = 10.0
TEMP_GAIN_C_PER_V = 100.0
IN = 0.0254
#: the file-name adjuster fields and the damper keys they set (those of the bundled crank-dyno-example profile:
#: the remote-reservoir adjusters); a damper set without a key simply does not feel that adjuster
DEFAULT_SETTING_KEYS = {"hsc": "n_hsc", "hsr": "n_hsr", "lsc": "n_lsc", "lsr": "n_lsr"}


def slider_crank(theta: np.ndarray, r: float = CRANK_RADIUS, L: float = ROD_LENGTH) -> np.ndarray:
    """Compression from the crank's bottom dead centre [m]: r (1 - cos theta) + L - sqrt(L^2 - r^2 sin^2 theta)."""
    return r * (1.0 - np.cos(theta)) + L - np.sqrt(L * L - (r * np.sin(theta)) ** 2)


def peak_speed_factor(r: float = CRANK_RADIUS, L: float = ROD_LENGTH) -> float:
    """max ds/dtheta / r: the peak slider speed is omega r times this (1 + r^2/(8 L^2) ... about 1.0078)."""
    th = np.linspace(0.0, math.pi, 200001)
    ds = np.gradient(slider_crank(th, r, L), th)
    return float(np.max(ds)) / r


@dataclasses.dataclass(frozen=True)
class CrankRun:
    """One generated run: its file, the settings in its name and the truth at the sample instants."""
    path: Path
    trial: int
    hsc: int
    hsr: int
    lsc: int
    lsr: int
    speed_inps: float
    cycles: int
    gas_psi: float
    heat_gun: bool
    t: np.ndarray                  # s from the first stamp
    x: np.ndarray                  # model convention: compression from full extension [m]
    v: np.ndarray                  # [m/s], + in compression
    F: np.ndarray                  # model convention: load-cell force, negative in compression [N]
    temperature_C: np.ndarray
    crank_hz: float                # mean crank frequency after the spin-up
    gas_force_N: float             # the static gas force at the start temperature, model convention (< 0)
    applied: dict = dataclasses.field(default_factory=dict)   # the settings the model was run with
    bdc: np.ndarray = dataclasses.field(default_factory=lambda: np.array([]))  # crank BDC times [s] (theta = 2 pi k)

    @property
    def name(self) -> str:
        return self.path.name


def file_name(trial: int, hsc: int, hsr: int, lsc: int, lsr: int, speed_inps: float, cycles: int, gas_psi: float,
              heat_gun: bool = False) -> str:
    speed = f"{speed_inps:g}"
    gas = f"{gas_psi:g}"
    return (f"t{trial}_{hsc}_{hsr}_{lsc}_{lsr}_s{speed}_n{cycles}_{gas}psi" + ("_with_heat_gun" if heat_gun else "")
            + ".csv")


def _apply_settings(params, settings: dict[str, float]):
    """(the damper set with those settings it has keys for, the settings used): p_gas0 always, adjusters
    where the set has them."""
    fields = param_keys(params)
    use = {k: v for k, v in settings.items() if k in fields}
    return (params.replace(**use) if use else params), use


def generate(folder: str | Path, *, damper="tfx-baseline", trial: int = 1, hsc: int = 10, hsr: int = 10,
             lsc: int = 10, lsr: int = 10, speed_inps: float = 5.0, cycles: int = 20, gas_psi: float = 150.0,
             heat_gun: bool = False, start: str = "2025-11-14 20:09:00.563811", ripple: float = 0.01,
             spin_up_s: float = 0.4, force_noise_N: float = 3.0, position_noise_mm: float = 0.01,
             temperature_noise_C: float = 0.03, ambient_C: float = 24.0, zero_offset_mm: float = -44.0,
             x_offset_mm: float = 0.0, seed: int | None = 0, dt: float | None = None,
             setting_keys: dict[str, str] | None = None, sidecar: bool = True,
             oil_C: float | None = None) -> CrankRun:
    """Write one crank-dyno run into *folder* (name from the settings) and return it with its truth.

    *speed_inps* is the peak slider speed [in/s] the crank turns for (about 1 Hz at 5 in/s);
    *cycles* the number of turns recorded after the spin-up; *x_offset_mm* how far into the damper's
    stroke the crank's bottom dead centre lies (0: at full extension). *setting_keys* maps the file-name
    adjusters (hsc, hsr, lsc, lsr) to damper keys (default :data:`DEFAULT_SETTING_KEYS`; e.g. ``{"lsc": "n_c"}``
    for a mono-tube whose bleed needle is the low-speed adjuster). *sidecar* writes ``<file>.json`` beside
    the export (whose format has no room for metadata) saying that the run is synthetic and what made it.
    *oil_C*: the run is made at this oil and gas temperature (:func:`damperlab.physics.temperature.params_at`:
    Walther's viscosity, the oil's expansion, the charge's pressure from its value at T_ref_C on the file name)
    and the recorded temperature's median is *oil_C* (it still rises with the heat dissipated); None: the
    set's own viscosity, the temperature rising from *ambient_C*.
    """

    for name, val in (("speed_inps", speed_inps), ("gas_psi", gas_psi), ("ripple", ripple)):
        if not (isinstance(val, (int, float)) and math.isfinite(val) and val >= 0):
            raise DamperlabError(f"crank dyno: {name} = {val!r} must be a finite number >= 0")
    if speed_inps <= 0:
        raise DamperlabError(f"crank dyno: speed {speed_inps!r} in/s must be > 0")
    if isinstance(cycles, bool) or int(cycles) != cycles or cycles < 2:
        raise DamperlabError(f"crank dyno: cycles {cycles!r} must be a whole number >= 2")
    params = load_damper(damper) if isinstance(damper, (str, Path)) else damper
    psi = 4.4482216152605 / IN ** 2
    keys = dict(DEFAULT_SETTING_KEYS if setting_keys is None else setting_keys)
    settings: dict[str, float] = {"p_gas0": gas_psi * psi}
    for field, value in (("hsc", hsc), ("hsr", hsr), ("lsc", lsc), ("lsr", lsr)):
        if field in keys:
            settings[keys[field]] = value
    params, applied = _apply_settings(params, settings)
    if oil_C is not None:
        if not (isinstance(oil_C, (int, float)) and math.isfinite(oil_C) and -60.0 <= oil_C <= 200.0):
            raise DamperlabError(f"crank dyno: oil temperature {oil_C!r} degC must be a number from -60 to 200")
        params = params_at(params, float(oil_C))
    r, L = CRANK_RADIUS, ROD_LENGTH
    omega0 = speed_inps * IN / (r * peak_speed_factor(r, L))
    f0 = omega0 / (2.0 * math.pi)
    duration = spin_up_s + cycles / f0 + 0.2 / f0
    rng = np.random.default_rng(seed)
    # crank angle on a fine grid: spin-up, slow wander of the motor speed, once-per-turn load ripple
    fine_dt = 1e-3
    tf = np.arange(int(duration / fine_dt) + 2) * fine_dt
    wander_f = 0.13 + 0.05 * rng.random()
    spin = 1.0 - np.exp(-tf / (spin_up_s / 3.0)) if spin_up_s > 0 else np.ones_like(tf)
    theta = np.zeros_like(tf)
    w = np.empty_like(tf)
    th = 0.0
    for i in range(tf.size):              # the load ripple depends on the angle: integrate omega(t, theta)
        w[i] = omega0 * spin[i] * (1.0 + ripple * math.sin(2 * math.pi * wander_f * tf[i] + 1.0)
                                   + 0.5 * ripple * math.sin(2.0 * th))
        theta[i] = th
        th += w[i] * fine_dt
    x_fine = x_offset_mm * 1e-3 + slider_crank(theta, r, L)
    traj = Trajectory(tf, x_fine, label=f"slider-crank {r * 1e3:g} mm / {L * 1e3:g} mm at {f0:.3g} Hz")
    step = default_dt(params) if dt is None else dt
    res = simulate(params, traj, dt=step)
    ts = np.arange(int(math.floor((tf[-1] - 2 * fine_dt) * SAMPLE_RATE)) + 1) / SAMPLE_RATE
    x = np.interp(ts, res.t, res.x)
    v = np.interp(ts, res.t, res.v)
    F_model = np.interp(ts, res.t, res.F)
    # temperature: first-order rise with the dissipated power; the heat gun adds heat from outside
    P = np.abs(np.interp(ts, res.t, res.F * res.v))
    tau = 120.0
    rise_per_J = 0.004 if not heat_gun else 0.004
    gun = 0.25 if heat_gun else 0.0                 # K/s from the heat gun
    temp = np.empty_like(ts)
    T = ambient_C
    dts = 1.0 / SAMPLE_RATE
    for i in range(ts.size):
        temp[i] = T
        T += dts * (rise_per_J * P[i] + gun - (T - ambient_C) / tau)
    if oil_C is not None:                 # the run was made at oil_C: the record's median temperature is oil_C
        shift = float(oil_C) - float(np.median(temp))
        temp += shift
        ambient_C += shift
    A_rod = math.pi / 4.0 * params.D_rod ** 2
    gas_N = -A_rod * (params.p_gas0 - params.p_0)       # model convention: the gas pushes the rod out (< 0)
    F_true = F_model + gas_N * (temp - ambient_C) / (ambient_C + 273.15) - 0.0
    F_meas = F_true + rng.normal(0.0, force_noise_N, ts.size)
    disp_mm = (x * 1e3 + zero_offset_mm) + rng.normal(0.0, position_noise_mm, ts.size)
    temp_meas = temp + rng.normal(0.0, temperature_noise_C, ts.size)
    force_file = -F_meas                                  # the dyno: positive in compression
    t0 = _dt.datetime.fromisoformat(start)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / file_name(trial, hsc, hsr, lsc, lsr, speed_inps, cycles, gas_psi, heat_gun)
    lines = [HEADER]
    us = np.rint(ts * 1e6).astype(np.int64)
    for k in range(ts.size):
        stamp = t0 + _dt.timedelta(microseconds=int(us[k]))
        fn, dm, tc = force_file[k], disp_mm[k], temp_meas[k]
        lines.append(f"{stamp},{fn / FORCE_GAIN_N_PER_V:.6f},{fn:.4f},{dm / DISP_GAIN_MM_PER_V:.6f},{dm:.4f},"
                     f"{tc / TEMP_GAIN_C_PER_V:.6f},{tc:.4f}")
    # the export format is kept exactly (no mark line); the sidecar says it is damperlab's (damperlab.outputs)
    if sidecar:
        check_sidecar(path, "crank-dyno file")
    write_text(path, "\n".join(lines) + "\n", "crank-dyno file")
    if sidecar:
        side = {"synthetic": True, "generator": "damperlab crank-dyno generator (model run plus sensor noise), "
                                               "not a measurement", "damper": params.name,
                "model_settings": ", ".join(f"{k}={v:g}" for k, v in applied.items()), "seed": str(seed)}
        write_sidecar(path, side, "crank-dyno file")
    steady = ts > spin_up_s * 2
    f_mean = float(np.mean(np.interp(ts[steady], tf, w))) / (2 * math.pi)
    turns = np.arange(1, int(theta[-1] / (2 * math.pi)) + 1) * 2 * math.pi
    bdc = np.interp(turns, theta, tf)
    bdc = bdc[bdc <= ts[-1]]
    return CrankRun(path, trial, hsc, hsr, lsc, lsr, float(speed_inps), int(cycles), float(gas_psi), heat_gun,
                    ts, x, v, F_true, temp, f_mean, gas_N, applied, bdc)


def generate_folder(folder: str | Path, *, speeds_inps=(2.0, 4.0, 6.0, 8.0, 10.0), lsc_settings=(5, 15),
                    cycles: int = 12, gas_psi: float = 150.0, damper="tfx-baseline", seed: int = 0,
                    **kwargs) -> list[CrankRun]:
    """A folder of runs: every speed at each LSC setting (a PVP per setting), trials numbered in order."""
    runs = []
    trial = 1
    for lsc in lsc_settings:
        for s in speeds_inps:
            runs.append(generate(folder, damper=damper, trial=trial, lsc=int(lsc), speed_inps=float(s),
                                 cycles=cycles, gas_psi=gas_psi, seed=seed + trial, **kwargs))
            trial += 1
    return runs
