"""Practice and assessment notebooks in a live JupyterLab (issue 20, item 8).

- **Practice** (what ``python3 tasks.py lab`` opens): the working copy of the PID tuner
  page (:mod:`lynxlab.exercises.working_copy`) is run with *Run All*, saved, closed and
  opened again in a new page. Every solution stays folded throughout (a closed
  ``<details>`` block, its text not displayed), a click on its summary opens it, the
  saved copy holds the outputs, and the book's own notebook is byte for byte unchanged.
  (The book notebook itself, opened the old way, fails all of it: Run All shows every
  solution's text, the save drops ``source_hidden`` so they open unfolded, and the PID
  page grew from 8723 to 68776 bytes in the repository.)
- **Assessment** (``python3 tasks.py release``): in a released Chapter 3 notebook the
  student's answer is run (``check`` records it, says nothing of right or wrong) and
  saved; none of the solutions' text is on the page or in the saved file.

Both run on the session's shared JupyterLab server (tests/conftest.py's ``lab_server``).
Screenshots go to ``_build/screenshots/lab/`` (or ``$LYNXLAB_LAB_SHOTS``).
"""

from __future__ import annotations

import json
import os
import re
import secrets
from pathlib import Path

import nbformat
import pytest
from browser import LabSession, require_chromium
from conftest import ROOT, SCREENSHOTS

require_chromium()
pytest.importorskip("jupyterlab")
pytestmark = pytest.mark.browser

SHOTS = Path(os.environ.get("LYNXLAB_LAB_SHOTS", SCREENSHOTS / "lab"))
PID = "03_pid_control/05_live_pid_tuner.ipynb"

# per solution cell of the open notebook: rendered (not an editor), its <details> closed,
# and whether anything of the solution's body is displayed
SOLUTIONS_JS = """async () => {
  const nb = jupyterapp.shell.currentWidget.content;
  const out = [];
  for (let i = 0; i < nb.widgets.length; i++) {
    const w = nb.widgets[i];
    const m = w.model.getMetadata('lynxlab_exercise');
    if (!(m && m.part === 'solution')) continue;
    // JupyterLab attaches a cell's DOM when it is scrolled to (windowed notebook)
    await nb.scrollToItem(i, 'center');
    let d = null;
    for (let k = 0; k < 50 && !d; k++) {
      await new Promise(r => setTimeout(r, 100));
      d = w.node.querySelector('.jp-RenderedMarkdown details');
    }
    const body = d ? Array.from(d.children).filter(c => c.tagName !== 'SUMMARY') : [];
    out.push({index: i, rendered: w.rendered === true, details: !!d, open: !!(d && d.open),
              shown: body.filter(c => c.checkVisibility()).length, n_body: body.length,
              summary: d && d.querySelector('summary') ? d.querySelector('summary').innerText
                       : null});
  }
  return out;
}"""

# the code cells of the open notebook have all run (an execution count each)
RAN_JS = """() => {
  const nb = jupyterapp.shell.currentWidget.content;
  const code = nb.widgets.filter(w => w.model.type === 'code');
  return code.length > 0 && code.every(w => w.model.executionCount !== null) &&
         jupyterapp.shell.currentWidget.sessionContext.session.kernel.status === 'idle';
}"""


def _solution_texts(book_notebook: Path) -> list[str]:
    """Distinctive lines of the book notebook's solutions (what must never be shown)."""
    out = []
    for cell in nbformat.read(book_notebook, as_version=4).cells:
        if cell.metadata.get("lynxlab_exercise", {}).get("part") != "solution":
            continue
        for line in cell.source.splitlines():
            line = line.strip("-* ").strip()
            if len(line) > 30 and not line.startswith((":", "%")):
                out.append(line[:40])
    return out


def _run_all(lab):
    lab.run_all()
    lab.page.wait_for(f"({RAN_JS})()", timeout=180)


def _shot(lab, name: str, cell_index: int | None = None):
    """A screenshot of the notebook area, scrolled to cell ``cell_index``."""
    if cell_index is not None:
        # twice: the cells above are painted (and grow) when they first come into view
        for wait in (1.5, 0.5):
            lab.page.eval(f"jupyterapp.shell.currentWidget.content.widgets[{cell_index}]"
                          ".node.scrollIntoView({block: 'center'})")
            lab.page.pump(wait)
    lab.page.screenshot(path=SHOTS / name)


def _first_solution(nb) -> int:
    return next(i for i, c in enumerate(nb.cells)
                if c.metadata.get("lynxlab_exercise", {}).get("part") == "solution")


def _assert_folded(states, n, when):
    assert len(states) == n, (when, states)
    for s in states:
        assert s["rendered"] and s["details"], (when, s)
        assert not s["open"] and s["shown"] == 0 and s["n_body"] > 0, (when, s)


