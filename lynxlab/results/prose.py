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

#: The MIME prefix under which myst-nb reads a glued value (``myst_nb.ext.glue.GLUE_PREFIX``,
#: papermill's record format). :func:`put` writes that output itself: importing myst-nb in
#: a kernel costs ~2 s of CPU per notebook (nbformat -> jsonschema builds its URI grammars).
GLUE_PREFIX = "application/papermill.record/"


def put(name: str, value) -> None:
    """Glue ``value`` under ``name`` for the page's prose, without displaying it.

    Parameters
    ----------
    name : str
        The key the markdown quotes (``{glue:text}`name```).
    value : str, number or numpy scalar
        A string is glued as it is; anything else as the plain Python number it holds.
    """
    from IPython.core.formatters import format_display_data  # only in a notebook
    from IPython.display import display

    if not isinstance(name, str) or not name:
        raise TypeError(f"name must be a non-empty string, got {name!r}")
    if not isinstance(value, str):
        arr = np.asarray(value)
        if arr.ndim != 0 or arr.dtype.kind not in "biuf":
            raise TypeError(f"value must be a string or one real number, got {value!r}")
        value = arr.item()
    # what myst_nb.glue(name, value, display=False) displays, without importing myst-nb
    bundle, metadata = format_display_data(value)
    metadata["scrapbook"] = {"name": name, "mime_prefix": GLUE_PREFIX}
    display({GLUE_PREFIX + k: v for k, v in bundle.items()}, raw=True, metadata=metadata)
