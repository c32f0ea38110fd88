"""The valve library: one component per module, each writing its passage block (see :mod:`.passage`).

- :mod:`.flow`: the loss law (4.30)-(4.33) all passages share;
- :mod:`.bleed_needle`: the bleed needle of Table 4.1 (4.34)-(4.36);
- :mod:`.shim_stack`: the piston's shim-stack valve (4.37)-(4.41);
- :mod:`.orifice_gap`: the physically bounded shim valve (port orifice + gap, Merritt 1967);
- :mod:`.orifice`: a fixed orifice with a constant coefficient (4.33);
- :mod:`.check_valve`: a light plate with its opening pressure;
- :mod:`.adjusters`: low-speed needle and high-speed preloaded blow-off adjusters.
"""
from .adjusters import HighSpeedBlowOff, LowSpeedNeedle
from .bleed_needle import BleedNeedle, NeedleValve, bleed_flow, bleed_loss_sum, needle_throttle_area
from .check_valve import CheckValve
from .flow import constant_zeta_flow, flow_from_dp, passage_constants, port_area, quadratic_flow, reynolds
from .orifice import FixedOrifice
from .orifice_gap import OrificeGapValve
from .passage import BLOCK, FlowLaw, passage_flow, passage_reynolds
from .shim_stack import ShimStackValve, valve_flow, valve_loss_sum

__all__ = ["HighSpeedBlowOff", "LowSpeedNeedle", "BleedNeedle", "NeedleValve", "CheckValve", "FixedOrifice", "OrificeGapValve",
           "ShimStackValve", "FlowLaw", "BLOCK", "passage_flow", "passage_reynolds", "bleed_flow", "bleed_loss_sum",
           "needle_throttle_area", "constant_zeta_flow", "flow_from_dp", "passage_constants", "port_area",
           "quadratic_flow", "reynolds", "valve_flow", "valve_loss_sum"]
