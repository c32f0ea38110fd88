"""Rig data: measurement files, noise reduction (Section 3.4) and a synthetic rig.

Pipeline: :class:`Measurement` (read/validate a CSV) -> :func:`residual_analysis`
(Winter, 3.4.1) -> :func:`filter_record` (zero-phase Butterworth, velocity from
the filtered position) -> :func:`average_cycles` (3.4.2); :func:`process_measurement`
runs the chain. :func:`synthesize` makes rig-like records from a model run.
"""
from .._lazy import lazy_attributes
from .averaging import CycleAverage, average_cycles
from .cycles import estimate_frequency
from .filtering import (
    THESIS_CUTOFF_HZ,
    THESIS_ORDER,
    FilteredRecord,
    derivative,
    filter_measurement,
    filter_record,
    lowpass,
    noise_gains,
)
from .measurement import Measurement
from .processing import Processed, process_measurement
from .residual import ResidualAnalysis, residual, residual_analysis
from .tables import read_table, write_table

__all__ = ["Measurement", "read_table", "write_table", "lowpass", "derivative", "noise_gains", "filter_record",
           "filter_measurement", "FilteredRecord", "THESIS_CUTOFF_HZ", "THESIS_ORDER", "residual",
           "residual_analysis", "ResidualAnalysis", "average_cycles", "estimate_frequency", "CycleAverage",
           "process_measurement", "Processed", "synthesize", "Disturbance"]


# the synthetic rig runs the model (damperlab.solve, numba): loaded when first asked for, so that reading and
# processing records (and the commands' --help) do not compile or import the solver
__getattr__, __dir__ = lazy_attributes(__name__, globals(), {"synthesize": "synthetic", "Disturbance": "synthetic"})
