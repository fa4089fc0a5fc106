"""Claims are computed, not typed: Chapter 7's prose holds no hand-typed measured numbers.

Every quantitative statement in the markdown of a Chapter 7 page -- a number with a unit or
a percent sign -- must come from the page's code: a myst-nb glue role (``{glue:text}`key```,
``{glue:}`key```) or a sentence a cell prints. The scan leaves out what is not a claim:

* maths (``$...$``, ``$$...$$``, ``\\begin...``): definitions and chosen parameters;
* inline code and code blocks (what to type, not what was found);
* references to sections, equations, figures, tables, chapters and appendices, and
  citations (``Table 6.4``, ``eq. 2.28``, ``Sec. 4.3``, ``§7.1``, ``(Wang and Mendel, 1992)``);
* the exercise cells (prompts state the inputs of a task; the reference answers of the
  solutions are computed by the catalog and checked by ``tests/test_exercises.py``).

Run it alone: ``python -m pytest tests/test_prose_numbers.py -q -p no:cacheprovider``.
"""

import re
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
CHAPTER7 = ROOT / "book" / "07_beyond_the_thesis"
#: Pages rewritten on other branches: the lead checks them at merge time (none now).
ELSEWHERE: set = set()

UNIT = (r"(?:%|°|percent\b|V/rad\b|V\s?s/rad\b|V\b|mV\b|ms\b|µs\b|us\b|s²|s\^2|s\b|Hz\b|"
        r"kHz\b|rad/s\b|rad\b|deg\b|degrees?\b|N·m\b|N\s?m\b|mm\b|cm\b|m\b|mA\b|A\b|W\b|J\b|"
        r"kg\b|g\b|baud\b|bytes?\b|times\b|×)")
NUMBER = r"(?<![\w.\-/])[-−+]?\d+(?:[.,]\d+)?(?:\s*[·x×]\s*10\^?[-−]?\d+)?"
CLAIM = re.compile(NUMBER + r"\s*" + UNIT)

_STRIP = [
    re.compile(r"```.*?```", re.S),                      # code blocks
    re.compile(r"\$\$.*?\$\$", re.S),                    # display maths
    re.compile(r"\\begin\{(\w+\*?)\}.*?\\end\{\1\}", re.S),
    re.compile(r"(?<!\\)\$[^$\n]+?(?<!\\)\$"),           # inline maths
    re.compile(r"\{glue(?::\w+)?\}`[^`]*`"),             # glue roles: computed
    re.compile(r"\{(?:ref|numref|eq|doc|cite(?::\w+)?)\}`[^`]*`"),
    re.compile(r"`[^`\n]*`"),                            # inline code
    re.compile(r"\((?:[A-Z][\w–\- ]+(?:,| and| et al\.)\s*)+\d{4}\)"),   # citations
    re.compile(r"\b(?:Tables?|Figs?\.|Figures?|Eqs?\.|eqs?\.|equations?|Sec\.|Secs\.|"
               r"[Ss]ections?|§|Chapters?|Appendix|App\.|rule|cells?|rows?)\s*"
               r"\(?[A-D]?\d+(?:\.\d+)*\)?(?:\s*(?:[-–,]|and)\s*[A-D]?\d+(?:\.\d+)*)*"),
]


def prose_claims(markdown: str) -> list:
    """The typed quantitative statements of one markdown cell (after the exemptions)."""
    text = markdown
    for rx in _STRIP:
        text = rx.sub(" ", text)
    return [m.group(0) for m in CLAIM.finditer(text)]


def _pages():
    out = []
    for p in sorted(CHAPTER7.glob("*.ipynb")):
        marks = ()
        if p.name in ELSEWHERE:
            marks = (pytest.mark.xfail(strict=False, reason="rewritten on another branch; "
                                       "the lead checks at merge"),)
        out.append(pytest.param(p, id=p.stem, marks=marks))
    return out


def test_the_scan_finds_typed_claims_and_leaves_the_exemptions():
    assert prose_claims("J falls by 78 % and the joint stops 2.5° short") == ["78 %", "2.5°"]
    assert prose_claims("a 0.8 s horizon at 1 kHz, 40 V") == ["0.8 s", "1 kHz", "40 V"]
    assert prose_claims("it is 180 times that of Table C.2") == ["180 times"]
    exempt = ("J falls by {glue:text}`gain:.0f` %; see Table 6.4, eq. 2.28, Sec. 4.3, §7.1, "
              "Chapter 6 (Wang and Mendel, 1992); $w_{os} = 0.05\\ \\mathrm{s}^2$ and "
              "`optimise_rules(w_os=0.5)`; 36 rules, 13 blank cells")
    assert prose_claims(exempt) == []
    assert prose_claims("$$J = 3\\,\\mathrm{s}$$ then 3 s") == ["3 s"]


