"""Working copies of the book's notebooks for JupyterLab and Binder (practice mode).

    python -m lynxlab.exercises.working_copy book work [--refresh PATH ...]
    python -m lynxlab.exercises.working_copy book --in-place      # Binder's postBuild

``python3 tasks.py lab`` opens the copies in ``work/``, never ``book/`` itself, so that a
student's outputs, edits and added cells stay out of the repository. Each copy is made
from its book notebook on the first start (:func:`sync_working_copies`) and is then the
student's: once it differs from what was written (run and saved, edited), it is never
overwritten. ``--refresh PATH`` replaces one copy with a fresh one from the book and keeps
the student's version beside it (``NAME.before-refresh-<time>.ipynb``).

A copy reads well without a MyST extension (:func:`lab_markdown`): the book's MyST
directives become plain Markdown and HTML. Exercises are block quotes headed by their id,
admonitions block quotes with a bold title, ``(label)=`` targets HTML anchors, ``{ref}`` and
``{doc}`` links, ``{glue:text}`` a marked placeholder, and ``% comments`` are dropped, as the
book drops them. Each solution becomes a closed ``<details>`` block (:func:`solution_html`):
its state lives in the cell's source, so JupyterLab's Run All (which shows every markdown
cell's input again) and a save and reopen (which drop ``source_hidden`` from the metadata)
both leave it folded.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import hashlib
import json
import re
import sys
from pathlib import Path

import nbformat

__all__ = ["lab_markdown", "solution_html", "practice_notebook", "sync_working_copies",
           "main"]

#: The file in the working folder that remembers what was written (to tell edited copies).
MANIFEST = ".lynxlab-working-copies.json"

_FENCE = re.compile(r"^(?P<fence>:{3,}|`{3,})\{(?P<name>[\w:-]+)\}[ \t]*(?P<arg>.*)$")
_OPTION = re.compile(r"^:(?P<key>[\w-]+):[ \t]*(?P<value>.*)$")
_TARGET = re.compile(r"^\((?P<label>[^()\s]+)\)=[ \t]*$")
_ROLE = re.compile(r"\{(?P<role>ref|doc|numref|eq|glue:text|glue)\}`(?P<body>[^`]*)`")
_LINK_TEXT = re.compile(r"^(?P<text>.*?)\s*<(?P<target>[^<>]+)>$", re.DOTALL)
# the exercises' heading tells where the solutions are; in a copy they are <details> blocks
_FOLDED_IN_LAB = re.compile(r"a collapsed cell in\s+JupyterLab\s+\(click the bar to open it\)")
_FOLDED_HERE = "a folded block in this notebook (click its “Solution of …” line to open it)"
_TITLES = {"note": "Note", "warning": "⚠ Warning", "tip": "Tip", "important": "Important",
           "caution": "Caution", "attention": "Attention", "danger": "Danger",
           "error": "Error", "hint": "Hint", "seealso": "See also"}


def _quote(lines: list[str]) -> list[str]:
    return [f"> {line}" if line.strip() else ">" for line in lines]


def _directive(name: str, arg: str, options: dict, body: list[str]) -> list[str]:
    """One MyST directive as Markdown/HTML lines."""
    if name == "exercise":
        label = options.get("label", "")
        head = f"**✎ Exercise `{label}`" + (f": {arg}**" if arg else "**")
        anchor = [f'<a id="{label}"></a>', ""] if label else []
        return anchor + _quote([head, "", *body])
    if name == "solution":
        return solution_html(arg, "\n".join(body)).splitlines()
    title = arg if name == "admonition" else _TITLES.get(name)
    if title is None:  # a code fence or a directive the pages do not use: leave it
        return None
    return _quote([f"**{title}**", "", *body])


def _links(text: str, labels: dict, here: str) -> str:
    def role(m):
        kind, body = m.group("role"), m.group("body")
        if kind in ("glue:text", "glue"):
            name = body.split(":")[0]
            return f"⟨`{name}`: computed by this page's cells; the book shows the number⟩"
        lm = _LINK_TEXT.match(body)
        text_, target = (lm.group("text"), lm.group("target")) if lm else (None, body)
        if kind == "doc":
            return f"[{text_ or target}]({target}.ipynb)"
        where = labels.get(target)
        href = f"#{target}" if where in (None, here) else f"{_relative(where, here)}#{target}"
        return f"[{text_ or target}]({href})"

    return _ROLE.sub(role, text)


def lab_markdown(source: str, labels: dict | None = None, here: str = "") -> str:
    """A markdown cell's MyST source as plain Markdown/HTML that JupyterLab renders.

    Parameters
    ----------
    source : str
        The cell's source (MyST Markdown).
    labels : dict, optional
        ``{label: notebook path relative to the book}`` for ``{ref}`` links to other pages.
    here : str
        This notebook's path relative to the book (its own labels link within the page).
    """
    if not isinstance(source, str):
        raise TypeError(f"source must be a str, got {type(source).__name__}")
    labels = labels or {}
    out: list[str] = []
    lines = source.splitlines()
    i, code_fence = 0, None
    while i < len(lines):
        line = lines[i]
        if code_fence is not None:  # inside ```python ... ```: copied as it is
            out.append(line)
            if line.strip() == code_fence:
                code_fence = None
            i += 1
            continue
        m = _FENCE.match(line)
        if m:
            fence, name = m.group("fence"), m.group("name")
            j, options = i + 1, {}
            while j < len(lines) and _OPTION.match(lines[j]):
                om = _OPTION.match(lines[j])
                options[om.group("key")] = om.group("value").strip()
                j += 1
            k = j
            while k < len(lines) and lines[k].strip() != fence:
                k += 1
            body = lab_markdown("\n".join(lines[j:k]), labels, here).splitlines()
            converted = _directive(name, m.group("arg").strip(), options, body)
            if converted is not None:
                out += converted
                i = k + 1
                continue
        if line.startswith("```"):
            code_fence = re.match(r"^`+", line).group(0)
            out.append(line)
        elif line.startswith("%"):
            pass  # a MyST comment: not shown in the book either
        elif _TARGET.match(line):
            out.append(f'<a id="{_TARGET.match(line).group("label")}"></a>')
        else:
            out.append(_links(line, labels, here))
        i += 1
    return "\n".join(out).strip("\n")


def solution_html(title: str, body: str) -> str:
    """A folded solution: a closed ``<details>`` block whose summary names it.

    Parameters
    ----------
    title : str
        What the solution solves (the exercise id).
    body : str
        The solution (Markdown; blank lines around it let JupyterLab render it).
    """
    if not isinstance(title, str) or not isinstance(body, str):
        raise TypeError("title and body must be str")
    name = f"Solution of {title}" if title else "Solution"
    return (f"<details>\n<summary><b>{name}</b> (folded: click to open)</summary>\n\n"
            f"{body.strip()}\n\n</details>")


def _labels(src: Path) -> dict:
    """``{label: notebook path relative to src}`` of every ``(label)=`` in the book."""
    found = {}
    for path in sorted(src.rglob("*.ipynb")):
        if ".ipynb_checkpoints" in path.parts:
            continue
        for cell in nbformat.read(path, as_version=4).cells:
            if cell.cell_type == "markdown":
                for line in cell.source.splitlines():
                    m = _TARGET.match(line)
                    if m:
                        found.setdefault(m.group("label"), path.relative_to(src).as_posix())
    return found


def _relative(target: str, here: str) -> str:
    """``target`` (relative to the book) as a link from the notebook ``here``."""
    return "../" * here.count("/") + target


def practice_notebook(nb, labels: dict | None = None, here: str = ""):
    """The JupyterLab working copy of a book notebook (a new nbformat notebook).

    Markdown cells go through :func:`lab_markdown`; solution cells become closed
    ``<details>`` blocks (and lose ``source_hidden``, which JupyterLab does not keep);
    outputs are cleared; the metadata says ``lynxlab.mode = "practice"`` and where the copy
    came from.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The book notebook (not changed).
    labels : dict, optional
        ``{label: notebook path relative to the book}`` (for ``{ref}`` links).
    here : str
        This notebook's path relative to the book.
    """
    copy = nbformat.from_dict(json.loads(json.dumps(nb)))
    for cell in copy.cells:
        if cell.cell_type == "markdown":
            cell.source = lab_markdown(cell.source, labels, here)
            if cell.metadata.get("lynxlab_exercise", {}).get("part") == "heading":
                cell.source = _FOLDED_IN_LAB.sub(_FOLDED_HERE, cell.source)
            jup = cell.metadata.get("jupyter", {})
            jup.pop("source_hidden", None)
            if not jup:
                cell.metadata.pop("jupyter", None)
        elif cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    copy.metadata["lynxlab"] = {"mode": "practice", "source": f"book/{here}"}
    return copy


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _render(src: Path, path: Path, labels: dict) -> bytes:
    here = path.relative_to(src).as_posix()
    nb = practice_notebook(nbformat.read(path, as_version=4), labels, here)
    return (nbformat.writes(nb) + "\n").encode("utf-8")


def sync_working_copies(src, dest, refresh=(), *, log=print) -> dict:
    """Make or update the working copies of the notebooks under ``src`` in ``dest``.

    A missing copy is written; a copy the student has not changed since it was written is
    brought up to date with its book notebook; a changed copy is **kept** (and ``log`` says
    how to refresh it when the book has changed since). A notebook named in ``refresh`` is
    written afresh; the student's version is moved to ``NAME.before-refresh-<time>.ipynb``.

    Parameters
    ----------
    src : str or Path
        The book folder (``book/``).
    dest : str or Path
        The working folder (``work/``); must not be ``src`` (see :func:`main`'s
        ``--in-place`` for Binder).
    refresh : iterable of str
        Notebooks to refresh: paths relative to ``src`` or ``dest`` or starting with
        ``book/`` or ``work/`` (``all`` refreshes every copy).
    log : callable or None
        Where the messages go (``print``; None: nowhere).

    Returns
    -------
    dict
        ``{path relative to src: "created" | "updated" | "unchanged" | "kept" | "refreshed"}``.
    """
    src, dest = Path(src).resolve(), Path(dest).resolve()
    log = log or (lambda *_: None)
    if not src.is_dir():
        raise ValueError(f"src must be a folder of notebooks, got {src}")
    if dest == src:
        raise ValueError("dest must not be src: the book's own notebooks stay clean "
                         "(Binder converts in place with main(['--in-place', src]))")
    notebooks = sorted(p for p in src.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
    names = {p.relative_to(src).as_posix() for p in notebooks}
    wanted = set()
    for r in refresh:
        r = str(r).replace("\\", "/")
        for prefix in (f"{src.name}/", f"{dest.name}/", "book/", "work/"):
            r = r.removeprefix(prefix)
        if r == "all":
            wanted |= names
        elif r in names:
            wanted.add(r)
        else:
            raise ValueError(f"refresh: {r!r} is not a notebook of {src} (e.g. "
                             f"{sorted(names)[0] if names else '...'})")
    manifest_path = dest / MANIFEST
    try:
        manifest = json.loads(manifest_path.read_text())
    except (OSError, ValueError):
        manifest = {}
    labels = _labels(src)
    status, stamp = {}, _dt.datetime.now().strftime("%Y%m%dT%H%M%S")
    for path in notebooks:
        name = path.relative_to(src).as_posix()
        out = dest / name
        data = _render(src, path, labels)
        source_digest = _digest(path.read_bytes())
        entry = manifest.get(name, {})
        if out.exists():
            current = _digest(out.read_bytes())
            edited = current != entry.get("written")
            if name in wanted:
                if edited:
                    keep = out.with_name(f"{out.stem}.before-refresh-{stamp}.ipynb")
                    out.rename(keep)
                    log(f"refreshed {name}; your version is kept as {keep.relative_to(dest)}")
                state = "refreshed"
            elif edited:
                if entry.get("source") not in (None, source_digest):
                    log(f"kept your copy of {name}; the book's version has changed since. "
                        f"For a fresh copy: python3 tasks.py lab --refresh {name}")
                status[name] = "kept"
                continue
            elif current == _digest(data):
                status[name] = "unchanged"
                manifest[name] = {"written": current, "source": source_digest}
                continue
            else:
                state = "updated"
        else:
            state = "created"
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(data)
        manifest[name] = {"written": _digest(data), "source": source_digest}
        status[name] = state
    dest.mkdir(parents=True, exist_ok=True)
    manifest_path.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return status


def convert_in_place(src) -> int:
    """Rewrite every notebook under ``src`` as its working copy (Binder's postBuild only:
    the image's checkout is thrown away with the session); the number of notebooks.

    Parameters
    ----------
    src : str or Path
        The folder of notebooks.
    """
    src = Path(src)
    labels = _labels(src)
    paths = sorted(p for p in src.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
    for path in paths:
        path.write_bytes(_render(src, path, labels))
    return len(paths)


def main(argv=None) -> int:
    """Command line (see the module docstring).

    Parameters
    ----------
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``).
    """
    p = argparse.ArgumentParser(prog="python -m lynxlab.exercises.working_copy",
                                description="Make the JupyterLab working copies of the book.")
    p.add_argument("src", help="the book folder")
    p.add_argument("dest", nargs="?", help="the working folder")
    p.add_argument("--refresh", action="append", default=[], metavar="NOTEBOOK",
                   help="replace this copy with a fresh one (yours is kept beside it); "
                        "'all' for every copy")
    p.add_argument("--in-place", action="store_true",
                   help="convert src itself (Binder's disposable checkout only)")
    args = p.parse_args(argv)
    try:
        if args.in_place:
            if args.dest:
                p.error("--in-place takes no dest")
            print(f"converted {convert_in_place(args.src)} notebooks in {args.src} in place")
            return 0
        if not args.dest:
            p.error("dest is required (or --in-place)")
        status = sync_working_copies(args.src, args.dest, args.refresh)
    except (ValueError, OSError) as exc:
        print(f"working_copy: {exc}", file=sys.stderr)
        return 2
    counts = {s: sum(v == s for v in status.values()) for s in sorted(set(status.values()))}
    print(f"working copies in {args.dest}: " + ", ".join(f"{n} {s}" for s, n in counts.items())
          + f" (the book's notebooks in {args.src} are not opened, so they stay clean)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
