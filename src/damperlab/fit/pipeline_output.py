"""Writing a fitted damper: the parameter-set TOML of :func:`damperlab.fit.pipeline.fit_campaign` and
:func:`damperlab.fit.identification.identify`, and the source strings of the campaign fit's constants.

:func:`write_params_toml` writes a set that :func:`damperlab.params.load_damper` and every command accept;
:func:`fitted_sources` says, for each fitted constant, the campaign, its 95 % interval and R^2.
"""
from __future__ import annotations

import datetime as _dt
from pathlib import Path

from ..errors import DamperlabError
from ..models import model_of
from ..outputs import write_text
from ..params.damper import DamperParams
from ..params.export import set_text
from ..params.stackfile import DATA_DIR, find_stack_file
from ..physics.shimstack import resolve_stiffness
from .correlations import CONSTANTS
from .pipeline import CampaignFit, correlation_label


def write_params_toml(params, path: str | Path, *, name: str | None = None, description: str = "",
                      sources: dict[str, str] | None = None, meta: dict[str, str] | None = None) -> Path:
    """Write *params* as a parameter-set file that :func:`damperlab.params.load_damper` reads.

    Written by the one set writer, :func:`damperlab.params.export.set_text`, every value in SI to the last
    bit; *sources* replaces the source of some keys (the fitted constants). A shim stack given by a file
    reference is kept (a bundled stack by its bundled name, another by its absolute path); an inline stack is
    written as the stiffness k_s it resolves to (B.6), its source saying so. The set's damper type is written in ``[meta] type``;
    *meta* adds ``[meta]`` entries (key -> a TOML value written as given).

    Parameters
    ----------
    params : DamperParams
        The damper to write.
    path : str or pathlib.Path
        The parameter-set file (TOML).
    name : str, optional
        Name of the set (None: the file's stem).
    description : str
        Description of the set.
    sources : dict of str to str, optional
        Source strings replacing those of some keys.
    meta : dict of str to str, optional
        Further ``[meta]`` entries (key -> a TOML value written as given).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = Path(path)
    srcs = dict(params.sources)
    srcs.update(sources or {})
    values = dict(params.values)
    stacks = dict(params.stacks)
    stack_files: dict[str, str] = {}
    model = model_of(params)
    derived = model.derived(params, model.constants(params)) if params.stacks and model.derived else {}
    for direction, key, ai in (("compression", "k_s_c", "a_v_c"), ("rebound", "k_s_r", "a_v_r")):
        table = params.stacks.get(direction)
        if table is None:
            continue
        ref = table.get("file") if set(table) == {"file"} else None
        try:
            found = find_stack_file(ref) if ref is not None else None
        except DamperlabError:
            found = None
        if found is not None:        # keep the stack: a bundled one by its bundled name, others by absolute path
            bundled = str(found).startswith(str(DATA_DIR))
            stack_files[direction] = str(ref) if bundled else str(Path(str(found)).resolve()).replace("\\", "/")
        else:                        # an inline stack (or one relative to a folder not known here): its stiffness
            values[key] = resolve_stiffness(params, direction, derived[ai])
            srcs[key] = f"resolved from the {direction} shim stack of {params.name} (Appendix B, B.6)"
            del stacks[direction]
    written = DamperParams(name=params.name, sources=srcs, stacks=stacks, values=values, type=params.type)
    header = f"# damper parameter set written by damperlab on {_dt.datetime.now():%Y-%m-%d %H:%M}"
    text = set_text(written, name or path.stem, description or f"{params.name} with fitted loss correlations",
                    stack_files, meta=meta, header=header, exact=True)
    return write_text(path, text, "--out (fitted parameter set)")


def fitted_sources(fit: CampaignFit) -> dict[str, str]:
    """Source strings for the twelve fitted constants (campaign, 95 % CI, R^2).

    Parameters
    ----------
    fit : CampaignFit
        The campaign fit.
    """
    out = {}
    for key, c in fit.correlations.items():
        what, eq = correlation_label(key)
        for n in CONSTANTS:
            if n in c.fixed:
                out[f"{n}_{key}"] = (f"kept at the input value: campaign {fit.campaign} cannot identify it "
                                     f"({eq}, {what}; damperlab fit)")
                continue
            ident = "identified" if c.identifiable(n) else "NOT identifiable by this campaign"
            out[f"{n}_{key}"] = (f"fitted {eq} ({what}) by damperlab fit on campaign {fit.campaign}: 95 % CI "
                                 f"+-{c.ci95[n]:.3g}, {ident}, R^2 = {c.r2:.4f}")
    return out


__all__ = ["write_params_toml", "fitted_sources"]
