"""Dyno profiles: how one dyno's exports are read, in one TOML file (bundled: generic, damperlab, crank-dyno-example).

A profile holds the column mapping and the sign conventions of
:mod:`damperlab.measurements.channels`, and a file-name pattern that turns names into
metadata, with a mapping of file-name fields to damper-set keys and units so
that the settings on the file names reach the model::

    [profile]
    name = "crank-dyno-example"
    [columns]
    time = "Timestamp"
    position = "Displacement (mm)"
    force = "Force (N)"
    temperature = "Temperature (C)"
    [convention]
    force_positive = "compression"
    position_positive = "compression"
    position_zero = "min"
    [filename]
    pattern = "t{trial}_{hsc}_{hsr}_{lsc}_{lsr}_s{speed_inps}_n{cycles}_{gas_psi}psi"
    [settings]
    gas_psi = { key = "p_gas0", unit = "psi" }
    lsc = { key = "n_lsc" }

Text after the pattern (``_with_heat_gun``) is kept as the run's ``note``. A
file name the pattern does not match is warned about, and the file is still
read. Settings are written into the metadata under their damper keys, in SI,
and listed in ``file_settings``. ``[filename] ignore = ["oil_C"]`` lists fields
that are deliberately mapped to nothing.

A field whose name (or the unit written right after it in the pattern, as in
``{gas_psi}psi``) says that it holds a physical quantity (a gas pressure, a
temperature, a speed, ...) but that is mapped to nothing is found by
:func:`unmapped_quantities`; ``damperlab identify`` refuses such a profile
(:func:`check_quantities_mapped`), since a gas charge left out of the mapping
is silently replaced by the prior's and the fit then absorbs the difference
(issue 27).
"""
from __future__ import annotations

import dataclasses
import re
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..units import dimension_of, parse_quantity, to_si
from .channels import FORCE_POSITIVE, POSITION_POSITIVE, ROLES, check_choice
from .raw import coerce_number

BUNDLED = ("generic", "damperlab", "crank-dyno-example")
_FIELD = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")


@dataclasses.dataclass(frozen=True)
class Profile:
    """A dyno profile (see the module docstring)."""
    name: str
    source: str
    description: str = ""
    columns: dict[str, str] | None = None
    force_positive: str | None = None
    position_positive: str | None = None
    position_zero: str | float | None = None
    sheet: str | int | None = None
    group: str | None = None
    sep: str | None = None
    decimal: str | None = None
    pattern: str | None = None
    glob: str = "*"
    settings: dict[str, tuple[str, str | None]] = dataclasses.field(default_factory=dict)
    meta_fields: dict[str, tuple[str, str | None]] = dataclasses.field(default_factory=dict)
    ignore: tuple[str, ...] = ()

    def fields(self) -> list[str]:
        """The fields of the file-name pattern, in order."""
        return _FIELD.findall(self.pattern or "")

    def regex(self) -> re.Pattern[str] | None:
        if not self.pattern:
            return None
        out, pos = "", 0
        for m in _FIELD.finditer(self.pattern):
            out += re.escape(self.pattern[pos:m.start()]) + f"(?P<{m.group(1)}>.+?)"
            pos = m.end()
        out += re.escape(self.pattern[pos:])
        return re.compile("^" + out + "(?P<_rest>.*)$")


def list_profiles() -> list[str]:
    return list(BUNDLED)


def load_profile(name_or_path: str | Path | Profile | None) -> Profile | None:
    """A bundled profile by name (``generic``, ``damperlab``, ``crank-dyno-example``) or a TOML file."""
    if name_or_path is None or isinstance(name_or_path, Profile):
        return name_or_path
    text_name = str(name_or_path)
    path = Path(text_name)
    if text_name in BUNDLED:
        text = resources.files("damperlab.measurements").joinpath("profiles", f"{text_name}.toml").read_text(encoding="utf-8")
        label = f"profile {text_name} (bundled)"
    elif path.is_file():
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise DamperlabError(f"{path}: cannot read the profile ({exc})") from None
        label = str(path)
    else:
        raise DamperlabError(f"--profile {text_name!r}: no such file and no bundled profile; bundled: "
                             f"{', '.join(BUNDLED)}")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DamperlabError(f"{label}: not valid TOML ({exc})") from None
    return _parse(doc, label)


