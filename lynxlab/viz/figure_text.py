"""A matplotlib figure described in words: its title, panels and axes.

The static book numbers every figure a cell draws and gives it a caption and an alt text
(``book/_ext/lynxlab_book.py``). Both come from the figure itself: the kernels of the book
build run :func:`install`, which puts :func:`describe`'s words into each PNG's metadata
(``Title``, ``Description``, and ``lynxlab:font_px``, the size of the figure's most
common text in image pixels, from which the browser tests judge legibility on screen;
an SVG carries the same in its Dublin Core metadata). Metadata a caller passes wins.

Nothing here changes how a figure looks.
"""

from __future__ import annotations

import collections
import re

__all__ = ["describe", "plain_text", "png_metadata", "svg_metadata", "install"]

#: metadata keys (PNG text chunks) written by :func:`png_metadata`
TITLE_KEY, DESCRIPTION_KEY, FONT_KEY = "Title", "Description", "lynxlab:font_px"

_GREEK = {"alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "Delta": "Δ",
          "epsilon": "ε", "zeta": "ζ", "eta": "η", "theta": "θ", "Theta": "Θ",
          "kappa": "κ", "lambda": "λ", "mu": "μ", "nu": "ν", "xi": "ξ", "pi": "π",
          "rho": "ρ", "sigma": "σ", "Sigma": "Σ", "tau": "τ", "phi": "φ", "Phi": "Φ",
          "omega": "ω", "Omega": "Ω", "cdot": "·", "times": "×", "pm": "±", "circ": "°",
          "infty": "∞", "le": "≤", "ge": "≥", "leq": "≤", "geq": "≥", "to": "→",
          "dot": "", "hat": "", "mathrm": "", "mathit": "", "text": "", "operatorname": "",
          "mathbf": "", "left": "", "right": "", "quad": " ", ",": " ", ";": " "}
MAX_CHARS = 900


def plain_text(s) -> str:
    """Matplotlib mathtext (``$K_p$ [V/rad]``) as plain words (``Kp [V/rad]``).

    Parameters
    ----------
    s : str
        A label as matplotlib shows it (``$...$`` is mathtext).

    Returns
    -------
    str
        The label without ``$``, TeX commands (Greek letters become letters), braces,
        or the underscores of subscripts.

    Examples
    --------
    >>> plain_text(r"$\\theta_1$ [deg], $k_{e} e$")
    'θ1 [deg], ke e'
    """
    s = str(s)
    if "$" not in s:
        return " ".join(s.split())

    def maths(m):
        t = m.group(1)
        t = re.sub(r"\\([A-Za-z]+|[,;])", lambda c: _GREEK.get(c.group(1), c.group(1)), t)
        t = re.sub(r"[_^]\{([^{}]*)\}", r"\1", t)
        t = re.sub(r"[_]", "", t)
        return t.replace("{", "").replace("}", "").replace("^", "^")

    s = re.sub(r"\$([^$]*)\$", maths, s)
    return " ".join(s.replace("$", "").split())


def _texts(fig):
    """The visible text artists of a figure (titles, labels, ticks, legends, notes)."""
    return [t for t in fig.findobj(lambda a: hasattr(a, "get_text") and hasattr(a, "get_fontsize"))
            if t.get_visible() and str(t.get_text()).strip()]


def _axes(fig):
    """The data axes (not colorbars) of a figure."""
    return [ax for ax in fig.get_axes()
            if ax.get_visible() and ax.get_label() != "<colorbar>"]


def _title(ax) -> str:
    """An axes' title: its centre, left and right titles (``set_title(loc=...)``), joined."""
    return " ".join(t for t in (ax.get_title(loc=loc) for loc in ("left", "center", "right"))
                    if t.strip())


def _axis_words(ax) -> str:
    parts = []
    for name in ("x", "y", "z"):
        getter = getattr(ax, f"get_{name}label", None)
        label = plain_text(getter()) if getter else ""
        if label:
            parts.append(f"{name}: {label}")
    notes = [plain_text(t.get_text()) for t in ax.texts if t.get_visible() and t.get_text()]
    if notes:
        parts.append("labels: " + ", ".join(notes[:12]) + (" …" if len(notes) > 12 else ""))
    legend = ax.get_legend()
    if legend is not None:
        names = [plain_text(t.get_text()) for t in legend.get_texts() if t.get_text()]
        if names:
            parts.append("curves: " + ", ".join(names[:8]) + (" …" if len(names) > 8 else ""))
    return "; ".join(parts)


