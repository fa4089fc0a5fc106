"""An exact fast path for Mamdani/Larsen systems with piecewise-linear terms.

When every output term is a triangle or a trapezoid, the aggregated output
set ``max_t min(s_t, mu_t(u))`` (or ``max_t s_t mu_t(u)``) is itself
piecewise linear. Its kinks can only be

* the terms' vertices and the universe bounds (fixed),
* where a clip level ``s_t`` meets a rising or falling edge (min), and
* where the lines of two overlapping terms cross,

so evaluating the aggregate exactly at all those candidate points and
integrating the trapezoids between them (:func:`lynxlab.fuzzy.defuzz.segment_moments`)
gives the centroid of the true set with no universe sampling at all -- to
rounding error. :class:`FastMamdani` wraps a :class:`~lynxlab.fuzzy.inference.MamdaniSystem`
and evaluates it this way, vectorised over leading dimensions, with the same
no-fire policy and input clipping. It is what the thesis FLC runs on in a
simulation; the dense system stays the readable reference.

Paths: a triangular (Ruspini) partition has a closed-form centroid (linear forms over
terms and neighbouring pairs); any other partition is cut once at its corners into fixed
intervals (:class:`_Intervals`: the kinks of all columns at once, also for the bisector);
mean/smallest/largest of maximum are read off the strongest terms' tops; one point of a
Mamdani system sums inclusion-exclusion tables over overlapping terms (:class:`_Overlaps`).
"""

from __future__ import annotations

import functools
import itertools
import math
from bisect import bisect_right as _bisect_right

import numpy as np

from ..checks import broadcast_inputs
from .inference import MamdaniSystem

__all__ = ["FastMamdani", "pl_params", "DEFUZZ_EXACT"]

_SMALLEST = 5e-324  # the smallest positive double: max(x, _SMALLEST) = x for every x > 0


def pl_params(term):
    """``(a, b, c, d)`` of a triangle (``c -> b``, ``d -> c``) or trapezoid."""
    p = term.params
    if term.shape == "trimf":
        return p[0], p[1], p[1], p[2]
    if term.shape == "trapmf":
        return p
    raise ValueError(f"term {term.name!r}: shape {term.shape!r} is not piecewise linear")


class _PL:
    """Vectorised piecewise-linear terms of one variable."""

    def __init__(self, var):
        P = np.array([pl_params(t) for t in var.terms], dtype=float)  # (n, 4)
        self.a, self.b, self.c, self.d = P.T
        self.rise = self.b > self.a
        self.fall = self.d > self.c
        with np.errstate(divide="ignore"):
            self.kr = np.where(self.rise, 1.0 / np.where(self.rise, self.b - self.a, 1.0), 0.0)
            self.kf = np.where(self.fall, 1.0 / np.where(self.fall, self.d - self.c, 1.0), 0.0)
        self.lo, self.hi = var.lo, var.hi

    def mu(self, x):
        """Memberships ``(..., n)`` at ``x`` (``(...,)`` or broadcastable ``(..., n)``).

        Identical expressions to :func:`~lynxlab.fuzzy.membership.trimf` /
        ``trapmf``: ``(x - a)/(b - a)`` on the rise, ``(d - x)/(d - c)`` on the fall.
        """
        r = np.where(self.rise, (x - self.a) * self.kr, np.where(x >= self.a, 1.0, 0.0))
        f = np.where(self.fall, (self.d - x) * self.kf, np.where(x <= self.d, 1.0, 0.0))
        return np.clip(np.minimum(r, f), 0.0, 1.0)

    def mu_exact(self, x):
        r = np.where(self.rise, (x - self.a) / np.where(self.rise, self.b - self.a, 1.0),
                     np.where(x >= self.a, 1.0, 0.0))
        f = np.where(self.fall, (self.d - x) / np.where(self.fall, self.d - self.c, 1.0),
                     np.where(x <= self.d, 1.0, 0.0))
        return np.clip(np.minimum(r, f), 0.0, 1.0)


#: the defuzzifiers :class:`FastMamdani` evaluates exactly (no sampled universe)
DEFUZZ_EXACT = ("centroid", "bisector", "mom", "som", "lom")


def _half_in_piece(sub, u0, du, y0, y1):
    """Where a straight piece from ``(u0, y0)`` to ``(u0 + du, y1)`` has gathered the area
    ``sub``: ``sub = y0 d + slope d^2 / 2`` solved for ``d`` without cancellation."""
    slope = (y1 - y0) / du
    root = math.sqrt(max(y0 * y0 + 2.0 * slope * sub, 0.0))
    return u0 + 2.0 * sub / (y0 + root)


