"""Mamdani / Larsen fuzzy inference systems (thesis Sec. 4.3.2-4.3.4).

:class:`Rule` holds one IF-THEN rule as term names; :class:`MamdaniSystem`
is a rule base over linguistic variables (:class:`~lynxlab.fuzzy.membership.Variable`)
with any number of inputs and outputs (MISO or MIMO; a rule's consequent
names one term per output, or ``None`` to leave that output alone).

Evaluation, vectorised over any leading dimensions (e.g. five joints):

1. fuzzify each input (values outside a universe are clipped to it);
2. rule firing strength ``w_r`` = AND of the antecedent memberships,
   by ``min`` or by product (eq. 4.11); ``None`` in an antecedent means
   "any" (membership 1);
3. per consequent term ``t`` of each output, ``s_t = max_r w_r`` over the
   rules concluding ``t`` -- max aggregation computed per term first,
   which is exact for both implications because ``min(w, mu)`` and
   ``w * mu`` are monotone in ``w``;
4. implication on a dense sampled universe: ``min(s_t, mu_t(u))``
   (Mamdani) or ``s_t * mu_t(u)`` (Larsen), eq. (4.22), aggregated by max
   (FITA, Sec. 4.3.3);
5. defuzzification (Appendix C.2) -- centroid by default.

No-fire policy: where no rule fires for an output (its aggregated set is
empty) the output is ``no_fire``: by default the middle of that output's
universe, which is what MATLAB's Fuzzy Logic Toolbox (the thesis's tool)
returns in that case. The result is never NaN; NaN inputs raise ValueError.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..checks import broadcast_inputs, positive_int, real_scalar
from .defuzz import METHODS, defuzz
from .membership import Term, Variable

__all__ = ["Rule", "MamdaniSystem", "rules_from_table", "AGGREGATIONS"]

AND_OPS = ("min", "prod")
IMPLICATIONS = ("min", "prod")
#: Rule aggregation of :meth:`MamdaniSystem.output_sets`: max (the thesis, Sec. 4.3.3) or sum.
AGGREGATIONS = ("max", "sum")


@dataclass(frozen=True)
class Rule:
    """``IF x1 is A1 AND x2 is A2 ... THEN y1 is C1, y2 is C2 ...``.

    Parameters
    ----------
    antecedent : tuple of (str or None)
        One term name per input variable, in the system's input order;
        ``None`` = this input does not appear in the rule.
    consequent : tuple of (str or None)
        One term name per output variable; ``None`` = the rule says nothing
        about this output. A single string is accepted for one output.
    weight : float
        Rule weight in ``[0, 1]`` multiplying the firing strength.
    """

    antecedent: tuple
    consequent: tuple
    weight: float = 1.0

    def __post_init__(self):
        ant = (self.antecedent,) if isinstance(self.antecedent, str) else tuple(self.antecedent)
        con = (self.consequent,) if isinstance(self.consequent, str) else tuple(self.consequent)
        for part, seq in (("antecedent", ant), ("consequent", con)):
            if not seq:
                raise ValueError(f"Rule {part} is empty")
            for name in seq:
                if name is not None and not isinstance(name, str):
                    raise TypeError(f"Rule {part} entries must be str or None, got {name!r}")
        if all(c is None for c in con):
            raise ValueError("Rule consequent names no term")
        w = real_scalar("Rule weight", self.weight)
        if not 0.0 <= w <= 1.0:
            raise ValueError(f"Rule weight must be in [0, 1], got {w}")
        object.__setattr__(self, "antecedent", ant)
        object.__setattr__(self, "consequent", con)
        object.__setattr__(self, "weight", w)

    def to_dict(self) -> dict:
        """The rule as plain data: ``{"if": [...], "then": [...], "weight": w}``.

        Returns
        -------
        dict
        """
        return {"if": list(self.antecedent), "then": list(self.consequent), "weight": self.weight}


def rules_from_table(table) -> tuple:
    """Rules from a mapping ``(term_in1, term_in2, ...) -> term_out`` (or tuple of outputs).

    E.g. ``rules_from_table(lynxlab.thesis.TABLE_C_2)`` gives the 36 rules of
    Table C.2 in the table's order.

    Parameters
    ----------
    table : Mapping
        ``(input terms) -> output term(s)``, e.g. :data:`lynxlab.thesis.TABLE_C_2`.

    Returns
    -------
    tuple of Rule

    Examples
    --------
    One rule of Table C.2: IF e is PS AND de is NB THEN u is PS.

    >>> from lynxlab import thesis
    >>> rules = rules_from_table(thesis.TABLE_C_2)
    >>> len(rules), rules[4].antecedent, rules[4].consequent
    (36, ('PS', 'NB'), ('PS',))
    """
    out = []
    for ant, con in table.items():
        ant = (ant,) if isinstance(ant, str) else tuple(ant)
        con = (con,) if isinstance(con, str) else tuple(con)
        out.append(Rule(ant, con))
    return tuple(out)


def _universe(var: Variable, resolution: int) -> np.ndarray:
    pts = [np.linspace(var.lo, var.hi, resolution)]
    for t in var.terms:
        bp = np.asarray(t.breakpoints(), dtype=float)
        pts.append(bp[(bp >= var.lo) & (bp <= var.hi)])
    return np.unique(np.concatenate(pts))


def _sum_terms(op, s, T):
    """``op(s[..., :, None], T).sum(-2)``, term by term in the same order (the same bits)."""
    s = s[..., None]
    agg = op(s[..., 0, :], T[0])
    for j in range(1, T.shape[0]):
        agg += op(s[..., j, :], T[j])
    return agg


class MamdaniSystem:
    """A Mamdani (min) or Larsen (product) fuzzy system, MISO or MIMO.

    Parameters
    ----------
    inputs, outputs : sequence of Variable
        The input and output linguistic variables, in order (universes in each
        variable's unit).
    rules : sequence of Rule
        Antecedents of length ``len(inputs)``, consequents of length
        ``len(outputs)``; every named term must exist.
    and_op : {"min", "prod"}
        Conjunction of the antecedent memberships (eq. 4.11).
    implication : {"min", "prod"}
        Mamdani clipping or Larsen scaling of the consequent term (eq. 4.22).
    defuzz : {"centroid", "bisector", "mom", "som", "lom"}
        Appendix C.2.
    resolution : int
        Samples of each output universe (the terms' vertices are added).
    no_fire : "middle", float or sequence of float
        Output value where no rule fires (see module docstring).
    clip_inputs : bool
        Clip inputs to their universes (default True); otherwise an input
        outside its universe raises ValueError.
    name : str
        A label for messages and ``repr``.
    """

    def __init__(self, inputs, outputs, rules, and_op="min", implication="min",
                 defuzz="centroid", resolution=2001, no_fire="middle", clip_inputs=True,
                 name="fis"):
        for kind, seq in (("inputs", inputs), ("outputs", outputs), ("rules", rules)):
            if isinstance(seq, (str, bytes, Variable, Rule)) or not hasattr(seq, "__iter__"):
                raise TypeError(f"{kind} must be a sequence, got {seq!r}")
        self.inputs = tuple(inputs)
        self.outputs = tuple(outputs)
        self.rules = tuple(rules)
        self.name = str(name)
        for kind, seq in (("inputs", self.inputs), ("outputs", self.outputs)):
            if not seq:
                raise ValueError(f"MamdaniSystem needs at least one variable in {kind}")
            for v in seq:
                if not isinstance(v, Variable):
                    raise TypeError(f"{kind} must be Variable objects, got {v!r}")
        names = [v.name for v in self.inputs + self.outputs]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"duplicate variable names {dup}")
        if not self.rules:
            raise ValueError("rules: the rule base is empty")
        for label, v, allowed in (("and_op", and_op, AND_OPS),
                                  ("implication", implication, IMPLICATIONS),
                                  ("defuzz", defuzz, tuple(sorted(METHODS)))):
            if not isinstance(v, str) or v not in allowed:
                raise ValueError(f"{label} must be one of {allowed}, got {v!r}")
        resolution = positive_int("resolution", resolution, minimum=3, maximum=10_000_000)
        self.and_op, self.implication, self.defuzz = and_op, implication, defuzz
        self.resolution, self.clip_inputs = resolution, bool(clip_inputs)
        for o in self.outputs:
            if any(t.shape == "singleton" for t in o.terms):
                raise ValueError(
                    f"output {o.name!r}: singleton terms have zero area and cannot be "
                    "defuzzified on a universe; use narrow triangles instead"
                )
        # --- rule tables as index arrays ---------------------------------
        nr = len(self.rules)
        self._ant = np.full((nr, len(self.inputs)), -1, dtype=int)
        self._cons = []  # per output: (n_rules, n_terms) 0/1 matrix
        for o in self.outputs:
            self._cons.append(np.zeros((nr, len(o.terms))))
        for r, rule in enumerate(self.rules):
            if not isinstance(rule, Rule):
                raise TypeError(f"rule {r}: must be a Rule, got {rule!r}")
            if len(rule.antecedent) != len(self.inputs):
                raise ValueError(
                    f"rule {r}: antecedent has {len(rule.antecedent)} terms, "
                    f"the system has {len(self.inputs)} inputs"
                )
            if len(rule.consequent) != len(self.outputs):
                raise ValueError(
                    f"rule {r}: consequent has {len(rule.consequent)} terms, "
                    f"the system has {len(self.outputs)} outputs"
                )
            for i, (v, tname) in enumerate(zip(self.inputs, rule.antecedent, strict=True)):
                if tname is not None:
                    self._ant[r, i] = self._term_index(v, tname, r)
            for o, (v, tname) in enumerate(zip(self.outputs, rule.consequent, strict=True)):
                if tname is not None:
                    self._cons[o][r, self._term_index(v, tname, r)] = 1.0
        self._weights = np.array([rule.weight for rule in self.rules])
        # --- dense output universes -------------------------------------
        self.universes = tuple(_universe(o, resolution) for o in self.outputs)
        self._T = tuple(np.stack([t(u) for t in o.terms]) for o, u in
                        zip(self.outputs, self.universes, strict=True))
        # per output, each rule's consequent term on the universe (sum aggregation, min)
        self._CT = tuple(C @ T for C, T in zip(self._cons, self._T, strict=True))
        # inputs whose terms are all triangles/trapezoids: their memberships as one array
        # expression (the same as trimf/trapmf, without a parameter check per term and call)
        from .fast import _PL  # fast.py builds on this module: no top-level import

        self._pl_inputs = tuple(
            _PL(v) if all(t.shape in ("trimf", "trapmf") for t in v.terms) else None
            for v in self.inputs)
        self.no_fire = self._no_fire_values(no_fire)

    # ------------------------------------------------------------------
    @staticmethod
    def _term_index(v, tname, r):
        if tname not in v.term_names:
            raise ValueError(
                f"rule {r}: variable {v.name!r} has no term {tname!r}; "
                f"terms are {list(v.term_names)}"
            )
        return v.term_names.index(tname)

    def _no_fire_values(self, no_fire):
        self._no_fire_spec = no_fire
        if isinstance(no_fire, str):
            if no_fire != "middle":
                raise ValueError(f"no_fire must be 'middle' or numbers, got {no_fire!r}")
            return tuple(0.5 * (o.lo + o.hi) for o in self.outputs)
        try:
            vals = np.asarray(no_fire, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"no_fire must be 'middle' or numbers, got {no_fire!r}") from None
        if vals.size not in (1, len(self.outputs)) or vals.ndim > 1:
            raise ValueError(f"no_fire must be 'middle', one number or one per output "
                             f"({len(self.outputs)}), got {no_fire!r}")
        vals = np.broadcast_to(vals.reshape(-1), (len(self.outputs),))
        if not np.isfinite(vals).all():
            raise ValueError(f"no_fire values must be finite, got {no_fire!r}")
        return tuple(float(v) for v in vals)

    @property
    def n_rules(self) -> int:
        return len(self.rules)

    def _inputs(self, x):
        if len(x) != len(self.inputs):
            raise TypeError(
                f"{self.name}: expected {len(self.inputs)} inputs "
                f"({', '.join(v.name for v in self.inputs)}), got {len(x)}"
            )
        arrs = broadcast_inputs([v.name for v in self.inputs], x)
        out = []
        for v, xi in zip(self.inputs, arrs, strict=True):
            xi = v.check(xi)
            if self.clip_inputs:
                xi = np.clip(xi, v.lo, v.hi)
            elif ((xi < v.lo) | (xi > v.hi)).any():
                raise ValueError(f"input {v.name!r} outside its universe [{v.lo}, {v.hi}]")
            out.append(xi)
        return out

    def memberships(self, *x):
        """Fuzzified (clipped) inputs: a list, one ``(..., n_terms)`` array per input.

        Parameters
        ----------
        *x : float or array_like
            One value (or array, shapes broadcasting) per input variable, in the system's
            input order and in each variable's unit.

        Returns
        -------
        list of numpy.ndarray
        """
        return [v.fuzzify(xi) if pl is None else pl.mu_exact(xi[..., None])
                for v, pl, xi in zip(self.inputs, self._pl_inputs, self._inputs(x), strict=True)]

    def firing(self, *x) -> np.ndarray:
        """Rule firing strengths ``w``, shape ``(..., n_rules)`` (times the rule weights).

        Parameters
        ----------
        *x : float or array_like
            One value (or array, shapes broadcasting) per input variable, in the system's
            input order and in each variable's unit.

        Returns
        -------
        numpy.ndarray, shape (..., n_rules)
        """
        mus = self.memberships(*x)
        w = None
        for i, mu in enumerate(mus):
            one = np.ones(mu.shape[:-1] + (1,))
            m = np.concatenate([mu, one], axis=-1)[..., self._ant[:, i]]  # -1 -> the ones column
            if w is None:
                w = m
            elif self.and_op == "min":
                w = np.minimum(w, m)
            else:
                w = w * m
        return w * self._weights

    def term_strengths(self, *x) -> list:
        """Per output, max firing of the rules concluding each term: ``(..., n_terms)``.

        Parameters
        ----------
        *x : float or array_like
            One value (or array, shapes broadcasting) per input variable, in the system's
            input order and in each variable's unit.

        Returns
        -------
        list of numpy.ndarray
            One ``(..., n_terms)`` array per output.
        """
        w = self.firing(*x)
        return [np.max(w[..., :, None] * C, axis=-2) for C in self._cons]

    def aggregate(self, *x) -> list:
        """Per output, ``(universe, aggregated set of shape (..., N))``.

        Parameters
        ----------
        *x : float or array_like
            One value (or array, shapes broadcasting) per input variable, in the system's
            input order and in each variable's unit.

        Returns
        -------
        list of tuple
            ``(universe (N,), aggregated memberships (..., N))`` per output.
        """
        return self.output_sets(self.firing(*x))

    def output_sets(self, w, aggregation: str = "max") -> list:
        """Per output, ``(universe, aggregated set (..., N))`` from rule strengths ``w``.

        Parameters
        ----------
        w : array_like (..., n_rules)
            Rule firing strengths, e.g. :meth:`firing`.
        aggregation : {"max", "sum"}
            How the implicated rule sets combine: their maximum (the system's
            own rule, eq. 4.22 with FITA, Sec. 4.3.3) or their sum, rule by rule
            (``sum_r min(w_r, mu_C_r(u))`` or ``sum_r w_r mu_C_r(u)``; the sum is
            not clipped to 1, as MATLAB's ``sum`` aggregation). The crisp
            outputs of :meth:`evaluate` always use ``"max"``.

        Returns
        -------
        list of tuple
            ``(universe (N,), aggregated memberships (..., N))`` per output.
        """
        if not isinstance(aggregation, str) or aggregation not in AGGREGATIONS:
            raise ValueError(f"aggregation must be one of {AGGREGATIONS}, got {aggregation!r}")
        try:
            w = np.asarray(w, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"w must be an array of rule strengths, got {w!r}") from None
        if w.ndim < 1 or w.shape[-1] != self.n_rules or not np.isfinite(w).all():
            raise ValueError(f"w must be finite rule strengths of shape (..., {self.n_rules}), "
                             f"got shape {w.shape}")
        return self._output_sets(w, aggregation)

    def _output_sets(self, w, aggregation):
        """:meth:`output_sets` without its checks: ``w`` a float array (..., n_rules) of
        finite strengths, ``aggregation`` one of :data:`AGGREGATIONS` (trusted callers)."""
        # term by term and rule by rule, in the order the reductions of one
        # (..., n, N) array take (a temporary n times smaller; the same bits)
        out = []
        for C, T, CT, u in zip(self._cons, self._T, self._CT, self.universes, strict=True):
            if aggregation == "max":
                agg = self._implicate(np.max(w[..., :, None] * C, axis=-2), T)
            elif self.implication == "prod":
                # sum_r w_r mu_c(r) = sum_t (sum over the rules concluding t of w_r) mu_t
                agg = _sum_terms(np.multiply, (w[..., :, None] * C).sum(-2), T)
            else:
                # only firing rules contribute: the k strongest of each point, exactly
                k = max(int((w > 0).sum(-1).max(initial=0)), 1)
                top = np.argpartition(-w, k - 1, axis=-1)[..., :k] if k < w.shape[-1] \
                    else np.broadcast_to(np.arange(k), w.shape)
                wk = np.take_along_axis(w, top, -1)[..., None]
                agg = np.minimum(wk[..., 0, :], CT[top[..., 0]])
                for j in range(1, k):
                    agg += np.minimum(wk[..., j, :], CT[top[..., j]])
            out.append((u, agg))
        return out

    def _implicate(self, s, T):
        # term by term: max and min are exact, so the same bits as
        # min(s[..., :, None], T).max(-2) with a temporary n_terms times smaller
        op = np.minimum if self.implication == "min" else np.multiply
        s = s[..., None]
        agg = op(s[..., 0, :], T[0])
        tmp = np.empty_like(agg)
        for j in range(1, T.shape[0]):
            np.maximum(agg, op(s[..., j, :], T[j], out=tmp), out=agg)
        return agg

    def evaluate(self, *x) -> tuple:
        """Crisp outputs: a tuple with one array (shape of the broadcast inputs) per output.

        Parameters
        ----------
        *x : float or array_like
            One value (or array, shapes broadcasting) per input variable, in the system's
            input order and in each variable's unit.

        Returns
        -------
        tuple of numpy.ndarray
            One crisp output (the broadcast inputs' shape) per output variable.

        Raises
        ------
        TypeError
            If the number of inputs is wrong or an input is not numeric.
        ValueError
            For NaN inputs (or, with ``clip_inputs=False``, one outside its universe).
        """
        w = self.firing(*x)
        res = []
        for o, (C, T, u) in enumerate(zip(self._cons, self._T, self.universes, strict=True)):
            s = np.max(w[..., :, None] * C, axis=-2)  # term strengths, as output_sets
            res.append(self._defuzz_strengths(s, T, u, self.no_fire[o]))
        return tuple(res)

    #: above this many points, :meth:`evaluate` defuzzifies each distinct row of term
    #: strengths once (on a grid of inputs many points share one: the supervisor's table)
    DISTINCT_MIN = 64
    #: rows of the sampled output set held at once (memory: rows x resolution x terms)
    ROWS_PER_PASS = 512

    def _defuzz_strengths(self, s, T, u, empty):
        """Crisp values of term strengths ``s`` (..., n_terms): implication, max, defuzz.

        Each row is computed on its own, so evaluating only the distinct rows (and
        copying their values to the repeats) gives the same numbers, bit for bit.
        """
        lead = s.shape[:-1]
        rows = s.reshape(-1, s.shape[-1])
        if rows.shape[0] <= self.DISTINCT_MIN:
            return defuzz(u, self._implicate(s, T), self.defuzz, empty=empty)
        # distinct rows by a sort on the columns (np.unique(axis=0) sorts void records:
        # several times slower for these few columns)
        order = np.lexsort(rows.T[::-1])
        srt = rows[order]
        new = np.empty(srt.shape[0], dtype=bool)
        new[0] = True
        np.any(srt[1:] != srt[:-1], axis=1, out=new[1:])
        uniq = srt[new]
        inv = np.empty(rows.shape[0], dtype=np.intp)
        inv[order] = np.cumsum(new) - 1
        vals = np.concatenate([
            np.atleast_1d(defuzz(u, self._implicate(uniq[a:a + self.ROWS_PER_PASS], T),
                                 self.defuzz, empty=empty))
            for a in range(0, uniq.shape[0], self.ROWS_PER_PASS)])
        return vals[inv.ravel()].reshape(lead)

    __call__ = evaluate

    def fires(self, *x) -> np.ndarray:
        """Boolean ``(..., n_outputs)``: does any rule fire for each output?

        Parameters
        ----------
        *x : float or array_like
            One value (or array, shapes broadcasting) per input variable, in the system's
            input order and in each variable's unit.

        Returns
        -------
        numpy.ndarray of bool, shape (..., n_outputs)
        """
        return np.stack([s.max(-1) > 0 for s in self.term_strengths(*x)], axis=-1)

    # ------------------------------------------------------------------
    def structure(self) -> dict:
        """Plain data (dicts, lists, str, float) that another fuzzy engine can rebuild from.

        Returns
        -------
        dict
            Name, inputs, outputs, rules, operators, resolution, universes, no-fire values;
            :meth:`from_structure` rebuilds the system from it.
        """
        return {
            "name": self.name,
            "inputs": [v.to_dict() for v in self.inputs],
            "outputs": [v.to_dict() for v in self.outputs],
            "rules": [r.to_dict() for r in self.rules],
            "and_op": self.and_op,
            "implication": self.implication,
            "defuzz": self.defuzz,
            "resolution": self.resolution,
            "universes": [u.tolist() for u in self.universes],
            "no_fire": list(self.no_fire),
            "clip_inputs": self.clip_inputs,
        }

    @classmethod
    def from_structure(cls, d: dict, **overrides) -> MamdaniSystem:
        """Rebuild a system from :meth:`structure` data (overrides replace settings).

        Parameters
        ----------
        d : dict
            What :meth:`structure` returned (plain data).
        **overrides
            Constructor settings replacing the stored ones (``and_op``, ``implication``,
            ``defuzz``, ``resolution``, ``no_fire``, ``clip_inputs``, ``name``); an unknown
            name raises TypeError.

        Returns
        -------
        MamdaniSystem
        """
        def var(v):
            terms = tuple(Term(t["name"], t["shape"], tuple(t["params"])) for t in v["terms"])
            return Variable(v["name"], v["lo"], v["hi"], terms)
        kw = dict(and_op=d["and_op"], implication=d["implication"], defuzz=d["defuzz"],
                  resolution=d["resolution"], no_fire=d["no_fire"],
                  clip_inputs=d.get("clip_inputs", True), name=d.get("name", "fis"))
        kw.update(overrides)
        rules = [Rule(tuple(r["if"]), tuple(r["then"]), r.get("weight", 1.0)) for r in d["rules"]]
        return cls([var(v) for v in d["inputs"]], [var(v) for v in d["outputs"]], rules, **kw)

    def __repr__(self):
        return (f"MamdaniSystem({self.name!r}: inputs={[v.name for v in self.inputs]}, "
                f"outputs={[v.name for v in self.outputs]}, rules={self.n_rules}, "
                f"and={self.and_op}, implication={self.implication}, defuzz={self.defuzz})")
