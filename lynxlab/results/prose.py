"""Numbers for the prose: glue a computed value so a page's text quotes the cell, not a typist.

The book's Chapter 7 pages state every quantitative claim through myst-nb's glue
(``{glue:text}`key:.3g```), so that a changed model changes the text
(``tests/test_prose_numbers.py`` fails on a typed number). :func:`put` glues a plain
Python value: a numpy scalar is converted first, because the role formats the value's
``text/plain`` form, and ``np.float64(1.5)`` is not a number to it.
"""

from __future__ import annotations

import numpy as np

__all__ = ["put"]


def put(name: str, value) -> None:
    """Glue ``value`` under ``name`` for the page's prose, without displaying it.

    Parameters
    ----------
    name : str
        The key the markdown quotes (``{glue:text}`name```).
    value : str, number or numpy scalar
        A string is glued as it is; anything else as the plain Python number it holds.
    """
    if not isinstance(name, str) or not name:
        raise TypeError(f"name must be a non-empty string, got {name!r}")
    if not isinstance(value, str):
        arr = np.asarray(value)
        if arr.ndim != 0 or arr.dtype.kind not in "biuf":
            raise TypeError(f"value must be a string or one real number, got {value!r}")
        value = arr.item()
    _glue(name, value)


#: myst-nb's prefix of a glued value's MIME types (``myst_nb.ext.glue.GLUE_PREFIX``).
GLUE_PREFIX = "application/papermill.record/"


def _glue(name: str, value) -> None:
    """``myst_nb.glue(name, value, display=False)``: the same display message, cheaper.

    myst-nb's own function is these lines, but its module imports ``nbformat`` (and with
    it ``jsonschema``, whose RFC 3987 grammars are compiled at import: about 2 s of CPU in
    every kernel that glues a number). ``tests/test_prose_numbers.py`` checks the message
    equals myst-nb's.
    """
    # IPython only in a kernel (put is called from notebooks)
    from IPython.core.formatters import format_display_data
    from IPython.display import display

    bundle, metadata = format_display_data(value)
    metadata["scrapbook"] = dict(name=name, mime_prefix=GLUE_PREFIX)
    display({GLUE_PREFIX + k: v for k, v in bundle.items()}, raw=True, metadata=metadata)