@pytest.mark.parametrize("path", _pages())
def test_chapter7_prose_numbers_come_from_cells(path):
    nb = nbformat.read(path, as_version=4)
    found = []
    for k, cell in enumerate(nb.cells):
        if cell.cell_type != "markdown" or "lynxlab_exercise" in cell.metadata and \
                cell.metadata["lynxlab_exercise"].get("part") in ("prompt", "solution"):
            continue
        found += [(k, c) for c in prose_claims(cell.source)]
    assert not found, (f"{path.name}: typed numbers in the prose (glue them from a cell or "
                       f"print the sentence): {found}")


GLUE_ROLE = re.compile(r"\{glue(?::\w+)?\}`([\w-]+)(?::[^`]*)?`")
GLUE_CALL = re.compile(r"\b(?:glue|put)\(\s*[\"']([\w-]+)[\"']")
#: A key made in a loop, ``put(f"servo_dev_{name}", ...)``: its literal prefix (non-empty).
GLUE_FCALL = re.compile(r"\b(?:glue|put)\(\s*f[\"']([\w-]+)\{")


def unglued(markdown: list, code: list) -> list:
    """The keys the markdown quotes that no code cell glues (by a literal key or f-prefix)."""
    used = {k for src in markdown for k in GLUE_ROLE.findall(src)}
    made = {k for src in code for k in GLUE_CALL.findall(src)}
    prefixes = tuple(p for src in code for p in GLUE_FCALL.findall(src))
    return sorted(k for k in used - made if not k.startswith(prefixes))


def test_a_role_needs_a_literal_glue_call_or_a_matching_f_string_prefix():
    md = ["{glue:text}`a:.1f` and {glue}`dev_base` and {glue:text}`dev_elbow:.0f`"]
    assert unglued(md, ['put("a", 1)', 'for k in K:\n    put(f"dev_{k}", 2)']) == []
    assert unglued(md, ['glue("a", 1, display=False)', 'glue(f"dev_{k}", 2)']) == []
    assert unglued(md, ['put("a", 1)', 'put(f"ff_{k}", 2)']) == ["dev_base", "dev_elbow"]
    assert unglued(md, ['put(f"{k}", 2)', 'put("dev_base", 1)']) == ["a", "dev_elbow"]


@pytest.mark.parametrize("path", _pages())
def test_every_glued_number_in_the_prose_is_glued_by_a_cell(path):
    # a role whose key no cell glues fails the book build (-W); catch it without building
    nb = nbformat.read(path, as_version=4)
    missing = unglued([c.source for c in nb.cells if c.cell_type == "markdown"],
                      [c.source for c in nb.cells if c.cell_type == "code"])
    assert not missing, f"{path.name}: glue roles without a glue call: {missing}"


@pytest.mark.parametrize("value", [1.25, 3, "a few", -0.0, 1e-300])
def test_put_sends_myst_nbs_own_glue_message(monkeypatch, value):
    # prose.put glues without importing myst_nb (its module pulls in nbformat/jsonschema):
    # the display message must stay exactly the one myst_nb.glue sends
    import IPython.display
    import myst_nb.ext.glue as mg

    from lynxlab.results import prose

    sent = []
    monkeypatch.setattr(IPython.display, "display",
                        lambda *a, **kw: sent.append((a, kw)))
    monkeypatch.setattr(mg, "ipy_display", lambda *a, **kw: sent.append((a, kw)))
    prose.put("key", value)
    mg.glue("key", value, display=False)
    assert len(sent) == 2 and sent[0] == sent[1]
    assert prose.GLUE_PREFIX == mg.GLUE_PREFIX


def test_put_does_not_import_nbformat():
    # the ~2 s of CPU per gluing page: nbformat -> jsonschema compiles its grammars
    import subprocess
    import sys

    code = ("import sys; from lynxlab.results.prose import put; put('x', 1.5); "
            "print('nbformat' in sys.modules, 'jsonschema' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    assert out.stdout.strip().splitlines()[-1] == "False False"
