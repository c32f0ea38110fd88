"""Production testing (issue 26): test specifications with tolerance bands, parts judged pass or fail, and the
capability statistics of a batch. The reports (HTML, PDF) are :mod:`damperlab.report.qa_report`; the command is
``damperlab qa``.
"""
from .judge import BatchResult, PartVerdict, PointVerdict, Refusal, judge_batch, judge_point
from .spec import Band, Gas, Repeats, Spec, Target, load_spec, parse_spec, spec_from_pvp
from .stats import Capability, batch_yield, capability

__all__ = ["Band", "BatchResult", "Capability", "Gas", "PartVerdict", "PointVerdict", "Refusal",
           "Repeats", "Spec", "Target", "batch_yield", "capability", "judge_batch", "judge_point", "load_spec",
           "parse_spec", "spec_from_pvp"]
