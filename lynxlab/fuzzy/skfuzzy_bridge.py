"""Rebuild a lynxlab fuzzy system in ``skfuzzy.control`` from its plain-data structure.

``to_skfuzzy(system.structure())`` returns a :class:`SkfuzzySystem` holding an
``skfuzzy.control.ControlSystem`` with the same variables (universes sampled
as in our system, vertices included), the same terms and the same rules, and
an ``evaluate(*x)`` that runs ``ControlSystemSimulation.compute()`` point by
point and applies our no-fire policy where skfuzzy produces no output.

This is an independent engine to check ours against (skfuzzy clips the
consequents itself and inserts the clip-level crossing points into the output
universe), not a fast path: ``compute()`` costs milliseconds per call.
Limits of skfuzzy 0.5: the implication is always ``min`` (Mamdani); Larsen
(product) systems raise NotImplementedError. Product AND is supported.
"""

from __future__ import annotations

import numpy as np

__all__ = ["to_skfuzzy", "SkfuzzySystem"]


def _mf(skfuzzy, universe, term):
    shape, p = term["shape"], term["params"]
    if shape == "trimf":
        return skfuzzy.trimf(universe, p)
    if shape == "trapmf":
        return skfuzzy.trapmf(universe, p)
    if shape == "gaussmf":
        return skfuzzy.gaussmf(universe, p[0], p[1])
    if shape == "sigmf":  # ours: (slope, center); skfuzzy: (b=center, c=slope)
        return skfuzzy.sigmf(universe, p[1], p[0])
    raise NotImplementedError(f"shape {shape!r} has no skfuzzy counterpart here")


def _universe(v, resolution):
    pts = [np.linspace(v["lo"], v["hi"], resolution)]
    for t in v["terms"]:
        bp = np.asarray(t["params"] if t["shape"] in ("trimf", "trapmf") else [], float)
        pts.append(bp[(bp >= v["lo"]) & (bp <= v["hi"])])
    return np.unique(np.concatenate(pts))


def _control_system(ctrl):
    """``skfuzzy.control.ControlSystem`` whose ``rules`` keeps one rule-order generator.

    skfuzzy 0.5 builds a new ``RuleOrderGenerator`` on every access of ``rules`` (twice per
    ``compute()``), and each one works out the firing order again by composing networkx
    graphs: ~50 ms a call, nearly all of ``compute()``'s time for Table C.2. The
    generator re-derives the order itself whenever the system's graph changes
    (``addrule``), so keeping one gives the same rules in the same order.
    """
    class _ControlSystem(ctrl.ControlSystem):
        @property
        def rules(self):
            gen = self.__dict__.get("_rule_order")
            if gen is None:
                gen = self.__dict__["_rule_order"] = super().rules
            return gen

    return _ControlSystem


class SkfuzzySystem:
    """A ``skfuzzy.control`` twin of one of our systems (see module docstring).

    Parameters
    ----------
    structure : dict
        What ``system.structure()`` of a :class:`~lynxlab.fuzzy.MamdaniSystem` returns.

    Raises
    ------
    NotImplementedError
        For Larsen (product) implication, a rule without antecedent or a membership shape
        with no skfuzzy counterpart.
    """

    def __init__(self, structure: dict):
        import skfuzzy
        from skfuzzy import control as ctrl

        s = structure
        if s["implication"] != "min":
            raise NotImplementedError("skfuzzy.control implements min (Mamdani) implication only")
        res = int(s["resolution"])
        self.inputs, self.outputs = [], []
        for v in s["inputs"]:
            a = ctrl.Antecedent(_universe(v, res), v["name"])
            for t in v["terms"]:
                a[t["name"]] = _mf(skfuzzy, a.universe, t)
            self.inputs.append(a)
        for k, v in enumerate(s["outputs"]):
            u = np.asarray(s["universes"][k], float) if "universes" in s else _universe(v, res)
            c = ctrl.Consequent(u, v["name"], defuzzify_method=s["defuzz"])
            for t in v["terms"]:
                c[t["name"]] = _mf(skfuzzy, c.universe, t)
            self.outputs.append(c)
        and_func = np.fmin if s["and_op"] == "min" else np.multiply
        rules = []
        for r in s["rules"]:
            pairs = zip(self.inputs, r["if"], strict=True)
            parts = [a[name] for a, name in pairs if name is not None]
            if not parts:
                raise NotImplementedError("a rule with no antecedent has no skfuzzy form")
            ant = parts[0]
            for p in parts[1:]:
                ant = ant & p
            cons = [c[name] % r.get("weight", 1.0) if r.get("weight", 1.0) != 1.0 else c[name]
                    for c, name in zip(self.outputs, r["then"], strict=True) if name is not None]
            rules.append(ctrl.Rule(ant, cons, and_func=and_func))
        self.system = _control_system(ctrl)(rules)
        # cache=False: with the cache, a repeated no-fire input returns the previous
        # output (skfuzzy 0.5 keeps the stale output dict on a cache hit)
        self.sim = ctrl.ControlSystemSimulation(self.system, cache=False)
        self.no_fire = list(s["no_fire"])
        self.names_in = [v["name"] for v in s["inputs"]]
        self.names_out = [v["name"] for v in s["outputs"]]

    def compute_one(self, *x) -> tuple:
        """One ``compute()`` call at scalar inputs; our no-fire value where skfuzzy gives none.

        Parameters
        ----------
        *x : float
            One scalar per input variable, in the system's input order.

        Returns
        -------
        tuple of float
            One value per output.
        """
        for name, xi in zip(self.names_in, x, strict=True):
            self.sim.input[name] = float(xi)
        self.sim.compute()
        out = []
        for k, name in enumerate(self.names_out):
            try:
                out.append(float(self.sim.output[name]))
            except KeyError:
                out.append(self.no_fire[k])
        return tuple(out)

    def evaluate(self, *x) -> tuple:
        """Point-by-point evaluation over broadcast inputs; tuple of arrays per output.

        Parameters
        ----------
        *x : float or array_like
            One value or array per input variable (shapes broadcasting).

        Returns
        -------
        tuple of numpy.ndarray
            One array (the broadcast shape) per output.
        """
        arrs = np.broadcast_arrays(*[np.asarray(xi, float) for xi in x])
        shape = arrs[0].shape
        flat = [a.ravel() for a in arrs]
        res = np.array([self.compute_one(*p) for p in zip(*flat, strict=True)]).reshape(
            shape + (len(self.names_out),))
        return tuple(res[..., k] for k in range(len(self.names_out)))


def to_skfuzzy(structure: dict) -> SkfuzzySystem:
    """Rebuild ``structure`` (``system.structure()``) in ``skfuzzy.control``.

    Parameters
    ----------
    structure : dict
        What ``system.structure()`` returns.

    Returns
    -------
    SkfuzzySystem
    """
    return SkfuzzySystem(structure)
