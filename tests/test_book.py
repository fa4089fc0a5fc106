"""Build the whole book the way an instructor does, warnings as errors.

The build executes every notebook (they are committed without outputs), so a
broken cell anywhere fails this test. Skip it locally with ``-m "not book"``. The
build itself is the session fixture ``built_book`` (``conftest.py``); what a reader sees
in a browser is checked in ``test_browser_book.py``.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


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
    # the pages made from notebooks: an executed cell must not leave a traceback (the API
    # pages may show one on purpose, in a docstring example of an error)
    for src in sorted((ROOT / "book").rglob("*.ipynb")):
        page = built_book / src.relative_to(ROOT).with_suffix(".html")
        html = page.read_text(encoding="utf-8")
        assert "Traceback (most recent call last)" not in html, page
        assert "You can open the visualizer" not in html, page
    for page in built_book.joinpath("book").rglob("*.html"):
        assert "You can open the visualizer" not in page.read_text(encoding="utf-8"), page
    intro = (built_book / "book" / "01_introduction.html").read_text(encoding="utf-8")
    assert "cell_output" in intro


def _image_outputs(nb: dict) -> int:
    return sum(1 for c in nb["cells"] if c["cell_type"] == "code" for o in c.get("outputs", [])
               if any(k.startswith("image/") for k in o.get("data", {})))


def _figure_cells(nb: dict) -> int:
    """Code cells whose source makes a matplotlib figure (what a reader expects to see)."""
    words = ("plt.", "figure(", "subplots(", "static_figure", ".plot(", "fig")
    return sum(1 for c in nb["cells"] if c["cell_type"] == "code"
               and any(w in "".join(c["source"]) for w in words))


@pytest.mark.book
def test_executed_notebooks_hold_their_figures(built_book, executed_notebooks):
    """Every notebook that draws leaves images; no figure is left as its text repr."""
    images, empty, reprs = 0, [], []
    for src in sorted((ROOT / "book").rglob("*.ipynb")):
        rel = src.relative_to(ROOT).with_suffix(".ipynb")
        done = json.loads((executed_notebooks / rel).read_text(encoding="utf-8"))
        n = _image_outputs(done)
        images += n
        if _figure_cells(json.loads(src.read_text(encoding="utf-8"))) and n == 0:
            empty.append(str(rel))
        for c in done["cells"]:
            for o in c.get("outputs", []):
                data = o.get("data", {})
                text = "".join(data.get("text/plain", "")) + "".join(o.get("text", ""))
                if "<Figure size" in text and not any(k.startswith("image/") for k in data):
                    reprs.append(f"{rel}: {text.strip()[:60]}")
    assert not empty, f"notebooks that draw but produced no image: {empty}"
    assert not reprs, f"figures shown as text instead of a picture: {reprs}"
    assert images >= 58, f"only {images} figures in the whole book"


# -- figure references (issue 22): "Figure 6.3", never a typed number -------------------
def _tiny_png() -> str:
    import base64
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (40, 30), (30, 90, 200)).save(buf, format="PNG")
    return base64.b64encode(buf.getvalue()).decode()


def _notebook(cells: list) -> str:
    nb = {"nbformat": 4, "nbformat_minor": 5, "cells": cells,
          "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3",
                                      "language": "python"}}}
    return json.dumps(nb)


def _md(text: str) -> dict:
    return {"cell_type": "markdown", "metadata": {}, "source": text}


def _figure_cell(png: str) -> dict:
    return {"cell_type": "code", "metadata": {}, "execution_count": 1, "source": "plot()",
            "outputs": [{"output_type": "display_data", "metadata": {},
                         "data": {"image/png": png, "text/plain": "<Figure>"}}]}


def _build_tiny_book(tmp_path: Path, cells: list) -> tuple[int, str, str]:
    """A two-page Sphinx book with the book's extension; (returncode, log, page HTML)."""
    import os
    import subprocess
    import sys

    src = tmp_path / "src"
    src.mkdir()
    (src / "conf.py").write_text(
        "import sys\n"
        f"sys.path.insert(0, {str(ROOT / 'book' / '_ext')!r})\n"
        "extensions = ['myst_nb', 'lynxlab_book']\n"
        "nb_execution_mode = 'off'\n"
        "myst_enable_extensions = ['colon_fence']\n"
        "html_theme = 'basic'\n", encoding="utf-8")
    (src / "index.md").write_text("# Book\n\n```{toctree}\n:numbered:\npage\n```\n",
                                  encoding="utf-8")
    (src / "page.ipynb").write_text(_notebook(cells), encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONSTARTUP"}
    run = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-W", "-q",
                          str(src), str(tmp_path / "out")], capture_output=True, text=True,
                         env=env, timeout=120)
    page = tmp_path / "out" / "page.html"
    return (run.returncode, run.stdout + run.stderr,
            page.read_text(encoding="utf-8") if page.is_file() else "")


