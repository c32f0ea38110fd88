"""Issue 9, item 3: the written-out DamperParams, replace() with units, k_s from a stack, with_stack, export."""
from __future__ import annotations

import dataclasses
import math
import typing

import pytest

from damperlab.errors import DamperlabError
from damperlab.params import SCHEMAS, DamperParams, list_dampers, load_damper
from damperlab.params.damper import META_FIELDS
from damperlab.params.stack import params_stack
from damperlab.physics.shimstack import port_area, stack_stiffness

BASE = "tfx-baseline"


def _expected_types() -> dict[str, str]:
    """The annotation every key must have, from the schemas: str for a typed option, float | None for an
    optional key that may stay empty, float otherwise (a key in several types takes the widest)."""
    from damperlab.models import MODELS       # importing it registers the bundled types' schemas
    bundled = [t for t, m in MODELS.items() if m.module.__name__.startswith("damperlab.models.")]   # not a test's own type
    assert {"monotube-emulsion", "twin-tube", "monotube-ifp", "remote-reservoir"} <= set(bundled)
    out: dict[str, str] = {}
    for schema in (SCHEMAS[t] for t in bundled):
        for k in schema.keys:
            empty = not k.required and schema.defaults.get(k.name) is None and k.name not in schema.derived_sources
            ty = "str" if k.choices else ("float | None" if empty else "float")
            out[k.name] = "float | None" if out.get(k.name, ty) != ty else ty
    return out


def test_written_out_fields_agree_with_the_schemas():
    """Every schema key is a typed field, every field is a schema key, with the type the schema implies."""
    hints = typing.get_type_hints(DamperParams)
    fields = {f.name: f for f in dataclasses.fields(DamperParams) if f.name not in META_FIELDS}
    expected = _expected_types()
    assert set(fields) == set(expected), (f"missing fields: {sorted(set(expected) - set(fields))}; "
                                          f"fields no schema has: {sorted(set(fields) - set(expected))}")
    for name, ty in expected.items():
        got = hints[name]
        want = {"str": str, "float": float, "float | None": float | None}[ty]
        assert got == want, f"DamperParams.{name} is annotated {got}, the schemas say {ty}"
        assert not fields[name].init and not fields[name].compare


def test_field_comments_carry_the_schema_units():
    """The comment above each field starts with the key's SI unit, as the schema's dimension gives it."""
    import inspect

    from damperlab.params.values import si_unit
    src = inspect.getsource(DamperParams).splitlines()
    by_name = {k.name: k for s in SCHEMAS.values() for k in s.keys}
    for i, line in enumerate(src):
        name = line.strip().split(":", 1)[0]
        if name in by_name and "field(init=False" in line:
            comment = src[i - 1].strip()
            k = by_name[name]
            unit = si_unit(k.dimension)
            if k.choices:
                assert comment.startswith("#: one of"), name
            elif k.integer:
                assert comment.startswith("#: whole number"), name
            elif unit != "1":
                assert comment.startswith(f"#: [{unit}]"), (name, comment)


@pytest.mark.parametrize("name", list_dampers())
def test_every_bundled_set_loads_with_its_keys_as_attributes(name):
    p = load_damper(name)
    for key in p.schema.keys:
        value = getattr(p, key.name)
        if key.choices:
            assert value in key.choices
        elif value is not None:
            assert isinstance(value, float) and math.isfinite(value)


def test_a_key_of_another_type_is_no_attribute():
    assert not hasattr(load_damper(BASE), "V_res")          # a twin-tube key on a mono-tube


def test_k_s_is_filled_from_the_stack():
    """k_s_c / k_s_r of a stacked set is the stack's (B.6) stiffness at the set's port area (4.41)."""
    p = load_damper(BASE)
    for d, key in (("compression", "k_s_c"), ("rebound", "k_s_r")):
        stack = params_stack(p, d)
        assert stack is not None
        assert getattr(p, key) == pytest.approx(stack_stiffness(stack, port_area(p, d)), rel=1e-12)
        assert p.sources[key].startswith(f"computed from [stack.{d}]")
    # the port area enters (B.6): doubling the ports' diameter changes k_s, and replace() follows it
    q = p.replace(D_wp="7.68 mm")
    assert q.k_s_c == pytest.approx(stack_stiffness(params_stack(q, "compression"), port_area(q, "c")), rel=1e-12)
    assert q.k_s_c != pytest.approx(p.k_s_c, rel=0.05)
    assert q.k_s_r == p.k_s_r                                # the rebound side uses D_wp_r, unchanged


