"""Fuzzy supervisory PID control (thesis Chapter 5, Figs. 5.1-5.6, Tables 5.1-5.3).

What this module holds:

* the supervisor's structure as data -- inputs ``e`` and ``de`` with seven
  terms each (NB..PB) on the normalised universe ``[-1, 1]``, outputs
  ``K'p`` and ``K'd`` with two sigmoid terms (S, B) and ``K'i`` with three
  triangles (S, M, B) on ``[0, 1]`` (Figs. 5.2-5.4);
* the rule base: Tables 5.1, 5.2 and 5.3 (49 cells each), read from
  :mod:`lynxlab.thesis`, and :func:`check_table_c3`, which compares them cell
  by cell with Table C.3 (the same rules printed in MIMO form, eq. 5.6);
* :class:`GainRange` / :func:`gain_ranges_around` -- the intervals
  ``[K_min, K_max]`` of eqs. (5.3)-(5.5), set around Ziegler-Nichols gains;
* :class:`FuzzySupervisor` -- the fuzzy tuner, built on the generic
  :class:`lynxlab.fuzzy.inference.MamdaniSystem` either as one
  three-output system (MIMO, Fig. 5.5) or as three one-output systems
  (MISO, Fig. 5.6); both give the same numbers (see
  :meth:`FuzzySupervisor.evaluate` and the tests);
* :class:`FuzzySupervisoryPID` -- the lower level of Fig. 5.1: a
  :class:`lynxlab.pid.PID` driven through ``PID.step_gains`` with the gains
  the supervisor sets at every sample; a controller per the lynxlab protocol
  with telemetry ``Kp``, ``Ki``, ``Kd``.

Design decisions (the thesis leaves them open; each is a parameter):

* **Scaling** (Sec. 5.2: "normalize in the range [-1, 1] using scaling
  factors"). ``e_n = e / e_max`` and ``de_n = (de/dt) / de_max`` clipped to
  ``[-1, 1]``. ``de`` is eq. (5.2), ``e(t) - e(t-1)``; we divide it by the
  sample time so that ``de_max`` (rad/s) does not change when the sample
  rate does. ``e_max="auto"`` takes ``|e|`` of the first sample after
  :meth:`~FuzzySupervisoryPID.reset` (the size of the step), per joint;
  ``de_max="auto"`` is ``e_max / tau_de`` with ``tau_de = 0.1`` s.
* **Rescaling the centroid.** The centroid of the complementary sigmoid pair
  S/B never reaches 0 or 1 (with slope 15 it stays inside about
  [0.23, 0.77]); likewise the centroid of K'i's triangles stays inside
  [1/6, 5/6]. Used raw in eqs. (5.3)-(5.5), the gains would never reach
  ``K_min`` or ``K_max``. With ``rescale=True`` (default) each output is
  mapped affinely so that "only S fires, fully" gives 0 and "only B fires,
  fully" gives 1: ``K' = (c - c_S) / (c_B - c_S)``. Because every other
  aggregated set adds area only on the far side of ``c_S`` (or ``c_B``),
  the rescaled value stays inside ``[0, 1]`` (checked by the tests); it is
  clipped anyway against round-off. ``rescale=False`` keeps the thesis's
  literal reading.
* **Inference**: Mamdani max-min with centroid (Sec. 5.3: "Mamdani ...
  (max-minimum)", "center of area"). All 49 cells have a rule, so with the
  input partition used here some rule always fires; the no-rule policy of
  the engine is never needed.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from lynxlab import thesis
from lynxlab.checks import check_dt, joint_signal, positive_int, real_scalar

__all__ = [
    "INPUT_TERMS", "OUTPUTS", "OUTPUT_TERMS", "RULE_TABLES", "rule_table",
    "check_table_c3", "text_rules_check", "input_terms", "output_terms",
    "GainRange", "gain_ranges_around", "FuzzySupervisor", "FuzzySupervisoryPID",
    "SupervisorError", "SupervisorTable", "default_supervisor",
]

#: The seven linguistic values of e and de (Fig. 5.3), NB .. PB.
INPUT_TERMS = tuple(thesis.TERMS7)
#: The three tuner outputs, in PID order (the thesis prints K'p, K'd, K'i in Table C.3).
OUTPUTS = ("Kp", "Ki", "Kd")
#: Terms of each output (Fig. 5.4): sigmoids S/B for K'p and K'd, triangles S/M/B for K'i.
OUTPUT_TERMS = MappingProxyType({"Kp": ("S", "B"), "Ki": ("S", "M", "B"), "Kd": ("S", "B")})
#: Output name -> the thesis's rule table (e, de) -> term (read-only).
RULE_TABLES = MappingProxyType(
    {"Kp": thesis.TABLE_5_1, "Ki": thesis.TABLE_5_3, "Kd": thesis.TABLE_5_2})
#: Which thesis table holds each output (for display).
TABLE_NAMES = MappingProxyType({"Kp": "Table 5.1", "Ki": "Table 5.3", "Kd": "Table 5.2"})

#: Default slope of the S/B sigmoids (per unit of the [0, 1] universe).
DEFAULT_SLOPE = 15.0
#: Default derivative time scale: de_max = e_max / TAU_DE when de_max="auto".
TAU_DE = 0.1


class SupervisorError(ValueError):
    """Bad configuration of the fuzzy supervisor (names the parameter)."""


# ---------------------------------------------------------------------------
# rule base as data
# ---------------------------------------------------------------------------
def rule_table(tables=None) -> dict:
    """The MIMO rule base (eq. 5.6): ``{(e, de): (Kp term, Ki term, Kd term)}``.

    Built from Tables 5.1-5.3 (default) or from ``tables``, a mapping
    output name -> ``{(e, de): term}``. Validates term names; an empty rule
    base raises :class:`SupervisorError`.
    """
    tables = RULE_TABLES if tables is None else tables
    if not hasattr(tables, "keys") or not hasattr(tables, "__getitem__"):
        raise TypeError(f"tables must be a mapping output name -> {{(e, de): term}}, "
                        f"got {type(tables).__name__}")
    missing = [k for k in OUTPUTS if k not in tables]
    if missing:
        raise SupervisorError(f"tables: missing rule table(s) for {missing}; need {OUTPUTS}")
    cells = set()
    for name in OUTPUTS:
        tab = tables[name]
        if not hasattr(tab, "items"):
            raise TypeError(f"tables[{name!r}] must be a mapping (e, de) -> term, "
                            f"got {type(tab).__name__}")
        if not tab:
            raise SupervisorError(f"tables[{name!r}]: empty rule base")
        for cell, term in tab.items():
            if not (isinstance(cell, tuple) and len(cell) == 2):
                raise SupervisorError(f"tables[{name!r}]: keys must be (e, de) term pairs, "
                                      f"got {cell!r}")
            e, de = cell
            if e not in INPUT_TERMS or de not in INPUT_TERMS:
                raise SupervisorError(
                    f"tables[{name!r}]: unknown input term in cell {(e, de)}; "
                    f"allowed {INPUT_TERMS}"
                )
            if term not in OUTPUT_TERMS[name]:
                raise SupervisorError(
                    f"tables[{name!r}][{(e, de)}] = {term!r}; allowed {OUTPUT_TERMS[name]}"
                )
        cells |= set(tab)
    # MIMO form needs every output to be defined in every cell it lists
    out = {}
    for cell in sorted(cells, key=lambda c: (INPUT_TERMS.index(c[0]), INPUT_TERMS.index(c[1]))):
        if not all(cell in tables[n] for n in OUTPUTS):
            raise SupervisorError(
                f"tables: cell {cell} is defined for some outputs only; the MIMO form "
                "(eq. 5.6) needs all three"
            )
        out[cell] = tuple(tables[n][cell] for n in OUTPUTS)
    return out


def check_table_c3() -> list[dict]:
    """Compare Table C.3 (MIMO form) with Tables 5.1-5.3, cell by cell.

    Returns one row per cell: ``{"e", "de", "C.3": (Kp, Kd, Ki), "5.x":
    (Kp, Kd, Ki), "agree": bool}`` in the thesis's printing order (Table
    C.3's rule number), K'p K'd K'i as printed there.
    """
    rows = []
    for e in INPUT_TERMS:
        for de in INPUT_TERMS:
            c3 = tuple(thesis.TABLE_C_3[(e, de)])
            t5 = (thesis.TABLE_5_1[(e, de)], thesis.TABLE_5_2[(e, de)], thesis.TABLE_5_3[(e, de)])
            rows.append({"rule": len(rows) + 1, "e": e, "de": de, "C.3": c3, "5.x": t5,
                         "agree": c3 == t5})
    return rows


#: The three rules the thesis writes out in the text (eqs. 5.8-5.10) as
#: (e, de) -> (Kp, Ki, Kd) -- read from the equations, not from the tables.
#: Added here (not in lynxlab.thesis) because it is prose turned into a rule, by H-fsc.
TEXT_RULES = MappingProxyType({
    "eq. 5.8": (("PB", "ZE"), ("B", "S", "S")),
    "eq. 5.9": (("ZE", "NB"), ("S", "B", "B")),
    "eq. 5.10": (("ZE", "ZE"), ("B", "M", "S")),
})


def text_rules_check() -> list[dict]:
    """Compare the rules written in the text (eqs. 5.8-5.10) with Tables 5.1-5.3."""
    table = rule_table()
    rows = []
    for where, (cell, terms) in TEXT_RULES.items():
        tab = table[cell]
        rows.append({"where": where, "e": cell[0], "de": cell[1], "text": terms,
                     "tables": tab, "agree": tab == terms,
                     "differs": [OUTPUTS[i] for i in range(3) if tab[i] != terms[i]]})
    return rows


# ---------------------------------------------------------------------------
# membership functions as data
# ---------------------------------------------------------------------------
def input_terms():
    """Seven evenly spread triangles on [-1, 1] (Fig. 5.3), end terms as shoulders."""
    from lynxlab.fuzzy.membership import evenly_spaced_terms

    return evenly_spaced_terms(-1.0, 1.0, INPUT_TERMS)


def output_terms(name: str, slope: float = DEFAULT_SLOPE):
    """Output terms of Fig. 5.4 on [0, 1].

    ``Kp``/``Kd``: S = falling sigmoid, B = rising sigmoid, both centred at
    0.5 with ``|slope|`` (a complementary pair, S + B = 1). ``Ki``:
    triangles S (0, 0, 0.5), M (0, 0.5, 1), B (0.5, 1, 1).
    """
    from lynxlab.fuzzy.membership import Term

    slope = real_scalar("slope", slope)
    if slope <= 0:
        raise SupervisorError(f"slope must be a finite number > 0, got {slope}")
    if name in ("Kp", "Kd"):
        return (Term("S", "sigmf", (-slope, 0.5)), Term("B", "sigmf", (slope, 0.5)))
    if name == "Ki":
        return (Term("S", "trimf", (0.0, 0.0, 0.5)), Term("M", "trimf", (0.0, 0.5, 1.0)),
                Term("B", "trimf", (0.5, 1.0, 1.0)))
    raise SupervisorError(f"output name must be one of {OUTPUTS}, got {name!r}")


# ---------------------------------------------------------------------------
# gain ranges, eqs. (5.3)-(5.5)
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class GainRange:
    """``[K_min, K_max]`` of one PID gain (eqs. 5.3-5.5); scalars or per joint (n,).

    ``K = (K_max - K_min) K' + K_min`` for a tuner output ``K'`` in [0, 1].
    Raises :class:`SupervisorError` for NaN/inf, negative gains or
    ``K_min > K_max``.
    """

    Kmin: np.ndarray
    Kmax: np.ndarray
    name: str = field(default="K", compare=False)

    def __post_init__(self):
        arrs = []
        for label, v in (("Kmin", self.Kmin), ("Kmax", self.Kmax)):
            if v is None or isinstance(v, (str, bytes)):
                raise TypeError(f"{self.name} range: {label} must be a number or an array, "
                                f"got {v!r}")
            try:
                arrs.append(np.array(v, dtype=float))  # a copy
            except (TypeError, ValueError):
                raise TypeError(f"{self.name} range: {label} must be a number or an array, "
                                f"got {v!r}") from None
        lo, hi = arrs
        for label, v in (("Kmin", lo), ("Kmax", hi)):
            if v.ndim > 1:
                raise SupervisorError(f"{self.name} range: {label} must be a scalar or (n,), "
                                      f"got shape {v.shape}")
            if not np.all(np.isfinite(v)):
                raise SupervisorError(f"{self.name} range: {label} must be finite, got {v}")
            if np.any(v < 0):
                raise SupervisorError(f"{self.name} range: {label} must be >= 0, got {v}")
        if lo.ndim and hi.ndim and lo.shape != hi.shape:
            raise SupervisorError(f"{self.name} range: Kmin and Kmax must have the same shape, "
                                  f"got {lo.shape} and {hi.shape}")
        if np.any(lo > hi):
            raise SupervisorError(
                f"{self.name} range: needs Kmin <= Kmax, got Kmin={lo}, Kmax={hi}"
            )
        lo.flags.writeable = False
        hi.flags.writeable = False
        object.__setattr__(self, "Kmin", lo)
        object.__setattr__(self, "Kmax", hi)

    def gain(self, k_norm):
        """Eq. (5.3)/(5.4)/(5.5): ``(Kmax - Kmin) * k_norm + Kmin``."""
        return (self.Kmax - self.Kmin) * k_norm + self.Kmin

    def to_dict(self) -> dict:
        return {"Kmin": self.Kmin.tolist(), "Kmax": self.Kmax.tolist()}


def gain_ranges_around(Kp, Ki, Kd, spread=0.5) -> dict:
    """Ranges ``[K (1 - s), K (1 + s)]`` around fixed (e.g. Ziegler-Nichols) gains.

    Sec. 5.3's second way of choosing the ranges: "determine the fixed PID
    parameters, which is obtained using Z-N tuning method, then choose values
    around it". ``spread`` is a fraction (0 <= s <= 1), one for all gains or
    a dict ``{"Kp": s, "Ki": s, "Kd": s}``. The default +-50 % is our choice
    (the thesis prints no ranges). Returns ``{"Kp": GainRange, ...}``.
    """
    gains = {"Kp": Kp, "Ki": Ki, "Kd": Kd}
    spreads = spread if isinstance(spread, dict) else dict.fromkeys(OUTPUTS, spread)
    out = {}
    for k in OUTPUTS:
        s = real_scalar(f"spread[{k!r}]", spreads.get(k, 0.5))
        if not 0.0 <= s <= 1.0:
            raise SupervisorError(f"spread[{k!r}] must be in [0, 1], got {s}")
        from lynxlab.checks import real_array

        g = real_array(k, gains[k])
        if np.any(g < 0):
            raise SupervisorError(f"{k} must be finite and >= 0, got {g}")
        out[k] = GainRange(g * (1.0 - s), g * (1.0 + s), name=k)
    return out


def _as_range(value, name) -> GainRange:
    if isinstance(value, GainRange):
        return GainRange(value.Kmin, value.Kmax, name=name)
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise SupervisorError(
            f"{name} range must be a GainRange or a pair (Kmin, Kmax), got {value!r}"
        ) from None
    return GainRange(lo, hi, name=name)


# ---------------------------------------------------------------------------
# the fuzzy tuner
# ---------------------------------------------------------------------------
class FuzzySupervisor:
    """The fuzzy tuner of Fig. 5.1 / Fig. 5.2: ``(e_n, de_n) -> (K'p, K'i, K'd)``.

    Parameters
    ----------
    form : {"mimo", "miso"}
        One Mamdani system with three outputs (Fig. 5.5, eq. 5.6) or three
        one-output systems (Fig. 5.6, eq. 5.7).
    slope : float
        Slope of the S/B sigmoids of K'p and K'd (> 0).
    rescale : bool
        Map each centroid so that its attainable extremes are 0 and 1 (see
        the module docstring). False keeps the raw centroid.
    tables : mapping, optional
        Output name -> ``{(e, de): term}``; defaults to Tables 5.1-5.3.
    resolution : int
        Samples of the output universes (dense: the sigmoids are sampled).
    and_op, implication, defuzz : str
        Passed to :class:`lynxlab.fuzzy.inference.MamdaniSystem`
        (thesis: min, min, centroid).
    """

    def __init__(self, *, form="mimo", slope=DEFAULT_SLOPE, rescale=True, tables=None,
                 resolution=1001, and_op="min", implication="min", defuzz="centroid"):
        from lynxlab.fuzzy.inference import MamdaniSystem, Rule
        from lynxlab.fuzzy.membership import Variable

        if not isinstance(form, str) or form not in ("mimo", "miso"):
            raise SupervisorError(f"form must be 'mimo' or 'miso', got {form!r}")
        if not isinstance(rescale, (bool, np.bool_)):
            raise TypeError(f"rescale must be True or False, got {rescale!r}")
        resolution = positive_int("resolution", resolution, minimum=3, maximum=1_000_000)
        self.form = form
        self.slope = real_scalar("slope", slope)
        self.rescale = bool(rescale)
        self.table = rule_table(tables)
        terms_in = input_terms()
        self.inputs = (Variable("e", -1.0, 1.0, terms_in), Variable("de", -1.0, 1.0, terms_in))
        self.outputs = tuple(Variable(k, 0.0, 1.0, output_terms(k, self.slope)) for k in OUTPUTS)
        kw = dict(and_op=and_op, implication=implication, defuzz=defuzz, resolution=resolution)
        cells = list(self.table)
        if form == "mimo":
            rules = [Rule(cell, self.table[cell]) for cell in cells]
            self.systems = (MamdaniSystem(self.inputs, self.outputs, rules, **kw),)
        else:
            self.systems = tuple(
                MamdaniSystem(self.inputs, (self.outputs[i],),
                              [Rule(cell, (self.table[cell][i],)) for cell in cells], **kw)
                for i in range(3)
            )
        self._lo, self._hi = self._extremes(resolution, defuzz)
        self._lo.flags.writeable = False
        self._hi.flags.writeable = False
        self.__dict__["_frozen"] = True

    def __setattr__(self, name, value):
        # a supervisor is shared (default_supervisor, its tabulated fast path): once
        # built it cannot change -- build a new one with other arguments instead
        if self.__dict__.get("_frozen"):
            raise AttributeError(
                f"FuzzySupervisor is immutable: cannot set {name!r} (build a new "
                f"FuzzySupervisor(..., {name}=...) instead)")
        object.__setattr__(self, name, value)

    def __delattr__(self, name):
        raise AttributeError(f"FuzzySupervisor is immutable: cannot delete {name!r}")

    def _extremes(self, resolution, method):
        """Centroid when only the lowest (S) / only the highest (B) term fires fully."""
        from lynxlab.fuzzy.defuzz import defuzz

        lo, hi = [], []
        for var in self.outputs:
            x = np.linspace(var.lo, var.hi, int(resolution))
            lo.append(float(defuzz(x, var.terms[0](x), method)))
            hi.append(float(defuzz(x, var.terms[-1](x), method)))
        return np.array(lo), np.array(hi)

    @property
    def n_rules(self) -> int:
        return len(self.table)

    @property
    def raw_bounds(self) -> dict:
        """Output name -> (centroid with only S firing, centroid with only B firing)."""
        return {k: (float(self._lo[i]), float(self._hi[i])) for i, k in enumerate(OUTPUTS)}

    def normalise_inputs(self, e_n, de_n):
        """Clip normalised inputs to the universe [-1, 1]; NaN raises ValueError."""
        e_n = _float_input("e_n", e_n)
        de_n = _float_input("de_n", de_n)
        if np.isnan(e_n).any() or np.isnan(de_n).any():
            raise SupervisorError("supervisor inputs e_n / de_n contain NaN")
        return np.clip(e_n, -1.0, 1.0), np.clip(de_n, -1.0, 1.0)

    def raw(self, e_n, de_n) -> tuple:
        """Defuzzified outputs ``(K'p, K'i, K'd)`` before rescaling (inputs clipped)."""
        e_n, de_n = self.normalise_inputs(e_n, de_n)
        if self.form == "mimo":
            return tuple(self.systems[0].evaluate(e_n, de_n))
        return tuple(s.evaluate(e_n, de_n)[0] for s in self.systems)

    def evaluate(self, e_n, de_n, *, clip=True) -> tuple:
        """Tuner outputs ``(K'p, K'i, K'd)`` in [0, 1], vectorised over inputs.

        MIMO and MISO agree exactly: a rule's firing strength depends only on
        its antecedent, and Mamdani aggregation and defuzzification act on
        each output separately, so splitting one three-consequent rule into
        three one-consequent rules changes nothing.
        """
        raw = self.raw(e_n, de_n)
        if not self.rescale:
            return raw
        out = []
        for i, c in enumerate(raw):
            k = (np.asarray(c) - self._lo[i]) / (self._hi[i] - self._lo[i])
            out.append(np.clip(k, 0.0, 1.0) if clip else k)
        return tuple(out)

    def lookup(self, k: int = 16) -> SupervisorTable:
        """The fast path: this supervisor tabulated on a term-aligned grid (cached per ``k``)."""
        k = positive_int("k", k, minimum=2, maximum=512)
        cache = self.__dict__.setdefault("_tables", {})
        if k not in cache:
            cache[k] = SupervisorTable(self, k)
        return cache[k]

    def skfuzzy_evaluator(self, resolution=None):
        """The same supervisor driven through ``skfuzzy.control`` (slow; for checks and timing).

        Returns a callable ``(e_n, de_n) -> (3, ...)`` array like
        :meth:`SupervisorTable.evaluate`: the MIMO system rebuilt by
        :func:`lynxlab.fuzzy.skfuzzy_bridge.to_skfuzzy`, one ``compute()`` per
        point, rescaled like :meth:`evaluate`.
        """
        from lynxlab.fuzzy.inference import MamdaniSystem
        from lynxlab.fuzzy.skfuzzy_bridge import to_skfuzzy

        st_ = self.systems[0].structure() if self.form == "mimo" else MamdaniSystem(
            self.inputs, self.outputs,
            [r for r in _mimo_rules(self.table)]).structure()
        if resolution is not None:
            st_ = MamdaniSystem.from_structure(st_, resolution=int(resolution)).structure()
        sk = to_skfuzzy(st_)
        lo, hi, rescale = self._lo, self._hi, self.rescale

        def evaluate(e_n, de_n):
            e_n, de_n = self.normalise_inputs(e_n, de_n)
            raw = np.stack(sk.evaluate(e_n, de_n))
            if not rescale:
                return raw
            k = (raw - lo.reshape((3,) + (1,) * (raw.ndim - 1))) / (
                hi - lo).reshape((3,) + (1,) * (raw.ndim - 1))
            return np.clip(k, 0.0, 1.0)

        return evaluate

    def gains(self, e_n, de_n, ranges: dict) -> dict:
        """PID gains by eqs. (5.3)-(5.5) for normalised inputs and ``ranges``."""
        if not hasattr(ranges, "__getitem__") or isinstance(ranges, (str, bytes)):
            raise TypeError(f"ranges must be a mapping 'Kp'/'Ki'/'Kd' -> GainRange, "
                            f"got {ranges!r}")
        missing = [k for k in OUTPUTS if k not in ranges]
        if missing:
            raise SupervisorError(f"ranges: missing {missing}; need {OUTPUTS}")
        k = self.evaluate(e_n, de_n)
        return {name: _as_range(ranges[name], name).gain(k[i]) for i, name in enumerate(OUTPUTS)}

    def structure(self) -> dict:
        """Plain data: form, variables with terms, the rule table, rescale bounds."""
        return {
            "form": self.form,
            "inputs": [v.to_dict() for v in self.inputs],
            "outputs": [v.to_dict() for v in self.outputs],
            "rules": [{"e": e, "de": de, **dict(zip(OUTPUTS, t, strict=True))}
                      for (e, de), t in self.table.items()],
            "n_rules": self.n_rules,
            "rescale": self.rescale,
            "raw_bounds": self.raw_bounds,
            "systems": len(self.systems),
        }


@functools.lru_cache(maxsize=1)
def default_supervisor() -> FuzzySupervisor:
    """The default :class:`FuzzySupervisor` (MIMO, Tables 5.1-5.3), built once per process.

    A supervisor does not change after construction, so controllers may share it
    (and its tabulated fast path).
    """
    return FuzzySupervisor()


def _float_input(name, value) -> np.ndarray:
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a real number or an array of reals, got {value!r}")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real number or an array of reals, "
                        f"got {value!r}") from None


def _mimo_rules(table):
    from lynxlab.fuzzy.inference import Rule

    return [Rule(cell, terms) for cell, terms in table.items()]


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

    def __init__(self, supervisor: FuzzySupervisor, k: int = 16, chunk: int = 500):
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
        fe, fd = E.ravel(), D.ravel()
        vals = np.empty((3, fe.size))
        for a in range(0, fe.size, chunk):
            out = supervisor.evaluate(fe[a:a + chunk], fd[a:a + chunk])
            for i in range(3):
                vals[i, a:a + chunk] = out[i]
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
        # the same planes as Python floats, for the few-joint hot path
        self._coef_py = self._coef.reshape(len(self._main), 2, 9).tolist()
        self._main_py = self._main.tolist()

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
        w = np.ones((z.shape[1], 3, 1))
        w[:, 1:, 0] = (x - idx).T  # (1, fx, fy) per point
        fx, fy = w[:, 1, 0], w[:, 2, 0]
        sq = idx[0] * (self._n - 1) + idx[1]
        tri = np.where(self._main[sq], fx < fy, fx + fy > 1.0).astype(np.intp)
        v = np.matmul(self._coef[sq, tri], w)[..., 0]  # (m, 3 outputs)
        return np.minimum(np.maximum(v.T, 0.0), 1.0).reshape((3,) + shape)

    def _evaluate_small(self, es, ds):
        """:meth:`evaluate` for a few points, in plain Python (same planes, same clipping)."""
        n1 = self._n - 1
        h = 0.5 * n1
        top = n1 - 1
        main, coef = self._main_py, self._coef_py
        o0, o1, o2 = [], [], []
        for e, d in zip(es, ds, strict=True):
            if e != e or d != d:
                raise SupervisorError("supervisor inputs e_n / de_n contain NaN")
            x = (-1.0 if e < -1.0 else 1.0 if e > 1.0 else e) * h + h
            y = (-1.0 if d < -1.0 else 1.0 if d > 1.0 else d) * h + h
            i = int(x)
            j = int(y)
            if i > top:
                i = top
            if j > top:
                j = top
            fx = x - i
            fy = y - j
            sq = i * n1 + j
            tri = (fx < fy) if main[sq] else (fx + fy > 1.0)
            c = coef[sq][1 if tri else 0]
            for out, k in ((o0, 0), (o1, 3), (o2, 6)):
                v = c[k] + c[k + 1] * fx + c[k + 2] * fy
                out.append(0.0 if v < 0.0 else 1.0 if v > 1.0 else v)
        return np.array((o0, o1, o2))

    def max_error(self, n: int = 2000, seed: int = 0) -> np.ndarray:
        """Largest ``|table - exact|`` per output over ``n`` random inputs (seeded)."""
        rng = np.random.default_rng(seed)
        e, d = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        return np.abs(self.evaluate(e, d) - np.stack(self.supervisor.evaluate(e, d))).max(axis=1)


# ---------------------------------------------------------------------------
# the supervised PID (controller protocol)
# ---------------------------------------------------------------------------
class FuzzySupervisoryPID:
    """PID whose gains a :class:`FuzzySupervisor` sets at every sample (Fig. 5.1).

    Parameters
    ----------
    Kp, Ki, Kd : GainRange or (Kmin, Kmax)
        Ranges of eqs. (5.3)-(5.5); scalars or per joint (n,). See
        :func:`gain_ranges_around` to set them around Ziegler-Nichols gains.
    supervisor : FuzzySupervisor, optional
        Default: :func:`default_supervisor` (MIMO, Tables 5.1-5.3, shared).
    e_max : float, (n,) array or "auto"
        Error scaling (rad): ``e_n = e / e_max``. "auto": ``|e|`` at the first
        sample after :meth:`reset`, per joint (floored at 1e-6 rad).
    de_max : float, (n,) array or "auto"
        Error-rate scaling (rad/s): ``de_n = (de/dt) / de_max`` with ``de``
        from eq. (5.2). "auto": ``e_max / tau_de``.
    tau_de : float
        Time scale of the "auto" ``de_max`` (s).
    fast : int or None
        ``k`` of the tabulated fast path (:class:`SupervisorTable`, default
        16); ``None`` calls the exact Mamdani system at every sample (about
        1 ms per sample).
    evaluator : callable, optional
        Replaces the supervisor's evaluation: ``(e_n, de_n) -> (3, n)``
        outputs in [0, 1] (e.g. :meth:`FuzzySupervisor.skfuzzy_evaluator`).
    pid_kwargs :
        Passed to :class:`lynxlab.pid.PID` (``Tf``, ``u_limit``, ``antiwindup``).

    Telemetry: ``{"Kp", "Ki", "Kd"}`` -- the gains used at the last step.
    """

    def __init__(self, Kp, Ki, Kd, *, supervisor=None, e_max="auto", de_max="auto",
                 tau_de=TAU_DE, fast=16, evaluator=None, **pid_kwargs):
        self.ranges = {"Kp": _as_range(Kp, "Kp"), "Ki": _as_range(Ki, "Ki"),
                       "Kd": _as_range(Kd, "Kd")}
        self.supervisor = default_supervisor() if supervisor is None else supervisor
        if not isinstance(self.supervisor, FuzzySupervisor):
            raise TypeError(f"supervisor must be a FuzzySupervisor, got {type(supervisor)}")
        self.e_max = self._scale(e_max, "e_max")
        self.de_max = self._scale(de_max, "de_max")
        tau_de = real_scalar("tau_de", tau_de)
        if not tau_de > 0:
            raise SupervisorError(f"tau_de must be a finite number > 0 s, got {tau_de}")
        self.tau_de = tau_de
        self.fast = None if fast is None else positive_int("fast", fast, minimum=2, maximum=512)
        if self.fast is not None and self.fast % 2:
            raise SupervisorError(f"fast must be None or an even integer >= 2 (the table's k), "
                                  f"got {fast!r}")
        from lynxlab.pid import PID

        allowed = {"Tf", "u_limit", "antiwindup", "Tt"}
        unknown = sorted(set(pid_kwargs) - allowed)
        if unknown:
            raise TypeError(f"unexpected keyword argument(s) {unknown}; PID options are "
                            f"{sorted(allowed)}")
        g = self._mid_gains()
        PID(g["Kp"], g["Ki"], g["Kd"], **pid_kwargs)  # validates Tf, u_limit, ... now
        if evaluator is not None:
            if not callable(evaluator):
                raise TypeError(f"evaluator must be callable, got {type(evaluator).__name__}")
            self._eval = evaluator
        else:
            self._eval = (self.supervisor.evaluate if self.fast is None
                          else self.supervisor.lookup(self.fast).evaluate)
        self.pid_kwargs = dict(pid_kwargs)
        self._pid = None
        self._n = None

    @staticmethod
    def _scale(value, name):
        if isinstance(value, str):
            if value != "auto":
                raise SupervisorError(f"{name} must be a positive number or 'auto', got {value!r}")
            return None
        if value is None:
            raise TypeError(f"{name} must be a positive number, an array or 'auto', got None")
        try:
            v = np.array(value, dtype=float)  # a copy
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be a positive number, an array or 'auto', "
                            f"got {value!r}") from None
        if v.ndim > 1 or not np.all(np.isfinite(v)) or np.any(v <= 0):
            raise SupervisorError(f"{name} must be finite and > 0 (scalar or (n,)), got {v}")
        v.flags.writeable = False
        return v

    def _mid_gains(self):
        return {k: r.gain(0.5) for k, r in self.ranges.items()}

    def reset(self, n: int) -> None:
        """Clear all state for ``n`` joints."""
        from lynxlab.pid import PID

        n = positive_int("n", n)
        for name, v in (("e_max", self.e_max), ("de_max", self.de_max)):
            if v is not None and v.ndim == 1 and v.size not in (1, n):
                raise ValueError(f"{name} has {v.size} entries but the controller was reset "
                                 f"for n={n}")
        g = self._mid_gains()
        self._pid = PID(g["Kp"], g["Ki"], g["Kd"], **self.pid_kwargs)
        self._pid.reset(n)
        self._n = n
        self._e_prev = None
        self._emax = None if self.e_max is None else np.broadcast_to(self.e_max, (n,)).copy()
        self._demax = None if self.de_max is None else np.broadcast_to(self.de_max, (n,)).copy()
        for name, rg in self.ranges.items():
            for label, v in (("Kmin", rg.Kmin), ("Kmax", rg.Kmax)):
                if v.ndim and v.shape != (n,):
                    raise ValueError(f"{name} range {label} has shape {v.shape}; reset for n={n}")
        # eqs. (5.3)-(5.5) for all three gains at once: G = Kmin + (Kmax - Kmin) K'
        self._Kmin = np.stack([np.broadcast_to(self.ranges[k].Kmin, (n,)) for k in OUTPUTS])
        self._span = np.stack([np.broadcast_to(self.ranges[k].Kmax, (n,)) for k in OUTPUTS]
                              ) - self._Kmin
        self._G = np.stack([np.broadcast_to(g[k], (n,)) for k in OUTPUTS]).astype(float)

    def step(self, r, y, dt):
        """One sample: supervisor -> gains (eqs. 5.1-5.5) -> ``PID.step_gains``."""
        if self._pid is None:
            raise RuntimeError("call reset(n) before step()")
        dt = check_dt(dt)
        r = joint_signal("r", r, self._n)
        y = joint_signal("y", y, self._n)
        e = r - y  # eq. (5.1)
        if not np.isfinite(e).all():
            raise ValueError("r - y must be finite, got an overflow")
        if self._emax is None:
            self._emax = np.maximum(np.abs(e), 1e-6) * np.ones(self._n)
        if self._demax is None:
            self._demax = self._emax / self.tau_de
        de = np.zeros_like(e) if self._e_prev is None else e - self._e_prev  # eq. (5.2)
        self._e_prev = e
        k = self._eval(e / self._emax, de / (dt * self._demax))
        G = self._G = self._Kmin + self._span * k  # (3, n): Kp, Ki, Kd
        return self._pid.step_gains(r, y, dt, G[0], G[1], G[2])

    def telemetry(self) -> dict:
        """The gains used at the last step: ``{"Kp", "Ki", "Kd"}`` each (n,)."""
        G = self._G
        return {"Kp": G[0].copy(), "Ki": G[1].copy(), "Kd": G[2].copy()}