def _table(doc: Mapping[str, Any], key: str, label: str) -> dict[str, Any]:
    val = doc.get(key, {})
    if not isinstance(val, dict):
        raise DamperlabError(f"{label}: [{key}] must be a table")
    return val


def _parse(doc: Mapping[str, Any], label: str) -> Profile:
    known = {"profile", "columns", "convention", "filename", "settings", "metadata", "read"}
    unknown = set(doc) - known
    if unknown:
        raise DamperlabError(f"{label}: unknown section(s) {', '.join(sorted(unknown))}; allowed: "
                             f"{', '.join(sorted(known))}")
    head = _table(doc, "profile", label)
    cols = _table(doc, "columns", label)
    for role, col in cols.items():
        if role not in ROLES:
            raise DamperlabError(f"{label}: [columns] {role!r} is not a quantity; choose from {', '.join(ROLES)}")
        if not isinstance(col, str) or not col.strip():
            raise DamperlabError(f"{label}: [columns] {role} must name a column (a string)")
    conv = _table(doc, "convention", label)
    bad = set(conv) - {"force_positive", "position_positive", "position_zero"}
    if bad:
        raise DamperlabError(f"{label}: [convention] unknown key(s) {', '.join(sorted(bad))}")
    try:
        check_choice("force_positive", conv.get("force_positive"), FORCE_POSITIVE)
        check_choice("position_positive", conv.get("position_positive"), POSITION_POSITIVE)
    except DamperlabError as exc:
        raise DamperlabError(f"{label}: [convention] {exc}") from None
    fn = _table(doc, "filename", label)
    pattern = fn.get("pattern")
    if pattern is not None and not isinstance(pattern, str):
        raise DamperlabError(f"{label}: [filename] pattern must be a string such as 't{{trial}}_s{{speed}}'")
    fields = set(_FIELD.findall(pattern or ""))

    def mapping(section: str) -> dict[str, tuple[str, str | None]]:
        out: dict[str, tuple[str, str | None]] = {}
        for field, spec in _table(doc, section, label).items():
            if isinstance(spec, str):
                spec = {"key": spec}
            if not isinstance(spec, dict) or "key" not in spec:
                raise DamperlabError(f"{label}: [{section}] {field} must be {{ key = \"...\", unit = \"...\" }}")
            if field not in fields:
                raise DamperlabError(f"{label}: [{section}] {field!r} is not a field of the file-name pattern "
                                     f"{pattern!r}; its fields: {', '.join(sorted(fields)) or 'none'}")
            unit = spec.get("unit")
            if unit is not None:
                to_si(1.0, str(unit), name=f"{label}: [{section}] {field} unit")
            out[field] = (str(spec["key"]), None if unit is None else str(unit))
        return out

    ignore = fn.get("ignore", [])
    if not isinstance(ignore, list) or not all(isinstance(f, str) for f in ignore):
        raise DamperlabError(f"{label}: [filename] ignore must be a list of field names, e.g. ignore = [\"oil_C\"]")
    for field in ignore:
        if field not in fields:
            raise DamperlabError(f"{label}: [filename] ignore {field!r} is not a field of the file-name pattern "
                                 f"{pattern!r}; its fields: {', '.join(sorted(fields)) or 'none'}")
    settings, meta_fields = mapping("settings"), mapping("metadata")
    both = sorted(set(ignore) & (set(settings) | set(meta_fields)))
    if both:
        raise DamperlabError(f"{label}: file-name field {both[0]!r} is both mapped (under [settings] or [metadata]) "
                             "and listed in [filename] ignore; keep one")
    read = _table(doc, "read", label)
    return Profile(name=str(head.get("name", Path(label).stem)), source=label,
                   description=str(head.get("description", "")), columns=dict(cols) or None,
                   force_positive=conv.get("force_positive"), position_positive=conv.get("position_positive"),
                   position_zero=conv.get("position_zero"), sheet=read.get("sheet"), group=read.get("group"),
                   sep=read.get("sep"), decimal=read.get("decimal"), pattern=pattern,
                   glob=str(fn.get("glob", "*")), settings=settings, meta_fields=meta_fields, ignore=tuple(ignore))


