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


def detach_exercise_nodes(env, docname: str) -> int:
    """Keep sphinx-exercise's registry entries of ``docname`` without the page around them.

    The registry (``env.sphinx_exercise_registry``) keeps each exercise's and solution's
    node for the post-transforms (titles, numbers, link texts: attributes and children).
    An exercise's is a copy that still names its notebook's document, a solution's is the
    node in the page itself (its parents lead to the whole page), so the pickled
    environment held every notebook's doctree with its outputs: 5.9 MB, 1.8 MB without.
    The parallel read sends the environment back from each chunk (one per notebook) and
    the main process unpickles it, so the read paid that ~55 times. Each entry gets a copy
    of its node with no parent and no document; what the post-transforms read is the same.
    How many entries were detached.
    """
    registry = getattr(env, "sphinx_exercise_registry", None) or {}
    done = 0
    for entry in registry.values():
        node = entry.get("node") if isinstance(entry, dict) else None
        if node is None or entry.get("docname") != docname:
            continue
        if node.parent is None and all(getattr(n, "_document", None) is None
                                       for n in node.findall()):
            continue  # already on its own (its children too: they may name the page)
        copy = node.deepcopy()
        copy.resolved_title = getattr(node, "resolved_title", False)
        for n in copy.findall():
            n._document = None
        entry["node"] = copy
        done += 1
    return done
