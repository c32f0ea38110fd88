"""The optional parts of damperlab and the one refusal when one is missing (issue 25: a lean core).

A bare ``pip install damperlab`` brings the core: the model, the command line, processing, fit, identify, ride
and design (numpy, scipy, numba, the plotting library, pandas, tqdm, tabulate: pyproject.toml's dependencies). The rest comes with an extra
(:data:`EXTRAS`, as ``[project.optional-dependencies]`` of pyproject.toml declares them); ``damperlab[all]``
brings them all. Every import of an extra's package goes through :func:`require`, so that a command whose
extra is missing says so in one line, with the ``pip install`` to run (a :class:`MissingExtraError`, which the
command line prints and exits 2 with).
"""
from __future__ import annotations

import importlib
from types import ModuleType

from .errors import DamperlabError

#: the extras: name -> what it is for and the packages it installs (distribution names, as pyproject.toml)
EXTRAS: dict[str, tuple[str, tuple[str, ...]]] = {
    "gui": ("the browser workbench (damperlab gui) over its lab store", ("nicegui", "SQLAlchemy")),
    "cluster": ("damperlab sweep: dask.distributed, its Zarr working store and its xarray Dataset",
                ("dask", "distributed", "xarray", "zarr", "h5netcdf")),
    "lab": ("the lab stores of the rig and of production testing, the QA report's PDF and workbook",
            ("SQLAlchemy", "psycopg", "weasyprint", "openpyxl")),
    "io": ("files beyond CSV and MAT: Excel, HDF5, Parquet, Zarr, NetCDF, LabVIEW TDMS, ASAM MDF4",
           ("openpyxl", "h5py", "pyarrow", "zarr", "h5netcdf", "nptdms", "asammdf")),
    "fmi": ("the FMI 2.0 co-simulation FMU of damperlab export --format fmu", ("pythonfmu",)),
    "docs": ("the documentation site (mkdocs build)", ("mkdocs-material", "mkdocstrings-python")),
}

#: how a message names an importable package (its distribution's own spelling)
_NAMES = {"sqlalchemy": "SQLAlchemy", "weasyprint": "WeasyPrint", "distributed": "dask.distributed"}


class MissingExtraError(DamperlabError):
    """A command needs a package of an extra that is not installed; the message names the extra and the
    ``pip install 'damperlab[EXTRA]'`` that brings it."""


def install_hint(extra: str) -> str:
    """The command that installs *extra*: ``pip install 'damperlab[EXTRA]'``.

    Parameters
    ----------
    extra : str
        One of :data:`EXTRAS` (or ``all``).
    """
    if extra not in EXTRAS and extra != "all":
        raise ValueError(f"extra {extra!r}: not one of {', '.join([*EXTRAS, 'all'])}")
    return f"pip install 'damperlab[{extra}]'"


def missing_message(module: str, extra: str, what: str, cause: ImportError | None = None) -> str:
    """The one line of a missing extra: ``WHAT needs PACKAGE, which is not installed: pip install ...``.

    Parameters
    ----------
    module : str
        The package that could not be imported (e.g. ``sqlalchemy``).
    extra : str
        The extra that brings it (:data:`EXTRAS`).
    what : str
        What needs it, as the sentence's subject (``damperlab gui``, ``reading run.xlsx``).
    cause : ImportError, optional
        The failed import: named in the line when another module than *module* was missing (a broken install).
    """
    name = _NAMES.get(module, module)
    line = f"{what} needs {name}, which is not installed: {install_hint(extra)}"
    missed = getattr(cause, "name", None)
    if cause is not None and (missed is None or missed.split(".")[0] != module.split(".")[0]):
        line += f" ({type(cause).__name__}: {' '.join(str(cause).split())})"
    return line


def require(module: str, extra: str, what: str) -> ModuleType:
    """Import *module*, a package of the extra *extra*; raise :class:`MissingExtraError` (one line naming the
    extra and its ``pip install``) when it cannot be imported.

    Parameters
    ----------
    module : str
        The module to import (``nicegui``, ``sqlalchemy``, ``dask.distributed``, ...).
    extra : str
        The extra that brings it (:data:`EXTRAS`).
    what : str
        What needs it, as the refusal's subject (``damperlab gui``, ``the lab store``, ``reading run.xlsx``).

    Returns
    -------
    types.ModuleType
        The imported module.
    """
    install_hint(extra)                  # an unknown extra is a programming error, also when the import works
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingExtraError(missing_message(module, extra, what, exc)) from None

