"""The shared machinery of damperlab's figures: the lazily imported pyplot, new axes or the caller's, the one
save helper, the force-sign labels of (4.5) and the settings line of a damper.

Every plot function in :mod:`damperlab.plotting` takes ``ax=None`` (one panel) or ``fig=None`` (several panels),
draws, and returns the :class:`matplotlib.figure.Figure`; it writes nothing. Writing a PNG is the caller's
job, through :func:`save`. matplotlib is imported on first use (Agg backend), so importing damperlab, or a
numerical module of it, never pulls in a plotting library.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from ..conventions import Convention, choose
from ..errors import DamperlabError
from ..outputs import FIGURE_SUFFIXES, check_format, save_figure

#: the unit micrometre as the figures write it (never "um")
MICRO_M = "\u00b5m"


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend, imported on first use (keeps `import damperlab` light)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def axes(ax: Any = None, figsize: tuple[float, float] = (7.0, 4.8)) -> tuple[Any, Any]:
    """(figure, axes): the caller's *ax* and its figure, or a new figure of *figsize* with one axes.

    Parameters
    ----------
    ax : matplotlib.axes.Axes, optional
        The caller's axes (None: a new figure with one axes).
    figsize : (float, float)
        Size of a new figure [inch].
    """
    if ax is not None:
        return ax.figure, ax
    fig, ax = pyplot().subplots(figsize=figsize)
    return fig, ax


def subplots(fig: Any = None, *args: Any, figsize: tuple[float, float] = (11.0, 4.2), **kwargs: Any
             ) -> tuple[Any, Any]:
    """(figure, axes array) of ``fig.subplots(*args, **kwargs)``: on the caller's (empty) *fig*, or a new one.

    Parameters
    ----------
    fig : matplotlib.figure.Figure, optional
        The caller's (empty) figure (None: a new one).
    args : Any
        Positional arguments of ``Figure.subplots`` (rows, columns).
    figsize : (float, float)
        Size of a new figure [inch].
    kwargs : Any
        Keyword arguments of ``Figure.subplots`` (sharex, gridspec_kw, ...); ``layout`` applies to a new figure.
    """
    if fig is None:
        layout = kwargs.pop("layout", None)
        fig = pyplot().figure(figsize=figsize, layout=layout)
    else:
        kwargs.pop("layout", None)
    return fig, fig.subplots(*args, **kwargs)


def force_label(convention: Convention = Convention.THESIS, what: str = "force") -> str:
    """Axis label of a force with its sign rule: (4.5), compression < 0, or the dyno's compression > 0.

    Parameters
    ----------
    convention : Convention or {"thesis", "dyno"}
        Sign of the force: "thesis" negative in compression (4.5), "dyno" positive in compression.
    what : str
        The quantity named on the axis.
    """
    if choose(Convention, convention, "convention") is Convention.DYNO:
        return f"{what} [N]  (dyno sign: compression > 0)"
    return f"{what} [N]  (sign of (4.5): compression < 0)"


def settings_line(params: Any) -> str:
    """The settings that matter on a damper's figure: the set's name, n_c and p_gas0 (when it has them).

    Parameters
    ----------
    params : DamperParams, optional
        The damper set (its n_c [clicks] and p_gas0 [Pa], shown in bar); None gives "".
    """
    if params is None:
        return ""
    parts = [str(getattr(params, "name", "") or "")]
    n_c = getattr(params, "n_c", None)
    if n_c is not None:
        parts.append(f"n_c = {n_c:g}")
    p_gas0 = getattr(params, "p_gas0", None)
    if p_gas0 is not None:
        parts.append(f"p_gas0 = {p_gas0 / 1e5:.3g} bar")
    return ", ".join(p for p in parts if p)


def check_figure_path(path: str | Path, what: str = "figure") -> Path:
    """Refuse, before any work, a figure path damperlab cannot write: a format other than png, pdf or svg
    (:data:`damperlab.outputs.FIGURE_SUFFIXES`), or a folder.

    Parameters
    ----------
    path : str or pathlib.Path
        The figure file; its extension names the format (png, pdf, svg).
    what : str
        The option or what the figure is, for messages (``--plot``).
    """
    path = Path(path)
    if path.is_dir():
        raise DamperlabError(f"{what} {path}: is a folder; give a file name such as {path / 'figure.png'}")
    check_format(path, what, FIGURE_SUFFIXES)
    return path


def save(fig: Any, path: str | Path, *, dpi: int = 110, tight: bool = True) -> Path:
    """Write *fig* to *path* (folders created) and close it; a path that cannot be written is one clear error.

    The one place damperlab writes a figure (atomically, with its mark in the metadata: damperlab.outputs).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to write (closed afterwards).
    path : str or pathlib.Path
        The figure file; its extension names the format.
    dpi : int
        Resolution [dots per inch].
    tight : bool
        Trim the figure to its content (``bbox_inches="tight"``).

    Returns
    -------
    pathlib.Path
        The path written.
    """
    path = check_figure_path(path)
    try:
        save_figure(fig, path, dpi=dpi, bbox_inches="tight" if tight else None)
    except (OSError, ValueError) as exc:
        raise DamperlabError(f"figure {path}: cannot be written ({exc})") from None
    finally:
        pyplot().close(fig)
    return path
