"""An exact fast path of the fuzzy supervisor: :class:`SupervisorTable`.

The supervisor's outputs are smooth functions of the two normalised inputs; the table
samples them on a grid once and interpolates, so a 1 kHz run does not call the Mamdani
system every sample. The tests hold it to the direct evaluation of
:class:`lynxlab.supervisory.FuzzySupervisor`.
"""

from __future__ import annotations

import functools

import numpy as np

from ..checks import positive_int
from ..errors import SupervisorError
from .supervisor import FuzzySupervisor, _float_input

#: the grid's term strengths and output columns of recent tables, keyed by everything
#: they depend on (the sigmoid-slope slider builds a table per slope: only K'p and K'd
#: change, the grid's rule strengths and K'i do not)
_PARTS: dict = {}
_PARTS_SIZE = 32


def _part(key, make):
    value = _PARTS.get(key)
    if value is None:
        value = make()
        while len(_PARTS) >= _PARTS_SIZE:
            _PARTS.pop(next(iter(_PARTS)))  # the oldest
        _PARTS[key] = value
    return value


def _defuzz_rows(system, i, rows):
    """Crisp output ``i`` of ``system`` for rows of term strengths, each distinct row once.

    What :meth:`lynxlab.fuzzy.inference.MamdaniSystem.evaluate` does after the term
    strengths (implication, max, defuzzification on the sampled universe), by the same
    code: the same numbers.
    """
    u = system.universes[i]
    T = np.stack([t(u) for t in system.outputs[i].terms])
    return system._defuzz_strengths(rows, T, u, system.no_fire[i])


def _grid_outputs(supervisor, fe, fd, k, chunk=40_000):
    """``supervisor.evaluate(fe, fd)`` at the table's grid nodes, as a (3, N) array.

    Built from parts kept across tables: the term strengths of the grid (they depend on
    the inputs, the rules and ``and_op`` only) and each output's column (also on its terms,
    implication, defuzzifier and rescaling). A new sigmoid slope recomputes K'p and K'd,
    whose distinct strength rows are defuzzified together (same terms), and reuses the
    rest. The tests hold the result to ``supervisor.evaluate`` bit for bit.

    Parameters
    ----------
    supervisor : FuzzySupervisor
        The supervisor.
    fe, fd : numpy.ndarray
        The grid nodes (normalised error and error rate in [-1, 1]), flattened.
    k : int
        The table's ``k`` (part of the cache key, with the grid it makes).
    chunk : int
        Points per call of the fuzzy system (memory).
    """
    systems = supervisor.systems
    where = [(systems[0], o) for o in range(3)] if len(systems) == 1 else \
        [(sy, 0) for sy in systems]
    base = repr((k, fe.size, supervisor.form, [v.to_dict() for v in supervisor.inputs],
                 sorted(supervisor.table.items()), systems[0].and_op))

    def strengths():
        out = [np.empty((fe.size, len(v.terms))) for v in supervisor.outputs]
        for a in range(0, fe.size, chunk):
            x = supervisor.normalise_inputs(fe[a:a + chunk], fd[a:a + chunk])
            ts = systems[0].term_strengths(*x) if len(systems) == 1 else \
                [sy.term_strengths(*x)[0] for sy in systems]
            for o in range(3):
                out[o][a:a + chunk] = ts[o]
        return out

    S = _part(("strengths", base), strengths)
    vals = np.empty((3, fe.size))
    groups: dict = {}
    for o, (sy, i) in enumerate(where):
        var = sy.outputs[i]  # what the defuzzification depends on (not the output's name)
        side = repr(([t.to_dict() for t in var.terms], var.lo, var.hi, sy.implication,
                     sy.defuzz, sy.resolution, np.asarray(sy.no_fire[i]).tolist()))
        key = ("column", base, o, side, supervisor.rescale,
               float(supervisor._lo[o]), float(supervisor._hi[o]))
        col = _PARTS.get(key)
        if col is None:
            groups.setdefault(side, []).append((o, sy, i, key))
        else:
            vals[o] = col
    for items in groups.values():  # outputs with the same terms: one defuzzification
        _, sy, i, _ = items[0]
        raw = _defuzz_rows(sy, i, np.concatenate([S[o] for o, *_ in items]))
        for j, (o, _, _, key) in enumerate(items):
            col = supervisor.rescaled(o, raw[j * fe.size:(j + 1) * fe.size])
            col.flags.writeable = False
            vals[o] = _part(key, lambda col=col: col)
    return vals


