"""Parameter sweeps of the damper model on a dask.distributed cluster, stored as xarray Datasets (issue 14).

    import damperlab.sweep as sw
    ds = sw.sweep("tfx-baseline", ["n_c=0:40:5", "p_gas0=8 bar:16 bar:3"], "pvp", freqs=(0.5, 1.0, 2.0))
    ds.F_N.sel(direction="rebound", freq_hz=1.0)        # a (n_c, p_gas0) array
"""
from .engine import sweep
from .tasks import TaskSpec, parse_task, run_task
from .variants import Design, Variable, make_design, parse_sample, parse_vary, variant_params

__all__ = ["sweep", "TaskSpec", "parse_task", "run_task", "Design", "Variable", "make_design", "parse_sample",
           "parse_vary", "variant_params"]
