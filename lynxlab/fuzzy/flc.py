"""The thesis's fuzzy logic controller (Sec. 4.3, Figs. 4.8-4.9, Table C.2).

**What this module holds.**

* :func:`rule_table` -- Table C.2 as data (``(e term, de term) -> u term``),
  or the same table at 5 terms (its NB/NS/ZE/PS/PB cells).
* :func:`thesis_flc_system` -- the Mamdani system: inputs ``e`` in
  ``[-160, 160]`` and ``de`` in ``[-100, 100]``, output ``u`` in
  ``[-160, 160]`` (:data:`lynxlab.thesis.FLC_UNIVERSES`), seven evenly spread
  triangles NB..PB on each, min AND, min implication, max aggregation,
  centroid (Sec. 4.3.1-4.3.4).
* :class:`FuzzyController` -- a fuzzy PD controller per the course's protocol
  (``reset(n)``, ``step(r, y, dt)``, ``telemetry()``) with the scaling factors
  ``k_e``, ``k_de``, ``k_u`` of Sec. 4.3; :func:`thesis_flc` builds it with the
  exact fast path (:class:`lynxlab.fuzzy.fast.FastMamdani`).

**Units and signals.**

The controller sees the joint error ``e = r - y`` in rad and its rate
``de/dt`` in rad/s (backward difference over one sample; zero on the first
sample after ``reset``, so a step in ``r`` gives no derivative kick). The
fuzzy inputs are ``E = k_e e`` and ``DE = k_de de/dt``; by default
``k_e = 180/pi`` (the universe of ``e`` is read as degrees -- it covers the
largest Chapter 6 move, 120 deg) and ``k_de = 0.1 * 180/pi`` (``DE = 100`` is
1000 deg/s). The crisp fuzzy output ``U`` is in the abstract units of its
universe; the armature voltage is ``v_a = k_u U`` with ``k_u = 0.25`` V per
unit by default (``U = 160`` is 40 V), which is what the FLC drives. These
defaults are our choices (the thesis prints no scaling factors); the book
shows how they were chosen and what changing them does.

**Policies.**

* Table C.2 fills 36 of the 49 ``(e, de)`` cells (Chapter 7 says 30 rules:
  :data:`lynxlab.thesis.CH7_FLC_RULE_COUNT`). With evenly spread triangles
  there are regions where no rule fires, e.g. ``e`` PB only and ``de`` PS
  only. There the output is the middle of the ``u`` universe, ``U = 0``, as
  MATLAB's Fuzzy Logic Toolbox returns (``no_fire="middle"``); or the
  controller holds its previous output (``no_fire="hold"``).
* Inputs outside a universe are clipped to it (the edge terms saturate).
* NaN measurements raise ValueError (they are never turned into a voltage).
"""

from __future__ import annotations

import math

import numpy as np

from .. import thesis
from ..checks import check_dt, joint_signal, positive_int, real_array, real_scalar
from ..tables import record_table
from .fast import FastMamdani
from .inference import MamdaniSystem, rules_from_table
from .membership import Variable, evenly_spaced_terms

__all__ = [
    "TERMS5", "TERMS7", "rule_table", "thesis_flc_system", "FuzzyController", "thesis_flc",
    "DEFAULT_K_E", "DEFAULT_K_DE", "DEFAULT_K_U", "no_fire_cells",
]

TERMS7 = thesis.TERMS7
TERMS5 = ("NB", "NS", "ZE", "PS", "PB")
#: rad -> deg: the e universe [-160, 160] read as degrees.
DEFAULT_K_E = 180.0 / math.pi
#: rad/s -> "0.1 s worth of deg/s": DE = 100 at 1000 deg/s.
DEFAULT_K_DE = 0.1 * 180.0 / math.pi
#: volts per unit of the u universe (U = 160 -> 40 V).
DEFAULT_K_U = 0.25


