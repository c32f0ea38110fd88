"""``damperlab pvp``: peak velocity plot (Section 2.2.2, Fig. 2.4) from the model or from periodic runs.

Runs may be files or folders (every export in them). With a profile, runs are grouped by the settings from
their file names (``--group-by lsc,hsc`` picks the fields) into one PVP curve per setting, overlaid in one
figure, and the CSV carries the settings as columns. With ``--damper`` beside runs, the model's PVP is drawn
for each group at that group's own settings (those the damper set has keys for). Several ``--damper`` values and
``--set KEY=V1,V2`` sweeps give one model PVP each, overlaid, with the columns ``damper`` and the swept keys in
the CSV. Also writes the velocity-to-force look-up table of Section 6.2.2 (``--lut``).
"""
from __future__ import annotations

import argparse
from pathlib import Path

from ..conventions import Convention
from ..errors import DamperlabError
from ..params.damper import default_amplitude
from ..plotting import check_figure_path
from ..units import parse_quantity
from .common import add_cycle_args, add_filter_args, emit_json, process_files
from .rig_args import add_convention_args, convention, gas_request, run_settings, write_rows
from .variants import add_variant_args, variants_from_args


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("pvp", help="peak velocity plot (PVP) from the model (--damper) or from sine runs (RUN.csv)",
                       description="Force at peak velocity, compression and rebound separately, against |v| "
                                   "(thesis Section 2.2.2, Fig. 2.4). Either simulate sines of one amplitude with "
                                   "--damper/--amplitude/--freqs, or give measured sine runs (each filtered and "
                                   "cycle-averaged as `damperlab process`). Prints a JSON summary.")
    p.add_argument("runs", nargs="*", metavar="RUN_OR_FOLDER",
                   help="measured periodic runs at one amplitude, or folders of them")
    add_variant_args(p, required=False)
    p.add_argument("--amplitude", metavar="A_M",
                   help="sine amplitude for --damper, e.g. 0.039 or '39 mm' (default: half the stroke, x_max/2)")
    p.add_argument("--freqs", metavar="F1,F2,...",
                   help="excitation frequencies for --damper in Hz (default: the look-up-table set of Section "
                        "6.2.2, 15 frequencies from 0.1 to 2.5 Hz)")
    add_filter_args(p, cutoff_default="220")
    add_cycle_args(p)
    p.add_argument("--out", required=True, metavar="PVP.csv", help="write columns v_peak_mps, F_N, direction, freq_hz (several dampers "
                                                                   "or a sweep: damper and the swept keys first)")
    p.add_argument("--plot", metavar="PNG", help="PVP figure (Fig. 2.4)")
    p.add_argument("--lut", metavar="LUT.csv",
                   help="also write the velocity-to-force look-up table (v_mps, F_N; + compression) of Section 6.2.2")
    p.add_argument("--group-by", metavar="FIELD,...",
                   help="group measured runs by these settings (file-name fields of the profile, or metadata keys) "
                        "into one PVP per setting (default with a profile: every setting the file names carry)")
    add_convention_args(p, gas=True)
    p.set_defaults(func=run)


def parse_freqs(text: str) -> list[float]:
    freqs = []
    for part in str(text).split(","):
        if not part.strip():
            raise DamperlabError(f"--freqs {text!r}: an empty entry; give frequencies as F1,F2,... e.g. 0.5,1,2")
        f = parse_quantity(part.strip(), name="--freqs", expected="frequency", default_unit="Hz")
        if not f > 0:
            raise DamperlabError(f"--freqs {text!r}: frequency {part.strip()!r} must be > 0")
        freqs.append(f)
    if len(set(freqs)) != len(freqs):
        raise DamperlabError(f"--freqs {text!r} repeats a frequency; each must be given once")
    return freqs


