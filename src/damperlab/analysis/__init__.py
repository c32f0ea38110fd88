"""Characteristics and error metrics: PVP, CVP, F-x, energy (6.20), d_s (6.21), look-up tables, E_NRMS (5.7)."""
from .characteristics import (
    CVP,
    LUT_FREQS_HZ,
    PVP,
    LookupTable,
    cvp_of,
    cycle_characteristics,
    dissipated_energy,
    equivalent_damping,
    lut_from_model,
    pick_peaks,
    pvp_from_cycles,
    pvp_from_measurements,
    pvp_from_model,
    pvp_from_processed,
)
from .metrics import Comparison, compare_with_model, e_nrms, e_rms

__all__ = ["CVP", "cvp_of", "PVP", "LookupTable", "LUT_FREQS_HZ", "dissipated_energy", "equivalent_damping", "lut_from_model",
           "pick_peaks", "pvp_from_cycles", "pvp_from_model",
           "pvp_from_measurements", "pvp_from_processed", "cycle_characteristics", "Comparison", "compare_with_model",
           "e_nrms", "e_rms"]
