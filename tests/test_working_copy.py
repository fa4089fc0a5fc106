"""The working copies ``tasks.py lab`` and Binder open (lynxlab/exercises/working_copy.py).

No browser: what the copies hold (plain Markdown/HTML for the book's MyST, each solution a
closed ``<details>`` block), and that a copy the student changed is never overwritten.
The live behaviour (Run All, save, reopen) is tests/test_browser_lab.py's.
"""

from __future__ import annotations

import json
import os
import re
import runpy
import shutil
import sys
import warnings

import nbformat
import pytest
from conftest import ROOT, _tasks
from hypothesis import given
from hypothesis import strategies as st

from lynxlab.exercises.working_copy import (
    MANIFEST,
    lab_markdown,
    main,
    practice_notebook,
    solution_html,
    sync_working_copies,
)

BOOK = ROOT / "book"
NOTEBOOKS = sorted(p for p in BOOK.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
PID = "03_pid_control/05_live_pid_tuner.ipynb"

# MyST a reader would see raw in JupyterLab (outside code fences)
RAW_MYST = re.compile(r"^(:{3,}|`{3,})\{|^\([^()\s]+\)=\s*$|^%|\{(ref|doc|glue:text|numref)\}`",
                      re.MULTILINE)


def _outside_code(text: str) -> str:
    return re.sub(r"^```[^\n]*\n.*?^```\s*$", "", text, flags=re.MULTILINE | re.DOTALL)


def test_directives_become_markdown_and_html():
    src = "\n".join([
        "(sec-a)=", "## A heading", "% a MyST comment", "",
        ":::{exercise} Find it", ":label: ex-9-9-9", "", "Compute $x$ in **m**.", ":::", "",
        ":::{admonition} Correction", ":class: note", "Body of it.", ":::",
        "```{warning}", "Mind the arm.", "```",
        "See {ref}`the table <sec-a>` and {doc}`other_page`; w = {glue:text}`w5:.3g` rad/s.",
        "```python", "% not a comment in code", "```"])
    out = lab_markdown(src, {"sec-a": "x/this.ipynb"}, "x/this.ipynb")
    assert '<a id="sec-a"></a>' in out and "## A heading" in out
    assert "a MyST comment" not in out
    assert '<a id="ex-9-9-9"></a>' in out
    assert "> **✎ Exercise `ex-9-9-9`: Find it**" in out and "> Compute $x$ in **m**." in out
    assert "> **Correction**" in out and "> Body of it." in out and ":class:" not in out
    assert "> **⚠ Warning**" in out and "> Mind the arm." in out
    assert "[the table](#sec-a)" in out and "[other_page](other_page.ipynb)" in out
    assert "`w5`" in out and "{glue:text}" not in out
    assert "% not a comment in code" in out  # code fences are left alone
    assert not RAW_MYST.search(_outside_code(out)), out


def test_a_reference_to_another_page_links_to_that_notebook():
    out = lab_markdown("see {ref}`kin-x`", {"kin-x": "02_k/02_ik.ipynb"}, "03_p/01_a.ipynb")
    assert out == "see [kin-x](../02_k/02_ik.ipynb#kin-x)"


@given(st.lists(st.text(alphabet="abc XYZ*_#-$1.,", max_size=40), max_size=6))
def test_plain_markdown_is_left_as_it_is(lines):
    text = "\n".join(lines).strip("\n")
    assert lab_markdown(text) == text


def test_solution_is_a_closed_details_block():
    html = solution_html("ex-1-1-1", "The answer is 42.")
    assert html.startswith("<details>\n<summary>") and "<details open" not in html
    assert "ex-1-1-1" in html.split("</summary>")[0]
    assert "\n\nThe answer is 42.\n\n</details>" in html


def test_bad_input_is_refused():
    with pytest.raises(TypeError, match="source"):
        lab_markdown(None)
    with pytest.raises(TypeError, match="title"):
        solution_html(1, "x")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.relative_to(BOOK).as_posix())
def test_every_book_notebook_reads_without_myst_and_folds_its_solutions(path):
    book = nbformat.read(path, as_version=4)
    frozen = json.dumps(book, sort_keys=True)
    copy = practice_notebook(book, None, path.relative_to(BOOK).as_posix())
    assert json.dumps(book, sort_keys=True) == frozen  # the book notebook is not changed
    assert len(copy.cells) == len(book.cells)
    for b, c in zip(book.cells, copy.cells, strict=True):
        assert c.metadata.get("lynxlab_exercise") == b.metadata.get("lynxlab_exercise")
        if c.cell_type == "code":
            assert c.source == b.source and c.outputs == []
            continue
        assert not RAW_MYST.search(_outside_code(c.source)), c.source[:300]
        if b.metadata.get("lynxlab_exercise", {}).get("part") == "solution":
            assert c.source.startswith("<details>\n<summary>"), c.source[:200]
            assert c.source.endswith("</details>") and c.source.count("<details") == 1
            assert "source_hidden" not in c.metadata.get("jupyter", {})
    assert copy.metadata["lynxlab"]["mode"] == "practice"


