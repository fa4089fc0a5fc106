"""The docstring examples of every public lynxlab module run here (``python3 tasks.py test``).

Each module found by the walk of ``test_docstrings.py`` (heavy optional dependencies
included: the module is imported like any user would) has its ``Examples`` run with
:mod:`doctest`, in the module's own namespace.  Most reproduce a number printed in the
thesis or the course; they print with a fixed precision (f-strings, ``round``), and numpy
prints with 6 significant digits and the legacy-free repr of numpy 2, so the expected
text is stable.
"""

from __future__ import annotations

import doctest

import numpy as np
import pytest
from test_docstrings import public_modules

MODULES = {m.__name__: m for m in public_modules()}
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
#: Modules whose examples fail today, each being rewritten by another change of issue 14
#: (strict xfail: the test says so once they pass, and the entry must go).
PENDING: set = set()


def _tests(module):
    finder = doctest.DocTestFinder(exclude_empty=True)
    return [t for t in finder.find(module, module.__name__) if t.examples]


@pytest.mark.parametrize("name", [
    pytest.param(n, marks=pytest.mark.xfail(strict=True, reason="pending rewrite"))
    if n in PENDING else n
    for n in sorted(n for n, m in MODULES.items() if _tests(m))])
def test_docstring_examples(name):
    saved = np.get_printoptions()
    np.set_printoptions(precision=6, suppress=True)
    try:
        runner = doctest.DocTestRunner(optionflags=FLAGS)
        for test in _tests(MODULES[name]):
            test.globs = dict(test.globs)  # a copy: examples never change the module
            runner.run(test)
        result = runner.summarize(verbose=False)
    finally:
        np.set_printoptions(**saved)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"


def test_examples_cover_the_package():
    """At least 15 docstrings carry examples, in several subpackages (issue 14)."""
    tests = [t for m in MODULES.values() for t in _tests(m)]
    assert len(tests) >= 15, [t.name for t in tests]
    packages = {t.name.split(".")[1] for t in tests}
    assert len(packages) >= 6, packages
