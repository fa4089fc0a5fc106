"""Inference and defuzzification choices for the thesis's FLC, run on the arm (thesis Ch. 7).

The thesis fixes one combination -- min implication, max aggregation,
centroid (Sec. 4.3.2-4.3.4) -- and its Chapter 7 suggests trying others.
:class:`StudyFLC` evaluates all twenty combinations of

* implication: ``min`` (Mamdani) or ``prod`` (Larsen), eq. (4.22);
* aggregation: ``max`` (Sec. 4.3.3) or ``sum`` (rule by rule, not clipped);
* defuzzification: the five methods of Appendix C.2
  (:mod:`lynxlab.fuzzy.defuzz`: centroid, bisector, mom, som, lom)

on the Table C.2 controller (same terms, scaling and no-fire value ``U = 0``
as :func:`lynxlab.fuzzy.flc.thesis_flc`): :class:`StudyFLC` runs them side by side. The
study that drives it through the Chapter 6 move and reports the Table 6.4 figures of
each is :func:`lynxlab.results.inference_choices.inference_study` (Sec. 7.8).

**How each is evaluated.** Centroid with max aggregation (min or prod) goes
through :class:`lynxlab.fuzzy.fast.FastMamdani`: exact, and for min the very
numbers of :func:`~lynxlab.fuzzy.flc.thesis_flc`. Every other combination is
evaluated on a sampled output universe (``resolution`` points plus the terms'
vertices, :meth:`lynxlab.fuzzy.inference.MamdaniSystem.output_sets` and
:func:`lynxlab.fuzzy.defuzz.defuzz`): there the kinks where a clip level meets
a term edge fall between samples, so centroid and bisector carry an error of
the order of the sample spacing squared, and mom/som/lom (the edges of the
highest plateau) one of up to a sample spacing. All twenty controllers run
side by side as columns of one simulation.

**No rule fires** where the inputs sit in an empty cell of Table C.2 alone
(e.g. ``e`` PB and ``de`` PS). Every combination then returns the system's
``no_fire`` value, the middle of the ``u`` universe (``U = 0``, 0 V) -- the
aggregated set is empty, and each defuzzifier is given that value for it.
:class:`InferenceStudy` records that value, the output just beside the
no-fire point, and how many samples of the run fell where nothing fired.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..checks import positive_int
from .defuzz import METHODS, _defuzz_trusted, _max_methods_trusted
from .fast import FastMamdani
from .flc import DEFAULT_K_DE, DEFAULT_K_E, DEFAULT_K_U, FuzzyController, thesis_flc_system
from .inference import AGGREGATIONS, IMPLICATIONS

__all__ = ["COMBINATIONS", "REFERENCE", "DEFUZZIFIERS", "StudyFLC", "check_combos"]

#: The defuzzifiers in Appendix C.2's order.
DEFUZZIFIERS = ("centroid", "bisector", "mom", "som", "lom")
#: Every (implication, aggregation, defuzzifier), the thesis's first.
COMBINATIONS = tuple(itertools.product(IMPLICATIONS, AGGREGATIONS, DEFUZZIFIERS))
#: The thesis's combination (Sec. 4.3).
REFERENCE = ("min", "max", "centroid")
_MAX_METHODS = ("mom", "som", "lom")


def check_combos(combos) -> tuple:
    """``combos`` as a tuple of valid ``(implication, aggregation, defuzz)`` triples.

    Parameters
    ----------
    combos : sequence of (implication, aggregation, defuzz)
        The combinations (a ValueError names a bad one).
    """
    try:
        combos = tuple(tuple(c) for c in combos)
    except TypeError:
        raise TypeError(f"combos must be a sequence of (implication, aggregation, defuzz) "
                        f"triples, got {combos!r}") from None
    if not combos:
        raise ValueError("combos must hold at least one combination")
    for c in combos:
        if (len(c) != 3 or c[0] not in IMPLICATIONS or c[1] not in AGGREGATIONS
                or c[2] not in METHODS):
            raise ValueError(f"combos: {c!r} is not (implication in {IMPLICATIONS}, "
                             f"aggregation in {AGGREGATIONS}, defuzz in {sorted(METHODS)})")
    return combos


class StudyFLC(FuzzyController):
    """The Table C.2 FLC with a different inference combination per block of columns.

    Parameters
    ----------
    combos : sequence of (implication, aggregation, defuzz)
        One per block of ``n_joints`` columns.
    n_joints : int
        Columns per combination.
    resolution : int
        Samples of the sampled output universe (combinations other than
        centroid with max aggregation).
    k_e, k_de, k_u : float
        Scaling factors, as :class:`~lynxlab.fuzzy.flc.FuzzyController`.
    """

    def __init__(self, combos, n_joints: int = 5, resolution: int = 321, k_e=DEFAULT_K_E,
                 k_de=DEFAULT_K_DE, k_u=DEFAULT_K_U):
        self.combos = check_combos(combos)
        self.n_joints = positive_int("n_joints", n_joints)
        resolution = positive_int("resolution", resolution, minimum=3, maximum=100_000)
        systems = {imp: thesis_flc_system(implication=imp, resolution=resolution)
                   for imp in IMPLICATIONS}
        self._ready = False
        super().__init__(systems["min"], k_e=k_e, k_de=k_de, k_u=k_u, fast=False)
        self._ready = True
        self.systems = systems
        self.exact = tuple(c[1] == "max" and c[2] == "centroid" for c in self.combos)
        self._fast = {imp: FastMamdani(s) for imp, s in systems.items()}
        names = [v.term_names for v in self.system.inputs]
        self._ant = [np.array([names[i].index(r.antecedent[i]) for r in self.system.rules])
                     for i in range(2)]
        cols = [np.arange(k * n_joints, (k + 1) * n_joints) for k in range(len(self.combos))]
        self._exact_cols = [(self._fast[c[0]], cols[k]) for k, c in enumerate(self.combos)
                            if self.exact[k]]
        groups = {}
        for k, c in enumerate(self.combos):
            if not self.exact[k]:
                groups.setdefault((c[0], c[1]), []).append(cols[k])
        self._groups = [(systems[imp], agg, np.concatenate(cs))
                        for (imp, agg), cs in groups.items()]
        by_method = {}
        for k, c in enumerate(self.combos):
            if not self.exact[k]:
                by_method.setdefault(c[2], []).append(cols[k])
        # centroid and bisector one by one; mom, som and lom share one pass for the plateau
        self._methods = [(m, np.concatenate(cs)) for m, cs in by_method.items()
                         if m not in _MAX_METHODS]
        plateau = [(m, np.concatenate(cs)) for m, cs in by_method.items() if m in _MAX_METHODS]
        self._plateau = None
        if plateau:
            union = np.concatenate([cs for _, cs in plateau])
            at = np.cumsum([0] + [cs.size for _, cs in plateau])
            self._plateau = (union, {m: np.arange(at[i], at[i + 1])
                                     for i, (m, _) in enumerate(plateau)})

    def reset(self, n: int) -> None:
        """Clear the state; ``n`` must be ``len(combos) * n_joints``.

        Parameters
        ----------
        n : int
            Number of columns of the run.
        """
        super().reset(n)
        if self._ready and self.n != len(self.combos) * self.n_joints:
            raise ValueError(f"StudyFLC runs {len(self.combos)} combinations x "
                             f"{self.n_joints} joints = {len(self.combos) * self.n_joints} "
                             f"columns, reset for n={self.n}")

    def fuzzy_output(self, E, DE):
        """Crisp ``U`` and "some rule fired" per column, each block with its combination.

        Parameters
        ----------
        E, DE : array_like (n,)
            Scaled error and error rate per column (block ``k`` of ``n_joints``
            columns uses ``combos[k]``); clipped to their universes.
        """
        E, DE = np.broadcast_arrays(np.asarray(E, float), np.asarray(DE, float))
        # rule strengths (min AND), the same for every combination: the exact piecewise-
        # linear memberships of FastMamdani instead of the sampled-term path of firing()
        mu = [pl.mu_exact(np.clip(x, pl.lo, pl.hi)[..., None])
              for pl, x in zip(self._fast["min"].ins, (E, DE), strict=True)]
        w = np.minimum(mu[0][..., self._ant[0]], mu[1][..., self._ant[1]])
        U = np.empty(E.shape)
        for engine, cols in self._exact_cols:
            U[cols] = engine.evaluate(E[cols], DE[cols])[0]
        if self._groups:
            u = self.system.universes[0]
            sets = np.zeros(E.shape + u.shape)
            # the unchecked paths: w (exact memberships, min) and the sets are valid
            for system, agg, cols in self._groups:
                sets[cols] = system._output_sets(w[cols], agg)[0][1]
            empty = self.system.no_fire[0]
            for method, cols in self._methods:
                U[cols] = _defuzz_trusted(u, sets[cols], method, empty)
            if self._plateau is not None:
                union, parts = self._plateau
                for m, v in _max_methods_trusted(u, sets[union], empty, parts).items():
                    U[union[parts[m]]] = v
        return U, w.max(-1) > 0
