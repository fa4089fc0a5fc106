"""Shared fixtures: the built book (one build per test session).

``built_book`` builds the whole book the way CI does (every notebook executed, warnings
as errors) into a temporary folder and yields its ``_build/html``. Set
``LYNXLAB_BUILT_BOOK`` to an existing ``.../_build/html`` to test a book you built
already (``python3 tasks.py book`` writes ``_build/html``); CI never sets it.

``lab_server`` is one JupyterLab server (tests/browser.py's ``LabServer``) for every
live-notebook test of the session: each test opens its own notebook in its own folder
(``LabSession(..., server=lab_server)``), so JupyterLab starts once, not once per test.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pytest
from hypothesis import settings

# Every property test draws the same examples on every run and machine (a test's own
# @settings keep this unless they say otherwise): a red run is reproducible, and CI never
# fails on an example a previous run did not draw. No example database either.
settings.register_profile("lynxlab", derandomize=True, database=None)
settings.load_profile("lynxlab")

ROOT = Path(__file__).resolve().parents[1]
#: screenshots the browser tests leave for a person to look at
SCREENSHOTS = ROOT / "_build" / "screenshots"


def _tasks():
    """The repository's tasks.py (not a package module), imported from its file."""
    spec = importlib.util.spec_from_file_location("lynxlab_tasks", ROOT / "tasks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def built_book(tmp_path_factory) -> Path:
    given = os.environ.get("LYNXLAB_BUILT_BOOK")
    if given:
        html = Path(given)
        if not (html / "index.html").is_file():
            raise FileNotFoundError(f"LYNXLAB_BUILT_BOOK={given} holds no index.html")
        return html
    out = tmp_path_factory.mktemp("book")
    env = dict(os.environ)
    env.setdefault("JUPYTER_PATH", str(Path(sys.prefix) / "share" / "jupyter"))
    # the same command as `python3 tasks.py book --force` (its output is captured by
    # pytest and shown if this fails)
    rc = _tasks().build_book(env, out, execute="force", python=sys.executable)
    assert rc == 0, "book build failed: see the captured output"
    return out / "_build" / "html"


@pytest.fixture(scope="session")
def executed_notebooks(built_book) -> Path:
    """``_build/jupyter_execute``: the notebooks as the build executed them."""
    return built_book.parent / "jupyter_execute"


@pytest.fixture(scope="session")
def lab_server():
    """One JupyterLab server on loopback for the live-notebook browser tests.

    Its environment has ``MPLBACKEND=Agg``, as a CI job or a shell profile might: the
    course kernelspec must still give every kernel the inline backend
    (tests/test_browser_figures_live.py), and the other live tests run under the same
    condition.
    """
    from browser import LabServer

    with LabServer(env={"MPLBACKEND": "Agg"}, timeout=180) as server:
        yield server