class _Intervals:
    """One output universe cut at every term's corners, for the exact defuzzifiers.

    Between two neighbouring corners (and the universe bounds) every term is one straight
    line -- its rise, its top or its fall -- or zero, and it is the same line for every
    set of strengths. So per interval the set ``max_t min(s_t, line_t)`` (or
    ``max_t s_t line_t``) is the upper envelope of a few known lines cut at known levels:
    its kinks can only be where a line meets a level (a clip point, or a term's line
    meeting another's plateau), where two lines cross (fixed: computed here once) or, for
    Larsen, where two scaled lines cross. Those candidates are computed for all columns at
    once; between two neighbouring candidates the set is one straight piece, integrated as
    a trapezoid. A vertical edge (``a == b`` or ``c == d``) is a corner, so it is an
    interval boundary and each side keeps its own value: no jump is bridged.

    Arrays are per kept interval (one with some term on it) and per slot (the terms on it,
    padded with the index ``n_terms``, whose strength is 0, on a zero line).
    """

    def __init__(self, o):
        n = o.a.size
        X = np.unique(np.clip(np.concatenate([o.a, o.b, o.c, o.d, [o.lo, o.hi]]), o.lo, o.hi))
        x0, x1 = X[:-1], X[1:]
        xm = (0.5 * (x0 + x1))[:, None]
        a, b, c, d = o.a, o.b, o.c, o.d
        act = (xm > a) & (xm < d)
        rise = act & (xm < b)
        fall = act & (xm > c)
        db, dd = np.where(o.rise, b - a, 1.0), np.where(o.fall, d - c, 1.0)

        def line(x):  # the same expressions as _PL.mu_exact on each piece
            x = x[:, None]
            return np.where(rise, (x - a) / db, np.where(fall, (d - x) / dd, act * 1.0))

        Y0, Y1 = line(x0), line(x1)
        keep = act.any(axis=1)
        act, Y0, Y1 = act[keep], Y0[keep], Y1[keep]
        self.x0, self.h = x0[keep], (x1 - x0)[keep]
        m = int(act.sum(axis=1).max()) if act.size else 0
        order = np.argsort(~act, axis=1, kind="stable")[:, :m]
        on = np.take_along_axis(act, order, axis=1)
        self.idx = np.where(on, order, n)
        self.y0 = np.where(on, np.take_along_axis(Y0, order, axis=1), 0.0)
        self.dy = np.where(on, np.take_along_axis(Y1, order, axis=1), 0.0) - self.y0
        self.m, self.n = m, n
        # where two lines cross inside an interval (min implication: fixed)
        i, j = np.triu_indices(m, 1)
        num = self.y0[:, i] - self.y0[:, j]
        den = self.dy[:, j] - self.dy[:, i]
        ok = den != 0.0
        self.cross = np.where(ok, num / np.where(ok, den, 1.0), 0.0)
        self.pairs = (i, j)
        # mom/som/lom from the strengths alone: every term's top meets the universe
        self.tops_inside = bool(np.all(np.maximum(b, o.lo) <= np.minimum(c, o.hi)))
        self.abcd, self.lo, self.hi = (a, b, c, d), float(o.lo), float(o.hi)

    def pieces(self, S, implication_min):
        """``(v, y)`` of shape (N, K, C): sorted candidate points of every kept interval in
        its own coordinate ``v = (u - x0)/h`` in [0, 1], and the set's value there."""
        N = S.shape[0]
        St = np.concatenate([S, np.zeros((N, 1))], axis=1)[:, self.idx]  # (N, K, m)
        y0, dy = self.y0, self.dy
        flat = dy == 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            if implication_min:
                # every line against every level: its own (the clip point) and the others'
                v = (St[:, :, None, :] - y0[:, :, None]) / np.where(flat, 1.0, dy)[:, :, None]
                v = np.where(flat[:, :, None], 0.0, v).reshape(St.shape[:2] + (-1,))
                fixed = np.broadcast_to(self.cross, (N,) + self.cross.shape)
                V = np.concatenate([np.zeros(St.shape[:2] + (1,)),
                                    np.ones(St.shape[:2] + (1,)), fixed, v], axis=-1)
            else:
                i, j = self.pairs
                P0, P1 = St * y0, St * (y0 + dy)
                num = P0[..., i] - P0[..., j]
                den = num - (P1[..., i] - P1[..., j])
                ok = den != 0.0
                v = np.where(ok, num / np.where(ok, den, 1.0), 0.0)
                V = np.concatenate([np.zeros(St.shape[:2] + (1,)),
                                    np.ones(St.shape[:2] + (1,)), v], axis=-1)
        V = np.minimum(np.maximum(V, 0.0), 1.0)
        V.sort(axis=-1)
        Y = None
        for t in range(self.m):
            g = y0[:, t:t + 1] + V * dy[:, t:t + 1]
            g = np.minimum(St[..., t:t + 1], g) if implication_min else St[..., t:t + 1] * g
            Y = g if Y is None else np.maximum(Y, g)
        return V, Y

    def centroid_or_bisector(self, S, implication_min, bisector=False):
        """Centroid (or bisector of area) per row of ``S`` (N, n); NaN where no area."""
        if self.m == 0:
            return np.full(S.shape[0], np.nan)
        V, Y = self.pieces(S, implication_min)
        va, vb, ya, yb = V[..., :-1], V[..., 1:], Y[..., :-1], Y[..., 1:]
        dv = vb - va
        Av = 0.5 * dv * (ya + yb)  # (N, K, C-1): the pieces' areas in v
        h, x0 = self.h[:, None], self.x0[:, None]
        if not bisector:
            Mv = dv / 6.0 * (ya * (2.0 * va + vb) + yb * (va + 2.0 * vb))
            Ak, Mk = Av.sum(-1), Mv.sum(-1)
            A = Ak @ self.h
            M = Ak @ (self.h * self.x0) + Mk @ (self.h * self.h)
            return np.where(A > 0.0, M / np.where(A > 0.0, A, 1.0), np.nan)
        N = S.shape[0]
        area = (h * Av).reshape(N, -1)
        cum = np.cumsum(area, axis=-1)
        A = cum[:, -1]
        half = 0.5 * A
        k = np.argmax(cum >= half[:, None], axis=-1)[:, None]  # the piece holding the half
        before = np.where(k > 0, np.take_along_axis(cum, np.maximum(k - 1, 0), -1), 0.0)
        sub = half - before[:, 0]

        def pick(z):
            return np.take_along_axis(np.broadcast_to(z, Av.shape).reshape(N, -1), k, -1)[:, 0]

        hk = pick(h)
        y0k, y1k, dxk = pick(ya), pick(yb), hk * pick(dv)
        slope = (y1k - y0k) / np.where(dxk > 0.0, dxk, 1.0)
        # sub = y0 d + slope d^2 / 2 solved for d without cancellation
        root = np.sqrt(np.maximum(y0k * y0k + 2.0 * slope * sub, 0.0))
        den = y0k + root
        u = pick(x0) + hk * pick(va) + 2.0 * sub / np.where(den > 0.0, den, 1.0)
        return np.where(A > 0.0, u, np.nan)

    def maximum(self, S, implication_min, method):
        """Mean, smallest or largest of the maximum per row of ``S`` (N, n); NaN if empty.

        The set's maximum is the largest strength ``S*``; it is reached exactly on the tops
        of the terms of strength ``S*`` -- ``[a + S*(b - a), d - S*(d - c)]`` (min) or
        ``[b, c]`` (prod) -- cut to the universe (they meet it: :attr:`tops_inside`). The
        mean of maximum is the mean over their union by length; where the union has no
        length (triangles under Larsen, or a strength of 1 on a triangle) it is the mean of
        its distinct points. A sampled universe gives the nearest samples instead: it
        agrees to about one sample step.
        """
        a, b, c, d = self.abcd
        Smax = S.max(axis=-1, keepdims=True)
        tie = (S == Smax) & (Smax > 0.0)
        if implication_min:
            lo_t, hi_t = a + Smax * (b - a), d - Smax * (d - c)
        else:
            lo_t, hi_t = np.broadcast_to(b, S.shape), np.broadcast_to(c, S.shape)
        lo_t = np.where(tie, np.maximum(lo_t, self.lo), np.nan)
        hi_t = np.where(tie, np.minimum(hi_t, self.hi), np.nan)
        fired = tie.any(axis=-1)
        if method == "som":
            return np.where(fired, np.nanmin(np.where(tie, lo_t, np.inf), axis=-1), np.nan)
        if method == "lom":
            return np.where(fired, np.nanmax(np.where(tie, hi_t, -np.inf), axis=-1), np.nan)
        ends = np.sort(np.concatenate([lo_t, hi_t], axis=-1), axis=-1)  # NaN last
        e0, e1 = ends[:, :-1], ends[:, 1:]
        mid = 0.5 * (e0 + e1)
        inside = ((mid[:, :, None] >= lo_t[:, None, :])
                  & (mid[:, :, None] <= hi_t[:, None, :])).any(axis=-1)
        length = np.where(inside, e1 - e0, 0.0)
        L = length.sum(-1)
        mean_len = np.where(inside, length * mid, 0.0).sum(-1) / np.where(L > 0.0, L, 1.0)
        pts = np.where(tie, lo_t, np.nan)  # a union without length: its distinct points
        p = np.sort(pts, axis=-1)
        new = np.concatenate([np.isfinite(p[:, :1]), p[:, 1:] > p[:, :-1]], axis=-1)
        mean_pts = np.where(new, p, 0.0).sum(-1) / np.maximum(new.sum(-1), 1)
        return np.where(fired, np.where(L > 0.0, mean_len, mean_pts), np.nan)