def rule_table(n_terms: int = 7) -> dict:
    """The FLC rule base as ``{(e term, de term): u term}``.

    ``n_terms=7`` is Table C.2 exactly (36 rules). ``n_terms=5`` keeps the
    cells of Table C.2 whose three terms are all among NB, NS, ZE, PS, PB --
    the same table read at coarser resolution (21 rules) -- used by the tuner.
    """
    if isinstance(n_terms, (bool, np.bool_)) or not isinstance(n_terms, (int, np.integer)):
        raise TypeError(f"n_terms must be the integer 5 or 7, got {n_terms!r}")
    if n_terms == 7:
        return dict(thesis.TABLE_C_2)
    if n_terms == 5:
        return {k: v for k, v in thesis.TABLE_C_2.items()
                if k[0] in TERMS5 and k[1] in TERMS5 and v in TERMS5}
    raise ValueError(f"n_terms must be 5 or 7, got {n_terms}")


def thesis_flc_system(n_terms: int = 7, overlap: float = 1.0, and_op: str = "min",
                      implication: str = "min", defuzz: str = "centroid",
                      resolution: int = 2001, universes=None) -> MamdaniSystem:
    """The Sec. 4.3 / Table C.2 fuzzy system (see module docstring).

    Parameters
    ----------
    n_terms : 5 or 7
        Terms per variable (7 in the thesis).
    overlap : float
        Half-width of each triangle in units of the peak spacing (1: each
        reaches its neighbours' peaks, Fig. 4.8).
    and_op, implication, defuzz, resolution
        As :class:`~lynxlab.fuzzy.inference.MamdaniSystem`; ``implication="prod"``
        is Larsen's method.
    universes : mapping, optional
        ``{"e": (lo, hi), "de": ..., "u": ...}``; default :data:`lynxlab.thesis.FLC_UNIVERSES`.
    """
    table = rule_table(n_terms)
    names = TERMS7 if n_terms == 7 else TERMS5
    overlap = real_scalar("overlap", overlap, positive=True)
    U = dict(thesis.FLC_UNIVERSES if universes is None else universes)
    missing = [k for k in ("e", "de", "u") if k not in U]
    if missing:
        raise ValueError(f"universes must give (lo, hi) for e, de and u; missing {missing}")
    variables = {}
    for key in ("e", "de", "u"):
        lo, hi = U[key]
        variables[key] = Variable(key, lo, hi, evenly_spaced_terms(lo, hi, names, overlap),
                                  check_coverage=overlap >= 1.0)
    return MamdaniSystem([variables["e"], variables["de"]], [variables["u"]],
                         rules_from_table(table), and_op=and_op, implication=implication,
                         defuzz=defuzz, resolution=resolution, name=f"FLC{n_terms}")


def no_fire_cells(n_terms: int = 7) -> list:
    """``(e term, de term)`` cells of the rule table that hold no rule."""
    names = TERMS7 if n_terms == 7 else TERMS5
    table = rule_table(n_terms)
    return [(e, de) for de in names for e in names if (e, de) not in table]


