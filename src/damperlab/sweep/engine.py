"""The sweep engine: every variant of a :class:`~damperlab.sweep.variants.Design` run as tasks on a
dask.distributed cluster (an embedded :class:`~dask.distributed.LocalCluster` with one worker process per
core by default, or an existing cluster at ``scheduler="tcp://HOST:PORT"``), the results streamed into a
Zarr working store as they finish, and the finished store written as an xarray Dataset (NetCDF or Zarr).

Memory stays bounded: at most a few batches per worker are in flight, and each finished batch goes
straight to the working store (``.NAME.sweep-work.zarr`` beside the output, flat over variants, with a
``done_`` flag per variant). A sweep that was killed leaves that store behind; ``resume=True`` reuses the
variants it holds when the damper, the variants and the task are the same (a fingerprint says so). The
final Dataset is copied from the store chunk by chunk (dask) through a temporary path and moved into place.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..errors import DamperlabError
from ..extras import require
from ..outputs import atomic_folder, atomic_path, check_output, check_output_folder
from ..params import DamperParams, load_damper
from ..progress import terminal_bar
from .tasks import BATCH_MIN, TaskSpec, parse_task, run_batch
from .variants import Design, Variable, make_design, parse_vary, variant_params

WORK_SUFFIX = ".sweep-work.zarr"
CHUNK = 1024          # variants per chunk of the working store
BATCHED_SIZE = 256    # most variants per batch of a task the batch kernel runs (pvp)
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def batch_size(task: TaskSpec, n_todo: int, n_workers: int) -> int:
    """Variants per batch: large for a task the batch kernel runs (it amortises the scheduling and runs at
    its best on many variants), else small enough that every worker gets about 8 batches."""
    if task.name == "pvp":
        return int(max(BATCH_MIN, 1, min(BATCHED_SIZE, -(-n_todo // (4 * n_workers)))))
    return int(max(1, min(64, n_todo // (n_workers * 8))))


def _versions() -> dict[str, str]:
    import dask
    import scipy
    import xarray
    return {"damperlab": __version__, "numpy": np.__version__, "scipy": scipy.__version__,
            "xarray": xarray.__version__, "dask": dask.__version__}


def _fingerprint(base: Any, design: Design, task: TaskSpec) -> str:
    doc = {"damper": base.name, "params": base.to_dict(), "stacks": base.stacks,
           "variables": [(v.name, v.values, v.labels, v.lo, v.hi) for v in design.variables],
           "sample": design.sample, "points": None if design.points is None else design.points.tolist(),
           "task": task.attrs()}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()


def work_path(out: Path) -> Path:
    return out.parent / f".{out.name}{WORK_SUFFIX}"


def _open_work(work: Path, design: Design, task: TaskSpec, fp: str, resume: bool) -> np.ndarray:
    """Create (or, resuming, reopen) the working store; returns the done flags of the variants."""
    import dask.array as da
    import xarray as xr
    if work.exists():
        if resume:
            try:
                old = xr.open_zarr(work)
                same = old.attrs.get("fingerprint") == fp
                done = np.asarray(old["done_"].values == 1.0) if same else None
                old.close()
            except Exception:           # a store killed while it was being created: start again
                same, done = False, None
            if same and done is not None:
                return done
            if same is False and done is None and work.exists():
                raise DamperlabError(f"--resume: the stored sweep {work} was made with another damper, other variants "
                                     "or another task; run without --resume to start afresh")
        shutil.rmtree(work)
    n = design.size
    sizes = task.sizes()
    data = {}
    for name, (dims, _, _) in task.outputs().items():
        shape = (n, *(sizes[d] for d in dims))
        data[name] = (("variant", *dims), da.full(shape, np.nan, chunks=(min(n, CHUNK), *shape[1:])))
    data["done_"] = (("variant",), da.full((n,), np.nan, chunks=(min(n, CHUNK),)))
    tmpl = xr.Dataset(data, attrs={"fingerprint": fp})
    tmpl.to_zarr(work, mode="w", compute=False, zarr_format=2)
    return np.zeros(n, dtype=bool)


@contextlib.contextmanager
def _client(scheduler: str | None, workers: int | None) -> Iterator[Any]:
    import logging

    from dask.distributed import Client, LocalCluster
    if scheduler:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise DamperlabError(f"--scheduler {scheduler!r}: no dask scheduler answers there ({exc}); start one "
                                 "with `dask scheduler` and workers with `dask worker ADDRESS`") from None
        with client:
            yield client
        return
    n = workers or os.cpu_count() or 1
    # one thread per worker process, and numba's batch kernels on one thread each: the workers share the cores
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR, env=WORKER_ENV) as cluster, Client(cluster) as client:
        yield client


def _batches(todo: np.ndarray, size: int) -> Iterator[list[int]]:
    for k in range(0, len(todo), size):
        yield [int(i) for i in todo[k:k + size]]


def _run(base: Any, design: Design, task: TaskSpec, work: Path, done: np.ndarray, *, scheduler: str | None,
         workers: int | None, bar: Any) -> int:
    """Run the variants not yet done, writing each finished batch to the store; returns the number run."""
    import zarr
    root = zarr.open_group(str(work), mode="r+", zarr_format=2)
    arrays: dict[str, Any] = {k: root[k] for k in task.outputs()}
    flags: Any = root["done_"]
    todo = np.flatnonzero(~done)

    def store(indices: list[int], outs: dict[str, np.ndarray]) -> None:
        idx = np.asarray(indices)
        for k, a in arrays.items():
            a.oindex[idx] = outs[k]
        flags.oindex[idx] = np.ones(len(idx))          # after the outputs: a flagged variant is complete
        if bar is not None:
            bar.update(len(idx))

    if not len(todo):
        return 0
    if workers == 0 and not scheduler:                 # in this process (the batch kernel on every core)
        for batch in _batches(todo, batch_size(task, len(todo), 1) if task.name == "pvp" else 1):
            store(*run_batch(base, design, task, batch))
        return len(todo)
    require("distributed", "cluster", "a sweep on a dask cluster (--workers 0 runs in this process without it)")
    from dask.distributed import as_completed
    with _client(scheduler, workers) as client:
        nw = max(1, len(client.scheduler_info().get("workers", {})) or (workers or 1))
        size = batch_size(task, len(todo), nw)
        pending = _batches(todo, size)
        b, d, t = client.scatter([base, design, task], broadcast=True)
        window = [client.submit(run_batch, b, d, t, batch, pure=False) for batch, _ in zip(pending, range(4 * nw), strict=False)]
        ac = as_completed(window)
        for fut in ac:
            store(*fut.result())
            fut.release()
            nxt = next(pending, None)
            if nxt is not None:
                ac.add(client.submit(run_batch, b, d, t, nxt, pure=False))
    return len(todo)


def _dataset(work: Path, base: Any, design: Design, task: TaskSpec, overrides: dict[str, Any]) -> Any:
    """The Dataset over the swept dimensions, lazily read from the working store."""
    import xarray as xr
    flat = xr.open_zarr(work)
    coords: dict[str, Any] = {k: (k, v if v.dtype != object else v.astype(str)) for k, v in task.coords().items()}
    if design.sample == "grid":
        for v in design.variables:
            c = v.coordinate()
            coords[v.name] = (v.name, c.astype(str) if c.dtype == object else c)
    else:
        assert design.points is not None
        coords["variant"] = ("variant", np.arange(design.size))
        for j, v in enumerate(design.variables):
            coords[v.name] = ("variant", design.points[:, j].astype(np.int64 if v.integer else np.float64))
    data = {}
    for name, (dims, unit, desc) in task.outputs().items():
        arr = flat[name].data
        arr = arr.reshape(design.shape + arr.shape[1:]) if design.sample == "grid" else arr
        data[name] = ((*design.dims, *dims), arr, {"units": unit, "long_name": desc})
    attrs = {"title": f"damperlab sweep of {base.name}: task {task.name}", "damper": base.name,
             "damper_parameters_json": json.dumps(base.to_dict(), sort_keys=True),
             "damper_stacks_json": json.dumps(base.stacks, sort_keys=True, default=str),
             "overrides_json": json.dumps(overrides, sort_keys=True, default=str),
             "task_json": json.dumps(task.attrs(), sort_keys=True), "task": task.name,
             "swept": [v.name for v in design.variables], "sample": design.sample,
             "versions_json": json.dumps(_versions(), sort_keys=True), "units": "SI (unless a variable says)"}
    for k, ver in _versions().items():
        attrs[f"version_{k}"] = ver
    return xr.Dataset(data, coords=coords, attrs=attrs)


def require_extras() -> Any:
    """Refuse a sweep on an installation without the ``cluster`` extra, in one line naming it; returns xarray.

    A sweep needs xarray (the Dataset), dask (dask.array writes the working store) and zarr (the working store),
    also in this process (``workers=0``); dask.distributed only when the variants run on a cluster (checked
    there), h5netcdf only for a NetCDF output (checked with *out*).

    Returns
    -------
    module
        xarray.
    """
    xr = require("xarray", "cluster", "damperlab sweep")
    for module in ("dask", "zarr"):
        require(module, "cluster", "damperlab sweep")
    return xr


def sweep(damper: Any, vary: Sequence[str | Variable], task: str | TaskSpec = "pvp", *,
          overrides: dict[str, Any] | None = None, sample: str = "grid", seed: int = 0,
          out: str | Path | None = None, resume: bool = False, scheduler: str | None = None,
          workers: int | None = None, progress: bool | None = None, stats: dict[str, Any] | None = None,
          **task_settings: Any) -> Any:
    """Run *task* on every variant of *damper* spanned by *vary*; returns an xarray Dataset.

    *damper*: a bundled set name, a TOML path or a DamperParams (*overrides* as ``--set``).
    *vary*: ``--vary`` strings (``"n_c=0:40:5"``, ``"p_gas0=8 bar,12 bar"``, ``"stack.rebound=A.toml,B.toml"``)
    or :class:`Variable` objects. *task*: ``pvp``, ``cvp``, ``energy`` or ``ride:ROAD``; *task_settings* are
    the fields of :class:`TaskSpec` (freqs, freq, amplitude, cycles, speed [m/s], length, road_seed, vehicle).
    *sample*: ``grid`` or ``lhs:N``. *out*: ``FILE.nc`` (NetCDF, h5netcdf) or ``DIR.zarr``; the returned
    Dataset then reads from that file. *workers*: worker processes of the embedded cluster (None: one per
    core; 0: run here, without dask); *scheduler*: an existing cluster's address. *stats*, when given,
    receives ``variants``, ``run``, ``reused``, ``wall_s`` and ``variants_per_s``.

    Parameters
    ----------
    damper : str, pathlib.Path or DamperParams
        A bundled set name, a TOML path or a damper set.
    vary : sequence of str or Variable
        The swept variables: ``--vary`` strings (:func:`parse_vary`) or :class:`Variable` objects.
    task : str or TaskSpec
        ``pvp``, ``cvp``, ``energy`` or ``ride:ROAD`` (:func:`parse_task`), or a :class:`TaskSpec`.
    overrides : dict, optional
        Overrides of the set's values when *damper* is a name or path, as ``--set`` (SI).
    sample : str
        ``grid`` (every combination) or ``lhs:N`` (N Latin-hypercube points of the ranges).
    seed : int
        Seed of the Latin-hypercube sampling.
    out : str or pathlib.Path, optional
        ``FILE.nc`` (NetCDF) or ``DIR.zarr`` to write the Dataset to (None: nothing is kept on disk; the Dataset
        is returned in memory).
    resume : bool
        Reuse the variants a killed sweep to the same *out* left in its working store (same damper, variants and
        task).
    scheduler : str, optional
        Address of an existing dask cluster (e.g. "tcp://HOST:PORT"); None: an embedded one.
    workers : int, optional
        Worker processes of the embedded cluster (None: one per core; 0: run here, without dask).
    progress : bool, optional
        Show a progress bar on stderr (None: when stderr is a terminal).
    stats : dict, optional
        Receives ``variants``, ``run``, ``reused``, ``wall_s`` [s] and ``variants_per_s`` [1/s].
    task_settings : Any
        Fields of :class:`TaskSpec`: freqs [Hz], freq [Hz], amplitude [m], cycles, speed [m/s], length [m],
        road_seed, vehicle.

    Returns
    -------
    xarray.Dataset
        The task's outputs over the variants (SI units, named in the variables, e.g. ``F_N``).
    """
    xr = require_extras()
    t0 = time.perf_counter()
    base = damper if isinstance(damper, DamperParams) else load_damper(damper, overrides or {})
    variables: list[Variable] = [v if isinstance(v, Variable) else parse_vary(v, base) for v in vary]
    design = make_design(variables, sample, seed)
    spec = task if isinstance(task, TaskSpec) else parse_task(task, **task_settings)
    spec.outputs()
    for v in design.variables:             # each value on its own is a valid damper (one line, before any run)
        for val in v.values[:1] + v.values[-1:] if not v.is_stack else v.values:
            variant_params(base, {v.name: val})
    if workers is not None and workers < 0:
        raise DamperlabError(f"workers = {workers} must be >= 0 (0: run in this process)")
    target = None if out is None else Path(out)
    fmt = None
    if target is not None:
        fmt = "zarr" if target.suffix == ".zarr" else "netcdf" if target.suffix in (".nc", ".nc4") else None
        if fmt is None:
            raise DamperlabError(f"--out {str(target)!r}: write a NetCDF file (.nc) or a Zarr folder (.zarr)")
        (check_output_folder if fmt == "zarr" else check_output)(target, "--out")
        if fmt == "netcdf":
            require("h5netcdf", "cluster", f"damperlab sweep --out {target}")
    tmpdir = None
    if target is None:
        tmpdir = Path(tempfile.mkdtemp(prefix="damperlab-sweep-"))
        work = tmpdir / "work.zarr"
    else:
        work = work_path(target.resolve())
    try:
        fp = _fingerprint(base, design, spec)
        done = _open_work(work, design, spec, fp, resume and target is not None)
        reused = int(done.sum())
        bar = terminal_bar(design.size, "variant", enabled=progress, initial=reused)
        try:
            ran = _run(base, design, spec, work, done, scheduler=scheduler, workers=workers, bar=bar)
        finally:
            if bar is not None:
                bar.close()
        ds = _dataset(work, base, design, spec, dict(overrides or {}))
        if target is None:
            result = ds.load()
        elif fmt == "netcdf":
            with atomic_path(target, "--out") as tmp:
                ds.to_netcdf(tmp, engine="h5netcdf")
            result = xr.open_dataset(target, engine="h5netcdf")
        else:
            with atomic_folder(target, "--out") as tmp:
                ds.to_zarr(tmp, mode="w", zarr_format=2)
            result = xr.open_zarr(target)
        if target is not None:
            shutil.rmtree(work, ignore_errors=True)
    finally:
        if tmpdir is not None:
            shutil.rmtree(tmpdir, ignore_errors=True)
    wall = time.perf_counter() - t0
    if stats is not None:
        stats.update(variants=design.size, run=ran, reused=reused, wall_s=wall,
                     variants_per_s=(ran / wall if wall > 0 else None))
    return result
