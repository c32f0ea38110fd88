"""The vehicle parameter sets now load through :mod:`damperlab.params.vehicle` (one loader in params/).

Kept so that ``from damperlab.vehicle.params import load_vehicle`` goes on working.
"""
from ..params.vehicle import (
    DATA,
    VEHICLE_KEYS,
    VEHICLE_KEYS_BY_NAME,
    VehicleParams,
    apply_vehicle_overrides,
    list_vehicles,
    load_vehicle,
)

__all__ = ["VehicleParams", "VEHICLE_KEYS", "VEHICLE_KEYS_BY_NAME", "load_vehicle", "list_vehicles",
           "apply_vehicle_overrides", "DATA"]
