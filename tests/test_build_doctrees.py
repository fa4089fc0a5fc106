"""The book build's saved doctrees do not carry the Sphinx environment (.ci/doctree_owner.py).

A MyST page whose ```{eval-rst}``` block is parsed in a document of its own (every API
page's automodule), with a directive that, like Sphinx's object descriptions (autodoc's
output), sets ``node.document = self.state.document``: without :func:`rehome`, those
nodes still name the block's document, whose settings hold the environment, and pickling
the page pickles the environment too.
"""

from __future__ import annotations

import importlib.util
import pickle

from conftest import ROOT

_spec = importlib.util.spec_from_file_location("doctree_owner", ROOT / ".ci" / "doctree_owner.py")
owner = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(owner)

PAGE = """# A page

Some prose.

```{eval-rst}
.. owned-paragraph:: A paragraph parsed as reStructuredText, with emphasis.

Another paragraph.
```
"""


class _Env:
    """Stands for the Sphinx environment: large, and it must not be pickled with a page."""

    def __init__(self):
        self.payload = "x" * 2_000_000


def _owned_paragraph():
    from docutils import nodes
    from docutils.parsers.rst import Directive

    class OwnedParagraph(Directive):
        has_content = False
        required_arguments = 1
        final_argument_whitespace = True

        def run(self):
            node = nodes.paragraph()
            node.document = self.state.document  # as sphinx.directives.ObjectDescription
            node += nodes.Text(self.arguments[0])  # (a child joins the block's document)
            return [node]

    return OwnedParagraph


def _parse(env):
    from docutils.core import publish_doctree
    from docutils.parsers.rst import directives
    from myst_parser.docutils_ import Parser

    directives.register_directive("owned-paragraph", _owned_paragraph())

    doc = publish_doctree(PAGE, parser=Parser(), settings_overrides={
        "report_level": 5, "myst_suppress_warnings": ["myst.header"]})
    # Sphinx's settings carry the environment (MyST's block document shares them); before
    # pickling, Sphinx gives the page a copy of its settings without it (write_doctree)
    doc.settings.env = env
    doc.settings = doc.settings.copy()
    doc.settings.env = None
    return doc


def test_an_eval_rst_block_names_another_document_until_rehomed():
    env = _Env()
    doc = _parse(env)
    foreign = [n for n in doc.findall() if getattr(n, "_document", None) not in (None, doc)]
    assert foreign, "MyST no longer parses eval-rst into its own document: drop rehome()"
    assert len(pickle.dumps(doc)) > 2_000_000  # the environment went with the page
    text = doc.astext()
    assert owner.rehome(doc) == len(foreign)
    assert len(pickle.dumps(doc)) < 100_000
    assert all(n.document is doc for n in doc.findall())
    assert doc.astext() == text and "with emphasis" in text
    assert owner.rehome(doc) == 0  # nothing left to move


def test_the_exercise_registry_keeps_its_nodes_without_their_pages():
    # sphinx-exercise's registry held a solution's own node (its parents: the whole page,
    # outputs and all) and an exercise's copy naming the page: the pickled environment
    # carried every notebook. After detaching, an entry pickles alone, and what the
    # post-transforms read (type, attributes, children, text) is unchanged.
    from types import SimpleNamespace

    from docutils import nodes
    from docutils.utils import new_document

    page = new_document("page.md")
    page += nodes.paragraph("", "x" * 500_000)  # stands for a notebook's outputs
    section = nodes.section()
    page += section
    solution = nodes.admonition("", nodes.title("", "Solution to"), nodes.paragraph("", "It is 3."))
    solution["label"], solution["docname"] = "sol-1", "a"
    section += solution
    exercise = solution.deepcopy()  # sphinx-exercise registers a copy: no parent, but its
    exercise._document = None       # children still name the page
    assert exercise.children[0].document is page
    other = nodes.paragraph("", "another page's")
    env = SimpleNamespace(sphinx_exercise_registry={
        "sol-1": {"type": "solution", "docname": "a", "node": solution},
        "ex-1": {"type": "exercise", "docname": "a", "node": exercise},
        "elsewhere": {"type": "exercise", "docname": "b", "node": other}})
    before = {k: (type(v["node"]), v["node"].attributes, v["node"].astext())
              for k, v in env.sphinx_exercise_registry.items()}
    assert len(pickle.dumps(env)) > 500_000  # the page went with the registry
    assert owner.detach_exercise_nodes(env, "a") == 2
    assert len(pickle.dumps(env)) < 10_000
    after = {k: (type(v["node"]), v["node"].attributes, v["node"].astext())
             for k, v in env.sphinx_exercise_registry.items()}
    assert after == before
    assert env.sphinx_exercise_registry["elsewhere"]["node"] is other  # not this page's
    assert solution.parent is section  # the page keeps its own node
    assert owner.detach_exercise_nodes(env, "a") == 0
    assert owner.detach_exercise_nodes(SimpleNamespace(), "a") == 0  # no sphinx-exercise