def test_replace_accepts_unit_strings_like_overrides():
    p = load_damper(BASE)
    assert p.replace(p_gas0="14 bar").p_gas0 == pytest.approx(14e5, rel=1e-15)
    assert p.replace(p_gas0="14 bar").to_dict() == load_damper(BASE, {"p_gas0": "14 bar"}).to_dict()
    assert p.replace(D_b="1.2 mm").D_b == pytest.approx(1.2e-3, rel=1e-15)
    assert p.replace(p_gas0="1.4e6").p_gas0 == 1.4e6                 # a bare number in a string is SI
    assert p.replace(theta="90 deg").theta == pytest.approx(math.pi / 2, rel=1e-15)
    assert p.replace(loss_model="orifice-gap").loss_model == "orifice-gap"
    assert p.replace(n_c=20).n_c == 20.0


@pytest.mark.parametrize("value, words", [
    ("14 bra", "unit 'bra' is unknown"),
    ("14 mm", "unit 'mm' is a length, but p_gas0 must be a pressure"),
    ("fourteen", "is not a number with an optional unit"),
    ([14], "must be a number (SI) or a string with a unit"),
    (True, "must be a number (SI) or a string with a unit"),
    ("-3 bar", "must be > 0"),
])
def test_replace_refuses_bad_values_in_one_sentence(value, words):
    with pytest.raises(DamperlabError) as err:
        load_damper(BASE).replace(p_gas0=value)
    msg = str(err.value)
    assert words in msg and "p_gas0" in msg and "\n" not in msg


def test_replace_refuses_an_unknown_key():
    with pytest.raises(DamperlabError, match="'V_res' is unknown to a monotube-emulsion damper"):
        load_damper(BASE).replace(V_res=1e-4)


def test_explicit_stiffness_replaces_the_stack():
    p = load_damper(BASE).replace(k_s_c=1.0e6)
    assert p.k_s_c == 1.0e6 and "compression" not in p.stacks and "rebound" in p.stacks
    assert not p.sources["k_s_c"].startswith("computed from")


def test_with_stack_by_name_table_and_object():
    base, mod = load_damper(BASE), load_damper("tfx-modified")
    by_name = base.with_stack("rebound", "tfx-modified-rebound")
    assert by_name.k_s_r == pytest.approx(mod.k_s_r, rel=1e-12)      # same stack, same ports: same k_s
    assert by_name.k_s_c == base.k_s_c and base.stacks["rebound"] != by_name.stacks["rebound"]
    stack = params_stack(mod, "compression")
    by_object = base.with_stack("compression", stack)
    assert by_object.k_s_c == pytest.approx(mod.k_s_c, rel=1e-12)
    assert params_stack(by_object, "c") == stack
    table = {"clamp_radius": "5 mm", "seat_radius": "7.5 mm", "shim": [{"radius": "12 mm", "thickness": "0.3 mm"}]}
    thick = base.with_stack("c", table)
    thin = base.with_stack("c", {**table, "shim": [{"radius": "12 mm", "thickness": "0.15 mm"}]})
    assert thick.k_s_c == pytest.approx(8 * thin.k_s_c, rel=1e-9)    # one plate: D = E t^3 / 12 (1 - nu^2)
    assert base.k_s_c == load_damper(BASE).k_s_c                     # the original is unchanged


def test_with_stack_refusals():
    base = load_damper(BASE)
    with pytest.raises(DamperlabError, match="direction 'sideways' is unknown"):
        base.with_stack("sideways", "tfx-modified-rebound")
    with pytest.raises(DamperlabError, match="no such file"):
        base.with_stack("rebound", "no-such-stack")
    with pytest.raises(DamperlabError, match="beyond the bore radius"):
        base.with_stack("rebound", {"clamp_radius": "5 mm", "seat_radius": "20 mm",
                                    "shim": [{"radius": "30 mm", "thickness": "0.3 mm"}]})
    with pytest.raises(DamperlabError, match="must be a Stack, a stack table or a stack file name"):
        base.with_stack("rebound", 3.0)