def describe(fig) -> dict:
    """A title and a description of a figure, from its own texts.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.

    Returns
    -------
    dict
        ``title`` (the suptitle, else the panel titles, else "y against x" of the
        first panel), ``description`` (the number of panels and, per panel, its title,
        axis labels and legend entries) and ``font_pt`` (the most common text size,
        points; NaN without text).
    """
    axes = _axes(fig)
    sup = getattr(fig, "_suptitle", None)
    title = plain_text(sup.get_text()) if sup is not None and sup.get_visible() else ""
    titles = [plain_text(_title(ax)) for ax in axes if _title(ax)]
    if not title and titles:
        title = titles[0] if len(titles) == 1 else "; ".join(dict.fromkeys(titles))
    if not title and axes:
        ys = list(dict.fromkeys(plain_text(ax.get_ylabel()) for ax in axes if ax.get_ylabel()))
        xs = list(dict.fromkeys(plain_text(ax.get_xlabel()) for ax in axes if ax.get_xlabel()))
        y, x = " and ".join(ys[:4]), " / ".join(xs[:3])
        title = f"{y} against {x}" if x and y else (y or x)
    panels = []
    for k, ax in enumerate(axes):
        head = plain_text(_title(ax)) or f"panel {k + 1}"
        words = _axis_words(ax)
        panels.append(f"{head} ({words})" if words else head)
    n = len(axes)
    desc = (f"A figure with {n} panel{'s' if n != 1 else ''}" if n else "A figure")
    if panels:
        desc += ": " + "; ".join(panels)
    desc += "."
    if len(desc) > MAX_CHARS:
        desc = desc[: MAX_CHARS - 1].rsplit(" ", 1)[0] + " …"
    sizes = collections.Counter(round(float(t.get_fontsize()), 1) for t in _texts(fig))
    font_pt = sizes.most_common(1)[0][0] if sizes else float("nan")
    return {"title": title, "description": desc, "font_pt": font_pt}


def png_metadata(fig, dpi=None) -> dict:
    """PNG text chunks describing ``fig`` (see :func:`describe`).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to describe.
    dpi : float, optional
        The resolution it is saved at (default: the figure's own).

    Returns
    -------
    dict of str to str
        ``Title``, ``Description`` and ``lynxlab:font_px`` (the most common text size in
        image pixels).
    """
    d = describe(fig)
    dpi = float(dpi or fig.dpi)
    return {TITLE_KEY: d["title"], DESCRIPTION_KEY: d["description"],
            FONT_KEY: f"{d['font_pt'] * dpi / 72.0:.2f}"}


def svg_metadata(fig) -> dict:
    """SVG metadata describing ``fig``: ``Title``, ``Description`` and, in ``Keywords``,
    ``lynxlab:font_px=...`` (the most common text size in CSS pixels at natural size:
    an SVG's points are 4/3 px).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to describe.

    Returns
    -------
    dict
    """
    d = describe(fig)
    return {TITLE_KEY: d["title"], DESCRIPTION_KEY: d["description"],
            "Keywords": [f"{FONT_KEY}={d['font_pt'] * 4.0 / 3.0:.2f}"]}


def install() -> bool:
    """Make every PNG a figure canvas prints carry :func:`png_metadata` (idempotent).

    Run by the book build's kernels (``book/_ext/kernel_startup.py``). A figure saved
    with its own ``metadata`` keeps it.

    Returns
    -------
    bool
        True when the hook was installed now, False when it already was.
    """
    from matplotlib.backend_bases import FigureCanvasBase

    original = FigureCanvasBase.print_figure
    if getattr(original, "_lynxlab_described", False):
        return False

    def print_figure(self, filename, *args, **kwargs):
        fmt = str(kwargs.get("format") or getattr(filename, "name", filename) or "").lower()
        given = kwargs.get("metadata") or {}
        if fmt.endswith("png"):
            kwargs["metadata"] = {**png_metadata(self.figure, kwargs.get("dpi")), **given}
        elif fmt.endswith("svg"):
            kwargs["metadata"] = {**svg_metadata(self.figure), **given}
        return original(self, filename, *args, **kwargs)

    print_figure._lynxlab_described = True
    print_figure.__doc__ = original.__doc__
    FigureCanvasBase.print_figure = print_figure
    return True