def test_a_label_above_a_figure_cell_gives_numref_its_number(tmp_path):
    """``(fig-b)=`` above the second figure cell: ``{numref}`fig-b``` reads "Figure 1.2",
    the number in that figure's caption (adding a figure before it renumbers both)."""
    png = _tiny_png()
    rc, log, html = _build_tiny_book(tmp_path, [
        _md("# Page\n\nAs {numref}`fig-b` shows, and {numref}`fig-a`.\n\n(fig-a)="),
        _figure_cell(png),
        _md("Some text.\n\n(fig-b)="),
        _figure_cell(png),
    ])
    assert rc == 0, log
    links = re.findall(r'<a class="reference internal" href="#(fig-[ab])">'
                       r'<span class="std std-numref">([^<]*)</span></a>', html)
    assert links == [("fig-b", "Figure 1.2"), ("fig-a", "Figure 1.1")], links
    for ident, text in links:  # the link's text is the number of the figure it points at
        m = re.search(rf'<figure[^>]*id="{ident}".*?'
                      r'<span class="caption-number">([^<]*?)\s*</span>', html, re.S)
        assert m and m.group(1) == text, (ident, m and m.group(1))


def test_a_label_above_a_cell_without_a_figure_fails_the_build(tmp_path):
    rc, log, _ = _build_tiny_book(tmp_path, [
        _md("# Page\n\nSee {numref}`fig-none`.\n\n(fig-none)="),
        {"cell_type": "code", "metadata": {}, "execution_count": 1, "source": "1",
         "outputs": []},
    ])
    assert rc != 0 and "fig-none" in log, log


#: a figure reference as Sphinx writes it: ``{numref}`fig-x``` -> a link to the figure
_NUMREF = re.compile(
    r'<a class="reference internal" href="([^"#]*)#([^"]+)"><span class="std std-numref">'
    r'([^<]*)</span></a>')


def figure_references(html: Path) -> list[tuple[str, str, str, str | None]]:
    """Every ``{numref}`` link of the built book: (page, target id, link text, the caption
    number of the figure with that id on its page, or None when there is no such figure)."""
    found, pages = [], {}
    for page in sorted(html.joinpath("book").rglob("*.html")):
        text = page.read_text(encoding="utf-8")
        for href, ident, label in _NUMREF.findall(text):
            target = (page.parent / href).resolve() if href else page
            if target not in pages:
                pages[target] = target.read_text(encoding="utf-8") if target.is_file() else ""
            m = re.search(rf'<figure[^>]*\bid="{re.escape(ident)}".*?'
                          r'<span class="caption-number">([^<]*?)\s*</span>', pages[target], re.S)
            found.append((page.relative_to(html).as_posix(), ident, label.strip(),
                          m.group(1).strip() if m else None))
    return found


@pytest.mark.book
def test_every_figure_reference_reads_the_number_of_its_figure(built_book):
    """The prose points at figures by number (issue 22): every ``{numref}`` link reads
    "Figure N.M" and N.M is the number printed under the figure it links to."""
    refs = figure_references(built_book)
    assert len(refs) >= 10, f"only {len(refs)} figure references in the book"
    bad = [r for r in refs if not re.fullmatch(r"Figure \d+(\.\d+)*", r[2]) or r[2] != r[3]]
    assert not bad, f"figure references whose text is not their figure's number: {bad}"