#: words of a file-name field that name a physical quantity: (word, what it is, the mapping a user would write);
#: a field's name is split at "_", "-" and lower-to-upper case changes and compared word by word, lower case
_QUANTITY_WORDS: tuple[tuple[tuple[str, ...], str, str], ...] = (
    (("gas", "pressure", "press", "charge", "psi", "bar", "kpa", "mpa", "pa", "nitrogen", "n2"), "a gas pressure",
     '[settings] {field} = {{ key = "p_gas0", unit = "{unit}" }}'),
    (("temp", "temperature", "oil", "degc", "degf", "celsius", "fahrenheit", "c", "f"), "a temperature",
     '[metadata] {field} = {{ key = "{field}", unit = "degC" }}'),
    (("speed", "velocity", "vel", "inps", "ips", "mps", "mmps", "v"), "a speed",
     '[metadata] {field} = {{ key = "v_peak_nominal_mps", unit = "{unit}" }}'),
    (("freq", "frequency", "hz", "rpm"), "a frequency",
     '[metadata] {field} = {{ key = "freq_hz", unit = "{unit}" }}'),
    (("stroke", "amplitude", "ampl", "disp", "displacement", "mm"), "a length",
     '[metadata] {field} = {{ key = "{field}", unit = "{unit}" }}'),
    (("force", "load", "lbf", "kn"), "a force", '[metadata] {field} = {{ key = "{field}", unit = "{unit}" }}'),
)
#: the unit a hint proposes where neither the field nor the pattern names one
_DEFAULT_UNIT = {"a gas pressure": "psi", "a temperature": "degC", "a speed": "in/s", "a frequency": "Hz",
                 "a length": "mm", "a force": "N"}
#: the words of a field name that are units, as the unit table spells them
_UNIT_WORDS = {"psi": "psi", "bar": "bar", "kpa": "kPa", "mpa": "MPa", "pa": "Pa", "degc": "degC", "c": "degC",
               "inps": "in/s", "ips": "in/s", "mps": "m/s", "mmps": "mm/s", "hz": "Hz", "mm": "mm", "lbf": "lbf",
               "kn": "kN"}
_WORD = re.compile(r"[A-Z]?[a-z0-9]+|[A-Z]+(?![a-z])")
_DIMENSION_WHAT = {"pressure": "a gas pressure", "celsius": "a temperature", "velocity": "a speed",
                   "frequency": "a frequency", "length": "a length", "force": "a force"}


def _unit_after(pattern: str, field: str) -> str | None:
    """The unit written right after ``{field}`` in *pattern* (``{gas_psi}psi`` -> ``psi``), or None."""
    m = re.search(r"\{" + re.escape(field) + r"\}([A-Za-z][A-Za-z/]*)", pattern)
    if not m:
        return None
    word = m.group(1)
    if word in ("C", "degC"):           # {T}C: degrees Celsius (the unit table's "degC")
        return "degC"
    try:
        dimension_of(word)
    except DamperlabError:
        return None
    return word


def unmapped_quantities(profile: Profile) -> list[tuple[str, str, str]]:
    """The file-name fields of *profile* that name a physical quantity and are mapped to nothing.

    A field names a quantity where a word of its name is one of a quantity or a unit (``gas_psi``, ``oil_C``,
    ``speed_inps``; :data:`_QUANTITY_WORDS`) or where the pattern writes a unit right after it
    (``{p}bar``); it is mapped when ``[settings]``, ``[metadata]`` or ``[filename] ignore`` name it.

    Parameters
    ----------
    profile : Profile
        The dyno profile.

    Returns
    -------
    list of (str, str, str)
        (field, what it is, the mapping line that would use it) for each such field.
    """
    out: list[tuple[str, str, str]] = []
    mapped = set(profile.settings) | set(profile.meta_fields) | set(profile.ignore)
    for field in profile.fields():
        if field in mapped:
            continue
        words = [w.lower() for part in re.split(r"[_\-]+", field) for w in _WORD.findall(part)]
        after = _unit_after(profile.pattern or "", field)
        what = _DIMENSION_WHAT.get(dimension_of(after)) if after else None
        hint = None
        for vocabulary, name, line in _QUANTITY_WORDS:
            if any(w in vocabulary for w in words) and (what is None or what == name):
                what, hint = name, line
                break
        if what is None:
            continue
        if hint is None:
            hint = next(line for _, name, line in _QUANTITY_WORDS if name == what)
        unit = after or next((_UNIT_WORDS[w] for w in words if w in _UNIT_WORDS), _DEFAULT_UNIT[what])
        out.append((field, what, hint.format(field=field, unit=unit)))
    order = [name for _, name, _ in _QUANTITY_WORDS]       # what reaches the model first: gas, temperature, ...
    return sorted(out, key=lambda item: order.index(item[1]))


