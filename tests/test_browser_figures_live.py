"""Figures in a live JupyterLab: a plain matplotlib cell shows its picture.

The first landing's environment set ``MPLBACKEND=Agg``; kernels inherited it and
``plt.show()`` drew nothing, in the book build and in ``tasks.py lab`` alike. The course
kernelspec now pins the inline backend in its own ``env``, so the figure must appear even
when the server that starts the kernel has ``MPLBACKEND=Agg`` in its environment, as a
CI job or a shell profile might: the shared server (tests/conftest.py's ``lab_server``) is
started with it.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from browser import LabSession, require_chromium

require_chromium()
pytest.importorskip("jupyterlab")
pytestmark = pytest.mark.browser

CELLS = [
    "import matplotlib.pyplot as plt\n"
    "fig, ax = plt.subplots(figsize=(4, 3))\n"
    "ax.plot([0, 1, 2], [0, 1, 4])\n"
    "ax.set(xlabel='t (s)', ylabel='theta (rad)')\n"
    "plt.show()",
    "import matplotlib\nprint(matplotlib.get_backend())",
]


def test_plt_show_draws_in_jupyterlab_even_with_an_inherited_agg_backend(lab_server):
    assert "MPLBACKEND=Agg" in (Path(f"/proc/{lab_server.proc.pid}/environ").read_bytes()
                                .decode().split("\0"))
    with LabSession(CELLS, server=lab_server) as lab:
        lab.run_all()
        lab.wait_idle()
        page = lab.page
        size = page.wait_for(
            "(()=>{const i=document.querySelector('.jp-OutputArea-output img');"
            "return i && i.naturalWidth > 100 && [i.naturalWidth, i.naturalHeight]})()",
            timeout=60)
        backend = page.wait_for(
            "(()=>{const o=document.querySelectorAll('.jp-OutputArea-output pre');"
            "return o.length && o[o.length - 1].innerText.trim()})()", timeout=30)
        assert "inline" in backend, backend
        assert size[0] > 200 and size[1] > 150, size
        assert page.errors == [], page.errors
