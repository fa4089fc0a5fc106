"""A student's view: which exercises of a notebook are right, not yet right, or pending.

>>> from lynxlab.exercises import progress
>>> progress("book/02_kinematics_and_modelling/05_dc_motor.ipynb")  # doctest: +SKIP

Without a path, the open notebook is used (the path JupyterLab gives its kernel in
``JPY_SESSION_NAME``, or VS Code's ``__vsc_ipynb_file__``), and the checks run in this
session count at once, before the notebook is saved. In assessment mode a done exercise is
``recorded`` (right or wrong is for the instructor's grader to say).
"""

from __future__ import annotations

import html
import os
from dataclasses import dataclass
from pathlib import Path

from . import CATALOG
from .mode import current_mode, current_student, session_results
from .nbsafe import read_cells

__all__ = ["progress", "Progress"]


@dataclass(frozen=True)
class Progress:
    """The state of each exercise of one notebook.

    Parameters
    ----------
    notebook : str
        The notebook's path.
    rows : tuple of (str, str)
        ``(exercise id, status)`` with status ``right``, ``not yet``, ``recorded``,
        ``rubric`` (prose: self-assess with the solution's rubric) or ``pending``.
    """

    notebook: str
    rows: tuple

    def _counts(self) -> str:
        status = [s for _, s in self.rows]
        checked = sum(CATALOG[k].checkable for k, _ in self.rows)
        if "recorded" in status:
            return f"{status.count('recorded')} of {checked} checked exercises recorded"
        return f"{status.count('right')} of {checked} checked exercises right"

    def __str__(self) -> str:
        width = max((len(k) for k, _ in self.rows), default=0)
        lines = [f"{Path(self.notebook).name}: {self._counts()}"]
        lines += [f"  {k:<{width}}  {s:<9} {CATALOG[k].title}" for k, s in self.rows]
        return "\n".join(lines)

    def _repr_html_(self) -> str:
        colour = {"right": "#1e7b34", "not yet": "#b03a2e", "recorded": "#1f5f99"}
        body = "".join(
            f"<tr><td><code>{html.escape(k)}</code></td><td style='color:"
            f"{colour.get(s, '#777')}'>{html.escape(s)}</td>"
            f"<td>{html.escape(CATALOG[k].title)}</td></tr>" for k, s in self.rows)
        return (f"<p><b>{html.escape(Path(self.notebook).name)}</b>: "
                f"{html.escape(self._counts())}</p><table><tr><th>exercise</th><th>status</th>"
                f"<th>title</th></tr>{body}</table>")


def _open_notebook() -> Path:
    name = os.environ.get("JPY_SESSION_NAME", "")
    if not name:
        try:
            from IPython import get_ipython

            shell = get_ipython()
            name = shell.user_ns.get("__vsc_ipynb_file__", "") if shell is not None else ""
        except ImportError:  # pragma: no cover - IPython comes with the course
            name = ""
    if not name:
        raise ValueError("give the notebook's path: progress('my_notebook.ipynb') (the open "
                         "notebook is not known outside JupyterLab or VS Code)")
    return Path(name)


def _catalog_notebook(path: Path, metadata: dict, ids) -> str | None:
    meta = metadata.get("lynxlab")
    if isinstance(meta, dict) and meta.get("notebook") in {e.notebook for e in
                                                           CATALOG.values()}:
        return meta["notebook"]
    for nb in sorted({e.notebook for e in CATALOG.values()}):
        if path.as_posix().endswith(nb) or Path(nb).name == path.name:
            return nb
    votes = [CATALOG[i].notebook for i in ids if i in CATALOG]
    return max(sorted(set(votes)), key=votes.count) if votes else None


def progress(notebook=None) -> Progress:
    """Which exercises of ``notebook`` are right, not yet right, or pending.

    Parameters
    ----------
    notebook : str or Path, optional
        The notebook (default: the open one, with this session's checks counted).
    """
    # imported here: grading and variants import this package's CATALOG, and the package
    # imports this module (an import cycle at the top)
    from .grading import saved_answers  # (see above)
    from .variants import judge_for  # (see above)

    live = notebook is None
    path = _open_notebook() if live else Path(notebook)
    meta, cells = read_cells(path)
    answers, _ = saved_answers(cells)
    ids = [str(c.metadata.get("lynxlab_exercise", {}).get("id", "")) for c in cells]
    nb = _catalog_notebook(path, meta, ids + list(answers))
    if nb is None:
        raise ValueError(f"notebook {str(path)!r} holds no exercise of the catalog")
    assessing = current_mode() == "assessment"
    seen = session_results() if live else {}
    rows = []
    for ex_id, ex in ((k, e) for k, e in CATALOG.items() if e.notebook == nb):
        if not ex.checkable:
            status = "rubric"
        elif ex_id in seen and seen[ex_id].answer is not None:
            status = seen[ex_id].status
        elif answers.get(ex_id) is not None:
            status = judge_for(ex_id, answers[ex_id], current_student()).status
        else:
            status = "pending"
        if assessing and status in ("right", "not yet"):
            status = "recorded"
        rows.append((ex_id, status))
    return Progress(str(path), tuple(rows))
