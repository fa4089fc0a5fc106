"""The book build's saved doctrees without the live Sphinx environment (.ci/jb_build.py).

MyST's ```{eval-rst}``` blocks (every API page's ``automodule``) are parsed into a docutils
document of their own, and the nodes they make keep a reference to it (``node._document``)
after they join the page. That document's settings hold the Sphinx environment, so
pickling the page's doctree pickled the whole environment with it (sphinx-exercise's
registry holds every exercise node with its notebook's doctree): each API page's doctree
was 5.1-5.6 MB instead of 0.3-1.1 MB, and Sphinx unpickles each doctree several times
(figure numbers, resolving, writing): 106 of the write's 173 s at load 5.
"""

from __future__ import annotations


def rehome(doctree) -> int:
    """Make every node of ``doctree`` belong to it; how many nodes named another document.

    Such a node forgets the other document, so its ``document`` is its parent's again
    (docutils' ``Node.document`` falls back to the parent), as for every other node of
    the page.
    """
    moved = 0
    for node in doctree.findall(include_self=False):
        own = getattr(node, "_document", None)
        if own is not None and own is not doctree:
            node._document = None
            moved += 1
    return moved