class SupervisorTable:
    """Fast path: a :class:`FuzzySupervisor` tabulated on a grid, interpolated per sample.

    :class:`~lynxlab.fuzzy.inference.MamdaniSystem` costs about a millisecond
    per call here (mostly per-call overhead), far too much for a 1 kHz loop.
    The supervisor is a fixed function of two bounded inputs, so we evaluate
    the *same* Mamdani system once on a grid and interpolate:

    * the grid has ``k`` sub-intervals inside each of the 6 input cells
      (``6 k + 1`` nodes per axis), so every term vertex is a node;
    * each grid square is split into two triangles along the diagonal that
      follows the ``min`` kinks of the rule strengths in that quarter of the
      input cell, and the value is interpolated linearly on the triangle.

    The error against the exact system is measured by
    :meth:`max_error` (about 5e-3 of the [0, 1] range for ``k = 16``; it
    halves when ``k`` doubles) and bounded in the tests. Values stay in
    [0, 1] (a convex combination of node values).
    """

    def __init__(self, supervisor: FuzzySupervisor, k: int = 16, chunk: int = 40_000):
        if not isinstance(supervisor, FuzzySupervisor):
            raise TypeError(f"supervisor must be a FuzzySupervisor, "
                            f"got {type(supervisor).__name__}")
        k = positive_int("k", k, minimum=2, maximum=512)
        chunk = positive_int("chunk", chunk)
        if k < 2 or k % 2:
            raise SupervisorError(f"k must be an even integer >= 2, got {k}")
        self.supervisor, self.k = supervisor, k
        n = 6 * k + 1
        g = np.linspace(-1.0, 1.0, n)
        E, D = np.meshgrid(g, g, indexing="ij")
        vals = _grid_outputs(supervisor, E.ravel(), D.ravel(), k, chunk)
        g.flags.writeable = False
        self.grid = g
        self.values = vals.reshape(3, n, n)
        self.values.flags.writeable = False
        self._n = n
        # diagonal choice per square: True = main diagonal (fx = fy)
        q = (np.arange(n - 1) % k) < (k // 2)
        main = q[:, None] == q[None, :]
        # each square's two triangles as planes v = c0 + cx fx + cy fy, per output:
        # coef[square, triangle, output, (c0, cx, cy)]
        V = self.values
        v00, v10 = V[:, :-1, :-1], V[:, 1:, :-1]
        v01, v11 = V[:, :-1, 1:], V[:, 1:, 1:]
        planes = np.empty((2, 2, 3, 3, n - 1, n - 1))  # (diag, tri, coeff, out, i, j)
        # main diagonal: tri 0 = fx >= fy, tri 1 = fx < fy
        planes[1, 0] = (v00, v10 - v00, v11 - v10)
        planes[1, 1] = (v00, v11 - v01, v01 - v00)
        # anti-diagonal: tri 0 = fx + fy <= 1, tri 1 = fx + fy > 1
        planes[0, 0] = (v00, v10 - v00, v01 - v00)
        planes[0, 1] = (v01 + v10 - v11, v11 - v01, v11 - v10)
        sel = np.where(main, 1, 0)
        coef = np.where(sel[None, None, None], planes[1], planes[0])  # (tri, coeff, out, i, j)
        self._coef = np.ascontiguousarray(coef.reshape(2, 3, 3, -1).transpose(3, 0, 2, 1))
        self._main = main.ravel()
        # the same planes as Python floats, for the few-joint hot path (:meth:`point`):
        # half the grid step, the last cell index, cells per row, diagonals, and each
        # square's planes as lists, made when a run first enters the square (a run visits
        # a few hundred of the grid's squares: converting all of them would cost more)
        self._py = (0.5 * (n - 1), n - 2, n - 1, self._main.tolist(),
                    [None] * len(self._main))

    @functools.cached_property
    def _coef_cols(self):
        # the planes coefficient-major for many points: row (coeff, output), column
        # 2 square + triangle (one gather of contiguous rows per sample)
        return np.ascontiguousarray(self._coef.transpose(3, 2, 0, 1).reshape(9, -1))

    #: up to this many points, :meth:`evaluate` uses plain Python floats (numpy's
    #: per-call overhead dominates for the five joints of a simulation step)
    SMALL = 16

    def evaluate(self, e_n, de_n):
        """``(K'p, K'i, K'd)`` as a (3, ...) array, inputs clipped to [-1, 1].

        Hot path: one gather of the triangle's plane and a dot product.
        """
        e_n = _float_input("e_n", e_n)
        de_n = _float_input("de_n", de_n)
        if e_n.shape != de_n.shape:
            e_n, de_n = np.broadcast_arrays(e_n, de_n)
        shape = e_n.shape
        if e_n.size <= self.SMALL:
            return self._evaluate_small(e_n.ravel().tolist(),
                                        de_n.ravel().tolist()).reshape((3,) + shape)
        z = np.concatenate((e_n.reshape(1, -1), de_n.reshape(1, -1)))
        if np.isnan(z).any():
            raise SupervisorError("supervisor inputs e_n / de_n contain NaN")
        h = 0.5 * (self._n - 1)
        x = np.minimum(np.maximum(z, -1.0), 1.0) * h + h
        idx = np.minimum(x.astype(np.intp), self._n - 2)
        fx, fy = x - idx
        sq = idx[0] * (self._n - 1) + idx[1]
        main = self._main[sq]
        tri = (main & (fx < fy)) | (~main & (fx + fy > 1.0))
        C = self._coef_cols.take(2 * sq + tri, axis=1)  # (9, m): c0, cx, cy per output
        v = C[0:3] + C[3:6] * fx + C[6:9] * fy
        return np.minimum(np.maximum(v, 0.0), 1.0).reshape((3,) + shape)

    def _evaluate_small(self, es, ds):
        """:meth:`evaluate` for a few points, in plain Python (same planes, same clipping)."""
        return np.array(self.evaluate_lists(es, ds))

    def evaluate_lists(self, es, ds):
        """``(K'p, K'i, K'd)`` as three lists for inputs given as lists of floats.

        :meth:`point` for each pair: the planes of :meth:`evaluate` in plain Python, with
        no array made or checked. NaN raises :class:`~lynxlab.errors.SupervisorError`.

        Parameters
        ----------
        es, ds : list of float
            Normalised error and error rate per point (clipped to [-1, 1]).
        """
        point = self.point
        out = [point(e, d) for e, d in zip(es, ds, strict=True)]
        if not out:
            return [], [], []
        return tuple(list(col) for col in zip(*out, strict=True))

    def point(self, e_n: float, de_n: float) -> tuple:
        """``(K'p, K'i, K'd)`` of one point, in plain Python floats (the controller's step).

        The same triangle, plane and clipping as :meth:`evaluate`, the same numbers bit
        for bit; for the few joints of a simulation step numpy's per-call overhead (about
        a microsecond per operation) would cost more than the arithmetic.

        Parameters
        ----------
        e_n, de_n : float
            Normalised error and error rate (clipped to [-1, 1]); NaN raises
            :class:`~lynxlab.errors.SupervisorError`.
        """
        if e_n != e_n or de_n != de_n:
            raise SupervisorError("supervisor inputs e_n / de_n contain NaN")
        h, top, n1, main, coef = self._py
        x = (-1.0 if e_n < -1.0 else 1.0 if e_n > 1.0 else e_n) * h + h
        y = (-1.0 if de_n < -1.0 else 1.0 if de_n > 1.0 else de_n) * h + h
        i = int(x)
        j = int(y)
        if i > top:
            i = top
        if j > top:
            j = top
        fx = x - i
        fy = y - j
        sq = i * n1 + j
        planes = coef[sq]
        if planes is None:
            planes = coef[sq] = self._coef[sq].reshape(2, 9).tolist()
        c0, c1, c2, c3, c4, c5, c6, c7, c8 = planes[(fx < fy) if main[sq] else (fx + fy > 1.0)]
        v0 = c0 + c1 * fx + c2 * fy
        v1 = c3 + c4 * fx + c5 * fy
        v2 = c6 + c7 * fx + c8 * fy
        return (0.0 if v0 < 0.0 else 1.0 if v0 > 1.0 else v0,
                0.0 if v1 < 0.0 else 1.0 if v1 > 1.0 else v1,
                0.0 if v2 < 0.0 else 1.0 if v2 > 1.0 else v2)

    def max_error(self, n: int = 2000, seed: int = 0) -> np.ndarray:
        """Largest ``|table - exact|`` per output over ``n`` random inputs (seeded)."""
        rng = np.random.default_rng(seed)
        e, d = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        return np.abs(self.evaluate(e, d) - np.stack(self.supervisor.evaluate(e, d))).max(axis=1)

