"""Parameter sets: bundled TOML files, validation, overrides; one schema per damper type."""
from .damper import DamperParams
from .loader import (
                     apply_overrides,
                     damper_type,
                     describe_units,
                     find_set,
                     list_dampers,
                     load_damper,
                     parse_set_option,
)
from .schema import DAMPER_KEYS, DEFAULT_TYPE, KEYS_BY_NAME, SCHEMAS, Schema, register_schema, schema_for

__all__ = ["DamperParams", "load_damper", "list_dampers", "apply_overrides", "parse_set_option",
           "find_set", "describe_units", "damper_type", "DAMPER_KEYS", "KEYS_BY_NAME", "DEFAULT_TYPE", "SCHEMAS",
           "Schema", "register_schema", "schema_for"]