class FuzzyController:
    """A fuzzy PD controller: ``v_a = k_u * FLC(k_e e, k_de de/dt)`` (Sec. 4.3, Fig. 4.6).

    Parameters
    ----------
    system : MamdaniSystem
        Two inputs (error, error rate), one output.
    k_e, k_de, k_u : float or (n,) array
        Scaling factors (see module docstring for units). Positive.
    fast : bool or "auto"
        Evaluate with :class:`~lynxlab.fuzzy.fast.FastMamdani` (exact
        centroid). ``"auto"`` (default) uses it when the system allows it
        (piecewise-linear terms, centroid), the dense system otherwise.
    no_fire : {"system", "hold"}
        Where no rule fires: the system's value (``U = 0``) or hold the last
        output.
    u_limit : float, optional
        Clip the voltage to ``+-u_limit``.
    """

    def __init__(self, system: MamdaniSystem, k_e=DEFAULT_K_E, k_de=DEFAULT_K_DE,
                 k_u=DEFAULT_K_U, fast="auto", no_fire="system", u_limit=None):
        if not all(hasattr(system, a) for a in ("inputs", "outputs", "term_strengths",
                                                  "evaluate")):
            raise TypeError(f"system must be a MamdaniSystem (or SugenoSystem), "
                            f"got {type(system).__name__}")
        if len(system.inputs) != 2 or len(system.outputs) != 1:
            raise ValueError("FuzzyController needs a system with inputs (e, de) and one output")
        ks = []
        for name, k in (("k_e", k_e), ("k_de", k_de), ("k_u", k_u)):
            k = real_array(name, k, positive=True, ndim=(0, 1), nonempty=True)  # a copy
            k.flags.writeable = False
            ks.append(k)
        if not isinstance(no_fire, str) or no_fire not in ("system", "hold"):
            raise ValueError(f"no_fire must be 'system' or 'hold', got {no_fire!r}")
        if not (fast is True or fast is False or (isinstance(fast, str) and fast == "auto")):
            raise ValueError(f"fast must be True, False or 'auto', got {fast!r}")
        self.system = system
        self.k_e, self.k_de, self.k_u = ks
        self.no_fire = no_fire
        self.u_limit = None if u_limit is None else real_scalar("u_limit", u_limit,
                                                                 positive=True, unit="V")
        self._engine = system
        if fast:
            try:
                self._engine = FastMamdani(system)
            except ValueError:
                if fast is True:
                    raise
        self.fast = self._engine is not system
        sizes = {k.size for k in ks if k.ndim == 1 and k.size > 1}
        if len(sizes) > 1:
            raise ValueError(f"k_e, k_de, k_u arrays must have the same length, "
                             f"got {sorted(sizes)}")
        self.reset(sizes.pop() if sizes else 1)

    def reset(self, n: int) -> None:
        """Clear the state for ``n`` joints."""
        n = positive_int("n", n)
        for name in ("k_e", "k_de", "k_u"):
            k = getattr(self, name)
            if k.ndim == 1 and k.size not in (1, n):
                raise ValueError(f"{name} has {k.size} entries but the controller was reset "
                                 f"for n={n}")
        self.n = n
        self._e_prev = None
        self._u_prev = np.zeros(n)
        self._tele = {k: np.zeros(n) for k in ("E", "dE", "U", "fired")}
        self._tele1 = None  # the last one-joint sample's (E, dE, U, fired), as floats
        # one joint on the exact fast path, this class's own inference: step() runs on
        # Python floats (_step1), the same operations as the array path, bit for bit
        self._one = None
        cls = type(self)
        if (n == 1 and self.fast and cls.fuzzy_output is FuzzyController.fuzzy_output
                and cls._infer is FuzzyController._infer):
            eng = self._engine
            point = eng.eval2_fired if getattr(eng, "_k2", None) is not None else None
            self._one = (self.k_e.item(), self.k_de.item(), self.k_u.item(), point,
                         eng.eval_point_fired)

    def fuzzy_output(self, E, DE):
        """Crisp ``U`` and "some rule fired" for scaled inputs ``E``, ``DE``."""
        if self.fast and getattr(self._engine, "_k2", None) is not None:
            E, DE = np.asarray(E, float), np.asarray(DE, float)
            if E.shape != DE.shape:
                E, DE = np.broadcast_arrays(E, DE)
            if E.size > 8:  # many points (a batch of runs, a surface): array operations
                U, fired = self._engine.eval2_columns(E.ravel(), DE.ravel())
                return U.reshape(E.shape), fired.reshape(E.shape)
            ev = self._engine.eval2_fired
            if E.size == 1:  # one joint (the tuners): no lists
                u1, f1 = ev(E.item(), DE.item())
                return np.full(E.shape, u1), np.full(E.shape, f1)
            res = [ev(a, b) for a, b in zip(E.ravel().tolist(), DE.ravel().tolist(), strict=True)]
            U = np.array([r[0] for r in res]).reshape(E.shape)
            return U, np.array([r[1] for r in res]).reshape(E.shape)
        if self.fast and np.size(E) == 1 and np.size(DE) == 1:  # one joint: no arrays
            E, DE = np.asarray(E, float), np.asarray(DE, float)
            (u1,), (f1,) = self._engine.eval_point_fired(E.item(), DE.item())
            shape = E.shape if E.shape == DE.shape else np.broadcast_shapes(E.shape, DE.shape)
            return np.full(shape, u1), np.full(shape, f1)
        S = self._engine.term_strengths(E, DE)[0]
        fired = S.max(-1) > 0
        if self.fast:
            U = self._engine._centroid(0, S)
        else:
            U = self.system.evaluate(E, DE)[0]
        return U, fired

    def _infer(self, r, y, dt):
        """Shared front end of a sample: scaled inputs, crisp ``U``, "fired"; records telemetry.

        Validates ``r``, ``y`` (no NaN) and ``dt`` (> 0); ``de`` is the backward difference
        of the error (zero on the first sample after :meth:`reset`).
        """
        if not (type(dt) is float and 0.0 < dt < np.inf):  # the engine passes a float
            dt = check_dt(dt)
        n = self.n
        if not (type(r) is np.ndarray and type(y) is np.ndarray and r.shape == y.shape == (n,)
                and r.dtype == y.dtype == np.float64 and np.isfinite(r - y).all()):
            r = joint_signal("r", r, n)  # the engine's (n,) floats skip these checks
            y = joint_signal("y", y, n)
        e = r - y
        de = np.zeros(self.n) if self._e_prev is None else (e - self._e_prev) / dt
        self._e_prev = e.copy()
        E, DE = self.k_e * e, self.k_de * de
        U, fired = self.fuzzy_output(E, DE)
        self._tele = {"E": E, "dE": DE, "U": U, "fired": fired.astype(float)}
        self._tele1 = None
        return U, fired, dt

    def _step1(self, r, y, dt):
        """:meth:`step` of one joint in Python floats, or None (then the array path runs).

        The same operations in the same order as :meth:`_infer` and :meth:`step` on
        (1,)-arrays (numpy's float64 arithmetic is Python's), without their ~20 us of
        array calls per sample; anything the array path would check or reject (a NaN, a
        bad ``dt``, another shape or type) is left to it.
        """
        if not (type(r) is np.ndarray and type(y) is np.ndarray and type(dt) is float
                and r.shape == y.shape == (1,) and r.dtype == y.dtype == np.float64
                and 0.0 < dt < math.inf):
            return None
        e = r.item() - y.item()
        if e - e != 0.0:  # not finite: the array path raises
            return None
        k_e, k_de, k_u, point, point_any = self._one
        prev = self._e_prev
        if prev is None:
            de = 0.0
        else:
            de = (e - (prev if type(prev) is float else prev.item())) / dt
        self._e_prev = e
        E, DE = k_e * e, k_de * de
        if point is not None:
            U, fired = point(E, DE)
        else:
            (U,), (fired,) = point_any(E, DE)
        U = float(U)
        self._tele1 = (E, DE, U, fired)
        u = k_u * U
        if not math.isfinite(u):
            raise ValueError(f"k_u = {self.k_u} is too large: the voltage k_u * U overflows")
        if self.no_fire == "hold" and not fired:
            u = self._u_prev.item()
        if self.u_limit is not None:
            lim = self.u_limit
            u = -lim if u < -lim else (lim if u > lim else u)
        out = np.array([u])
        self._u_prev = out
        return out

    def step(self, r, y, dt):
        """One sample: reference ``r`` and angle ``y`` in rad (n,), ``dt`` in s -> volts (n,)."""
        if self._one is not None:
            u = self._step1(r, y, dt)
            if u is not None:
                return u
        U, fired, _ = self._infer(r, y, dt)
        u = self.k_u * U
        if not np.isfinite(u).all():
            raise ValueError(f"k_u = {self.k_u} is too large: the voltage k_u * U overflows")
        if self.no_fire == "hold":
            u = np.where(fired, u, self._u_prev)
        if self.u_limit is not None:
            u = np.clip(u, -self.u_limit, self.u_limit)
        self._u_prev = u
        return u

    def tiled(self, copies: int) -> FuzzyController:
        """A fresh controller for ``copies`` arms side by side (per-joint factors repeated).

        Parameters
        ----------
        copies : int
            Number of copies (>= 1); column ``c n + j`` is joint ``j`` of copy ``c``.
        """
        copies = positive_int("copies", copies)
        n = self.n

        def rep(k):
            return k if k.ndim == 0 else np.tile(np.broadcast_to(k, (n,)), copies)

        return FuzzyController(self.system, rep(self.k_e), rep(self.k_de), rep(self.k_u),
                               fast=self.fast, no_fire=self.no_fire, u_limit=self.u_limit)

    def telemetry(self) -> dict:
        """Scaled inputs ``E``, ``dE``, crisp ``U`` and ``fired`` (1/0) of the last step.

        The arrays are the step's own (each step makes new ones; none is changed later).
        """
        if self._tele1 is not None:  # a one-joint sample (_step1) keeps floats
            return {k: np.array([float(v)]) for k, v in zip(("E", "dE", "U", "fired"),
                                                            self._tele1, strict=True)}
        return dict(self._tele)

    def surface(self, E, DE):
        """The control surface ``U(E, DE)`` in fuzzy units (vectorised)."""
        return self.fuzzy_output(np.asarray(E, float), np.asarray(DE, float))[0]

    def structure(self) -> dict:
        """The fuzzy system's plain-data structure plus the scaling factors."""
        d = self.system.structure()
        d["scaling"] = {"k_e": self.k_e.tolist(), "k_de": self.k_de.tolist(),
                        "k_u": self.k_u.tolist()}
        return d

    def _table(self):
        def k(v):
            return float(v) if v.size == 1 else ", ".join(f"{x:.4g}" for x in v.ravel())

        sys_ = self.system
        rows = [("fuzzy system", getattr(sys_, "name", type(sys_).__name__), ""),
                ("rules", getattr(sys_, "n_rules", None), ""),
                ("k_e (E = k_e e)", k(self.k_e), "1/rad"),
                ("k_de (DE = k_de de/dt)", k(self.k_de), "s/rad"),
                ("k_u (v_a = k_u U)", k(self.k_u), "V"),
                ("voltage limit", self.u_limit, "V"),
                ("where no rule fires", self.no_fire, ""),
                ("exact fast evaluation", self.fast, "")]
        return record_table("Fuzzy PD controller (Sec. 4.3)", rows)

    def _repr_html_(self) -> str:
        return self._table()._repr_html_()

    def _repr_markdown_(self) -> str:
        return self._table().to_markdown()

    def __str__(self) -> str:
        return ", ".join(f"{label} = {value} {unit}".rstrip()
                         for label, value, unit in self._table().cells())

    def __repr__(self):
        return (f"FuzzyController({self.system!r}, k_e={self.k_e}, k_de={self.k_de}, "
                f"k_u={self.k_u}, fast={self.fast})")


def thesis_flc(k_e=DEFAULT_K_E, k_de=DEFAULT_K_DE, k_u=DEFAULT_K_U, *, n_terms: int = 7,
               overlap: float = 1.0, implication: str = "min", defuzz: str = "centroid",
               no_fire: str = "system", u_limit=None, fast="auto") -> FuzzyController:
    """The Table C.2 FLC as a controller per the protocol (usable in ``run_ijc``).

    ``u_limit`` (V) must be a finite number > 0 or None (no limit).

    Examples
    --------
    >>> from lynxlab.ijc import run_ijc
    >>> res = run_ijc(thesis_flc())      # doctest: +SKIP
    """
    system = thesis_flc_system(n_terms=n_terms, overlap=overlap, implication=implication,
                               defuzz=defuzz)
    return FuzzyController(system, k_e=k_e, k_de=k_de, k_u=k_u, fast=fast, no_fire=no_fire,
                           u_limit=u_limit)
