"""The main job, ``damperlab demo``: run the standard programme and write one HTML report.

The report is assembled from sections, each a function ``section(report, quick)``
named in ``SECTIONS`` as ``"module:function"``. Each part of damperlab
(model, shim stacks, rig data, ride, estimation) contributes its own section,
so this file only orders them.

The programme runs on the bundled baseline (tfx-baseline) unless a damper is
given (``damperlab demo --damper NAME_OR_TOML --set K=V``). :func:`run_demo`
then offers each section the keywords of :func:`section_inputs`; a section
takes the ones its signature names (``params``: the loaded damper, at its
settings), so a section
written as ``section(report, quick)`` still runs, and every section called
without them runs the baseline as before.

A section that needs an extra this installation lacks (the rig's lab store: ``lab``; the sweep: ``cluster``)
raises :class:`~damperlab.extras.MissingExtraError` before it writes anything; the report then says, in place of
the section, which extra it needs and the ``pip install`` that brings it, and goes on with the next.
"""
from __future__ import annotations

import importlib
import inspect
import re
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..extras import MissingExtraError
from ..params import describe_units, load_damper
from .html import Report

SECTIONS: list[str] = [
    "damperlab.report.model_section:section",
    "damperlab.report.types_section:section",
    "damperlab.report.shimstack_section:section",
    "damperlab.report.measurements_section:section",
    "damperlab.report.rig_section:section",
    "damperlab.report.dyno_section:section",
    "damperlab.report.ride_section:section",
    "damperlab.report.sweep_section:section",
    "damperlab.report.identify_section:section",
    "damperlab.report.qa_section:section",
    "damperlab.report.fit_section:section",
    "damperlab.report.physics_section:section",
]

#: the damper of the standard programme
DEFAULT_DAMPER = "tfx-baseline"
DEFAULT_TITLE = "damperlab demo report: TFX mono-tube baseline damper"


def is_default(params) -> bool:
    """True when *params* is None or equal to the bundled baseline as stored (the standard programme)."""
    if params is None:
        return True
    return params == load_damper(DEFAULT_DAMPER)


def file_part(name: str) -> str:
    """*name* made safe as part of a file name (a damper's name may come from the user's file)."""
    return re.sub(r"[^\w.-]+", "_", name)


def display_name(params) -> str:
    """The damper's set name and the values its ``--set`` overrides changed, for the report's text."""
    over = [k for k, src in params.sources.items() if src == "override (--set)"]
    if not over:
        return params.name
    units = describe_units()
    return params.name + " with " + ", ".join(
        f"{k} = {getattr(params, k):.4g}" + ("" if units[k] == "1" else f" {units[k]}") for k in over)


def damper_label(damper: str | Path | None = None, overrides: Mapping[str, Any] | None = None,
                 params=None) -> str:
    """How the report names a damper: its set name, the file it came from and the ``--set`` overrides."""
    spec = DEFAULT_DAMPER if damper is None else str(damper)
    name = params.name if params is not None else spec
    label = name if name == spec else f"{name} (from {spec})"
    if overrides:
        label += " with " + ", ".join(f"{k} = {v}" for k, v in overrides.items())
    return label


def section_inputs(damper: str | Path | None = None,
                   overrides: Mapping[str, Any] | None = None) -> tuple[dict[str, Any], str]:
    """The keywords offered to the sections and the damper's label, for *damper* (name or TOML) and *overrides*.

    ``params`` is the damper as loaded (``load_damper(damper, overrides)``), at its own settings
    (the set's ``[settings]`` under the overrides), which every section uses, the ride included.
    Raises DamperlabError on a bad damper or override, before anything is written.
    """
    spec = DEFAULT_DAMPER if damper is None else str(damper)
    over = dict(overrides or {})
    params = load_damper(spec, over)
    return {"params": params}, damper_label(spec, over, params)


def _call(fn, report: Report, quick: bool, inputs: Mapping[str, Any]) -> None:
    names: Mapping[str, Any]
    try:
        names = inspect.signature(fn).parameters
    except (TypeError, ValueError):        # a builtin or C function: no keywords offered
        names = {}
    fn(report, quick=quick, **{k: v for k, v in inputs.items() if k in names})


def run_demo(outdir: str | Path, *, quick: bool = False, damper: str | Path | None = None,
             overrides: Mapping[str, Any] | None = None, progress=print) -> Path:
    """Run every demo section into *outdir*; return the path of ``index.html``.

    *damper*: a bundled set name or a TOML file (default: tfx-baseline);
    *overrides*: ``--set`` style values applied on top of it. Without either
    the report is the standard one on the baseline.
    """
    inputs, label = section_inputs(damper, overrides)
    default = is_default(inputs["params"])
    report = Report(outdir, DEFAULT_TITLE if default else f"damperlab demo report: damper {label}")
    report.paragraph("Parameters marked 'representative' stand in for the thesis' confidential Table E.3; "
                     "measurements in this report are synthetic (generated by damperlab's rig model).",
                     note=True)
    if not default:
        report.paragraph(f"Damper of this report: {label}. The standard programme (model, shim stacks, rig "
                         "processing, ride) runs on it; the estimation section stays the known-truth "
                         f"demonstration on {DEFAULT_DAMPER}.", note=True)
    for done, spec in enumerate(SECTIONS, 1):
        module, func = spec.split(":")
        t0 = time.perf_counter()
        try:
            _call(getattr(importlib.import_module(module), func), report, quick, inputs)
        except MissingExtraError as exc:         # a lean install: this part of the programme is left out, said so
            part = module.rsplit(".", 1)[-1].removesuffix("_section")
            report.section(f"Left out: the {part} section",
                           f"This section needs an extra that is not installed here: {exc}.")
            progress(f"  {module.rsplit('.', 1)[-1]}: left out ({exc})")
            report.write(partial=(done, len(SECTIONS)))
            continue
        progress(f"  {module.rsplit('.', 1)[-1]}: {time.perf_counter() - t0:.1f} s")
        # keep a readable report even if a later section fails or the run is stopped, marked as incomplete
        # with what it holds: only the last write, after every section, is the finished report
        report.write(partial=(done, len(SECTIONS)))
    return report.write()
