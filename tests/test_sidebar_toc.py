"""The sidebar from titles-only tables of contents (.ci/sidebar_toc.py) is Sphinx's own.

A small project -- sections, a toctree inside a subsection, a hidden toctree, a page with
``tocdepth``, a page whose contents hold an ``only`` node -- is built twice with Sphinx's
HTML builder: once as Sphinx does it, once with the prepared copies. Every page records
the titles-only toctrees the book's theme asks for (collapsed and not); they must agree.
"""

from __future__ import annotations

import importlib.util

import pytest
from conftest import ROOT

sphinx_app = pytest.importorskip("sphinx.application")

_spec = importlib.util.spec_from_file_location("sidebar_toc", ROOT / ".ci" / "sidebar_toc.py")
sidebar_toc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(sidebar_toc)

PAGES = {
    "index": """Book
====

.. toctree::
   :caption: Part one

   a
   b

.. toctree::
   :caption: Part two
   :titlesonly:

   c
   d
""",
    "a": """Chapter A
=========

Intro of A.

Section A.1
-----------

Sub A.1.1
^^^^^^^^^

.. toctree::

   a1
   a2

Section A.2
-----------
""",
    "a1": "A one\n=====\n\nS1\n--\n\nS1.1\n^^^^\n\nS2\n--\n",
    "a2": "A two\n=====\n\nOnly text.\n",
    "b": """Chapter B
=========

.. toctree::
   :hidden:

   b1

Section B.1
-----------
""",
    "b1": "B one\n=====\n\nDeep\n----\n\nDeeper\n^^^^^^\n\nDeepest\n~~~~~~~\n",
    "c": ":tocdepth: 1\n\nChapter C\n=========\n\nC.1\n---\n\n.. toctree::\n\n   c1\n",
    "c1": "C one\n=====\n",
    "d": """Chapter D
=========

.. only:: html

   HTML part
   ---------

D.2
---
""",
}

CONF = '''
extensions = ["probe"]
html_theme = "alabaster"
'''

PROBE = '''
import json, os

def _record(app, pagename, templatename, context, doctree):
    if "toctree" not in context:
        return
    out = {}
    for collapse in (False, True):
        for maxdepth in (-1, 2, 4):
            out[f"{collapse}-{maxdepth}"] = context["toctree"](
                titles_only=True, includehidden=True, collapse=collapse, maxdepth=maxdepth)
    os.makedirs(os.path.join(app.outdir, "_probe"), exist_ok=True)
    with open(os.path.join(app.outdir, "_probe", pagename + ".json"), "w") as f:
        json.dump(out, f, indent=0, sort_keys=True)

def setup(app):
    app.connect("html-page-context", _record)
    return {"parallel_read_safe": True}
'''


def _project(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    for name, text in PAGES.items():
        (src / f"{name}.rst").write_text(text)
    (src / "conf.py").write_text(CONF)
    (src / "probe.py").write_text(PROBE)
    return src


def _build(src, out, *, prepared):
    import sys

    sys.path.insert(0, str(src))
    try:
        app = sphinx_app.Sphinx(str(src), str(src), str(out), str(out / ".doctrees"), "html",
                                status=None, warning=None, freshenv=True)
        if prepared:
            app.connect("write-started", lambda app, builder: sidebar_toc.prepare(builder.env))
        app.build(force_all=True)
    finally:
        sys.path.remove(str(src))
    return {p.stem: p.read_text() for p in sorted((out / "_probe").glob("*.json"))}


def test_the_prepared_sidebar_is_the_one_sphinx_makes(tmp_path, monkeypatch):
    from sphinx.environment.adapters import toctree

    src = _project(tmp_path)
    plain = _build(src, tmp_path / "plain", prepared=False)
    monkeypatch.setattr(toctree, "_entries_from_toctree", sidebar_toc._entries_from_toctree)
    monkeypatch.setattr(sidebar_toc, "_prepared", [])
    cut = _build(src, tmp_path / "cut", prepared=True)
    assert set(PAGES) <= set(plain)  # (and genindex, search)
    assert cut == plain
    # and the copies were used: smaller than the full contents where exact, the same
    # object (Sphinx's order) for the page with tocdepth and the one with an `only`
    full, copies = sidebar_toc._prepared
    assert copies["c"] is full["c"] and copies["d"] is full["d"]
    assert len(list(copies["b1"].findall())) < len(list(full["b1"].findall()))
    # the nested toctree of A stays in A's copy, under its title
    assert [n["entries"] for n in copies["a"].findall(toctree.addnodes.toctree)] == \
        [[(None, "a1"), (None, "a2")]]
