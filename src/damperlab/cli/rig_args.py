"""Options shared by the commands that read rig measurements: channels, profiles, folders, conventions, gas force."""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..conventions import Convention, Direction, choose
from ..errors import DamperlabError
from ..outputs import check_sidecar, write_columns, write_sidecar
from ..units import parse_quantity

SIDECAR_SUFFIXES = (".json",)


def add_read_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("reading the files (any export: CSV/text, Excel, .mat, HDF5, Parquet, LabVIEW TDMS, "
                             "ASAM MDF4)")
    g.add_argument("--columns", metavar="MAP",
                   help="which column is which, e.g. 'time=Timestamp,position=Displacement (mm),force=Force (N),"
                        "temperature=Temperature (C)'; a unit may follow a colon: 'position=Disp:mm' "
                        "(default: guessed from the names and units)")
    g.add_argument("--profile", metavar="NAME_OR_TOML",
                   help="dyno profile: bundled generic, damperlab or crank-dyno-example, or a TOML file (columns, "
                        "signs, zero and a file-name pattern whose fields become the run's settings)")
    g.add_argument("--force-positive", choices=[d.value for d in Direction],
                   help="the stroke in which the file's force is positive (default rebound: damperlab's own)")
    g.add_argument("--position-positive", choices=("compression", "extension"),
                   help="the direction in which the file's position grows (default compression)")
    g.add_argument("--position-zero", metavar="min|max|first|VALUE",
                   help="the file's position at full extension (VALUE in the column's unit unless one is given)")
    g.add_argument("--sheet", metavar="NAME_OR_INDEX", help="Excel sheet (default: the first)")
    g.add_argument("--group", metavar="NAME", help="TDMS or HDF5 group (default: the only TDMS group of channels; "
                                                   "the whole HDF5 file)")


def add_convention_args(p: argparse.ArgumentParser, *, gas: bool = False) -> None:
    p.add_argument("--convention", choices=[c.value for c in Convention], default=Convention.THESIS.value,
                   help="sign of the forces written: thesis (compression negative, as (4.5); default) or dyno "
                        "(compression positive, CVP in the first and third quadrants)")
    if gas:
        p.add_argument("--gas-compensate", action="store_true",
                       help="subtract the static gas force from the CVP and PVP: measured from each run (the mean of "
                            "the forces at the two zero-velocity reversals) or given with --gas-force")
        p.add_argument("--gas-force", metavar="N",
                       help="the static gas force to subtract, in the model's sign (negative: pushing the rod out), "
                            "e.g. -190 or '-0.19 kN'; implies --gas-compensate")


def read_options(args: argparse.Namespace):
    from ..measurements.channels import ReadOptions
    from ..measurements.profiles import load_profile

    profile = load_profile(getattr(args, "profile", None))
    return ReadOptions(columns=getattr(args, "columns", None), force_positive=getattr(args, "force_positive", None),
                       position_positive=getattr(args, "position_positive", None),
                       position_zero=getattr(args, "position_zero", None), sheet=getattr(args, "sheet", None),
                       group=getattr(args, "group", None), resample=bool(getattr(args, "resample", False)), profile=profile)


def expand_inputs(paths: list[str], args: argparse.Namespace) -> list[str]:
    """Files of the arguments, a folder standing for every run in it (the profile's glob, else every export)."""
    from ..measurements.profiles import load_profile
    from ..measurements.raw import ALL_SUFFIXES
    from ..measurements.readers import is_export

    profile = load_profile(getattr(args, "profile", None))
    out: list[str] = []
    for p in paths:
        path = Path(p)
        if path.is_dir():
            pattern = profile.glob if profile is not None else "*"
            files = sorted(f for f in path.glob(pattern) if f.is_file() and not f.name.startswith(".")
                           and is_export(f))
            if not files:
                raise DamperlabError(f"{path}: the folder holds no measurement files ({', '.join(ALL_SUFFIXES)}, "
                                     "also .gz)")
            out += [str(f) for f in files]
        else:
            out.append(p)
    return out


def convention(args: argparse.Namespace) -> Convention:
    """The ``--convention`` of a command (the thesis' where it has none), as a :class:`Convention`."""
    return choose(Convention, getattr(args, "convention", None) or Convention.THESIS, "--convention")


def gas_request(args: argparse.Namespace) -> tuple[bool, float | None]:
    """(compensate?, the given gas force or None to measure it)."""
    given = getattr(args, "gas_force", None)
    if given is not None:
        return True, parse_quantity(given, name="--gas-force", expected="force", default_unit="N")
    return bool(getattr(args, "gas_compensate", False)), None


def write_rows(path: str | Path, rows: list[dict[str, Any]], columns: list[str], what: str,
               metadata: dict[str, Any] | None = None) -> Path:
    """A table of *rows* (one dict each) with *columns*, in the format the extension names
    (:func:`damperlab.outputs.write_columns`); a value a row lacks is an empty cell. *metadata* (e.g. the sign
    of its forces) go into its JSON sidecar ``<file>.json``."""
    if metadata is not None:
        check_sidecar(path, what)
    out = write_columns(Path(path), {c: [r.get(c) for r in rows] for c in columns}, what)
    if metadata is not None:
        write_sidecar(path, metadata, what)
    return out


def run_settings(m) -> dict[str, Any]:
    """The settings a run's file name (profile fields) and metadata carry, for tables and legends."""
    from ..measurements.settings import file_settings

    out: dict[str, Any] = {}
    for k in str(m.metadata.get("filename_fields", "")).split(","):
        k = k.strip()
        if k and k in m.metadata:
            out[k] = m.metadata[k]
    for k, v in file_settings(m.metadata).items():
        out.setdefault(k, v)
    return out
