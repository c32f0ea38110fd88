"""The kernel templates render to clean Python for every damper model (damperlab.solve.codegen.render)."""
from __future__ import annotations

import dataclasses
import re
import subprocess
import sys

import pytest

import damperlab.solve.kernels as solve_kernels
import damperlab.vehicle.integrators as ride
from damperlab.caches import registered
from damperlab.models import MODELS
from damperlab.solve import codegen

#: (folder module, template) of every kernel template in the package
TEMPLATES = [(solve_kernels, name) for name in solve_kernels.TEMPLATES] + [(ride, "ride_kernels.tmpl")]
#: the bundled damper types (a test's own types registered elsewhere are not this test's)
BUNDLED = sorted(t for t, m in MODELS.items() if m.module.__name__.startswith("damperlab.models."))
#: what a rendered kernel must no longer hold: the macros and the names render replaces
LEFTOVERS = ("$", "@(", "@and(", "@or(", "#@", "{Y}", "MODEL_MODULE", "SOLVER_MODULE", "STIFF_WEIGHTS", "P_R_STATE",
             "P_C_STATE")


def _rendered(module, name: str, model) -> str:
    return codegen.render(codegen.template(module.__file__, name), model, SOLVER_MODULE="_damperlab_solver_kernels")


@pytest.mark.parametrize("module, name", TEMPLATES, ids=[name for _, name in TEMPLATES])
@pytest.mark.parametrize("type_name", BUNDLED)
def test_every_template_renders_to_python_that_compiles_and_lints_clean(module, name, type_name, tmp_path):
    model = MODELS[type_name]
    text = _rendered(module, name, model)
    left = [m for m in LEFTOVERS if m in text]
    assert not left, f"{name} for {type_name}: {left} left in the rendered source"
    assert f"from {model.module.__name__} import rhs as m_rhs" in text
    compile(text, f"{name}[{type_name}]", "exec")            # a SyntaxError names the line
    path = tmp_path / f"{name.removesuffix('.tmpl')}_{type_name.replace('-', '_')}.py"
    path.write_text(text, encoding="utf-8")
    # pyflakes and the statement/syntax rules: undefined and unused names, shadowed imports, bad comparisons
    lint = subprocess.run([sys.executable, "-m", "ruff", "check", "--isolated", "--no-cache", "--select", "E4,E7,E9,F",
                           str(path)], capture_output=True, text=True, check=False)
    assert lint.returncode == 0, lint.stdout + lint.stderr


def test_the_rk4_stage_is_written_once_and_expands_as_the_kernels_took_it():
    # the templates take every RK4 step through codegen.RK4_STAGE (a #@rk4 line), none spells its own
    for module, name in TEMPLATES[:2]:
        raw = codegen.template(module.__file__, name)
        assert "#@rk4" in raw and "2.0 * k3[$]" not in raw, name
    model = MODELS["monotube-emulsion"]
    text = _rendered(solve_kernels, "solver_kernels.tmpl", model)
    # rk4_kernel: the stiffness check between k3 and k4, the update in place, two states unrolled
    assert re.search(r"k3 = m_rhs\(xm, vm, y0 \+ 0\.5 \* dt \* k2\[0\], y1 \+ 0\.5 \* dt \* k2\[1\], c\)\n"
                     r" +m_sub = substeps_needed\(k1, k2, k3\)\n +if m_sub == 1:\n"
                     r" +k4 = m_rhs\(x1, v1, y0 \+ dt \* k3\[0\], y1 \+ dt \* k3\[1\], c\)\n"
                     r" +y0 \+= dt / 6\.0 \* \(k1\[0\] \+ 2\.0 \* k2\[0\] \+ 2\.0 \* k3\[0\] \+ k4\[0\]\)\n"
                     r" +y1 \+= dt / 6\.0 \* \(k1\[1\] \+ 2\.0 \* k2\[1\] \+ 2\.0 \* k3\[1\] \+ k4\[1\]\)\n", text)
    # rk4_step: no check, k4 at once
    assert re.search(r"k3 = m_rhs\(xb, vb, [^\n]+\n +k4 = m_rhs\(xc, vc, ", text)
    batch = _rendered(solve_kernels, "batch_kernels.tmpl", model)
    assert "z1 = y1 + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])" in batch


def test_the_events_follow_the_states_by_role_not_their_position():
    for type_name in BUNDLED:
        model = MODELS[type_name]
        text = _rendered(solve_kernels, "solver_kernels.tmpl", model)
        i, j = model.states.index("p_r"), model.states.index("p_c")
        assert (i, j) == (model.state_index("p_r"), model.state_index("p_c"))
        assert f"P_R, P_C = {i}, {j}" in text, type_name
    # a type without the main piston's chambers locates no valve-switching events
    bare = dataclasses.replace(MODELS["monotube-emulsion"], p_r=None, p_c=None)
    text = _rendered(solve_kernels, "solver_kernels.tmpl", bare)
    assert "P_R, P_C = -1, -1" in text and "locate = events.shape[0] > 0 and P_R >= 0" in text


def test_render_is_cached_and_cleared_by_clear_caches():
    model = MODELS["twin-tube"]
    first = _rendered(solve_kernels, "solver_kernels.tmpl", model)
    assert _rendered(solve_kernels, "solver_kernels.tmpl", model) is first
    assert "damperlab.solve.codegen" in registered()
    # codegen's own clearer, the one clear_caches() calls (the whole of clear_caches() runs in a fresh interpreter
    # in test_clear_caches.py: here it would also forget the types other test modules of this worker register)
    codegen.clear()
    assert codegen.render.cache_info().currsize == 0 and not codegen._LOADED
    again = _rendered(solve_kernels, "solver_kernels.tmpl", model)
    assert again == first and again is not first