def run(args: argparse.Namespace) -> int:
    from ..analysis.characteristics import LUT_FREQS_HZ, pvp_from_model

    if not args.runs and not args.damper:
        raise DamperlabError("give measured runs (RUN.csv or FOLDER ...) or a model (--damper NAME)")
    if args.plot:
        check_figure_path(args.plot)                 # before any work
    if args.runs:
        return _run_measured(args)
    if args.group_by:
        raise DamperlabError("--group-by groups measured runs; give runs (RUN.csv or FOLDER)")
    summary: dict = {}
    variants = variants_from_args(args)
    freqs = list(LUT_FREQS_HZ) if args.freqs is None else parse_freqs(args.freqs)
    pvps = []
    for var in variants:
        params = var.params
        amp = default_amplitude(params, None if args.amplitude is None else
                                parse_quantity(args.amplitude, name="--amplitude", expected="length", default_unit="m"))
        if not 0.0 < amp <= default_amplitude(params):
            raise DamperlabError(f"--amplitude {amp * 1e3:.4g} mm must lie in (0, {default_amplitude(params) * 1e3:.4g}] "
                                 f"mm (half the stroke of {params.name})")
        pvps.append(pvp_from_model(params, freqs, amp))
    if len(variants) > 1:
        return _finish_variants(args, variants, pvps)
    summary.update(source="model", damper=variants[0].params.name, settings=variants[0].params.settings)
    _finish(args, pvps[0], summary, [], _stroke(variants[0].params))
    return 0


def _finish_variants(args, variants, pvps) -> int:
    """Several dampers or a sweep: one model PVP each, in one CSV (columns damper, the swept keys, ...) and
    overlaid in one figure (issue 9, item 6)."""
    from ..measurements.conventions import force_sign
    from ..plotting import plot_pvp_groups, save
    if args.lut:
        raise DamperlabError(f"--lut writes one look-up table, but {len(variants)} dampers/settings are given "
                             f"({'; '.join(v.label for v in variants)}); give one")
    conv = convention(args)
    sign = force_sign(conv)
    keys = list(dict.fromkeys(k for v in variants for k in v.columns()))
    rows, entries = [], []
    for var, pvp in zip(variants, pvps, strict=True):
        points = [{"freq_hz": f, "direction": d, "v_peak_mps": v, "F_N": sign * F}
                  for v, F, d, f in zip(pvp.v_peak, pvp.F, pvp.direction, pvp.freq, strict=True)]
        rows += [{**var.columns(), **pt} for pt in points]
        entries.append({**var.columns(), "label": var.label, "settings": var.params.settings,
                        "amplitude_m": pvp.amplitude, "points": points,
                        "warnings": list(pvp.warnings)})
    cols = [*keys, "v_peak_mps", "F_N", "direction", "freq_hz"]
    summary: dict = {"source": "model", "convention": conv, "swept": sorted({k for v in variants for k in v.swept}),
                     "output": str(write_rows(args.out, rows, cols, "PVP comparison", _convention_keys(conv))),
                     "variants": entries,
                     "warnings": [f"{v.label}: {w}" for v, p in zip(variants, pvps, strict=True) for w in p.warnings]}
    if args.plot:
        amp = pvps[0].amplitude
        title = ("PVP, simulated sines" + (f" of {amp * 1e3:.3g} mm" if amp else "") + ": "
                 + ", ".join(dict.fromkeys(v.damper for v in variants))
                 + (f" over {', '.join(summary['swept'])}" if summary["swept"] else ""))
        summary["plot"] = str(save(plot_pvp_groups([(v.label, _signed(p, sign)) for v, p in zip(variants, pvps, strict=True)],
                                                   title=title, convention=conv), args.plot, tight=False))
    emit_json(summary, omit_absent=True)
    return 0


def _convention_keys(conv: Convention) -> dict:
    from ..measurements.tables import convention_keys
    return convention_keys(conv)


def _stroke(params) -> dict:
    """The damper's stroke for a look-up table's sidecar (``ride --damper lut:FILE`` rides with it)."""
    from ..vehicle.dampers import stroke_of
    l_ext, x_max = stroke_of(params)
    return {"damper": params.name, "L_ext_m": round(l_ext, 9), "x_max_m": round(x_max, 9)}


def _signed(pvp, sign: float):
    import dataclasses
    return pvp if sign == 1.0 else dataclasses.replace(pvp, F=sign * pvp.F)