class _Overlaps:
    """The centroid of ``max_t min(s_t, mu_t)`` by inclusion-exclusion, for one point.

    Pointwise ``max_t f_t = sum over non-empty sets Q of (-1)^(|Q|+1) min_{t in Q} f_t``, and
    ``min_{t in Q} min(s_t, mu_t) = min(c_Q, g_Q)`` with ``c_Q = min_Q s_t`` and the fixed
    function ``g_Q = min_Q mu_t`` -- concave on the terms' common support, cut to the
    universe. By the layer-cake formula ``int min(c, g) du = int_0^c w(y) dy`` with
    ``[l(y), r(y)]`` the set where ``g >= y`` and ``w = r - l``; ``l`` and ``r`` are linear
    between the heights of ``g``'s vertices, so the area ``Phi_A(c)`` and the moment
    ``Phi_M(c) = int_0^c (r^2 - l^2)/2 dy`` are tabulated once per set and read for any
    ``c`` with a bisection and a few operations (exact: trapezoid / Simpson on linear /
    quadratic integrands). Only sets whose terms share some support enter (in 1-D, those
    that overlap pairwise). Min implication only (Larsen's ``min(s_i mu_i, s_j mu_j)`` is
    no function of one level). :attr:`ok` is False when there would be too many sets.
    """

    MAX_SETS = 256

    def __init__(self, o):
        a, d = o.a, o.d
        lo, hi = float(o.lo), float(o.hi)
        n = a.size
        L0, R0 = np.maximum(a, lo), np.minimum(d, hi)
        sets, grow = [], [(t,) for t in range(n) if R0[t] > L0[t]]
        while grow and len(sets) <= self.MAX_SETS:
            sets += grow
            grow = [q + (t,) for q in grow for t in range(q[-1] + 1, n)
                    if min(R0[list(q)].min(), R0[t]) > max(L0[list(q)].max(), L0[t])]
        self.ok = len(sets) <= self.MAX_SETS
        self.by_first = [[] for _ in range(n)]
        self._arrays = ()
        if not self.ok:
            return
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            self._tabulate(sets, o)
        self.by_first = tuple(tuple(sets) for sets in self.by_first)  # shared: read only

        def frozen(v):
            v = np.array(v)
            v.flags.writeable = False
            return v

        # the same tables as arrays, for centroid_rows
        self._arrays = tuple(tuple((tuple(rest), sign, tuple(frozen(v) for v in tab[:7]), tab[7])
                                   for rest, sign, tab in sets) for sets in self.by_first)

    def _tabulate(self, sets, o):
        """The layer-cake tables of every set of overlapping terms (see the class)."""
        a, b, c, d = o.a, o.b, o.c, o.d
        lo, hi = float(o.lo), float(o.hi)
        L0, R0 = np.maximum(a, lo), np.minimum(d, hi)
        pl = _PL.__new__(_PL)
        for q in sets:
            idx = list(q)
            L, R = float(L0[idx].max()), float(R0[idx].min())
            # vertices of g_Q: corners, crossings of any two edges, the ends
            lines = []  # (slope, intercept) of every edge of the set's terms
            for t in idx:
                if b[t] > a[t]:
                    lines.append((1.0 / (b[t] - a[t]), -a[t] / (b[t] - a[t])))
                if d[t] > c[t]:
                    lines.append((-1.0 / (d[t] - c[t]), d[t] / (d[t] - c[t])))
                lines.append((0.0, 1.0))
            pts = [L, R] + [float(v) for t in idx for v in (a[t], b[t], c[t], d[t])]
            for i in range(len(lines)):
                for j in range(i + 1, len(lines)):
                    (k1, m1), (k2, m2) = lines[i], lines[j]
                    if k1 != k2:
                        pts.append((m2 - m1) / (k1 - k2))
            pts = np.array(pts)
            u = np.unique(np.clip(pts[np.isfinite(pts)], L, R))
            pl.a, pl.b, pl.c, pl.d = a[idx], b[idx], c[idx], d[idx]
            pl.rise, pl.fall = b[idx] > a[idx], d[idx] > c[idx]
            g = _PL.mu_exact(pl, u[:, None]).min(axis=1)
            # inside limits at the ends (a vertical edge there is the set's own jump)
            top = int(np.argmax(g))
            G = float(g[top])
            if G <= 0.0:
                continue
            last = int(np.flatnonzero(g == G)[-1])
            ui, gi = u[:top + 1], g[:top + 1]  # rising part: l(y)
            ud, gd = u[last:][::-1], g[last:][::-1]  # falling part, reversed: r(y)
            H = np.unique(np.concatenate([[0.0], g[g > 0.0], [G]]))
            H = H[H <= G]
            lH, rH = np.interp(H, gi, ui), np.interp(H, gd, ud)
            if gi[0] > 0.0:  # a jump at the left end: l = L up to its height
                lH = np.where(H <= gi[0], ui[0], lH)
            if gd[0] > 0.0:
                rH = np.where(H <= gd[0], ud[0], rH)
            wH, qH = rH - lH, 0.5 * (rH * rH - lH * lH)
            dH = np.diff(H)
            lm, rm = 0.5 * (lH[:-1] + lH[1:]), 0.5 * (rH[:-1] + rH[1:])
            qm = 0.5 * (rm * rm - lm * lm)
            cumA = np.concatenate([[0.0], np.cumsum(0.5 * dH * (wH[:-1] + wH[1:]))])
            cumM = np.concatenate([[0.0], np.cumsum(dH / 6.0 * (qH[:-1] + 4.0 * qm + qH[1:]))])
            dl = np.diff(lH) / np.where(dH > 0, dH, 1.0)
            dr = np.diff(rH) / np.where(dH > 0, dH, 1.0)
            sign = 1.0 if len(q) % 2 else -1.0
            table = (tuple(H.tolist()), tuple(lH.tolist()), tuple(rH.tolist()),
                     tuple(dl.tolist()) + (0.0,), tuple(dr.tolist()) + (0.0,),
                     tuple(cumA.tolist()), tuple(cumM.tolist()), G)
            self.by_first[q[0]].append((q[1:], sign, table))

    def centroid(self, S, no_fire):
        """Centroid for one list of strengths ``S`` (plain Python floats)."""
        A, M = self._sums(S, True)
        return M / A if A > 0.0 else no_fire

    def area(self, S):
        """The set's area for one list of strengths ``S`` (plain Python floats): the
        centroid's first sum alone (the exact bisector's total, see centroid_exact)."""
        return self._sums(S, False)[0]

    def _sums(self, S, moment):
        """``(area, moment)`` of the set for strengths ``S`` (the moment 0.0 unless asked)."""
        bis = _bisect_right
        A = M = 0.0
        for t0, sets in enumerate(self.by_first):
            s0 = S[t0]
            if not s0 > 0.0:
                continue
            for rest, sign, (H, lH, rH, dl, dr, cumA, cumM, G) in sets:
                cq = s0
                for t in rest:
                    st = S[t]
                    if st < cq:
                        cq = st
                if not cq > 0.0:
                    continue
                if cq > G:
                    cq = G
                k = bis(H, cq) - 1
                y = cq - H[k]
                l0, r0 = lH[k], rH[k]
                l1, r1 = l0 + y * dl[k], r0 + y * dr[k]
                A += sign * (cumA[k] + 0.5 * y * ((r0 - l0) + (r1 - l1)))
                if moment:
                    lm, rm = l0 + 0.5 * y * dl[k], r0 + 0.5 * y * dr[k]
                    M += sign * (cumM[k] + y / 12.0 * ((r0 * r0 - l0 * l0)
                                                        + 4.0 * (rm * rm - lm * lm)
                                                        + (r1 * r1 - l1 * l1)))
        return A, M

    def centroid_rows(self, S, no_fire):
        """:meth:`centroid` for every row of ``S`` (N, n_terms) at once, bit for bit.

        The same operations in the same order, each over the N rows: the sets are visited
        as in :meth:`centroid` and a set adds exactly 0.0 to the rows where it does not
        fire, so every row's sums are the one-point sums (tests/test_fuzzy_fast.py).
        """
        arrays = self._arrays
        N = S.shape[0]
        A, M = np.zeros(N), np.zeros(N)
        cols = [S[:, t] for t in range(S.shape[1])]
        for t0, sets in enumerate(arrays):
            s0 = cols[t0]
            if not sets or not (s0 > 0.0).any():
                continue
            for rest, sign, (H, lH, rH, dl, dr, cumA, cumM), G in sets:
                cq = s0
                for t in rest:
                    cq = np.minimum(cq, cols[t])
                live = cq > 0.0
                if not live.any():
                    continue
                cq = np.minimum(cq, G)
                k = np.searchsorted(H, cq, side="right") - 1
                y = cq - H[k]
                l0, r0, dlk, drk = lH[k], rH[k], dl[k], dr[k]
                l1, r1 = l0 + y * dlk, r0 + y * drk
                lm, rm = l0 + 0.5 * y * dlk, r0 + 0.5 * y * drk
                a = sign * (cumA[k] + 0.5 * y * ((r0 - l0) + (r1 - l1)))
                m = sign * (cumM[k] + y / 12.0 * ((r0 * r0 - l0 * l0)
                                                  + 4.0 * (rm * rm - lm * lm)
                                                  + (r1 * r1 - l1 * l1)))
                A += np.where(live, a, 0.0)
                M += np.where(live, m, 0.0)
        pos = A > 0.0
        return np.where(pos, M / np.where(pos, A, 1.0), no_fire)


@functools.lru_cache(maxsize=32)
def _overlaps_cached(key):
    """The :class:`_Overlaps` of one output partition, ``key = (a + b + c + d, lo, hi)``
    (corners as one tuple): tabulated once per process and shared, read only, by every
    system with that partition (a tuner builds a system for its run and one for its
    surface at each new overlap; the tables cost ~6 ms)."""
    flat, lo, hi = key
    n = len(flat) // 4
    o = _PL.__new__(_PL)
    o.a, o.b, o.c, o.d = (np.array(flat[i * n:(i + 1) * n]) for i in range(4))
    o.lo, o.hi = lo, hi
    return _Overlaps(o)


