"""Parameter estimation of the flow-resistance coefficients (Section 5.2) and predictive quality (Section 5.3).

Pipeline: :func:`load_campaign` (runs and roles) -> :func:`fit_run` per run
(constant coefficients (4.33), bounded least squares (5.1)-(5.2)) ->
:func:`fit_correlation` of k, C1, C2 in (4.35)/(4.36) and (4.38)/(4.39) ->
:func:`fit_campaign` (the two stages) -> :func:`write_params_toml`.
:func:`write_campaign` makes a synthetic campaign on the synthetic rig. :func:`identify` fits a sealed damper
of any type from its outside dimensions and a folder of dyno runs (issue 13).
"""
from .campaign import Campaign, Run, load_campaign, write_manifest
from .correlations import CorrelationFit, fit_correlation, fit_identified, zeta_correlation
from .identification import Identification, identify, write_identified
from .perrun import RunFit, RunModel, fit_run
from .pipeline import CampaignFit, Validation, fit_campaign, validate
from .pipeline_output import fitted_sources, write_params_toml
from .synth import RunSpec, standard_design, validation_design, write_campaign

__all__ = ["Campaign", "Run", "load_campaign", "write_manifest", "CorrelationFit", "fit_correlation", "fit_identified",
           "zeta_correlation", "RunFit", "RunModel", "fit_run", "CampaignFit", "Validation", "fit_campaign",
           "fitted_sources", "validate", "write_params_toml", "RunSpec", "standard_design", "validation_design",
           "write_campaign", "identify", "Identification", "write_identified"]
