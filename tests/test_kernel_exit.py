"""The book build kills a notebook's kernel after its last cell (.ci/kernel_exit.py).

What the build keeps: every output of every cell, and what the cells wrote. What it gives
up: the kernel's exit handlers, which a graceful shutdown runs. Both are shown here on
one notebook, executed once the book's way and once nbclient's default way.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from conftest import ROOT

nbformat = pytest.importorskip("nbformat")
pytest.importorskip("nbclient")

_spec = importlib.util.spec_from_file_location("kernel_exit", ROOT / ".ci" / "kernel_exit.py")
kernel_exit = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(kernel_exit)


def _notebook(tmp_path):
    written, at_exit = tmp_path / "written.txt", tmp_path / "at_exit.txt"
    cells = [
        # a cell that writes a file and one that prints in pieces, with a pause
        f"_ = open({str(written)!r}, 'w').write('cell')",
        "import time\nfor i in range(3):\n    print(i, flush=True); time.sleep(0.05)",
        f"import atexit\n_ = atexit.register(lambda: open({str(at_exit)!r}, 'w').write('exit'))",
        "6 * 7",
        # the channels the kernel was started with
        "from ipykernel import get_connection_info\n"
        "info = get_connection_info(unpack=True)\n"
        "print(info['transport'], info['ip'])",
    ]
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])
    return nb, written, at_exit


def _texts(cell):
    return "".join(o.get("text") or o.get("data", {}).get("text/plain", "")
                   for o in cell.get("outputs", []))


@pytest.mark.parametrize("how", ["book", "graceful"])
def test_the_kernel_is_killed_after_every_output_arrived(tmp_path, how):
    nb, written, at_exit = _notebook(tmp_path)
    run = kernel_exit.execute if how == "book" else __import__("nbclient").execute
    run(nb, cwd=str(tmp_path), kernel_name="python3", timeout=120)
    # every output arrived and the cells' own file is there, either way
    texts = [_texts(c) for c in nb.cells]
    assert texts[:4] == ["", "0\n1\n2\n", "", "42"]
    transport, ip = texts[4].split()
    if how == "book":  # Unix sockets in a folder of the kernel's own, removed after
        assert transport == "ipc" and ip.endswith("/kernel")
        assert not Path(ip).parent.exists()
    else:  # nbclient's default: TCP on loopback
        assert transport == "tcp" and ip == "127.0.0.1"
    assert written.read_text() == "cell"
    # the exit handler ran only where the kernel was asked to shut down
    assert at_exit.exists() == (how == "graceful")


def test_install_replaces_the_executor_that_myst_nb_calls(monkeypatch):
    import jupyter_cache.executors.utils as executor_utils

    monkeypatch.setattr(executor_utils, "executenb", executor_utils.executenb)
    kernel_exit.install()
    assert executor_utils.executenb is kernel_exit.execute
