"""What an identification starts from: the prior set of the type and the values given with ``--set``.

:func:`prior_set` is the damper set the keys the runs do not fix are held at; :func:`parse_known` reads the
``--set`` items (``KEY=VALUE`` or a partial damper set's file, :func:`known_from_file`), in SI.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import DamperlabError
from ..models import get_model
from ..params import load_damper, parse_set_option
from ..params.loader import damper_type, list_dampers
from ..params.schemas import schema_for
from ..params.tomlfile import read_toml
from ..params.values import choice_index, coerce_value, value_from_entry


def prior_set(type_name: str, prior: str | Path | None = None):
    """The damper set the type's unidentified keys are held at: *prior*, else the type's bundled set.

    For the emulsion mono-tube the bounded orifice-gap set is preferred (the natural law for a sealed
    damper: physically bounded, its constants textbook values rather than fitted correlations).

    Parameters
    ----------
    type_name : str
        The damper type.
    prior : str or pathlib.Path, optional
        A damper set of that type (None: the type's bundled set).
    """
    get_model(type_name)
    if prior is not None:
        p = load_damper(prior)
        if p.type != type_name:
            raise DamperlabError(f"--prior {prior}: a {p.type} set, but --type is {type_name}")
        return p
    names = [n for n in list_dampers() if damper_type(n) == type_name]
    if not names:
        raise DamperlabError(f"damper type {type_name!r} has no bundled set to hold its unidentified keys at; "
                             "give one with --prior")
    sets = [load_damper(n) for n in names]
    bounded = [s for s in sets if str(getattr(s, "loss_model", "")) == "orifice-gap"]
    return (bounded or sets)[0]


def known_from_file(path: str | Path, type_name: str) -> dict[str, Any]:
    """The keys of a partial damper set (``--set known.toml``): what is known of the damper, in SI.

    The file has the layout of a damper set, ``[parameters]`` with any keys of the type (``D_c = { value = 46,
    unit = "mm", source = "..." }``; the source may be left out, and ``D_c = "46 mm"`` is accepted as in
    ``--set``) and an optional ``[meta]`` whose ``type``, if given, must be *type_name*. Every value is checked
    as a set's would be; anything else is refused in one line naming the file.

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file.
    type_name : str
        The damper type being identified (``--type``).
    """
    get_model(type_name)
    p = Path(path)
    label = f"--set {p}"
    if not p.is_file():
        raise DamperlabError(f"{label}: no such file (a partial damper set is a TOML file with a [parameters] "
                             "table; or give KEY=VALUE)")
    doc = read_toml(p, label, "partial damper set")
    unknown = set(doc) - {"meta", "parameters"}
    if unknown:
        raise DamperlabError(f"{label}: unknown tables {sorted(unknown)}; a partial damper set holds [parameters] "
                             "(and [meta])")
    meta = doc.get("meta", {})
    if not isinstance(meta, Mapping):
        raise DamperlabError(f"{label}: 'meta' must be a table")
    if "type" in meta and meta["type"] != type_name:
        raise DamperlabError(f"{label}: [meta] type = {meta['type']!r}, but --type is {type_name}")
    raw = doc.get("parameters")
    if not isinstance(raw, Mapping) or not raw:
        raise DamperlabError(f"{label}: no [parameters] table with at least one key (e.g. D_c = {{ value = 46, "
                             "unit = \"mm\" }})")
    keys = schema_for(type_name).by_name
    out: dict[str, Any] = {}
    for k, entry in raw.items():
        key = keys.get(k)
        if key is None:
            raise DamperlabError(f"{label}: parameter {k!r} is unknown to a {type_name} damper; known keys: "
                                 f"{', '.join(keys)}")
        if isinstance(entry, str) and not key.choices:
            out[k] = coerce_value(key, entry, f"{label}: {k}")
        elif isinstance(entry, str):
            out[k] = choice_index(key, entry, f"{label}")
        else:
            if isinstance(entry, Mapping) and not entry.get("source"):
                entry = {**entry, "source": f"given in {p.name}"}
            out[k] = value_from_entry(key, entry, label)[0]
    return out


def parse_known(items: Sequence[str], type_name: str) -> dict[str, Any]:
    """The ``--set`` items: ``KEY=VALUE`` (as every command's ``--set``) or a partial damper set's file
    (:func:`known_from_file`); a key given twice, in either form, is refused.

    Parameters
    ----------
    items : sequence of str
        The ``--set`` values.
    type_name : str
        The damper type being identified (``--type``).
    """
    out: dict[str, Any] = {}
    pairs: list[str] = []
    for item in items:
        if "=" not in item:
            for k, v in known_from_file(item, type_name).items():
                if k in out:
                    raise DamperlabError(f"--set {item}: {k} is given twice (also in an earlier --set file)")
                out[k] = v
        else:
            pairs.append(item)
    for k, v in parse_set_option(pairs).items():
        if k in out:
            raise DamperlabError(f"--set {k}={v}: {k} is also given in a --set file; give each key once")
        out[k] = v
    return out


__all__ = ["prior_set", "known_from_file", "parse_known"]