def test_practice_copy_keeps_solutions_folded_and_the_book_clean(lab_server):
    from lynxlab.exercises.working_copy import sync_working_copies

    book = ROOT / "book"
    before = {p: p.read_bytes() for p in book.rglob("*.ipynb")}
    work = lab_server.root / f"work-{secrets.token_hex(4)}"
    status = sync_working_copies(book, work, log=lambda *a: None)
    assert set(status.values()) == {"created"}, status
    copy = work / PID
    nb = nbformat.read(copy, as_version=4)
    n_solutions = sum(c.metadata.get("lynxlab_exercise", {}).get("part") == "solution"
                      for c in nb.cells)
    assert n_solutions >= 2
    first = _first_solution(nb)
    with LabSession(server=lab_server, notebook=copy, width=1200, height=1000,
                    timeout=180) as lab:
        _assert_folded(lab.page.page.evaluate(SOLUTIONS_JS), n_solutions, "opened")
        _run_all(lab)
        _assert_folded(lab.page.page.evaluate(SOLUTIONS_JS), n_solutions, "after Run All")
        _shot(lab, "practice_after_run_all.png", first)
        lab.save()
        saved = nbformat.read(copy, as_version=4)
        assert any(c.get("outputs") for c in saved.cells if c.cell_type == "code")
        for cell in saved.cells:
            if cell.metadata.get("lynxlab_exercise", {}).get("part") == "solution":
                assert "<details>" in cell.source and "open" not in cell.source.split(">")[0]
        lab.close_page()
        lab.open(1200, 1000)
        _assert_folded(lab.page.page.evaluate(SOLUTIONS_JS), n_solutions, "after save and reopen")
        _shot(lab, "practice_after_save_and_reopen.png", first)
        # the student can still read a solution: one click on its summary
        lab.page.page.locator(".jp-Notebook .jp-Cell").nth(first).locator(
            "details summary").click()
        lab.page.pump(0.3)
        opened = lab.page.page.evaluate(SOLUTIONS_JS)
        assert opened[0]["open"] and opened[0]["shown"] > 0, opened[0]
        _shot(lab, "practice_solution_clicked_open.png", first)
        bad = [e for e in lab.page.errors if "favicon" not in e]
        assert not bad, bad
    after = {p: p.read_bytes() for p in book.rglob("*.ipynb")}
    assert after == before, [str(p) for p in after if after[p] != before.get(p)]


def test_assessment_notebook_shows_no_solution(lab_server):
    from lynxlab.exercises.assignment import load_assignment
    from lynxlab.exercises.release import release

    out = lab_server.root / f"assess-{secrets.token_hex(4)}"
    release(load_assignment(ROOT / "assignments" / "chapter3.toml"), out, ["s001"])
    notebook = out / "s001" / Path(PID).name
    # the student's answer to the design exercise, typed in as the prompt asks
    released = nbformat.read(notebook, as_version=4)
    answer = next(c for c in released.cells
                  if c.metadata.get("lynxlab_exercise", {}).get("part") == "answer")
    assert "answer = None" in answer.source
    answer.source = answer.source.replace("answer = None", "answer = [13.0, 1.3, 0.3]")
    nbformat.write(released, notebook)
    secrets_ = _solution_texts(ROOT / "book" / PID)
    assert secrets_, "the book page has solutions to look for"
    with LabSession(server=lab_server, notebook=notebook, width=1200, height=1000,
                    timeout=180) as lab:
        # the student runs their answer cell (the page's other cells are the practice
        # page's, which the practice test runs) and saves
        exercise = lab.page.eval(
            "jupyterapp.shell.currentWidget.content.widgets.findIndex(w => {"
            "const m = w.model.getMetadata('lynxlab_exercise'); return m && m.part === 'answer'})")
        lab.page.eval(f"jupyterapp.shell.currentWidget.content.activeCellIndex = {exercise}")
        lab.command("notebook:run-cell")
        lab.page.wait_for(f"jupyterapp.shell.currentWidget.content.widgets[{exercise}]"
                          ".model.executionCount !== null", timeout=120)
        lab.wait_idle()
        lab.save()
        page_text = lab.page.eval(
            "jupyterapp.shell.currentWidget.content.widgets.map(w => w.node.innerText)"
            ".join('\\n')")
        sources = lab.page.eval(
            "jupyterapp.shell.currentWidget.content.widgets.map(w => w.model.sharedModel"
            ".getSource()).join('\\n')")
        _shot(lab, "assessment_after_answer.png", exercise)
        bad = [e for e in lab.page.errors if "favicon" not in e]
        assert not bad, bad
    saved = notebook.read_text()
    for text in (page_text, sources, saved):
        assert not re.search(r"\{solution\}|\bReference:", text)
        assert not [s for s in secrets_ if s in text], [s for s in secrets_ if s in text]
    # the check ran in recording mode: it records the answer and does not judge it
    outputs = json.dumps([c.get("outputs") for c in nbformat.reads(saved, as_version=4).cells
                          if c.cell_type == "code"], ensure_ascii=False)
    assert "recorded for grading" in outputs, outputs[:2000]
    assert "✔" not in outputs and "✘" not in outputs
