"""Issue 9, item 9: every public function and method documents every argument (numpydoc "Parameters").

The public API is what a package's ``__all__`` exports; for a class, its constructor (a dataclass's
fields may be documented under "Parameters" or "Attributes") and its public methods (a docstring
inherited from the base class counts). Packages listed in NOT_YET are checked by a strict xfail: it
fails the suite as soon as one of them is complete, so that it moves into CHECKED.
"""
from __future__ import annotations

import dataclasses
import importlib
import inspect
import re

import pytest

CHECKED = ["damperlab", "damperlab.params", "damperlab.solve"]
NOT_YET = ["damperlab.analysis", "damperlab.fit", "damperlab.rig", "damperlab.testrig", "damperlab.design",
           "damperlab.sweep", "damperlab.models", "damperlab.report"]

_SECTION = re.compile(r"^(Parameters|Other Parameters|Attributes)\n-{3,}\n(.*?)(?=^\S[^\n]*\n-{3,}\n|\Z)", re.S | re.M)


def documented(doc: str | None) -> set[str]:
    """The names a numpydoc docstring documents: ``name : type`` (or ``a, b : type``) lines of its sections."""
    names: set[str] = set()
    for m in _SECTION.finditer(inspect.cleandoc(doc or "")):
        for line in m.group(2).splitlines():
            if line and not line[0].isspace():
                names.update(n.strip().lstrip("*") for n in line.split(" : ")[0].split(","))
    return names


def _arguments(func, method: bool) -> list[str]:
    try:
        sig = inspect.signature(func)
    except (TypeError, ValueError):
        return []
    names = list(sig.parameters)
    if method and names and names[0] in ("self", "cls"):
        names = names[1:]
    return [n for n in names if not n.startswith("_")]


def _public(packages: list[str]):
    seen: set[int] = set()
    for pkg in packages:
        mod = importlib.import_module(pkg)
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name, None)
            if obj is None or id(obj) in seen:
                continue
            seen.add(id(obj))
            if inspect.isclass(obj) and obj.__module__.startswith("damperlab"):
                if dataclasses.is_dataclass(obj):
                    args = [f.name for f in dataclasses.fields(obj) if f.init]
                elif "__init__" in vars(obj):
                    args = _arguments(vars(obj)["__init__"], True)
                else:
                    args = []
                yield f"{pkg}.{name}", args, obj.__doc__
                for mname, member in vars(obj).items():
                    func = member.__func__ if isinstance(member, (classmethod, staticmethod)) else member
                    if mname.startswith("_") or not inspect.isfunction(func):
                        continue
                    yield (f"{pkg}.{name}.{mname}", _arguments(func, not isinstance(member, staticmethod)),
                           inspect.getdoc(getattr(obj, mname)))
            elif inspect.isfunction(getattr(obj, "py_func", obj)):
                func = getattr(obj, "py_func", obj)
                if func.__module__.startswith("damperlab"):
                    yield f"{pkg}.{name}", _arguments(func, False), func.__doc__


def undocumented(packages: list[str]) -> list[str]:
    out = []
    for qual, args, doc in _public(packages):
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


def test_every_public_argument_is_documented():
    missing = undocumented(CHECKED)
    assert missing == [], "undocumented arguments:\n" + "\n".join(missing)


@pytest.mark.xfail(strict=True, reason="numpydoc Parameters sections not yet written for these packages")
def test_not_yet_checked_packages():
    assert undocumented(NOT_YET) == []
