"""``damperlab export``: a damper set (bundled, a TOML file or what ``fit`` / ``identify`` wrote) in the formats of
the neighbouring tools, one function: :func:`export_damper`.

- ``dpr``: the TeimOrbit damper property file of the set's gas-compensated steady curve over +-v_max
  (:mod:`damperlab.analysis.dpr`; Adams Car, SIMPACK, MotionSolve's AutoDamper).
- ``mat``: the same curve as MATLAB variables ``v_mps`` and ``F_N`` (damperlab's convention: + compression, F
  negative in compression, (4.5)), its sidecar naming the source and the stroke, as ``pvp --lut`` writes a table.
- ``fmu``: an FMI 2.0 co-simulation FMU of the dynamic model (:mod:`damperlab.analysis.fmu`).
"""
from __future__ import annotations

from pathlib import Path

from ..conventions import ExportFormat, choose
from ..errors import DamperlabError
from .dpr import steady_curve, write_dpr
from .fmu import build_fmu

#: the extension each export format writes
EXPORT_SUFFIXES = {f".{f.value}": f.value for f in ExportFormat}


def export_damper(params, fmt: ExportFormat | str, path: str | Path) -> Path:
    """Write *params* as *fmt* to *path* (its extension must name the format); returns the path written.

    Parameters
    ----------
    params : DamperParams
        The damper set, overrides applied.
    fmt : ExportFormat or {"dpr", "fmu", "mat"}
        What to write (module docstring).
    path : str or pathlib.Path
        The file; its extension must be ``.dpr``, ``.fmu`` or ``.mat`` as *fmt* says.
    """
    fmt = choose(ExportFormat, fmt, "--format")
    path = Path(path)
    if path.suffix.lower() != f".{fmt.value}":
        raise DamperlabError(f"--out {path}: --format {fmt.value} writes a .{fmt.value} file; name it so (got "
                             f"{path.suffix or 'no extension'})")
    if fmt is ExportFormat.DPR:
        return write_dpr(params, path)
    if fmt is ExportFormat.MAT:
        meta = {"damper": params.name, "x_max_m": round(float(params.x_max), 9)}
        if getattr(params, "L_ext", None):
            meta["L_ext_m"] = round(float(params.L_ext), 9)      # ``ride --damper lut:FILE.mat`` rides with it
        return steady_curve(params).to_csv(path, meta)
    return build_fmu(params, path)


__all__ = ["EXPORT_SUFFIXES", "export_damper"]
