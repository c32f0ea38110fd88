"""Issue 27: a 1,000-shim stack is solved (section 10), and a killed demo leaves no report that looks complete."""
from __future__ import annotations

import dataclasses
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from _signals import interruptible

from damperlab.params import load_stack
from damperlab.params.stackfile import list_bundled_stacks
from damperlab.physics import shimstack, shimstack_contact
from damperlab.physics.plate import annular_plate_deflection
from damperlab.params.stack import Shim, Stack
from damperlab.physics.shimstack import solve_stack
from damperlab.report import demo

EPS = np.finfo(float).eps


def _clear_contact_caches():
    shimstack_contact._assemble.cache_clear()
    shimstack_contact.two_stage_lift.cache_clear()
    shimstack.unit_solution.cache_clear()


@pytest.fixture
def sparse_contact(monkeypatch):
    """The distributed-contact algebra forced onto its sparse path (DENSE_LIMIT 0), the caches cleared around it."""
    _clear_contact_caches()
    monkeypatch.setattr(shimstack_contact, "DENSE_LIMIT", 0)
    yield
    monkeypatch.undo()
    _clear_contact_caches()


def _dense_K_as_before(stack, nodes=shimstack_contact.CONTACT_NODES):
    """The compliance matrix K as the code before issue 27 assembled it: a dense (k, m, m) cube of influences."""
    inf = shimstack_contact._Influence(stack)
    A = shimstack_contact._assemble(stack, nodes)
    pairs, pts = A.pairs, A.pts
    m = len(pts)
    radii = np.array([p[1] for p in pts])
    lower = np.array([pairs[q].lower for q, _ in pts])
    upper = np.array([pairs[q].upper for q, _ in pts])
    G = np.zeros((stack.k, m, m))
    for c, (q, rc) in enumerate(pts):
        for s in (pairs[q].lower, pairs[q].upper):
            G[s, :, c] = annular_plate_deflection(np.minimum(radii, inf.r[s]), inf.b, inf.r[s], inf.D[s], inf.nu,
                                                  ring_radius=min(rc, inf.r[s]))
    K = np.zeros((m, m))
    for s in range(stack.k):
        sa = np.where(lower == s, 1.0, 0.0) - np.where(upper == s, 1.0, 0.0)
        K -= np.outer(sa, -sa) * G[s]
    return 0.5 * (K + K.T)


def _distributed(name):
    return dataclasses.replace(load_stack(name), contact="distributed")


@pytest.mark.parametrize("name", list_bundled_stacks())
def test_the_shim_by_shim_assembly_is_the_dense_one(name):
    stack = _distributed(name)
    K = shimstack_contact._assemble(stack, shimstack_contact.CONTACT_NODES).K
    K = K.toarray() if hasattr(K, "toarray") else K
    ref = _dense_K_as_before(stack)
    # every entry is the sum of at most two shims' influences of the same closed form (B.2) at the same radii; the
    # assembly solves the plate constants of all a shim's ring loads in one batched 6 x 6 solve
    # (plate.ring_load_deflections), the reference one load at a time (annular_plate_deflection): equal up to
    # LAPACK's pivoting on the two forms and the sum's order, measured at most 13 eps of the largest entry
    np.testing.assert_allclose(K, ref, rtol=0, atol=32 * EPS * np.max(np.abs(ref)))
    assert np.count_nonzero(ref) == np.count_nonzero(K)


@pytest.mark.parametrize("name", list_bundled_stacks())
def test_sparse_contact_algebra_gives_the_dense_solution_on_the_bundled_stacks(name, sparse_contact, monkeypatch):
    stack = _distributed(name)
    sparse = {dp: shimstack_contact.solve_contact(stack, dp) for dp in (1.0, 2e6, 8e6)}
    A = shimstack_contact._assemble(stack, shimstack_contact.CONTACT_NODES)
    K, index = A.K.toarray(), A.index
    kappa = np.linalg.cond(K)
    monkeypatch.setattr(shimstack_contact, "DENSE_LIMIT", 10**9)
    _clear_contact_caches()
    for dp, s in sparse.items():
        d = shimstack_contact.solve_contact(stack, dp)
        # both paths solve the same SPD systems K[P, P] F = d0 on the same active sets with backward-stable
        # factorizations (LAPACK LU, SuperLU): each F within kappa(K) eps of the exact one, so 2 kappa eps apart
        # (kappa 1.5e6 .. 3.1e9 on these stacks: bounds of 7e-10 and more; the tips measured at most 4.4e-14 apart)
        bound = 2 * kappa * EPS
        tips = np.linalg.norm(s.tip_deflections - d.tip_deflections) / np.linalg.norm(d.tip_deflections)
        assert tips <= bound, (dp, tips, bound)
        # the ring forces at every candidate point (a point whose force is at round-off may be active on one
        # path and not on the other: compared as forces, not as sets)
        f_s, f_d = np.zeros(K.shape[0]), np.zeros(K.shape[0])
        for f, sol in ((f_s, s), (f_d, d)):
            for lo, up, r, force in sol.contacts:
                f[index[lo, up, r]] = force
        assert np.linalg.norm(f_s - f_d) <= bound * np.linalg.norm(f_d), (dp, np.linalg.norm(f_s - f_d))


