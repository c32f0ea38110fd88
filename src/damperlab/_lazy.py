"""Names of a package imported on first use (PEP 562): the one implementation of the packages' lazy
``__getattr__`` (damperlab itself, :mod:`damperlab.rig`, :mod:`damperlab.measurements`), so that importing a
package does not import the heavy modules behind names its caller may never use."""
from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_attributes(package: str, namespace: dict[str, Any], names: Mapping[str, str], *,
                    first: Mapping[str, str] | None = None) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of *package*, which import ``names[name]`` (a submodule) on first use.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    namespace : dict
        Its ``globals()``: a name once imported is put there, so later look-ups skip ``__getattr__``.
    names : mapping of str to str
        Public name -> the submodule (relative to *package*) that defines it.
    first : mapping of str to str, optional
        Name -> a module (relative to *package*) to import before the name's own, for a name that needs it.
    """
    def __getattr__(name: str) -> Any:
        module = names.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        if first and name in first:
            importlib.import_module(first[name], package)
        value = getattr(importlib.import_module(f".{module}", package), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(names))

    return __getattr__, __dir__
