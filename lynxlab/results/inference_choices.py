"""Sec. 7.8's study: every inference combination on the arm, and the digits that can be printed.

:func:`inference_study` runs the twenty (implication, aggregation, defuzzifier)
combinations of :class:`lynxlab.fuzzy.inference_study.StudyFLC` through the Chapter 6 move
and reports the Table 6.4 figures of each. It evaluates eighteen of its twenty
combinations on a sampled output universe, and their Table 6.4 figures move with its
resolution (the kinks and plateau edges of the aggregated set fall between samples; a
joint that stops at the edge of a dead band stops elsewhere). This module runs the study at
a resolution and at the doubled one (half the spacing) and prints each figure only to the
significant digits on which the two agree (:func:`surviving_digits`); where not even the
first digit agrees, both values are shown as a range.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .. import thesis
from ..checks import frozen_mapping, positive_int, readonly
from ..fuzzy.inference_study import COMBINATIONS, REFERENCE, StudyFLC, check_combos
from ..fuzzy.rule_search import result_columns
from ..ijc import ijc_metrics, run_ijc
from ..motor import LYNX6_MOTORS
from .case_study import CaseStudy, case_study_table, metrics_row

__all__ = ["InferenceStudy", "inference_study", "surviving_digits", "format_surviving",
           "ResolutionCheck", "resolution_check"]


@dataclass(frozen=True)
class InferenceStudy:
    """Result of :func:`inference_study`.

    Parameters
    ----------
    combos : tuple
        ``(implication, aggregation, defuzz)`` per row.
    exact : tuple of bool
        Evaluated exactly (FastMamdani) or on the sampled universe.
    figures : np.ndarray (n_combos, n_joints, 3)
        Overshoot %, rise time s, SSE deg per joint (:func:`lynxlab.results.metrics_row`).
    no_fire_u, beside_u : np.ndarray (n_combos,)
        Voltage (V) at the no-fire point (the peaks of ``e`` PB and ``de`` PS,
        ``(E, DE) = (160, 100/3)``; that cell of Table C.2 is empty) and just
        beside it (``DE`` smaller by ``1e-3``, where the rule (PB, ZE) -> PB
        fires with a strength of about ``3e-5``).
    no_fire_samples : np.ndarray (n_combos,)
        Samples x joints of the run in which no rule fired.
    peak_u : np.ndarray (n_combos, n_joints)
        Largest ``|u|`` of each joint, V.
    runs : mapping
        combo -> the RunResult of its columns.
    resolution : int
        Sampled-universe resolution.
    """

    combos: tuple
    exact: tuple
    figures: np.ndarray
    no_fire_u: np.ndarray
    beside_u: np.ndarray
    no_fire_samples: np.ndarray
    peak_u: np.ndarray
    runs: MappingProxyType
    resolution: int

    def rows(self) -> list:
        """One row per combination: the combo, exact?, mean and worst figures over the joints,
        no-fire u, u beside it, no-fire samples."""
        return list(self._rows)

    @functools.cached_property
    def _rows(self) -> tuple:
        # computed once: ResolutionCheck asks for them once per printed figure (the page's
        # tables asked ~1800 times, a quarter of the notebook's time)
        out = []
        for k, c in enumerate(self.combos):
            f = self.figures[k]
            out.append((*c, "exact" if self.exact[k] else f"sampled ({self.resolution})",
                        float(np.nanmean(f[:, 0])), float(np.nanmax(f[:, 0])),
                        float(np.nanmean(f[:, 1])), float(np.nanmean(f[:, 2])),
                        float(self.no_fire_u[k]), float(self.beside_u[k]),
                        int(self.no_fire_samples[k])))
        return tuple(out)

    def table_6_4(self, combo=REFERENCE):
        """Our figures for one combination beside Table 6.4 (``results.case_study_table``).

        Parameters
        ----------
        combo : (implication, aggregation, defuzz)
            Default the thesis's (min, max, centroid).
        """
        combo = check_combos([combo])[0]
        if combo not in self.runs:
            raise ValueError(f"combo {combo!r} was not run; the runs are {list(self.runs)}")
        res = self.runs[combo]
        return case_study_table(CaseStudy({"FLC": res}, {"FLC": ijc_metrics(res)}), "FLC")


def _int_readonly(a):
    a = np.array(a, dtype=int)
    a.flags.writeable = False
    return a


def inference_study(combos=COMBINATIONS, *, resolution: int = 321, t_end: float = 3.0,
                    dt: float = 1e-3) -> InferenceStudy:
    """The Chapter 6 move with every inference combination (module docstring).

    Parameters
    ----------
    combos : sequence of (implication, aggregation, defuzz)
        Default all twenty (:data:`COMBINATIONS`).
    resolution : int
        Points of the sampled output universe.
    t_end, dt : float
        Record length and sample time, s.
    """
    c = StudyFLC(combos, n_joints=len(thesis.DESIRED_DEG), resolution=resolution)
    combos, nj = c.combos, c.n_joints
    res = run_ijc(c, target_deg=np.tile(thesis.DESIRED_DEG, len(combos)),
                  motors=list(LYNX6_MOTORS) * len(combos), t_end=t_end, dt=dt)
    runs, figs = {}, []
    for k, combo in enumerate(combos):
        r = result_columns(res, slice(k * nj, (k + 1) * nj))
        runs[combo] = r
        figs.append([metrics_row(m) for m in ijc_metrics(r)])
    fired = res.extra["fired"].reshape(res.t.size, len(combos), nj)
    # the no-fire point and a point just beside it, for every combination at once
    e_var, de_var = c.system.inputs
    E = np.full(len(combos) * nj, e_var.terms[-1].params[1])        # PB peak
    DE = np.full(E.shape, de_var.terms[4].params[1])                # PS peak
    U0 = c.fuzzy_output(E, DE)[0][::nj]
    U1 = c.fuzzy_output(E, DE - 1e-3)[0][::nj]
    k_u = float(np.asarray(c.k_u).reshape(-1)[0])
    return InferenceStudy(
        combos, c.exact, readonly(figs), readonly(k_u * U0), readonly(k_u * U1),
        _int_readonly((fired == 0).sum(axis=(0, 2))),
        readonly(np.abs(res.u).max(0).reshape(len(combos), nj)), frozen_mapping(runs),
        c.systems["min"].resolution)


def surviving_digits(a: float, b: float, nmax: int = 3) -> int:
    """Significant digits (0..nmax) that ``a`` and ``b`` print alike.

    The largest ``n`` for which both, rounded to the same ``n`` significant digits (counted
    from the leading digit of the larger), are the same number.

    Parameters
    ----------
    a, b : float
        The same figure at two resolutions (``b`` the finer).
    nmax : int
        Most digits to keep.

    Examples
    --------
    >>> surviving_digits(0.0204, 0.0288), surviving_digits(5.0128, 5.0252)
    (0, 2)
    """
    nmax = positive_int("nmax", nmax)
    a, b = float(a), float(b)
    if math.isnan(a) and math.isnan(b):
        return nmax
    if not (math.isfinite(a) and math.isfinite(b)):
        return 0
    if a == b:
        return nmax
    top = math.floor(math.log10(max(abs(a), abs(b))))
    for n in range(nmax, 0, -1):
        q = 10.0 ** (top - n + 1)
        if round(a / q) == round(b / q):
            return n
    return 0


def format_surviving(a: float, b: float, nmax: int = 3) -> str:
    """``b`` to the digits that survive (:func:`surviving_digits`); ``"a–b"`` if none does.

    Parameters
    ----------
    a, b : float
        The figure at the coarse and at the doubled resolution.
    nmax : int
        Most significant digits.

    Examples
    --------
    >>> format_surviving(5.0128, 5.0252), format_surviving(0.0204, 0.0288)
    ('5.0', '0.020–0.029')
    >>> format_surviving(27.68, 26.40), format_surviving(3.1e-6, 3.1e-6)
    ('≈30', '3.10e-06')
    """
    n = surviving_digits(a, b, nmax)
    if math.isnan(float(b)):
        return "nan"
    if n == 0:
        lo, hi = sorted((float(a), float(b)))
        return f"{lo:#.2g}".rstrip(".") + "–" + f"{hi:#.2g}".rstrip(".")
    if float(b) == 0.0:
        return "0"
    top = math.floor(math.log10(max(abs(float(a)), abs(float(b)))))  # as surviving_digits
    if top < -3:  # a tiny figure: in powers of ten
        q = 10.0 ** (top - n + 1)
        return f"{round(float(b) / q) * q:.{n - 1}e}"
    places = n - 1 - top
    if places < 0:  # rounded to tens, hundreds, ...: say so
        return f"≈{round(float(b), places):.0f}"
    return f"{round(float(b), places):.{places}f}"


@dataclass(frozen=True)
class ResolutionCheck:
    """The study at two resolutions (:func:`resolution_check`).

    Parameters
    ----------
    coarse, fine : InferenceStudy
        At ``resolution`` and at ``2 resolution - 1`` points (half the spacing); the fine
        study runs only the sampled combinations, the exact ones are taken from ``coarse``.
    """

    coarse: InferenceStudy
    fine: InferenceStudy

    def value(self, combo, k: int) -> tuple:
        """``(coarse, fine)`` of column ``k`` of :meth:`InferenceStudy.rows` for ``combo``.

        Parameters
        ----------
        combo : tuple
            ``(implication, aggregation, defuzz)``.
        k : int
            Column of the rows (4..10: the figures, the no-fire voltages).
        """
        rc = self.coarse.rows()[self.coarse.combos.index(tuple(combo))]
        if tuple(combo) not in self.fine.combos:
            return rc[k], rc[k]
        return rc[k], self.fine.rows()[self.fine.combos.index(tuple(combo))][k]

    def rows(self, columns=(4, 5, 6, 7)) -> list:
        """Per combination: its name, how it is evaluated, and the columns as strings.

        Parameters
        ----------
        columns : sequence of int
            Columns of :meth:`InferenceStudy.rows` to print (default the four figures).
        """
        out = []
        for k, c in enumerate(self.coarse.combos):
            how = ("exact" if self.coarse.exact[k] else
                   f"sampled ({self.coarse.resolution} vs {self.fine.resolution})")
            out.append((" / ".join(c), how,
                        *(format_surviving(*self.value(c, j)) for j in columns)))
        return out


def resolution_check(combos=COMBINATIONS, *, resolution: int = 321,
                     t_end: float = 3.0) -> ResolutionCheck:
    """:func:`inference_study` at a resolution and doubled.

    Parameters
    ----------
    combos : sequence of (implication, aggregation, defuzz)
        Default all twenty.
    resolution : int
        Points of the coarse sampled universe; the fine one has ``2 resolution - 1``.
    t_end : float
        Record length, s.
    """
    resolution = positive_int("resolution", resolution, minimum=3, maximum=50_000)
    coarse = inference_study(combos, resolution=resolution, t_end=t_end)
    sampled = [c for c, ex in zip(coarse.combos, coarse.exact, strict=True) if not ex]
    fine = inference_study(sampled or coarse.combos[:1], resolution=2 * resolution - 1,
                           t_end=t_end)
    return ResolutionCheck(coarse, fine)