class FastMamdani:
    """Exact centroid evaluation of a piecewise-linear :class:`MamdaniSystem`.

    Parameters
    ----------
    system : MamdaniSystem
        Inputs and outputs with triangle/trapezoid terms only; ``defuzz`` any of
        :data:`DEFUZZ_EXACT` (mom/som/lom: every output term's top meets its universe).
    force_generic : bool
        Use the candidate-point algorithm even where the closed form for a
        triangular partition (neighbouring peaks, memberships summing to one)
        applies -- for testing one against the other.

    Examples
    --------
    The thesis FLC with wider triangles (not a Ruspini partition: the exact interval
    path); the dense-universe system agrees to about one of its 2001 samples:

    >>> import numpy as np
    >>> from lynxlab.fuzzy.flc import thesis_flc_system
    >>> system = thesis_flc_system(overlap=1.3)
    >>> e, de = np.array([10.0, -40.0]), np.array([5.0, 20.0])
    >>> (u,) = FastMamdani(system).evaluate(e, de)
    >>> u
    array([11.631109, -9.96364 ])
    >>> bool(np.abs(u - system.evaluate(e, de)[0]).max() < 320 / 2000)
    True
    """

    def __init__(self, system: MamdaniSystem, force_generic: bool = False):
        if not isinstance(system, MamdaniSystem):
            raise ValueError(f"FastMamdani needs a MamdaniSystem, got {type(system).__name__}")
        if system.defuzz not in DEFUZZ_EXACT:
            raise ValueError(f"FastMamdani evaluates defuzz in {DEFUZZ_EXACT}, got "
                             f"{system.defuzz!r}; evaluate the MamdaniSystem itself")
        self.system = system
        self._force_generic = bool(force_generic)
        self.ins = [_PL(v) for v in system.inputs]
        self.outs = [_PL(v) for v in system.outputs]
        self._ant = system._ant
        self._cons = [C.astype(bool) for C in system._cons]
        self._w = system._weights
        self._allw1 = bool(np.all(self._w == 1.0))
        self._method = system.defuzz
        self._prep_outputs()
        if self._method in ("mom", "som", "lom") and not all(e.tops_inside for e in self._env):
            raise ValueError(f"FastMamdani: defuzz={self._method!r} is exact when every output "
                             "term's top [b, c] meets its universe; evaluate the "
                             "MamdaniSystem itself")
        self._prep_small()
        self._prep_cells()
        self._prep_scalar()
        self._prep_kernel2()

    def _prep_cells(self):
        """Cell table for the common case: triangular partitions on every input,
        one rule per cell of the input grid, unit weights. Then at most
        ``2**n_inputs`` rules fire and they are found by index arithmetic."""
        self._cells = None
        sysm = self.system
        rus = [self._is_ruspini(pl) for pl in self.ins]
        if (self._force_generic or any(r is None for r in rus) or not self._allw1
                or (self._ant < 0).any() or len(self.ins) > 3):
            return
        shape = tuple(pl.a.size for pl in self.ins)
        tables = []
        for C in self._cons:
            T = np.full(shape, -1, dtype=int)
            for r, idx in enumerate(self._ant):
                hit = np.flatnonzero(C[r])
                if hit.size:
                    if T[tuple(idx)] >= 0:
                        return  # two rules in one cell: use the general path
                    T[tuple(idx)] = hit[0]
            tables.append(T)
        self._cells = (rus, tables, [np.arange(C.shape[1]) for C in self._cons],
                       sysm.and_op == "min")

    def _strengths_cells(self, xs):
        rus, tables, aranges, use_min = self._cells
        d = len(xs)
        W, idx = None, []
        for i, ((p0, _h), pl, xi) in enumerate(zip(rus, self.ins, xs, strict=True)):
            k = np.minimum(np.searchsorted(pl.b, xi, side="right") - 1, p0.size - 1)
            k = np.maximum(k, 0)
            lo, hi = pl.b[k], pl.b[k + 1]
            # the same expressions as trimf: falling edge of term k, rising edge of k+1
            mu = np.stack(((hi - xi) / (hi - lo), (xi - lo) / (hi - lo)), axis=-1)
            mu = np.minimum(np.maximum(mu, 0.0), 1.0)
            shape = mu.shape[:-1] + tuple(2 if j == i else 1 for j in range(d))
            mu = mu.reshape(shape)
            W = mu if W is None else (np.minimum(W, mu) if use_min else W * mu)
            idx.append(k.reshape(k.shape + (1,) * d) + np.arange(2).reshape(shape[-d:]))
        W = W.reshape(W.shape[:-d] + (-1,))[..., None]  # (..., 2**d, 1)
        out = []
        for T, ar in zip(tables, aranges, strict=True):
            t = T[tuple(idx)].reshape(W.shape[:-1] + (1,))
            out.append((W * (t == ar)).max(axis=-2))
        return out

    def _prep_outputs(self):
        self._ruspini = [self._is_ruspini(o) for o in self.outs]
        self._env = [_Intervals(o) for o in self.outs]

    @staticmethod
    def _is_ruspini(o):
        """Triangles, each reaching exactly the peaks of its neighbours, ends at lo/hi."""
        p = o.b
        tol = 1e-12 * (o.hi - o.lo)

        def same(x, y):
            return bool(np.all(np.abs(np.asarray(x) - np.asarray(y)) <= tol))

        if p.size < 2 or not same(o.b, o.c) or np.any(np.diff(p) <= 0):
            return None
        if not same([p[0], p[-1], o.a[0], o.d[-1]], [o.lo, o.hi, o.lo, o.hi]):
            return None
        if not (same(o.a[1:], p[:-1]) and same(o.d[:-1], p[1:])):
            return None
        return p[:-1].copy(), np.diff(p)

    # ------------------------------------------------------------------
    def _inputs(self, x):
        sysm = self.system
        if len(x) != len(sysm.inputs):
            raise TypeError(f"{sysm.name}: expected {len(sysm.inputs)} inputs, got {len(x)}")

        arrs = broadcast_inputs([v.name for v in sysm.inputs], x)
        out = []
        for v, xi in zip(sysm.inputs, arrs, strict=True):
            if np.isnan(xi).any():
                raise ValueError(f"input {v.name!r} contains NaN")
            out.append(np.clip(xi, v.lo, v.hi) if sysm.clip_inputs else v.check(xi))
        return out

    def term_strengths(self, *x):
        """Per output ``(..., n_terms)`` max firing per consequent term (as the system)."""
        if self._cells is None or self._method != "centroid":  # (else: eval2 / the cells)
            pts = self._points_small(x)
            if pts is not None:
                return self._strengths_small(*pts)
        xs = self._inputs(x)
        if self._cells is not None:
            return self._strengths_cells(xs)
        w = None
        for pl, xi, idx in zip(self.ins, xs, self._ant.T, strict=True):
            mu = pl.mu_exact(xi[..., None])
            if (idx < 0).any():
                mu = np.concatenate([mu, np.ones(mu.shape[:-1] + (1,))], axis=-1)
            m = mu[..., idx]
            if w is None:
                w = m
            elif self.system.and_op == "min":
                w = np.minimum(w, m)
            else:
                w = w * m
        if not self._allw1:
            w = w * self._w
        return [np.where(C, w[..., :, None], 0.0).max(axis=-2) for C in self._cons]

    def _ruspini_weights(self, k):
        """Per-term and per-interval weights of :meth:`_centroid_ruspini` (cached).

        On ``[p_j, p_j+1]`` (width ``h_j``, ``v = (u - p_j)/h_j``) the set is
        ``max(f1, f2)``, ``f1`` the falling term ``j`` (strength ``a``), ``f2`` the rising
        term ``j + 1`` (strength ``b``). Its area is ``area f1 + area f2 - area min(f1, f2)``
        and so is its moment; the first two depend on one strength each, so summed over the
        intervals they are one weight per term times a function of its strength:

        * min (Mamdani): ``area f1 = F(a) = a - a^2/2``, ``int v f1 dv = m1(a) = (1 - (1 - a)^3)/6``
          (``f2`` the mirror image); ``min(f1, f2) = min(c, v, 1 - v)`` with
          ``c = min(a, b, 1/2)``, of area ``G(c) = c - c^2`` and centre ``v = 1/2``;
        * prod (Larsen): ``area f1 = a/2``, ``int v f1 = a/6`` (``f2``: ``b/2``, ``b/3``);
          ``min(f1, f2)`` has area ``q/2`` and moment ``q (1 + r)/6`` with ``q = ab/(a + b)``,
          ``r = a/(a + b)`` (the crossing).

        Returns the weights ``(per term (2, 2, n) [area; moment] x [F or s; m1 or 0],
        per interval (2, n - 1) [area; moment])`` (Larsen: the moment's second pair weight
        is in row 2 of a (3, n - 1) array).
        """
        cache = self.__dict__.setdefault("_rw", {})
        if k in cache:
            return cache[k]
        p0, h = self._ruspini[k]
        z = np.zeros(1)
        hl, hr = np.concatenate([z, h]), np.concatenate([h, z])  # interval left/right of a term
        pl, pr = np.concatenate([z, p0]), np.concatenate([p0, z])
        if self.system.implication == "min":
            term = np.array([hl + hr, hr * pr + hl * pl + hl * hl, hr * hr - hl * hl])
            pair = np.array([h, h * (p0 + 0.5 * h)])
        else:
            term = np.array([0.5 * (hl + hr),
                             0.5 * (hr * pr + hl * pl) + hr * hr / 6.0 + hl * hl / 3.0])
            pair = np.array([0.5 * h, 0.5 * h * p0 + h * h / 6.0, h * h / 6.0])
        cache[k] = (term, pair)
        return cache[k]

    def _centroid_ruspini(self, k, s, axis=-1):
        """Closed-form centroid on a triangular (Ruspini) partition, as linear forms.

        Area and moment of the set are sums of one function of each term's strength and
        one of each neighbouring pair's (:meth:`_ruspini_weights`, where they are derived),
        so the whole centroid is a few array operations and two small matrix products.
        ``axis=0``: ``s`` is term-major ``(terms, m)`` (a batch; sums over a short last
        axis are slow in numpy).
        """
        term, pair = self._ruspini_weights(k)
        if axis != 0:
            lead = s.shape[:-1]
            s = s.reshape(-1, s.shape[-1]).T
        a, b = s[:-1], s[1:]
        if self.system.implication == "min":
            F = s - 0.5 * s * s
            c = np.minimum(np.minimum(a, b), 0.5)
            G = c - c * c
            A = term[0] @ F - pair[0] @ G
            M = term[1] @ F + term[2] @ (s * (s * (s - 3.0) + 3.0) / 6.0) - pair[1] @ G
        else:
            ab = a + b
            r = a / np.maximum(ab, _SMALLEST)  # 0 where a = b = 0
            q = r * b
            A = term[0] @ s - pair[0] @ q
            M = term[1] @ s - pair[1] @ q - pair[2] @ (q * r)
        U = M / np.maximum(A, _SMALLEST)  # M = A = 0 where no rule fired
        if axis != 0:
            U, A = U.reshape(lead), A.reshape(lead)
        nofire = self.system.no_fire[k]
        return U + (A <= 0.0) * nofire if nofire else U

    def _centroid(self, k, s):
        """Crisp value of output ``k`` for term strengths ``s`` (..., n_terms), by the
        system's defuzzifier (the name is historical: centroid or any of
        :data:`DEFUZZ_EXACT`)."""
        if self._method == "centroid" and self._ruspini[k] is not None \
                and not self._force_generic:
            return self._centroid_ruspini(k, s)
        if s.size <= self.SCALAR_MAX * s.shape[-1]:
            return self._centroid_small(k, s)
        if self._method != "centroid":
            return self._generic(k, s, self._method)
        ov = self._overlaps_of(k) if self.system.implication == "min" else None
        if ov is not None:  # Mamdani: the one-point tables, over all rows at once
            S = s.reshape(-1, s.shape[-1])
            return ov.centroid_rows(S, float(self.system.no_fire[k])).reshape(s.shape[:-1])
        return self._centroid_generic(k, s)

    def _overlaps_of(self, k):
        """The :class:`_Overlaps` tables of output ``k`` (made when first used), or None
        when it has too many overlapping sets."""
        ov = self._overlaps[k]
        if ov is None:
            o = self.outs[k]
            key = (tuple(np.concatenate([o.a, o.b, o.c, o.d]).tolist()), float(o.lo),
                   float(o.hi))
            ov = self._overlaps[k] = _overlaps_cached(key)
        return ov if ov.ok else None

    # -- any piecewise-linear partition, a few points: plain Python ---------------------
    def _prep_small(self):
        """Plain-Python tables of the generic path (:meth:`_strengths_small`,
        :meth:`_centroid_small`): per input the terms' ``(a, b, c, d)``, the rules grouped by
        their first input's term, and per output the terms' corners."""
        ins = [list(zip(pl.a.tolist(), pl.b.tolist(), pl.c.tolist(), pl.d.tolist(),
                        strict=True)) for pl in self.ins]
        w = self._w.tolist()
        cons = [[np.flatnonzero(C[r]).tolist() for r in range(C.shape[0])] for C in self._cons]
        # rules by antecedent (-1: the input is not used): the firing ones are found from
        # the few non-zero memberships of each input
        rules = {}
        for r, idx in enumerate(self._ant.tolist()):
            rules.setdefault(tuple(idx), []).append((w[r], [c[r] for c in cons]))
        outs = [(list(zip(o.a.tolist(), o.b.tolist(), o.c.tolist(), o.d.tolist(),
                          strict=True)), float(o.lo), float(o.hi)) for o in self.outs]
        dont_care = [bool((self._ant[:, i] < 0).any()) for i in range(len(self.ins))]
        self._small = (ins, rules, outs, dont_care)
        # what one point's path reads at every sample, looked up once
        self._clips = [(v.lo, v.hi, v.name) for v in self.system.inputs]
        self._nofire = [float(u) for u in self.system.no_fire]
        self._imp_min = self.system.implication == "min"
        # two inputs, one output, every rule using both: the rules as a (term, term) table
        self._rules2 = None
        if len(ins) == 2 and len(outs) == 1 and not any(dont_care):
            self._rules2 = [[None] * len(ins[1]) for _ in ins[0]]
            for (t0, t1), hit in rules.items():
                self._rules2[t0][t1] = [(wr, cons[0]) for wr, cons in hit]
        self._overlaps = [None] * len(self.outs)  # _Overlaps per output, made when first used
        # per input, which terms can be non-zero where: the breakpoints X (every corner and
        # the universe bounds), and per interval between them (and per breakpoint: both its
        # intervals, for a vertical edge there) the terms whose support meets it
        self._cands = []
        for pl, terms in zip(self.ins, ins, strict=True):
            X = np.unique(np.clip(np.concatenate([pl.a, pl.b, pl.c, pl.d, [pl.lo, pl.hi]]),
                                  pl.lo, pl.hi))
            xm = 0.5 * (X[:-1] + X[1:])
            inside = (xm[:, None] > pl.a) & (xm[:, None] < pl.d)
            on = [np.flatnonzero(row).tolist() for row in inside] + [[]]
            at = [sorted(set(on[j]) | set(on[j - 1] if j else [])) for j in range(X.size)]
            # strictly inside interval j every term on it is one line: its rise, its top or
            # its fall; so its membership is one expression there, the one _mu1 picks
            # ((x - a) / (b - a) <= 1 <= (d - x) / (d - c) on a rise, and so on)
            lines = []
            for j, m in enumerate(xm.tolist()):
                tj = [(t, *terms[t]) for t in on[j]]
                lines.append(([(t, a, b - a) for t, a, b, c, d in tj if m < b],
                              [(t, d, d - c) for t, a, b, c, d in tj if m > c],
                              [t for t, a, b, c, d in tj if b <= m <= c]))
            self._cands.append((X.tolist(), on, at, lines))

    @staticmethod
    def _mu1(x, a, b, c, d):
        """One membership, the same expressions as :meth:`_PL.mu_exact`."""
        r = (x - a) / (b - a) if b > a else (1.0 if x >= a else 0.0)
        f = (d - x) / (d - c) if d > c else (1.0 if x <= d else 0.0)
        m = r if r < f else f
        return 0.0 if m < 0.0 else (1.0 if m > 1.0 else m)

    def _points_small(self, x):
        """``(shape, points)`` of a few same-shape float inputs, validated and clipped as
        :meth:`_inputs` does (None: let :meth:`_inputs` handle them)."""
        sysm = self.system
        if (not sysm.clip_inputs or len(x) != len(sysm.inputs)
                or not all(type(xi) is np.ndarray for xi in x)):
            return None
        shape = x[0].shape
        if x[0].size > self.SCALAR_MAX or any(xi.shape != shape or xi.dtype != np.float64
                                               for xi in x):
            return None
        cols = []
        for v, xi in zip(sysm.inputs, x, strict=True):
            col = xi.ravel().tolist()
            lo, hi = v.lo, v.hi
            if any(xv != xv for xv in col):
                raise ValueError(f"input {v.name!r} contains NaN")
            cols.append([lo if xv < lo else (hi if xv > hi else xv) for xv in col])
        return shape, list(zip(*cols, strict=True))

    def _strengths_small(self, shape, points):
        """:meth:`term_strengths` of a few points, one at a time (no array overhead)."""
        outs = self._small[2]
        res = [np.zeros(shape + (len(o[0]),)) for o in outs]
        flat = [r.reshape(-1, r.shape[-1]) for r in res]
        for p, point in enumerate(points):
            for f, Sk in zip(flat, self._point_strengths(point), strict=True):
                f[p] = Sk
        return res

    def _point_strengths(self, point):
        """Per output, the list of term strengths of one clipped point (floats, one per
        input)."""
        ins, rules, outs, dont_care = self._small
        mu1 = self._mu1
        use_min = self.system.and_op == "min"
        nz = []  # per input: (term, membership) of the terms it belongs to
        bis = _bisect_right
        for terms, xv, dc, (X, _, at, lines) in zip(ins, point, dont_care, self._cands,
                                                    strict=True):
            j = bis(X, xv) - 1
            if X[j] == xv:  # on a breakpoint: the terms of both intervals, as _mu1 has them
                m = [(t, mu) for t in at[j] if (mu := mu1(xv, *terms[t])) > 0.0]
            else:
                rise, fall, top = lines[j]
                m = [(t, mu) for t, a, ba in rise if (mu := (xv - a) / ba) > 0.0]
                if fall:
                    m += [(t, mu) for t, d, dc_ in fall if (mu := (d - xv) / dc_) > 0.0]
                if top:
                    m += [(t, 1.0) for t in top]
            if dc:
                m.append((-1, 1.0))
            nz.append(m)
        S = [[0.0] * len(o[0]) for o in outs]
        if self._rules2 is not None:  # two inputs, one output: rules by (term, term) index
            Sk = S[0]
            table = self._rules2
            for t0, v0 in nz[0]:
                row = table[t0]
                for t1, v1 in nz[1]:
                    hit = row[t1]
                    if hit is None:
                        continue
                    w = (v0 if v0 < v1 else v1) if use_min else v0 * v1
                    for wr, ck in hit:
                        wk = w * wr
                        for t in ck:
                            if wk > Sk[t]:
                                Sk[t] = wk
            return S
        if len(nz) == 2:  # two inputs (a PD-type FLC): no tuples of tuples
            fired = [((t0, t1), ((v0 if v0 < v1 else v1) if use_min else v0 * v1))
                     for t0, v0 in nz[0] for t1, v1 in nz[1]]
        else:
            fired = []
            for combo in itertools.product(*nz):
                w = None
                for _, v in combo:
                    w = v if w is None else ((w if w < v else v) if use_min else w * v)
                fired.append((tuple(t for t, _ in combo), w))
        get = rules.get
        for key, w in fired:
            hit = get(key)
            if hit is None:
                continue
            for wr, cons in hit:
                wk = w * wr
                for Sk, ck in zip(S, cons, strict=True):
                    for t in ck:
                        if wk > Sk[t]:
                            Sk[t] = wk
        return S

    def eval_point_fired(self, *x) -> tuple:
        """``(outputs, fired)`` for one point given as real numbers, in plain Python.

        The per-sample path of a controller on any partition and defuzzifier: the same
        memberships, rules and exact defuzzifier as :meth:`evaluate` (its few-points path),
        with no array made. ``fired[k]``: some term of output ``k`` has a strength > 0.

        Parameters
        ----------
        *x : float
            One value per input (clipped to its universe when the system clips; NaN raises
            ValueError).
        """
        sysm = self.system
        if len(x) != len(sysm.inputs):
            raise TypeError(f"{sysm.name}: expected {len(sysm.inputs)} inputs, got {len(x)}")
        if not sysm.clip_inputs:
            outs = self.evaluate(*x)
            S = self.term_strengths(*x)
            return tuple(float(o) for o in outs), tuple(bool(Sk.max() > 0) for Sk in S)
        point = []
        for (lo, hi, name), xv in zip(self._clips, x, strict=True):
            xv = float(xv)
            if xv != xv:
                raise ValueError(f"input {name!r} contains NaN")
            point.append(lo if xv < lo else (hi if xv > hi else xv))
        S = self._point_strengths(point)
        if len(S) == 1:  # one output (a controller)
            return (self._crisp_small(0, S[0]),), (max(S[0]) > 0.0,)
        return (tuple(self._crisp_small(k, Sk) for k, Sk in enumerate(S)),
                tuple(max(Sk) > 0.0 for Sk in S))

    def _crisp_small(self, k, row):
        """The crisp value of output ``k`` for one list of strengths (plain Python)."""
        terms, lo, hi = self._small[2][k]
        nofire = self._nofire[k]
        mn = self._imp_min
        if self._method in ("mom", "som", "lom"):
            return self._maximum_exact(terms, row, lo, hi, mn, self._method, nofire)
        bisector = self._method == "bisector"
        total = None
        if mn:
            ov = self._overlaps_of(k)
            if ov is not None:
                if not bisector:
                    return ov.centroid(row, nofire)
                total = ov.area(row)  # so that the bisector's scan stops at the half
        return self.centroid_exact(terms, row, lo, hi, mn, nofire, bisector, total)

    def _centroid_small(self, k, s):
        """:meth:`_centroid_generic` for a few points: per point, the exact centroid of
        ``max_t min(s_t, mu_t)`` (or ``max_t s_t mu_t``) by :meth:`centroid_exact`."""
        out = [self._crisp_small(k, row) for row in s.reshape(-1, s.shape[-1]).tolist()]
        return np.array(out, dtype=float).reshape(s.shape[:-1])

    @staticmethod
    def centroid_exact(terms, strengths, lo, hi, implication_min=True, no_fire=0.0,
                       bisector=False, total_area=None):
        """Exact centroid of an aggregated piecewise-linear output set, in plain Python.

        Between consecutive breakpoints of the clipped (or scaled) terms -- their corners,
        the clip points ``a + s (b - a)``, ``d - s (d - c)`` and the universe bounds -- every
        term is one straight line, so the aggregate there is the upper envelope of a few
        lines: it is followed from line to line at their crossings, and each straight piece
        adds its trapezoid's area and moment. No sampling; the result is exact to rounding.

        Parameters
        ----------
        terms : sequence of (a, b, c, d)
            Trapezoid corners of each output term (a triangle has ``b == c``).
        strengths : sequence of float
            Firing strength of each term, in [0, 1].
        lo, hi : float
            The output universe (the set is cut to it, as the dense universe is).
        implication_min : bool
            ``min(s, mu)`` (Mamdani) if True, ``s mu`` (Larsen) if False.
        no_fire : float
            The result when the set is empty (no area).
        bisector : bool
            Return the bisector of area instead: the point splitting the area in halves,
            found on the same straight pieces (each a trapezoid: a quadratic to solve).
        total_area : float, optional
            The set's area, when it is known otherwise (the layer-cake tables of
            :class:`_Overlaps`): the bisector is then found as the pieces are summed, left
            to right, and the rest of them is not computed. Equal to the full scan to
            rounding (the half is half of this area instead of the pieces' sum).
        """
        pieces = [] if bisector else None
        half = (0.5 * total_area if bisector and total_area is not None and total_area > 0.0
                else None)
        live, xs = [], [lo, hi]
        for (a, b, c, d), st in zip(terms, strengths, strict=True):
            if st > 0.0 and d >= lo and a <= hi:
                live.append((a, b, c, d, st))
                xs += (a, b, c, d)
                if implication_min:
                    xs += (a + st * (b - a), d - st * (d - c))
        if not live:
            return no_fire
        xs = sorted({lo if x < lo else (hi if x > hi else x) for x in xs})
        A = M = 0.0
        for x0, x1 in zip(xs[:-1], xs[1:], strict=True):
            xm = 0.5 * (x0 + x1)
            lines = []  # (value at x0, value at x1) of each term on (x0, x1)
            for a, b, c, d, st in live:
                if xm <= a or xm >= d:
                    continue
                if xm < b:
                    y0, y1 = (x0 - a) / (b - a), (x1 - a) / (b - a)
                elif xm > c:
                    y0, y1 = (d - x0) / (d - c), (d - x1) / (d - c)
                else:
                    lines.append((st, st))
                    continue
                if not implication_min:
                    lines.append((st * y0, st * y1))
                elif y0 + y1 >= 2.0 * st:  # the clip points are breakpoints: clipped on all
                    lines.append((st, st))
                else:
                    lines.append((y0, y1))
            if not lines:
                continue
            du = x1 - x0
            if len(lines) == 1:
                y0, y1 = lines[0]
                area = 0.5 * du * (y0 + y1)
                before, A = A, A + area
                if bisector:  # the bisector needs the pieces, not the moment
                    if half is not None and A >= half and area > 0.0:
                        return _half_in_piece(half - before, x0, du, y0, y1)
                    pieces.append((area, x0, du, y0, y1))
                else:
                    M += du / 6.0 * (y0 * (2.0 * x0 + x1) + y1 * (x0 + 2.0 * x1))
                continue
            # upper envelope of the lines on (x0, x1), in the fraction f of the interval:
            # start on the highest line at x0 (the one ending higher on a tie), and move to
            # the line crossing it first from below, until none does
            cur = max(lines)
            f, yf = 0.0, cur[0]
            while True:
                best, g_best = None, 1.0
                c0, c1 = cur
                for ln in lines:
                    if ln[1] > c1:  # ends above the current line: crosses it in [f, 1)
                        d0 = c0 - ln[0]
                        g = d0 / (d0 - c1 + ln[1])
                        if g < g_best or (g == g_best and best is not None and ln[1] > best[1]):
                            best, g_best = ln, g
                g = g_best if g_best > f else f
                yg = c0 + (c1 - c0) * g
                u0, u1 = x0 + f * du, x0 + g * du
                h = u1 - u0
                area = 0.5 * h * (yf + yg)
                before, A = A, A + area
                if bisector:
                    if half is not None and A >= half and area > 0.0:
                        return _half_in_piece(half - before, u0, h, yf, yg)
                    pieces.append((area, u0, h, yf, yg))
                else:
                    M += h / 6.0 * (yf * (2.0 * u0 + u1) + yg * (u0 + 2.0 * u1))
                if best is None:
                    break
                cur, f, yf = best, g, yg
        if not A > 0.0:
            return no_fire
        if not bisector:
            return M / A
        half, before = 0.5 * A, 0.0
        for area, u0, du, y0, y1 in pieces:  # each piece's area as it was summed into A
            if before + area >= half and area > 0.0:
                return _half_in_piece(half - before, u0, du, y0, y1)
            before += area
        return pieces[-1][1] + pieces[-1][2]  # rounding left the half past the last piece

    @staticmethod
    def _maximum_exact(terms, strengths, lo, hi, implication_min, method, no_fire):
        """:meth:`_Intervals.maximum` for one point, in plain Python (mom, som or lom)."""
        top = max(strengths)
        if not top > 0.0:
            return no_fire
        spans = []
        for (a, b, c, d), st in zip(terms, strengths, strict=True):
            if st == top:
                l, r = (a + top * (b - a), d - top * (d - c)) if implication_min else (b, c)
                spans.append((l if l > lo else lo, r if r < hi else hi))
        if method == "som":
            return min(sp[0] for sp in spans)
        if method == "lom":
            return max(sp[1] for sp in spans)
        spans.sort()
        L = M = 0.0
        cur_l, cur_r = spans[0]
        for l, r in spans[1:] + [(math.inf, math.inf)]:  # merge the overlapping tops
            if l <= cur_r:
                cur_r = r if r > cur_r else cur_r
                continue
            L += cur_r - cur_l
            M += (cur_r - cur_l) * 0.5 * (cur_l + cur_r)
            cur_l, cur_r = l, r
        if L > 0.0:
            return M / L
        pts = sorted({sp[0] for sp in spans})
        return sum(pts) / len(pts)

    def _centroid_generic(self, k, s):
        """The exact centroid of output ``k`` for strengths ``s`` (..., n_terms), any
        piecewise-linear partition, vectorised over the leading axes (:class:`_Intervals`)."""
        return self._generic(k, s, "centroid")

    def _generic(self, k, s, method):
        """The crisp output of output ``k`` by ``method`` (a :data:`DEFUZZ_EXACT` name) for
        strengths ``s`` (..., n_terms), vectorised over the leading axes."""
        env = self._env[k]
        lead = s.shape[:-1]
        S = s.reshape(-1, s.shape[-1])
        mn = self.system.implication == "min"
        nofire = self.system.no_fire[k]
        if method in ("mom", "som", "lom"):
            out = env.maximum(S, mn, method)
        else:
            out = env.centroid_or_bisector(S, mn, method == "bisector")
        out = np.where(np.isnan(out), nofire, out)
        return out.reshape(lead)

    def evaluate(self, *x) -> tuple:
        """Crisp outputs, one array per output (exact centroid; no-fire -> system.no_fire).

        Small inputs (up to :attr:`SCALAR_MAX` points, e.g. one simulation step
        of the arm) go through a plain-Python loop of the same formulas, which
        is faster than numpy's per-call overhead at that size.
        """
        if self._k2 is not None and len(x) == 2:
            a0, a1 = x
            if isinstance(a0, float | int) and isinstance(a1, float | int):
                return (np.float64(self.eval2(a0, a1)),)
        if self._scalar is not None:
            arrs = [np.asarray(xi, dtype=float) for xi in x]
            if len(arrs) == len(self.ins) and all(a.size <= self.SCALAR_MAX for a in arrs):
                arrs = np.broadcast_arrays(*arrs)
                if arrs[0].size <= self.SCALAR_MAX:
                    if self._k2 is not None:
                        shape = arrs[0].shape
                        out = [self.eval2(p, q) for p, q in
                               zip(arrs[0].ravel().tolist(), arrs[1].ravel().tolist(),
                                   strict=True)]
                        return (np.array(out, dtype=float).reshape(shape),)
                    return self._evaluate_scalar(arrs)
        return tuple(self._centroid(k, s) for k, s in enumerate(self.term_strengths(*x)))

    #: largest number of points evaluated by the plain-Python loop
    SCALAR_MAX = 8

    def _prep_scalar(self):
        self._scalar = None
        if (self._method != "centroid" or self._cells is None
                or any(r is None for r in self._ruspini)):
            return
        rus, tables, _, use_min = self._cells
        ins = [(pl.b.tolist(), float(pl.lo), float(pl.hi), v.name)
               for pl, v in zip(self.ins, self.system.inputs, strict=True)]
        outs = [(r[0].tolist(), r[1].tolist(), self.system.no_fire[k])
                for k, r in enumerate(self._ruspini)]
        corners = list(itertools.product((0, 1), repeat=len(ins)))
        self._scalar = (ins, outs, [T.tolist() for T in tables], corners, use_min,
                        self.system.implication == "min", self.system.clip_inputs)

    def _prep_kernel2(self):
        """Straight-line kernel for two inputs and one output (the thesis FLC's shape)."""
        self._k2 = None
        if self._scalar is None or len(self.ins) != 2 or len(self.outs) != 1:
            return
        ins, outs, tables, _, use_min, imp_min, clip = self._scalar
        (p1, lo1, hi1, n1), (p2, lo2, hi2, n2) = ins
        p0, h, nofire = outs[0]
        T = tables[0]
        self._k2 = (tuple(p1), lo1, hi1, n1, tuple(p2), lo2, hi2, n2, tuple(p0), tuple(h),
                    nofire, tuple(tuple(r) for r in T), use_min, imp_min, clip, len(p0))
        # the same table for eval2_columns: cell -> term, an empty cell -> a spare row
        nt = len(p0) + 1
        Tf = np.array(T, dtype=np.intp).ravel()
        self._k2_cols = (np.array(p1), np.array(p2), np.where(Tf < 0, nt, Tf), nt)

    def eval2_columns(self, e, de):
        """``(output, some rule fired)`` for many points at once, 1-D arrays (m,).

        The vector form of :meth:`eval2_fired` (same cell table, memberships and closed
        -form centroid, :meth:`_centroid_ruspini`), laid out term-major ``(terms, m)`` so
        that every operation runs over the m points: the FLC of a batch of runs costs a
        few dozen array operations per sample whatever the batch size.

        Parameters
        ----------
        e, de : ndarray (m,)
            The two inputs (clipped to their universes; NaN raises ValueError).
        """
        (p1, lo1, hi1, n1, p2, lo2, hi2, n2, _, _, _, _, use_min, _, clip, _) = self._k2
        P1, P2, Tf, nt = self._k2_cols
        e = np.asarray(e, dtype=float)
        de = np.asarray(de, dtype=float)
        if np.isnan(e).any():
            raise ValueError(f"input {n1!r} contains NaN")
        if np.isnan(de).any():
            raise ValueError(f"input {n2!r} contains NaN")
        if clip:
            e = np.minimum(np.maximum(e, lo1), hi1)
            de = np.minimum(np.maximum(de, lo2), hi2)
        elif (e < lo1).any() or (e > hi1).any() or (de < lo2).any() or (de > hi2).any():
            raise ValueError("input outside its universe")
        m = e.size
        mus, cell = [], None
        for P, x in ((P1, e), (P2, de)):
            i = np.minimum(np.maximum(np.searchsorted(P, x, side="right") - 1, 0), P.size - 2)
            a, b = P[i], P[i + 1]
            mus.append((np.minimum(np.maximum((b - x) / (b - a), 0.0), 1.0),
                        np.minimum(np.maximum((x - a) / (b - a), 0.0), 1.0)))
            cell = i if cell is None else cell * P.size + i
        (ea, eb), (da, db) = mus
        comb = np.minimum if use_min else np.multiply
        S = np.zeros((nt + 1) * m)  # (terms + spare, m), flat
        col = np.arange(m)
        n2c = P2.size
        for off, w in ((0, comb(ea, da)), (1, comb(ea, db)), (n2c, comb(eb, da)),
                       (n2c + 1, comb(eb, db))):
            idx = Tf[cell + off] * m + col
            S[idx] = np.maximum(S[idx], w)
        S = S.reshape(nt + 1, m)[:nt]
        U = self._centroid_ruspini(0, S, axis=0)
        fired = U != self.system.no_fire[0]
        if fired.all():
            return U, fired
        # fired is "area > 0" (as eval2_fired); a centroid can equal the no-fire value
        return U, S.max(axis=0) > 0.0

    def eval2(self, e, de) -> float:
        """Exact output for one point of a two-input, one-output system, as a float.

        The same formulas as :meth:`evaluate` in plain Python, with no array
        overhead: the per-sample path of the FLC. Raises ValueError on NaN.
        """
        return self.eval2_fired(e, de)[0]

    def eval2_fired(self, e, de) -> tuple:
        """``(output, some rule fired)`` for one point (see :meth:`eval2`)."""
        (p1, lo1, hi1, n1, p2, lo2, hi2, n2, p0, h, nofire, T, use_min, imp_min, clip,
         nint) = self._k2
        bis = _bisect_right
        try:
            e, de = float(e), float(de)
        except (TypeError, ValueError):
            raise TypeError(f"inputs {n1!r}, {n2!r} must be real numbers, got {e!r}, {de!r}") \
                from None
        if e != e:
            raise ValueError(f"input {n1!r} contains NaN")
        if de != de:
            raise ValueError(f"input {n2!r} contains NaN")
        if clip:
            e = lo1 if e < lo1 else (hi1 if e > hi1 else e)
            de = lo2 if de < lo2 else (hi2 if de > hi2 else de)
        elif e < lo1 or e > hi1 or de < lo2 or de > hi2:
            raise ValueError("input outside its universe")
        i = bis(p1, e) - 1
        i = 0 if i < 0 else (len(p1) - 2 if i > len(p1) - 2 else i)
        j = bis(p2, de) - 1
        j = 0 if j < 0 else (len(p2) - 2 if j > len(p2) - 2 else j)
        a, b = p1[i], p1[i + 1]
        ea, eb = (b - e) / (b - a), (e - a) / (b - a)
        a, b = p2[j], p2[j + 1]
        da, db = (b - de) / (b - a), (de - a) / (b - a)
        ea = 0.0 if ea < 0.0 else (1.0 if ea > 1.0 else ea)
        eb = 0.0 if eb < 0.0 else (1.0 if eb > 1.0 else eb)
        da = 0.0 if da < 0.0 else (1.0 if da > 1.0 else da)
        db = 0.0 if db < 0.0 else (1.0 if db > 1.0 else db)
        s = {}
        r0, r1 = T[i], T[i + 1]
        for t, w in ((r0[j], (ea if ea < da else da) if use_min else ea * da),
                     (r0[j + 1], (ea if ea < db else db) if use_min else ea * db),
                     (r1[j], (eb if eb < da else da) if use_min else eb * da),
                     (r1[j + 1], (eb if eb < db else db) if use_min else eb * db)):
            if t >= 0 and w > 0.0 and w > s.get(t, 0.0):
                s[t] = w
        if not s:
            return nofire, False
        A = M = 0.0
        for k in set(s) | {t - 1 for t in s}:
            if k < 0 or k >= nint:
                continue
            a = s.get(k, 0.0)
            b = s.get(k + 1, 0.0)
            if imp_min:
                m = a if a < b else b
                m = m if m < 0.5 else 0.5
                vs = a if m == a else (1.0 - b if m == b else 0.5)
                q = 1.0 - a
                q = vs if vs < q else q
                vs2, q2 = vs * vs, q * q
                I = a * q + (vs - q) - 0.5 * (vs2 - q2)
                J = 0.5 * a * q2 + 0.5 * (vs2 - q2) - (vs2 * vs - q2 * q) / 3.0
                r = vs if vs > b else b
                r2 = r * r
                I += 0.5 * (r2 - vs2) + b * (1.0 - r)
                J += (r2 * r - vs2 * vs) / 3.0 + 0.5 * b * (1.0 - r2)
            else:
                vs = a / (a + b)
                vs2 = vs * vs
                I = a * (vs - 0.5 * vs2) + 0.5 * b * (1.0 - vs2)
                J = a * (0.5 * vs2 - vs2 * vs / 3.0) + b * (1.0 - vs2 * vs) / 3.0
            hk = h[k]
            A += hk * I
            M += hk * (p0[k] * I + hk * J)
        return (M / A, True) if A > 0.0 else (nofire, False)

    def _evaluate_scalar(self, arrs):
        import bisect

        ins, outs, tables, corners, use_min, imp_min, clip = self._scalar
        shape = arrs[0].shape
        cols = [a.ravel().tolist() for a in arrs]
        res = [[] for _ in outs]
        for point in zip(*cols, strict=True):
            ks, mus = [], []
            for (p, lo, hi, name), xv in zip(ins, point, strict=True):
                if xv != xv:
                    raise ValueError(f"input {name!r} contains NaN")
                if clip:
                    xv = lo if xv < lo else (hi if xv > hi else xv)
                elif xv < lo or xv > hi:
                    raise ValueError(f"input {name!r} outside its universe [{lo}, {hi}]")
                k = bisect.bisect_right(p, xv) - 1
                k = 0 if k < 0 else (len(p) - 2 if k > len(p) - 2 else k)
                a, b = p[k], p[k + 1]
                m0, m1 = (b - xv) / (b - a), (xv - a) / (b - a)
                mus.append((min(max(m0, 0.0), 1.0), min(max(m1, 0.0), 1.0)))
                ks.append(k)
            for o, ((p0, h, nofire), T) in enumerate(zip(outs, tables, strict=True)):
                s = [0.0] * (len(p0) + 1)
                for c in corners:
                    w = 1.0
                    for mu, ci in zip(mus, c, strict=True):
                        w = min(w, mu[ci]) if use_min else w * mu[ci]
                    t = T
                    for k, ci in zip(ks, c, strict=True):
                        t = t[k + ci]
                    if t >= 0 and w > s[t]:
                        s[t] = w
                A = M = 0.0
                for j in range(len(p0)):
                    a, b = s[j], s[j + 1]
                    if a == 0.0 and b == 0.0:
                        continue
                    if imp_min:
                        m = min(a, b, 0.5)
                        vs = a if m == a else (1.0 - b if m == b else 0.5)
                        q = min(vs, 1.0 - a)
                        vs2, q2 = vs * vs, q * q
                        I1 = a * q + (vs - q) - 0.5 * (vs2 - q2)
                        J1 = 0.5 * a * q2 + 0.5 * (vs2 - q2) - (vs2 * vs - q2 * q) / 3.0
                        r = max(vs, b)
                        r2 = r * r
                        I2 = 0.5 * (r2 - vs2) + b * (1.0 - r)
                        J2 = (r2 * r - vs2 * vs) / 3.0 + 0.5 * b * (1.0 - r2)
                    else:
                        vs = a / (a + b)
                        vs2 = vs * vs
                        I1 = a * (vs - 0.5 * vs2)
                        J1 = a * (0.5 * vs2 - vs2 * vs / 3.0)
                        I2 = 0.5 * b * (1.0 - vs2)
                        J2 = b * (1.0 - vs2 * vs) / 3.0
                    hj = h[j]
                    A += hj * (I1 + I2)
                    M += hj * (p0[j] * (I1 + I2) + hj * (J1 + J2))
                res[o].append(M / A if A > 0.0 else nofire)
        return tuple(np.array(r, dtype=float).reshape(shape) for r in res)

    __call__ = evaluate