@pytest.mark.parametrize("name", list_bundled_stacks())
def test_the_contact_solution_per_pascal_is_the_same_at_1_pa_and_at_2_mpa(name):
    # without a closed gap the contact problem is homogeneous in dp (module docstring): the active set does not
    # depend on dp > 0 and the lift is linear, so k_s (B.6), which unit_lift takes at dp = 1 Pa, is one number.
    # (2 MPa is below the crossover stack's knee, 3.64 MPa.) Both solve the same SPD system on the same active
    # set, within kappa(K) eps each: bound 2 kappa eps. The tolerances before issue 27 had an absolute force floor
    # that let negative forces stand at 1 Pa: 1.6e-5 .. 1.6e-3 apart
    stack = _distributed(name)
    _clear_contact_caches()
    K = shimstack_contact._assemble(stack, shimstack_contact.CONTACT_NODES).K
    kappa = np.linalg.cond(K.toarray() if hasattr(K, "toarray") else K)
    one = shimstack_contact.solve_contact(stack, 1.0).tip_deflections
    two = shimstack_contact.solve_contact(stack, 2e6).tip_deflections / 2e6
    assert np.linalg.norm(one - two) <= 2 * kappa * EPS * np.linalg.norm(two)


@pytest.mark.slow
def test_a_1000_shim_stack_is_solved_with_sparse_algebra_not_a_dense_cube():
    # the bad-input trial's case: 1,000 shims of 0.1 mm, 10 -> 6 mm radius; the code before allocated the
    # (1000, 23976, 23976) influence cube (4.18 TiB) and stopped with a MemoryError
    n = 1000
    stack = Stack(4e-3, 6.2e-3, tuple(Shim((10.0 - 4.0 * i / n) * 1e-3, 0.1e-3) for i in range(n)),
                  contact="distributed")
    _clear_contact_caches()
    try:
        sol = solve_stack(stack, 2e6)
        K = shimstack_contact._assemble(stack, shimstack_contact.CONTACT_NODES).K
    finally:
        _clear_contact_caches()
    # K is sparse: 48 x 48 influences per shim (its two pairs' points), 2.3 million non-zeros of 24,000^2
    assert hasattr(K, "nnz") and K.nnz <= n * (2 * shimstack_contact.CONTACT_NODES) ** 2
    y = sol.tip_deflections
    assert np.all(np.isfinite(y)) and y[0] > 0.0
    assert np.all(sol.contact_forces >= 0.0)                  # unilateral contact: compressive only
    # the shims do not pass through each other: between the solved contact radii the smooth plates overlap by
    # less than 1e-3 of the tip lift, the bound test_shimstack_contact sets for the bundled stacks (measured 1.1e-4)
    assert np.max(sol.overlaps) <= 1e-3 * y[0]


# ---------------------------------------------------------------- a killed demo (section 10)

def _started_demo(out):
    code = "import sys; from damperlab.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.Popen([sys.executable, "-c", code, "demo", "--quick", "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, preexec_fn=interruptible)


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
def test_a_demo_stopped_after_some_sections_leaves_a_page_that_says_it_is_incomplete(sig, tmp_path):
    # the case: killed at 38 s, index.html held 8 of its 12 sections and nowhere said it was incomplete.
    # Here the run is stopped as soon as the page holds a first section (a real damperlab process)
    out = tmp_path / "report"
    p = _started_demo(out)
    try:
        deadline = time.monotonic() + 300
        page = ""
        while time.monotonic() < deadline and p.poll() is None:
            index = out / "index.html"
            page = index.read_text() if index.exists() else ""       # written atomically: whole or absent
            if "<h2" in page:
                break
            time.sleep(0.05)
        assert p.poll() is None, f"the demo ended before a section was written: {p.stderr.read()}"
        assert "<h2" in page, "no section written within 300 s"
        p.send_signal(sig)
        assert p.wait(timeout=60) != 0
    finally:
        if p.poll() is None:
            p.kill()
            p.wait(timeout=60)
        p.stderr.close()
    page = (out / "index.html").read_text()
    sections = page.count("<h2")
    assert sections >= 1                                     # what was written is kept, and says what it is:
    assert "INCOMPLETE REPORT" in page and "has not finished it" in page
    assert re.search(rf"<title>INCOMPLETE \(\d+ of {len(demo.SECTIONS)}\)", page)
    assert re.search(rf"\d+ of its {len(demo.SECTIONS)} parts are written so far", page)


def test_a_finished_demo_page_carries_no_incomplete_mark(tmp_path, monkeypatch):
    # the same pages, run to the end: two stand-in sections, so that the finished page is checked quickly
    def one(report, quick):
        report.section("one", "first")

    def two(report, quick):
        report.section("two", "second")

    seen = []

    def watch(report, quick):
        seen.append((report.outdir / "index.html").read_text())
        report.section("three")

    monkeypatch.setattr(demo, "SECTIONS", [f"{__name__}:{f}" for f in ("_one", "_two", "_watch")])
    monkeypatch.setitem(globals(), "_one", one)
    monkeypatch.setitem(globals(), "_two", two)
    monkeypatch.setitem(globals(), "_watch", watch)
    page = demo.run_demo(tmp_path / "rep", quick=True, progress=lambda _: None).read_text()
    assert "INCOMPLETE (2 of 3)" in seen[0] and "2 of its 3 parts are written so far" in seen[0]
    assert "INCOMPLETE" not in page and page.count("<h2") == 3