@pytest.fixture
def book(tmp_path):
    src = tmp_path / "book" / "03_pid_control"
    src.mkdir(parents=True)
    shutil.copy(BOOK / PID, src)
    return tmp_path / "book"


def test_first_start_creates_then_leaves_unchanged(book, tmp_path):
    work = tmp_path / "work"
    assert sync_working_copies(book, work, log=None) == {PID: "created"}
    assert (work / MANIFEST).is_file()
    assert sync_working_copies(book, work, log=None) == {PID: "unchanged"}


def test_a_changed_copy_is_never_overwritten(book, tmp_path):
    work = tmp_path / "work"
    sync_working_copies(book, work, log=None)
    nb = nbformat.read(work / PID, as_version=4)
    nb.cells.append(nbformat.v4.new_markdown_cell("my own notes"))
    nbformat.write(nb, work / PID)
    mine = (work / PID).read_bytes()
    # the book changes (a new version of the course)
    page = nbformat.read(book / PID, as_version=4)
    page.cells.append(nbformat.v4.new_markdown_cell("a new paragraph"))
    nbformat.write(page, book / PID)
    said = []
    assert sync_working_copies(book, work, log=said.append) == {PID: "kept"}
    assert (work / PID).read_bytes() == mine
    assert len(said) == 1 and "--refresh" in said[0] and PID in said[0]
    # refreshing gives the new page and keeps the student's version beside it
    assert sync_working_copies(book, work, ["work/" + PID], log=said.append) == \
        {PID: "refreshed"}
    assert "a new paragraph" in (work / PID).read_text()
    kept = list((work / "03_pid_control").glob("*.before-refresh-*.ipynb"))
    assert len(kept) == 1 and kept[0].read_bytes() == mine


def test_an_untouched_copy_follows_the_book(book, tmp_path):
    work = tmp_path / "work"
    sync_working_copies(book, work, log=None)
    page = nbformat.read(book / PID, as_version=4)
    page.cells.append(nbformat.v4.new_markdown_cell("a new paragraph"))
    nbformat.write(page, book / PID)
    assert sync_working_copies(book, work, log=None) == {PID: "updated"}
    assert "a new paragraph" in (work / PID).read_text()


def test_bad_folders_and_refresh_names_are_refused(book, tmp_path):
    with pytest.raises(ValueError, match="dest must not be src"):
        sync_working_copies(book, book, log=None)
    with pytest.raises(ValueError, match="src must be a folder"):
        sync_working_copies(tmp_path / "nowhere", tmp_path / "work", log=None)
    with pytest.raises(ValueError, match="refresh"):
        sync_working_copies(book, tmp_path / "work", ["03_pid_control/nope.ipynb"], log=None)


def test_command_line_and_binder_in_place(book, tmp_path, capsys, monkeypatch):
    assert main([str(book), str(tmp_path / "work")]) == 0
    assert "1 created" in capsys.readouterr().out
    assert main([str(book), str(book)]) == 2
    assert "dest must not be src" in capsys.readouterr().err
    # binder/postBuild converts the image's own checkout in place, with `python -m`
    post = (ROOT / "binder" / "postBuild")
    assert os.access(post, os.X_OK), "binder/postBuild must be executable"
    assert "python -m lynxlab.exercises.working_copy book --in-place" in post.read_text()
    monkeypatch.chdir(book.parent)
    monkeypatch.setattr(sys, "argv", ["working_copy", "book", "--in-place"])
    # what `python -m` runs (runpy warns that the module is imported already: it is)
    with pytest.raises(SystemExit) as stop, warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        runpy.run_module("lynxlab.exercises.working_copy", run_name="__main__")
    assert stop.value.code == 0
    assert (book / PID).read_text().count("<details>") >= 2


def test_tasks_lab_opens_the_working_copies_and_parses_refresh():
    tasks = _tasks()
    cmd = [str(c) for c in tasks.lab_command([], euid=1000)]
    assert f"--ServerApp.root_dir={tasks.WORK}" in cmd
    assert str(tasks.WORK / "01_introduction.ipynb") in cmd
    assert not [c for c in cmd if "/book/" in c or c.startswith("book/")]
    assert tasks.split_refresh(["--refresh", "a.ipynb", "--no-browser", "--refresh=b"]) == \
        (["a.ipynb", "b"], ["--no-browser"])
    with pytest.raises(ValueError, match="--refresh needs a notebook"):
        tasks.split_refresh(["--refresh"])
    assert "/work/" in (ROOT / ".gitignore").read_text().splitlines()
