"""The book's sidebar from titles-only tables of contents, prepared once (.ci/jb_build.py).

sphinx-book-theme draws every page's sidebar with Sphinx's ``toctree(titles_only=True,
...)``: the whole book's tree, of which it keeps each document's title and the toctrees
under it. Sphinx (7.4, ``environment/adapters/toctree.py``) gets there by first copying
each document's complete table of contents -- every section heading of all 85 pages,
whole, since no page sets ``tocdepth`` -- and then cutting the headings away, for every
page it writes. In a write of the book that was 17.9 s of the workers' 32.7 s of CPU
(99 calls, ``/tmp/jb_probe2.py``).

Here the cut comes first: :func:`titles_only` applies Sphinx's own titles-only step to a
copy of each document's table of contents, once per build (before the write forks its
workers), and while Sphinx resolves a titles-only toctree it reads those copies instead
of the full ones (nothing changes before :func:`prepare` is called). Copying is exact
where nothing is cut (``tocdepth`` 0), so cutting before or after the copy gives the same
tree; a document that sets ``tocdepth`` or whose contents hold an ``only`` node (which
the copy evaluates) keeps Sphinx's order. The book's HTML came out byte for byte the same
(all 85 pages rewritten, ``diff -r``), and the toctree's CPU went from 17.9 s to 1.3 s.
tests/test_sidebar_toc.py builds a small project both ways and compares the trees.
"""

from __future__ import annotations

from sphinx import addnodes
from sphinx.environment.adapters import toctree as _toctree

_original_entries = _toctree._entries_from_toctree


def titles_only(toc):
    """A copy of a document's table of contents with what ``titles_only`` keeps of it:
    the top-level titles and, under each, the toctrees found anywhere below it (the step
    of Sphinx's ``_entries_from_toctree``, on a copy)."""
    toc = toc.deepcopy()
    for top_level in toc.children:
        if len(top_level) > 1:
            if subtrees := list(top_level.findall(addnodes.toctree)):
                top_level[1][:] = subtrees
            else:
                top_level.pop(1)
    return toc


def _cuttable(env, docname) -> bool:
    toc = env.tocs[docname]
    return (not env.metadata.get(docname, {}).get("tocdepth", 0)
            and next(toc.findall(addnodes.only), None) is None)


def _titles_only_tocs(env) -> dict:
    """``env.tocs`` as a titles-only toctree reads it: the cut copy where it is exact."""
    return {docname: titles_only(toc) if _cuttable(env, docname) else toc
            for docname, toc in env.tocs.items()}


#: (the full tables of contents, their titles-only copies), as :func:`prepare` made them
_prepared: list = []


def prepare(env) -> None:
    """Make the titles-only copies of ``env``'s tables of contents; from now on the
    titles-only toctrees of that same ``env.tocs`` are resolved from them (jb_build.py
    calls it as the write begins, after the read, so forked workers share the copies)."""
    _prepared[:] = [env.tocs, _titles_only_tocs(env)]


def _entries_from_toctree(env, prune, titles_only_, *args, **kwargs):
    if not (titles_only_ and _prepared and env.tocs is _prepared[0]):
        return _original_entries(env, prune, titles_only_, *args, **kwargs)
    env.tocs = _prepared[1]  # (the nested calls of this one read the copies too)
    try:
        return _original_entries(env, prune, titles_only_, *args, **kwargs)
    finally:
        env.tocs = _prepared[0]


def install() -> None:
    """Resolve titles-only toctrees from the copies that :func:`prepare` made."""
    _toctree._entries_from_toctree = _entries_from_toctree