def check_quantities_mapped(profile: Profile | None, command: str) -> None:
    """Refuse, in one line, a profile with a file-name field that names a quantity and is mapped to nothing.

    Parameters
    ----------
    profile : Profile or None
        The dyno profile (None: nothing to check).
    command : str
        The command that refuses it (for the message).

    Raises
    ------
    DamperlabError
        Naming the field, what it holds and the mapping line that would use it.
    """
    if profile is None:
        return
    found = unmapped_quantities(profile)
    if not found:
        return
    field, what, hint = found[0]
    more = f" (also unmapped: {', '.join(f for f, _, _ in found[1:])})" if len(found) > 1 else ""
    effect = ("would use the prior's value instead of the runs'" if what in ("a gas pressure", "a temperature")
              else "would ignore it")
    raise DamperlabError(f"{profile.source}: file-name field {field!r} holds {what} but is mapped to nothing, so "
                         f"{command} {effect}; map it, e.g. {hint}, or list "
                         f"it in [filename] ignore = [\"{field}\"] if the runs must not use it{more}")


def parse_filename(profile: Profile, path: str | Path) -> tuple[dict[str, Any], str | None]:
    """(fields, warning): the file-name fields (numbers where they are numbers) and ``note``; a warning when the
    pattern does not match."""
    rx = profile.regex()
    if rx is None:
        return {}, None
    stem = Path(path).name
    for suffix in (".gz",):
        if stem.endswith(suffix):
            stem = stem[: -len(suffix)]
    stem = Path(stem).stem
    m = rx.match(stem)
    if not m:
        return {}, (f"{path}: the file name does not match the pattern {profile.pattern!r} of profile "
                    f"{profile.name}; no settings were taken from it")
    out: dict[str, Any] = {k: coerce_number(v) for k, v in m.groupdict().items() if k != "_rest"}
    rest = m.group("_rest").strip("_- .")
    if rest:
        out["note"] = rest
    return out, None


def apply_filename(profile: Profile, path: str | Path, meta: Mapping[str, Any]) -> dict[str, Any]:
    """Metadata from the file name: the fields, ``note``, the settings under their damper keys (SI) and
    ``file_settings`` naming them; a mismatch adds to ``warnings``."""
    fields, warning = parse_filename(profile, path)
    add: dict[str, Any] = {"profile": profile.name}
    if warning:
        add["warnings"] = "; ".join(w for w in (str(meta.get("warnings", "")), warning) if w)
        return add
    add.update(fields)
    add["filename_fields"] = ", ".join(fields)
    keys = []
    for field, (key, unit) in profile.settings.items():
        if field not in fields:
            continue
        v = fields[field]
        if unit is not None:
            v = parse_quantity(f"{v} {unit}", name=f"{path}: file-name field {field}")
        elif not isinstance(v, (int, float)):
            raise DamperlabError(f"{path}: file-name field {field} = {v!r} is not a number (it sets {key})")
        add[key] = v
        keys.append(key)
    for field, (key, unit) in profile.meta_fields.items():
        if field in fields:
            v = fields[field]
            add[key] = parse_quantity(f"{v} {unit}", name=f"{path}: file-name field {field}") if unit else v
    if keys:
        add["file_settings"] = ", ".join(keys)
    return add
