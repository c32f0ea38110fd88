"""Adjusters as data (issue 23, item 7): one description of every adjuster's range, read by every front end."""
from __future__ import annotations

import dataclasses
import json

import pytest

import damperlab as dl
from damperlab.cli import main
from damperlab.errors import DamperlabError
from damperlab.params import Adjuster, adjusters, list_dampers, schema_for
from damperlab.params.schema import Key, Schema
from damperlab.params.schemas import SCHEMAS
from damperlab.sweep import parse_vary

#: one bundled set of each damper type (the adjusters are the type's)
ONE_PER_TYPE = {"monotube-emulsion": "tfx-baseline", "monotube-ifp": "ifp-representative",
                "twin-tube": "twin-tube-representative", "remote-reservoir": "remote-reservoir-representative"}


def _show_json(capsys, name: str, *extra: str) -> dict:
    assert main(["params", "show", name, "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("name", list_dampers())
def test_params_show_json_lists_every_adjuster_of_every_bundled_set(capsys, name):
    shown = _show_json(capsys, name)
    params = dl.load_damper(name)
    adj = shown["adjusters"]
    # the schema's settings keys are exactly the adjusters, in its order, and the set holds a setting of each
    assert list(adj) == list(params.schema.settings) == list(params.settings) and adj
    for key, a in adj.items():
        assert set(a) == {"min", "max", "firm", "unit", "label"}
        assert isinstance(a["min"], int) and isinstance(a["max"], int) and a["min"] < a["max"]
        assert a["firm"] in (a["min"], a["max"])
        assert a["unit"].strip() and a["label"].strip()
        assert a["min"] <= shown[key] <= a["max"]                 # the set's own setting lies in the range
        # the key that holds the setting is bounded by the adjuster: one definition
        k = params.schema.by_name[key]
        assert (k.lo, k.hi, k.integer, k.adjuster) == (a["min"], a["max"], True, adjusters(params)[key])
    # the rest of the output is as before: the type and the set's values in SI
    rest = {k: v for k, v in shown.items() if k not in ("adjusters", "type")}
    values = {k: v for k, v in params.to_dict().items() if v is not None}
    named = {k.name for k in params.schema.keys if k.choices}
    assert shown["type"] == params.type and set(rest) == set(values)
    assert all(rest[k] == pytest.approx(v, rel=1e-12) for k, v in values.items() if k not in named)


def test_the_issues_example_and_the_remote_reservoirs_four():
    assert adjusters("monotube-emulsion")["n_c"].as_dict() == {
        "min": 0, "max": 43, "firm": 0, "unit": "clicks", "label": "bleed needle, clicks from closed"}
    rr = adjusters(dl.load_damper("remote-reservoir-representative"))
    assert list(rr) == ["n_lsc", "n_hsc", "n_lsr", "n_hsr"]
    assert all((a.min, a.max, a.firm, a.soft) == (0, 40, 0, 40) for a in rr.values())
    with pytest.raises(DamperlabError, match="neither a damper set nor"):
        adjusters(3)


def test_the_text_form_shows_an_adjusters_table(capsys):
    assert main(["params", "show", "remote-reservoir-representative", "--set", "n_hsr=7"]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.startswith("n_hsr ")]
    # the values table's row (value 7) and the adjusters table's row (setting, min, max, firm, unit, label)
    assert ["n_hsr", "7", "0", "40", "0", "clicks", "high-speed"] == rows[-1][:7]


@pytest.mark.parametrize("type_name", sorted(ONE_PER_TYPE))
def test_a_setting_outside_its_range_is_refused_naming_the_adjuster_and_its_range(capsys, type_name):
    name = ONE_PER_TYPE[type_name]
    for a in adjusters(type_name).values():
        for bad in (a.min - 1, a.max + 1):
            assert main(["params", "show", name, "--set", f"{a.key}={bad}"]) == 2
            err = capsys.readouterr().err
            assert err.count("\n") == 1 and f"{a.key} = {bad}" in err and a.label in err, err
            assert f"{a.min}..{a.max} clicks ({a.firm} = firm)" in err, err
        # both ends themselves are settings
        for good in (a.min, a.max):
            assert dl.load_damper(name, {a.key: good}).settings[a.key] == good


def test_sweeps_take_an_adjusters_range_from_it():
    rr = dl.load_damper("remote-reservoir-representative")
    a = adjusters(rr)["n_lsr"]
    v = parse_vary(f"n_lsr={a.min}:{a.max}:5", rr)            # a remote reservoir's own adjuster is swept
    assert v.values == (0, 10, 20, 30, 40) and v.integer
    for spec in (f"n_lsr={a.max + 1},3", f"n_lsr={a.min - 1}:{a.max}:3"):
        with pytest.raises(DamperlabError) as e:
            parse_vary(spec, rr)
        assert spec in str(e.value) and a.label in str(e.value) and a.range_text in str(e.value)
    with pytest.raises(DamperlabError, match="unknown key 'n_c' for remote-reservoir-representative"):
        parse_vary("n_c=0:40:5", rr)


def test_design_searches_exactly_an_adjusters_range(monkeypatch):
    import scipy.optimize

    from damperlab.design import Target, design
    from damperlab.design.search import parse_design_vary
    base = dl.load_damper("tfx-baseline")
    for params in (base, dl.load_damper("remote-reservoir-representative")):
        for a in adjusters(params).values():
            k = parse_design_vary(a.key, params)
            assert (k.lo, k.hi, k.integer) == (a.min, a.max, True)
    with pytest.raises(DamperlabError, match=r"--vary 'n_c=0:50': 50 lies outside the range of the adjuster n_c "
                                             r"\(bleed needle, clicks from closed\): 0\.\.43 clicks"):
        parse_design_vary("n_c=0:50", base)

    seen = {}

    class Stop(Exception):
        pass

    def capture(func, bounds, **kw):
        seen["bounds"], seen["integrality"] = bounds, list(kw["integrality"])
        raise Stop
    # design() imports differential_evolution when it runs: the search is stopped once its bounds are known
    monkeypatch.setattr(scipy.optimize, "differential_evolution", capture)
    import numpy as np
    target = Target(np.array([0.2, 0.2]), np.array([-600.0, 900.0]), ("compression", "rebound"), amplitude=0.01)
    with pytest.raises(Stop):
        design(base, target, ["n_c"], maxiter=1, popsize=2)
    assert seen == {"bounds": [(0.0, 43.0)], "integrality": [True]}


def test_an_adjuster_is_checked_when_it_is_made_and_a_run_time_type_gets_one_from_its_key():
    with pytest.raises(ValueError, match="firm = 5 must be one of its ends"):
        Adjuster("n_x", 0, 10, 5, "clicks", "a needle")
    with pytest.raises(ValueError, match="min < max"):
        Adjuster("n_x", 10, 10, 10, "clicks", "a needle")
    with pytest.raises(ValueError, match="unit and its label"):
        Adjuster("n_x", 0, 10, 0, "", "a needle")
    # a type registered at run time whose settings key carries no Adjuster: one made from its bounds
    key = Key("n_x", "dimensionless", "a needle, clicks out", integer=True, lo=0, hi=12)
    schema = Schema((*SCHEMAS["monotube-emulsion"].keys, key), settings=("n_c", "n_x"))
    assert schema.adjusters["n_x"] == Adjuster("n_x", 0, 12, 0, "clicks", "a needle, clicks out")
    assert schema.adjusters["n_c"] is schema_for("monotube-emulsion").adjusters["n_c"]
    # without settings given, they are the keys that carry an adjuster
    assert dataclasses.replace(schema, settings=()).settings == ("n_c",)


def test_the_workbench_reads_the_ranges_from_it():
    from damperlab.gui.pages.damper import key_rule
    from damperlab.gui.sets import adjuster_defaults
    rr = dl.load_damper("remote-reservoir-representative")
    assert key_rule(rr.schema.by_name["n_hsc"]) == "0..40 clicks (0 = firm), a whole number"

    class WB:
        pass
    assert adjuster_defaults(WB(), "tfx-baseline") == {"vary": "n_c=0:43:10", "target": "n_c=30", "design": "n_c"}
    assert adjuster_defaults(WB(), "remote-reservoir-representative")["vary"] == "n_lsc=0:40:10"
    assert adjuster_defaults(WB(), "no-such-set")["design"] == "n_c"


@pytest.mark.parametrize("type_name", sorted(ONE_PER_TYPE))
def test_each_models_settings_are_its_schemas_adjusters(type_name):
    from damperlab.models import get_model
    assert get_model(type_name).settings == schema_for(type_name).settings == tuple(adjusters(type_name))
