"""Issue 9, item 9: every public function and method documents every argument (numpydoc "Parameters").

The public API is what a package's ``__all__`` exports; for a class, its constructor (a dataclass's
fields may be documented under "Parameters" or "Attributes") and its public methods (a docstring
inherited from the base class counts). An object is checked when the module that defines it is in
CHECKED (a package name covers its modules). CHECKED covers every package of PACKAGES, and
:func:`test_every_exported_object_is_checked` fails as soon as a package exports an object defined in a
module outside CHECKED (add the module, and document it), so the whole exported API stays documented.
"""
from __future__ import annotations

import dataclasses
import importlib
import inspect
import re

PACKAGES = ["damperlab", "damperlab.params", "damperlab.solve", "damperlab.analysis", "damperlab.fit", "damperlab.measurements",
            "damperlab.rig", "damperlab.design", "damperlab.sweep", "damperlab.models", "damperlab.report", "damperlab.qa",
            "damperlab.plotting", "damperlab.plotting.vehicle",
            # the vehicle package (chapter 6) exports nothing itself; its modules do
            *(f"damperlab.vehicle.{m}" for m in ("comfort", "compare", "dampers", "figures", "halfbike", "histogram",
                                                 "metrics", "ride", "roads")),
            # the physics modules that declare an __all__ (Appendix B and the valve laws of chapter 4)
            *(f"damperlab.physics.{m}" for m in ("geometry", "plate", "shimstack", "shimstack_contact", "shimstack_large", "temperature",
                                                 "valves", "valves.orifice", "valves.orifice_gap",
                                                 "valves.passage")),
            "damperlab.solve.thermal", "damperlab.outputs",
            # modules inside the packages above whose own __all__ exports more than the package does
            "damperlab.analysis.hysteresis", "damperlab.analysis.dpr", "damperlab.analysis.exports", "damperlab.analysis.fmu", "damperlab.analysis.plausibility", "damperlab.params.export", "damperlab.params.loader", "damperlab.params.stack", "damperlab.params.values", "damperlab.params.rules", "damperlab.params.tomlfile", "damperlab.params.laws", "damperlab.params.schemas", "damperlab.models.derived", "damperlab.measurements.sanity",
            "damperlab.report.identify_figures", "damperlab.report.identify_report",
            *(f"damperlab.fit.{m}" for m in ("correlations", "effective", "friction", "friction_pressure",
                                             "identifiability", "identification", "identify_prior", "identify_problem",
                                             "identify_runs", "identify_synth", "perrun", "pipeline", "pipeline_output",
                                             "scaling", "synth", "verdict")),
            *(f"damperlab.rig.{m}" for m in ("dimensions", "interface", "limits", "procedure", "programme",
                                             "session", "store", "virtual")),
            "damperlab.params.damper", "damperlab.params.vehicle", "damperlab.solve.simulation", "damperlab.excitation"]
#: front ends (the command line and the GUI), whose modules' __all__ is not library API
FRONT_ENDS = ["damperlab.cli", "damperlab.gui"]
#: modules (or packages) whose exported functions and classes are documented completely: every package of
#: PACKAGES, and the modules outside them that the top level re-exports (its excitations and its errors)
CHECKED = [*PACKAGES[1:], "damperlab.excitation", "damperlab.errors", "damperlab.units", "damperlab.caches",
           "damperlab.conventions"]

_SECTION = re.compile(r"^(Parameters|Other Parameters|Attributes)\n-{3,}\n(.*?)(?=^\S[^\n]*\n-{3,}\n|\Z)", re.S | re.M)


def documented(doc: str | None) -> set[str]:
    """The names a numpydoc docstring documents: ``name : type`` (or ``a, b : type``) lines of its sections."""
    names: set[str] = set()
    for m in _SECTION.finditer(inspect.cleandoc(doc or "")):
        for line in m.group(2).splitlines():
            if line and not line[0].isspace():
                names.update(n.strip().lstrip("*") for n in line.split(" : ")[0].split(","))
    return names


def entries(doc: str | None, sections: tuple[str, ...] = ("Parameters",)) -> list[tuple[str, bool, bool]]:
    """(name line, has a `` : type``, has an indented description) of every entry of the given sections."""
    out = []
    for m in _SECTION.finditer(inspect.cleandoc(doc or "")):
        if m.group(1) not in sections:
            continue
        lines = m.group(2).rstrip().splitlines()
        for i, line in enumerate(lines):
            if line and not line[0].isspace():
                described = i + 1 < len(lines) and lines[i + 1].startswith(" ") and bool(lines[i + 1].strip())
                out.append((line, " : " in line, described))
    return out


def _arguments(func, method: bool) -> list[str]:
    try:
        sig = inspect.signature(func)
    except (TypeError, ValueError):
        return []
    names = list(sig.parameters)
    if method and names and names[0] in ("self", "cls"):
        names = names[1:]
    return [n for n in names if not n.startswith("_")]


def _checked(module: str) -> bool:
    return any(module == m or module.startswith(m + ".") for m in CHECKED)


