"""The course text is our own: no notebook or page repeats a sentence of the thesis.

The thesis may be quoted for equations, numbers, tables and rule bases (with a
citation), never for its sentences. This test looks for any run of 10 consecutive
words of a notebook's markdown (or a book page) that also stands, in order, in the
thesis text. Maths, code, the thesis's title, quotations in quotation marks (cited
claims) and runs made only of rule-base words are not our prose and are skipped.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
THESIS = ROOT.parent / "shared" / "seeds" / "000_ba04a7d9d6d5dd73.txt"
RUN = 10


TITLE = "Modeling and Control of 5DOF Robot Arm Using Supervisory Control"


def _words(text: str) -> list[str]:
    text = text.replace(TITLE, " ")
    text = re.sub(r"\$\$.*?\$\$|\$[^$]*\$|`[^`]*`", " ", text, flags=re.S)  # maths, code
    # a quotation in quotation marks is a citation, not our prose
    text = re.sub(r'"[^"]{0,300}"|\u201c[^\u201d]{0,300}\u201d', " ", text)
    return re.findall(r"[a-z]+(?:'[a-z]+)?", text.lower())


def _shingles(words: list[str]) -> set[tuple[str, ...]]:
    return {tuple(words[i:i + RUN]) for i in range(len(words) - RUN + 1)}


def _pages():
    for nb in sorted((ROOT / "book").rglob("*.ipynb")):
        cells = json.loads(nb.read_text())["cells"]
        yield nb, "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "markdown")
    for md in sorted((ROOT / "book").rglob("*.md")):
        yield md, md.read_text()


@pytest.fixture(scope="module")
def thesis_shingles():
    if not THESIS.exists():
        pytest.skip("the thesis text (../shared/seeds) is not beside this checkout")
    return _shingles(_words(THESIS.read_text(encoding="utf-8")))


_RULE_WORDS = {"if", "is", "and", "then", "e", "nb", "nm", "ns", "ze", "z", "ps", "pm", "pb",
               "s", "m", "b", "output", "k", "p", "d", "i"}


@pytest.mark.parametrize("page", [p for p, _ in _pages()], ids=lambda p: str(p.relative_to(ROOT)))
def test_no_thesis_sentence_is_repeated(page, thesis_shingles):
    text = dict(_pages())[page]
    hits = [" ".join(s) for s in _shingles(_words(text)) & thesis_shingles
            if not set(s) <= _RULE_WORDS]
    assert not hits, f"{page.name} repeats thesis wording: {sorted(hits)[:5]}"