def _finish(args, pvp, summary: dict, file_warnings: list[str], stroke: dict | None = None) -> None:
    from ..measurements.conventions import force_sign

    conv = convention(args)
    sign = force_sign(conv)
    out = _signed(pvp, sign)
    pvp.to_csv(args.out, conv)
    d = out.to_dict()                   # the points in the chosen convention: the API's own JSON
    summary.update(label=d["label"], amplitude_m=d["amplitude_m"], output=str(Path(args.out)), convention=conv,
                   points=d["points"], warnings=file_warnings + d["warnings"])
    if args.plot:
        amp = f", amplitude {pvp.amplitude * 1e3:.3g} mm" if pvp.amplitude and "amplitude" not in pvp.label else ""
        from ..plotting import save
        summary["plot"] = str(save(out.plot(title=f"{pvp.label}{amp}", convention=conv), args.plot, tight=False))
    if args.lut:
        summary["lut"] = str(pvp.lookup_table().to_csv(args.lut, stroke))
    emit_json(summary, omit_absent=True)


def _group_keys(args, processed) -> list[str]:
    if args.group_by:
        keys = [k.strip() for k in args.group_by.split(",") if k.strip()]
        if not keys:
            raise DamperlabError(f"--group-by {args.group_by!r}: name at least one setting, e.g. lsc,hsc")
        for p in processed:
            st = {**p.measurement.metadata, **run_settings(p.measurement)}
            missing = [k for k in keys if k not in st]
            if missing:
                have = ", ".join(run_settings(p.measurement)) or "none (no profile pattern matched its name?)"
                raise DamperlabError(f"{p.measurement.label}: --group-by {missing[0]!r}: the run has no such setting; "
                                     f"its settings: {have}")
        return keys
    from ..measurements.settings import file_settings
    found: list[str] = []
    for p in processed:
        found += [k for k in file_settings(p.measurement.metadata) if k not in found and k != "n_c"]
    # only the settings that differ between runs make groups
    return [k for k in found if len({str(p.measurement.metadata.get(k)) for p in processed}) > 1]


