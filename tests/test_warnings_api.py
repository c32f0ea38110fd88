"""Issue 9, item 2: damperlab's warnings are Python warnings of one tree, raised where a result is made
(naming the caller's line), still kept on the result, and said once by the CLI."""
from __future__ import annotations

import tomllib
import warnings
from pathlib import Path

import pytest

import damperlab
from damperlab import errors
from damperlab.cli import main
from damperlab.excitation import Sine
from damperlab.solve import simulate

CATEGORIES = ("CavitationWarning", "OverPressureWarning", "ShimLiftWarning", "ShimContactWarning",
              "DischargeCoefficientWarning", "IntegrationWarning", "UnsteadyRunWarning", "LimitWarning", "MeasurementWarning", "FitWarning",
              "TemperatureWarning")


def test_one_tree_under_userwarning_exported_at_the_top():
    assert issubclass(damperlab.DamperlabWarning, UserWarning)
    for name in CATEGORIES:
        cat = getattr(damperlab, name)
        assert issubclass(cat, damperlab.DamperlabWarning) and cat is getattr(errors, name)
    assert not hasattr(errors, "CavitationError")          # exported but never raised: removed


def test_a_simulation_raises_where_it_is_made_and_keeps_the_text(baseline):
    p = baseline.replace(p_gas0=2e5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", damperlab.DischargeCoefficientWarning)
        with pytest.warns(damperlab.CavitationWarning) as raised:
            res = simulate(p, Sine(2.0, p.x_max / 2, cycles=1))
    cav = [w for w in raised if issubclass(w.category, damperlab.CavitationWarning)]
    assert len(cav) == 1
    assert cav[0].filename == __file__                      # the caller's line, not damperlab's internals
    assert [w for w in res.warnings if w.startswith("cavitation")] == [str(cav[0].message)]


def test_a_warning_can_be_silenced_by_its_category(baseline):
    p = baseline.replace(p_gas0=2e5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", damperlab.DamperlabWarning)
        res = simulate(p, Sine(2.0, p.x_max / 2, cycles=1))     # raises nothing
    assert any(w.startswith("cavitation") for w in res.warnings)


def test_the_cli_says_each_warning_once(capsys):
    code = main(["simulate", "--damper", "tfx-baseline", "--set", "p_gas0=2 bar", "--sine", "2", "--cycles", "1",
                 "--json"])
    err = capsys.readouterr().err
    assert code == 0
    lines = err.splitlines()
    cav = [ln for ln in lines if "cavitation:" in ln]
    assert len(cav) == 1 and cav[0].startswith("damperlab simulate: warning: cavitation: the rebound chamber")
    assert len(lines) == len(set(lines))                    # nothing twice (warnings.warn and the list)
    assert "Warning:" not in err                            # no raw Python warning display


def test_many_warnings_of_one_kind_are_said_as_a_count():
    from damperlab.cli import SAME_KIND_SHOWN, said_once
    with warnings.catch_warnings(record=True) as raised:
        warnings.simplefilter("always")
        for k in "abcdefg":
            warnings.warn(f"tyre lift-off: ride {k}", damperlab.LimitWarning)
        warnings.warn("tyre lift-off: ride a", damperlab.LimitWarning)       # the same text again
    lines = said_once(["note about an input"], raised)
    assert lines[0] == "note about an input"
    assert lines[1:1 + SAME_KIND_SHOWN] == [f"tyre lift-off: ride {k}" for k in "abcdefg"[:SAME_KIND_SHOWN]]
    assert lines[-1].startswith(f"{7 - SAME_KIND_SHOWN} more LimitWarning like 'tyre lift-off: ...'")
    assert len(lines) == 1 + SAME_KIND_SHOWN + 1


def test_the_same_warning_with_other_numbers_is_said_once_with_a_count():
    # the rig's preview, move and run of one trajectory each say the shim lift at their own times
    from damperlab.cli import said_once
    with warnings.catch_warnings(record=True) as raised:
        warnings.simplefilter("always")
        for t, y in (("0.315", "0.447"), ("0.3145", "0.447"), ("0.3166", "-4.36e-4")):
            warnings.warn(f"rebound shim lift exceeds 0.4 mm from t = {t} s (peak {y} mm)", damperlab.ShimLiftWarning)
        warnings.warn("compression shim lift exceeds 0.4 mm from t = 1 s (peak 2 mm)", damperlab.ShimLiftWarning)
        warnings.warn("rebound shim lift exceeds 0.4 mm from t = 2 s", damperlab.LimitWarning)   # another category
    lines = said_once([], raised)
    assert lines == ["rebound shim lift exceeds 0.4 mm from t = 0.315 s (peak 0.447 mm) (and 2 more like it, "
                     "with other numbers)",
                     "compression shim lift exceeds 0.4 mm from t = 1 s (peak 2 mm)",
                     "rebound shim lift exceeds 0.4 mm from t = 2 s"]


def test_the_suite_runs_with_warnings_as_errors():
    cfg = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]
    assert cfg["filterwarnings"][0] == "error"
    with pytest.raises(UserWarning):                         # and it is in force here
        warnings.warn("a stray warning", UserWarning)


def test_the_demo_counts_its_warnings_in_one_line():
    from damperlab.cli import summarised
    with warnings.catch_warnings(record=True) as raised:
        warnings.simplefilter("always")
        for k in range(3):
            warnings.warn(f"cavitation: run {k}", damperlab.CavitationWarning)
        warnings.warn("over-pressure: run 0", damperlab.OverPressureWarning)
    (line,) = summarised([], raised)
    assert line.endswith("3 CavitationWarning, 1 OverPressureWarning") and "raised 4 warnings" in line
