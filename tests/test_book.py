"""Build the whole book the way an instructor does, warnings as errors.

The build executes every notebook (they are committed without outputs), so a
broken cell anywhere fails this test. Skip it locally with ``-m "not book"``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def built_book(tmp_path_factory):
    out = tmp_path_factory.mktemp("book")
    env = dict(os.environ)
    env.setdefault("JUPYTER_PATH", str(Path(sys.prefix) / "share" / "jupyter"))
    proc = subprocess.run(
        [sys.executable, str(ROOT / ".ci" / "jb_build.py"), "build", str(ROOT), "-W",
         "--keep-going", "--all", "--path-output", str(out)],
        cwd=ROOT, env=env, capture_output=True, text=True,
    )
    log = proc.stdout[-20000:] + proc.stderr[-20000:]
    assert proc.returncode == 0, f"book build failed:\n{log}"
    return out / "_build" / "html"


@pytest.mark.book
def test_book_builds_with_every_chapter(built_book):
    pages = {p.relative_to(built_book).as_posix() for p in built_book.rglob("*.html")}
    for stem in ("book/01_introduction", "book/errata", "book/api"):
        assert f"{stem}.html" in pages, stem
    for chapter in ("02_kinematics_and_modelling", "03_pid_control", "04_fuzzy_logic_control",
                    "05_fuzzy_supervisory_control", "06_results", "07_beyond_the_thesis",
                    "appendix_a_derivations", "appendix_b_root_locus",
                    "appendix_c_fuzzy_reference", "appendix_d_from_simulink"):
        assert f"book/{chapter}.html" in pages, chapter
        assert any(p.startswith(f"book/{chapter}/") for p in pages), f"{chapter} has no sections"


@pytest.mark.book
def test_book_pages_hold_executed_outputs_and_no_tracebacks(built_book):
    for page in built_book.joinpath("book").rglob("*.html"):
        html = page.read_text(encoding="utf-8")
        assert "Traceback (most recent call last)" not in html, page
        assert "You can open the visualizer" not in html, page
    intro = (built_book / "book" / "01_introduction.html").read_text(encoding="utf-8")
    assert "cell_output" in intro