def _public(packages: list[str] = PACKAGES, checked: bool = True):
    """(name, arguments, docstring) of every exported function, class and method whose defining module is
    (*checked*) or is not (not *checked*) in CHECKED."""
    seen: set[int] = set()
    for pkg in packages:
        mod = importlib.import_module(pkg)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name, None)
            if obj is None or id(obj) in seen:
                continue
            seen.add(id(obj))
            module = getattr(getattr(obj, "py_func", obj), "__module__", "") or ""
            if not module.startswith("damperlab") or _checked(module) != checked:
                continue
            if inspect.isclass(obj):
                if dataclasses.is_dataclass(obj):
                    args = [f.name for f in dataclasses.fields(obj) if f.init]
                elif "__init__" in vars(obj):
                    args = _arguments(vars(obj)["__init__"], True)
                else:
                    args = []
                # a subclass's fields may stay documented where they are declared: its damperlab bases' sections
                inherited = [m.group(0).rstrip("\n") for c in obj.__mro__[1:]
                             if c.__module__.startswith("damperlab") and c.__doc__
                             for m in _SECTION.finditer(inspect.cleandoc(c.__doc__))]
                yield f"{pkg}.{name}", args, "\n\n".join([inspect.cleandoc(obj.__doc__ or ""), *inherited])
                for mname, member in vars(obj).items():
                    func = member.__func__ if isinstance(member, (classmethod, staticmethod)) else member
                    if mname.startswith("_") or not inspect.isfunction(func):
                        continue
                    yield (f"{pkg}.{name}.{mname}", _arguments(func, not isinstance(member, staticmethod)),
                           inspect.getdoc(getattr(obj, mname)))
            elif inspect.isfunction(getattr(obj, "py_func", obj)):
                func = getattr(obj, "py_func", obj)
                yield f"{pkg}.{name}", _arguments(func, False), func.__doc__


def undocumented(checked: bool = True) -> list[str]:
    out = []
    for qual, args, doc in _public(checked=checked):
        missing = [a for a in args if a not in documented(doc)]
        if missing:
            out.append(f"{qual}: {', '.join(missing)}")
    return out


def test_the_checker_sees_a_missing_argument():
    def f(a, b):
        """Doc.

        Parameters
        ----------
        a : float
            A [m].
        """
    assert documented(f.__doc__) == {"a"} and _arguments(f, False) == ["a", "b"]


def test_the_checker_sees_a_malformed_entry():
    doc = """Doc.

    Parameters
    ----------
    a : float
        A [m].
    b
    Raises a stray sentence.
    """
    assert entries(doc) == [("a : float", True, True), ("b", False, False),
                            ("Raises a stray sentence.", False, False)]


def test_every_public_argument_is_documented():
    missing = undocumented()
    assert missing == [], "undocumented arguments:\n" + "\n".join(missing)


def test_every_parameters_entry_is_well_formed():
    """Each "Parameters" entry is ``name : type`` followed by an indented description, and names an argument (a
    stale entry for an argument that was renamed or removed fails here)."""
    bad = []
    for qual, args, doc in _public():
        for line, typed, described in entries(doc):
            names = [n.strip().lstrip("*") for n in line.split(" : ")[0].split(",")]
            if not (typed and described):
                bad.append(f"{qual}: {line!r} needs ' : type' and an indented description")
            elif args and any(n not in args for n in names):
                bad.append(f"{qual}: {line!r} names no argument of {args}")
    assert bad == [], "malformed Parameters entries:\n" + "\n".join(bad)


def test_the_checked_modules_cover_the_top_level_api():
    import damperlab
    for name in damperlab.__all__:
        obj = getattr(damperlab, name)
        if callable(obj) and not (isinstance(obj, type) and issubclass(obj, Exception)):
            assert _checked(obj.__module__), name


def test_every_exported_object_is_checked():
    """Nothing exported by PACKAGES is defined in a module outside CHECKED (which would escape the check)."""
    outside = [qual for qual, _, _ in _public(checked=False)]
    assert outside == [], "exported from modules outside CHECKED:\n" + "\n".join(outside)


def test_every_module_with_an_all_is_checked():
    """A library module that declares an ``__all__`` (its public API) is one of PACKAGES, so a new one is checked."""
    import pkgutil

    import damperlab
    missing = []
    for info in pkgutil.walk_packages(damperlab.__path__, "damperlab."):
        name = info.name
        if name.rpartition(".")[2].startswith("_") or any(name == f or name.startswith(f + ".") for f in FRONT_ENDS):
            continue
        if "__all__" in vars(importlib.import_module(name)) and name not in PACKAGES:
            missing.append(name)
    assert missing == [], "modules with an __all__ missing from PACKAGES: " + ", ".join(missing)


def test_the_checked_api_is_the_whole_api():
    """Every package of PACKAGES is checked, and the check sees a sizeable API (not an empty import)."""
    assert all(_checked(pkg + ".x") for pkg in PACKAGES[1:])
    assert len(list(_public())) > 300
