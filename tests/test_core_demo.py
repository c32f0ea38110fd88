"""``damperlab demo --damper/--set``: the standard report on the user's damper (quick mode, ~30 s together)."""
from __future__ import annotations

import html
import re
from importlib import resources
from pathlib import Path

import pytest

from damperlab.cli import main
from damperlab.errors import DamperlabWarning
from damperlab.params import load_damper
from damperlab.params.stack import params_stack
from damperlab.physics.shimstack import port_area, stack_stiffness
from damperlab.report import shimstack_section
from damperlab.report.demo import DEFAULT_TITLE, SECTIONS, run_demo
from damperlab.report.html import Report

# one worker runs this module: its module-scoped `reports` (two quick demos, about 50 s) is then made once, not
# once on each xdist worker that draws one of its tests (both did)
pytestmark = pytest.mark.xdist_group("core_demo")

OVERRIDES = {"k_s_c": "1.5e6", "n_c": "10"}
PEAK_CAPTION = "Peak forces and chamber pressures of the last cycle"


def _headings(index: Path) -> list[str]:
    return [html.unescape(h) for h in re.findall(r'<h2 id="s\d+">([^<]*)</h2>', index.read_text(encoding="utf-8"))]


def _title(index: Path) -> str:
    return html.unescape(re.search(r"<h1>([^<]*)</h1>", index.read_text(encoding="utf-8")).group(1))


def _table(index: Path, caption: str) -> dict[tuple[str, str], list[str]]:
    """Rows of the table with *caption*, keyed by their first two cells (n_c, f)."""
    doc = index.read_text(encoding="utf-8")
    m = re.search(r"<table><caption>" + re.escape(html.escape(caption)) + r"</caption>(.*?)</table>", doc)
    assert m, f"no table {caption!r}"
    rows = [re.findall(r"<td>([^<]*)</td>", r) for r in re.findall(r"<tr>(.*?)</tr>", m.group(1))]
    return {(r[0], r[1]): r[2:] for r in rows if r}


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    """The quick report of the default damper and of tfx-baseline --set k_s_c=1.5e6 --set n_c=10."""
    base = tmp_path_factory.mktemp("demo")
    quiet = lambda *_: None          # noqa: E731 (the section timings)
    # the demo strokes its dampers beyond the load cell and into cavitation on purpose: it warns (its
    # warnings are the report's matter, not this test's); any other warning still fails
    with pytest.warns(DamperlabWarning):
        default = run_demo(base / "default", quick=True, progress=quiet)
    with pytest.warns(DamperlabWarning):
        user = run_demo(base / "user", quick=True, overrides=OVERRIDES, progress=quiet)
    return default, user


def test_default_report_is_the_standard_one(reports):
    default, user = reports
    assert _title(default) == DEFAULT_TITLE
    # one or two headings per section (the shim stacks add the large-deflection one), same list for any damper
    heads = _headings(default)
    assert len(heads) == len(SECTIONS) + 1
    assert heads == _headings(user)
    assert heads[-2].startswith("Parameter estimation")
    assert heads[-1].startswith("Physics real dampers show")        # issue 11's section comes last
    doc = default.read_text(encoding="utf-8")
    assert "tfx-modified" in doc                               # the shim-stack comparison of the default
    assert "Damper of this report" not in doc
    # the default damper runs every section, the known-truth estimation and identification too (a set loaded
    # before the plate mechanics were imported once compared unequal to the default and left them out)
    assert "Left out in quick mode" not in doc