def _run_measured(args) -> int:
    import dataclasses

    from ..analysis.characteristics import pvp_from_model, pvp_from_processed
    from ..measurements.conventions import force_sign, static_gas_force
    from ..measurements.settings import SettingsLog, params_for_run
    from ..params import parse_set_option
    from ..plotting import plot_pvp_groups, save

    if args.set and not args.damper:
        raise DamperlabError("--set changes a model parameter; it needs --damper")
    for name in ("amplitude", "freqs"):
        if getattr(args, name) is not None:
            raise DamperlabError(f"--{name} is for the model alone (--damper without runs); measured runs carry "
                                 "their own")
    conv = convention(args)
    sign = force_sign(conv)
    compensate, given_gas = gas_request(args)
    processed = process_files(args.runs, args)
    file_warnings = [f"{p.measurement.label}: {w}" for p in processed for w in p.summary()["warnings"]]
    gas_forces: dict[str, float] = {}
    if compensate:
        for p in processed:
            gas_forces[p.measurement.label] = (given_gas if given_gas is not None
                                               else static_gas_force(p.average.x, p.average.F))
    keys = _group_keys(args, processed)
    groups: dict[tuple, list] = {}
    for p in processed:
        st = {**p.measurement.metadata, **run_settings(p.measurement)}
        groups.setdefault(tuple(st.get(k) for k in keys), []).append(p)
    pvps = []
    for gkey, members in sorted(groups.items(), key=lambda kv: tuple((0, v, "") if isinstance(v, (int, float))
                                                                    else (1, 0, str(v)) for v in kv[0])):
        pvp = pvp_from_processed(members)
        if compensate:
            per_point = [gas_forces[m.measurement.label] for m in members for _ in (0, 1)]
            pvp = dataclasses.replace(pvp, F=pvp.F - per_point)
        name = ", ".join(f"{k}={v}" for k, v in zip(keys, gkey, strict=True))
        pvps.append((name, dict(zip(keys, gkey, strict=True)), pvp, members))
    models = []
    log = SettingsLog()
    if args.damper:
        variants = variants_from_args(args)
        for var in variants:
            base = var.params
            explicit = {**parse_set_option([s for s in args.set if "," not in s.partition("=")[2]]), **var.swept}
            for name, _st, pvp, members in pvps:
                params, applied = params_for_run(base, members[0].measurement, explicit, log)
                for other in members[1:]:
                    params_for_run(base, other.measurement, explicit, log)
                freqs = sorted({float(m.average.freq) for m in members})
                amp = min(float(pvp.amplitude or default_amplitude(base)), default_amplitude(base))
                model = pvp_from_model(params, freqs, amp)
                tag = var.label if len(variants) > 1 else ""
                models.append((name, applied, model, tag))
    from ..measurements.channels import describe_guess
    summary: dict = {"source": "measured runs", "runs": [p.measurement.label for p in processed],
                     "columns": {p.measurement.label: describe_guess(p.measurement) for p in processed},
                     "synthetic": any(p.measurement.synthetic for p in processed),
                     "cutoff_hz": [p.record.cutoff_hz for p in processed], "order": processed[0].record.order,
                     "n_avg": [p.average.cycles_in for p in processed], "convention": conv,
                     "group_by": keys}
    if compensate:
        summary["gas_force_N"] = {k: sign * v for k, v in gas_forces.items()}
        summary["gas_force_source"] = ("given (--gas-force)" if given_gas is not None
                                       else "measured: the mean force at the two zero-velocity reversals")
    if len(pvps) == 1 and not keys and not models:
        _finish(args, pvps[0][2], summary, file_warnings)
        return 0
    if args.lut:
        if len(pvps) > 1:
            raise DamperlabError(f"--lut writes one look-up table, but the runs make {len(pvps)} PVP groups "
                                 f"({'; '.join(n for n, *_ in pvps)}); give the runs of one setting")
        summary["lut"] = str(pvps[0][2].lookup_table().to_csv(args.lut))
    rows = []
    for _name, st, pvp, _members in pvps:
        for v, F, d, f in zip(pvp.v_peak, pvp.F, pvp.direction, pvp.freq, strict=True):
            rows.append({**st, "source": "measured", "v_peak_mps": v, "F_N": sign * F, "direction": d,
                         "freq_hz": f})
    for name, _applied, model, tag in models:
        st = next(s for n, s, *_ in pvps if n == name)
        source = f"model {tag or model.label.split(',')[0].replace('PVP of ', '')}"
        for v, F, d, f in zip(model.v_peak, model.F, model.direction, model.freq, strict=True):
            rows.append({**st, "source": source,
                         "v_peak_mps": v, "F_N": sign * F, "direction": d, "freq_hz": f})
    cols = [*keys, "source", "v_peak_mps", "F_N", "direction", "freq_hz"]
    summary["output"] = str(write_rows(args.out, rows, cols, "PVP table", _convention_keys(conv)))
    summary["groups"] = [{"settings": st, "runs": [m.measurement.label for m in members],
                          "amplitude_m": pvp.amplitude,
                          "points": _signed(pvp, sign).to_dict()["points"],
                          "warnings": list(pvp.warnings)} for name, st, pvp, members in pvps]
    if models:
        summary["model"] = [{"group": name, "settings_from_files": applied, **({"variant": tag} if tag else {}),
                             "points": _signed(m, sign).to_dict()["points"]}
                            for name, applied, m, tag in models]
    summary["warnings"] = file_warnings + [w for *_, pvp, _m in pvps for w in pvp.warnings] + log.warnings
    if args.plot:
        title = f"PVP of {len(processed)} run(s)" + (f", grouped by {', '.join(keys)}" if keys else "") + \
            (", static gas force subtracted" if compensate else "")
        curves = [(name or "all runs", _signed(pvp, sign)) for name, st, pvp, members in pvps]
        model_curves = [(", ".join(x for x in (f"model {tag}" if tag else "model", name) if x), _signed(m, sign))
                        for name, applied, m, tag in models]
        summary["plot"] = str(save(plot_pvp_groups(curves, models=model_curves, title=title, convention=conv),
                                   args.plot, tight=False))
    emit_json(summary, omit_absent=True)
    return 0
