"""Fuzzy logic: sets, inference, defuzzification and the thesis's FLC (Chapter 4, Appendix C).

Modules: :mod:`.membership` (Table C.1 shapes, terms, variables), :mod:`.sets`
(eqs. 4.6-4.11), :mod:`.defuzz` (Appendix C.2), :mod:`.inference`
(Mamdani/Larsen systems), :mod:`.fast` (exact piecewise-linear centroid),
:mod:`.flc` (the Table C.2 controller), :mod:`.pid_structures` (Sec. 4.4),
:mod:`.skfuzzy_bridge` (rebuild any system in ``skfuzzy.control``).
"""

from __future__ import annotations

import importlib

from . import defuzz  # the module (defuzz.defuzz is the function)
from .inference import MamdaniSystem, Rule, rules_from_table
from .membership import (
    Term,
    Variable,
    evenly_spaced_terms,
    gaussmf,
    sigmf,
    singleton,
    trapmf,
    trimf,
)

_LAZY = {
    "FuzzyController": "lynxlab.fuzzy.flc",
    "thesis_flc": "lynxlab.fuzzy.flc",
    "thesis_flc_system": "lynxlab.fuzzy.flc",
    "FastMamdani": "lynxlab.fuzzy.fast",
}

__all__ = [
    "Term", "Variable", "evenly_spaced_terms", "trimf", "trapmf", "gaussmf", "sigmf",
    "singleton", "Rule", "MamdaniSystem", "rules_from_table", "defuzz", *sorted(_LAZY),
]


def __getattr__(name):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'lynxlab.fuzzy' has no attribute {name!r}")