def test_user_damper_is_named_and_used(reports):
    default, user = reports
    title = _title(user)
    assert "tfx-baseline" in title and "k_s_c = 1.5e6" in title and "n_c = 10" in title
    doc = html.unescape(user.read_text(encoding="utf-8"))
    # the model section names the damper with the values it changed (SI, as the parameters hold them)
    model = re.search(r"The damper (tfx-baseline with [^<]*) stroked", doc)
    assert model and set(model.group(1)[len("tfx-baseline with "):].split(", ")) == {"k_s_c = 1.5e+06 N/m",
                                                                                     "n_c = 10"}
    ours, ref = _table(user, PEAK_CAPTION), _table(default, PEAK_CAPTION)
    # the damper's own bleed setting joins the sweep 0/20/40
    assert {k[0] for k in ours} == {"0", "10", "20", "40"} and {k[0] for k in ref} == {"0", "20", "40"}
    # the softer compression stack (1.5 against 0.848 MN/m) changes the compression peak force F_min at
    # every common setting (compared as printed, 4 significant figures)
    common = sorted(set(ours) & set(ref))
    assert len(common) == 9
    assert all(ours[k][1] != ref[k][1] for k in common)
    # shim stacks: the compression k_s is a number now, the rebound stack is still drawn; no tfx-modified
    assert "k_s_c = 1.5 MN/m" in doc and "tfx-modified" not in doc.split("Rig data")[0]
    assert (user.parent / "shimstack_tfx-baseline_rebound.png").is_file()
    assert not (user.parent / "shimstack_tfx-baseline_compression.png").exists()
    # ride: at the set's settings under the user's n_c = 10, as every command (issue 27)
    assert "at its settings (n_c = 10 clicks)" in doc
    # estimation: left out in quick mode, with a note that it is the baseline's demonstration
    assert "Left out in quick mode" in doc and "known-truth demonstration" in doc


def _user_toml(tmp_path: Path, thickness_mm: float) -> Path:
    """A copy of tfx-baseline under another name whose rebound stack has a thicker bottom shim."""
    data = resources.files("damperlab.params") / "data"
    text = (data / "tfx-baseline.toml").read_text(encoding="utf-8")
    text = text.replace('name = "tfx-baseline"', 'name = "my-damper"')
    text = text.replace('file = "stacks/tfx-baseline-rebound.toml"', 'file = "my-rebound.toml"')
    stack = (data / "stacks" / "tfx-baseline-rebound.toml").read_text(encoding="utf-8")
    stack = stack.replace('thickness = "0.40 mm"', f'thickness = "{thickness_mm} mm"', 1)   # the bottom shim
    (tmp_path / "my-rebound.toml").write_text(stack, encoding="utf-8")
    path = tmp_path / "my-damper.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_shimstack_section_of_a_user_file(tmp_path):
    path = _user_toml(tmp_path, 0.50)
    params = load_damper(path)
    report = Report(tmp_path / "rep", "t")
    shimstack_section.section(report, quick=True, params=params)
    doc = html.unescape(report.write().read_text(encoding="utf-8"))
    rows = _table(report.write(), "Stack stiffness k_s (B.6) against the bundled baseline's stack of the same "
                                  "direction; the linear theory holds for lifts up to about one bottom-shim "
                                  "thickness (Section 7.2)")
    # k_s of the user's rebound stack, computed independently of the section, and the baseline's
    base = load_damper("tfx-baseline")
    k_user = stack_stiffness(params_stack(params, "rebound"), port_area(params, "rebound"))
    k_base = stack_stiffness(params_stack(base, "rebound"), port_area(base, "rebound"))
    assert k_user > k_base                     # a thicker bottom shim stiffens the stack
    row = rows[("my-damper", "rebound")]
    assert float(row[5]) == pytest.approx(k_user / 1e6, rel=1e-3)     # 4 printed figures
    assert float(row[6]) == pytest.approx(k_base / 1e6, rel=1e-3)
    assert "0.50" in row[1]                                           # bottom shim D x t
    assert "tfx-modified" not in doc
    assert (tmp_path / "rep" / "shimstack_my-damper_rebound.png").is_file()


@pytest.mark.parametrize("argv, words", [
    (["--damper", "no-such-damper"], "no-such-damper"),
    (["--damper", "missing.toml"], "missing.toml"),
    (["--set", "n_c=99"], "n_c = 99"),
    (["--set", "k_s_c"], "KEY=VALUE"),
    (["--set", "nonsense=1"], "nonsense"),
])
def test_cli_bad_damper_is_one_line(tmp_path, capsys, argv, words):
    out = tmp_path / "rep"
    assert main(["demo", "--quick", "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("damperlab demo: error:") and words in err and "\n" not in err
    assert not out.exists()                    # refused before anything is written
