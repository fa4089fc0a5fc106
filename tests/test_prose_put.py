"""results.prose.put writes the very output myst-nb's glue writes, without importing myst-nb."""

import sys

import numpy as np
import pytest


def _displayed(monkeypatch, module, attr, call):
    got = []
    monkeypatch.setattr(module, attr, lambda *a, **k: got.append((a, k)))
    call()
    return got


@pytest.mark.parametrize("value", [np.float64(0.01513), 3, np.int64(7), "joint 2, joint 3",
                                   1e-300, -0.0])
def test_put_displays_what_myst_nb_glue_displays(monkeypatch, value):
    import IPython.display
    import myst_nb.ext.glue as mg
    from myst_nb import glue

    from lynxlab.results.prose import GLUE_PREFIX, put

    assert GLUE_PREFIX == mg.GLUE_PREFIX
    ours = _displayed(monkeypatch, IPython.display, "display", lambda: put("key_1", value))
    py = value if isinstance(value, str) else np.asarray(value).item()
    theirs = _displayed(monkeypatch, mg, "ipy_display", lambda: glue("key_1", py, display=False))
    assert ours == theirs and len(ours) == 1


def test_put_does_not_import_myst_nb(monkeypatch):
    import IPython.display

    for m in [m for m in sys.modules if m == "myst_nb" or m.startswith("myst_nb.")]:
        monkeypatch.delitem(sys.modules, m)
    from lynxlab.results.prose import put

    _displayed(monkeypatch, IPython.display, "display", lambda: put("a", 1.5))
    assert "myst_nb" not in sys.modules
