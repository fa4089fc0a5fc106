"""The fuzzy supervisor of thesis Chapter 5 (Figs. 5.2-5.6, eqs. 5.2-5.5).

What this module holds:

* the supervisor's structure as data -- inputs ``e`` and ``de`` with seven
  terms each (NB..PB) on the normalised universe ``[-1, 1]``, outputs
  ``K'p`` and ``K'd`` with two sigmoid terms (S, B) and ``K'i`` with three
  triangles (S, M, B) on ``[0, 1]`` (Figs. 5.2-5.4);
* the rule base is :mod:`lynxlab.supervisory.rules` (Tables 5.1-5.3);
* :class:`GainRange` / :func:`gain_ranges_around` -- the intervals
  ``[K_min, K_max]`` of eqs. (5.3)-(5.5), set around Ziegler-Nichols gains;
* :class:`FuzzySupervisor` -- the fuzzy tuner, built on the generic
  :class:`lynxlab.fuzzy.inference.MamdaniSystem` either as one
  three-output system (MIMO, Fig. 5.5) or as three one-output systems
  (MISO, Fig. 5.6); both give the same numbers (see
  :meth:`FuzzySupervisor.evaluate` and the tests);
* the controller of Fig. 5.1 is :mod:`lynxlab.supervisory.controller`.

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

import numpy as np

from ..checks import positive_int, real_array, real_scalar
from ..errors import SupervisorError
from ..fuzzy.defuzz import defuzz
from ..fuzzy.inference import MamdaniSystem, Rule
from ..fuzzy.membership import Term, Variable, evenly_spaced_terms
from ..fuzzy.skfuzzy_bridge import to_skfuzzy
from .rules import INPUT_TERMS, OUTPUTS, _mimo_rules, rule_table

#: Default slope of the S/B sigmoids (per unit of the [0, 1] universe).
DEFAULT_SLOPE = 15.0


#: Default derivative time scale: de_max = e_max / TAU_DE when de_max="auto".
TAU_DE = 0.1


# ---------------------------------------------------------------------------
# membership functions as data
# ---------------------------------------------------------------------------
def _float_input(name, value) -> np.ndarray:
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a real number or an array of reals, got {value!r}")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real number or an array of reals, "
                        f"got {value!r}") from None


def input_terms():
    """Seven evenly spread triangles on [-1, 1] (Fig. 5.3), end terms as shoulders.

    Returns
    -------
    tuple of Term
    """

    return evenly_spaced_terms(-1.0, 1.0, INPUT_TERMS)


def output_terms(name: str, slope: float = DEFAULT_SLOPE):
    """Output terms of Fig. 5.4 on [0, 1].

    ``Kp``/``Kd``: S = falling sigmoid, B = rising sigmoid, both centred at
    0.5 with ``|slope|`` (a complementary pair, S + B = 1). ``Ki``:
    triangles S (0, 0, 0.5), M (0, 0.5, 1), B (0.5, 1, 1).

    Parameters
    ----------
    name : {"Kp", "Ki", "Kd"}
        The output.
    slope : float
        Slope of the sigmoids (> 0), per unit of the [0, 1] universe.

    Returns
    -------
    tuple of Term

    Raises
    ------
    SupervisorError
        For a slope <= 0 or another name.
    """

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

    Parameters
    ----------
    Kmin, Kmax : float or array_like, shape (n,)
        Bounds of the gain, in its unit (V/rad, V/(rad*s), V*s/rad); >= 0, kept
        read-only.
    name : str
        The gain's name, used in messages.

    Examples
    --------
    Eq. (5.3) a quarter of the way up a range:

    >>> float(GainRange(10.0, 30.0, name="Kp").gain(0.25))
    15.0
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
        """Eq. (5.3)/(5.4)/(5.5): ``(Kmax - Kmin) * k_norm + Kmin``.

        Parameters
        ----------
        k_norm : float or array_like
            The tuner output ``K'`` in [0, 1].

        Returns
        -------
        numpy.ndarray
            The gain, in the unit of ``Kmin``/``Kmax``.
        """
        return (self.Kmax - self.Kmin) * k_norm + self.Kmin

    def to_dict(self) -> dict:
        """Plain data: ``{"Kmin": [...], "Kmax": [...]}``.

        Returns
        -------
        dict
        """
        return {"Kmin": self.Kmin.tolist(), "Kmax": self.Kmax.tolist()}


def gain_ranges_around(Kp, Ki, Kd, spread=0.5) -> dict:
    """Ranges ``[K (1 - s), K (1 + s)]`` around fixed (e.g. Ziegler-Nichols) gains.

    Sec. 5.3's second way of choosing the ranges: "determine the fixed PID
    parameters, which is obtained using Z-N tuning method, then choose values
    around it". ``spread`` is a fraction (0 <= s <= 1), one for all gains or
    a dict ``{"Kp": s, "Ki": s, "Kd": s}``. The default +-50 % is our choice
    (the thesis prints no ranges). Returns ``{"Kp": GainRange, ...}``.

    Parameters
    ----------
    Kp, Ki, Kd : float or array_like, shape (n,)
        The fixed gains, V/rad, V/(rad*s), V*s/rad (>= 0).
    spread : float or dict
        Relative half-width in [0, 1], for all gains or per gain.

    Returns
    -------
    dict
        ``{"Kp": GainRange, "Ki": GainRange, "Kd": GainRange}``.

    Raises
    ------
    SupervisorError
        For a spread outside [0, 1] or a negative gain.
    """
    gains = {"Kp": Kp, "Ki": Ki, "Kd": Kd}
    spreads = spread if isinstance(spread, dict) else dict.fromkeys(OUTPUTS, spread)
    out = {}
    for k in OUTPUTS:
        s = real_scalar(f"spread[{k!r}]", spreads.get(k, 0.5))
        if not 0.0 <= s <= 1.0:
            raise SupervisorError(f"spread[{k!r}] must be in [0, 1], got {s}")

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
        """Clip normalised inputs to the universe [-1, 1]; NaN raises ValueError.

        Parameters
        ----------
        e_n : float or array_like
            Normalised error ``e / e_max`` (clipped to [-1, 1]).
        de_n : float or array_like
            Normalised error rate ``(de/dt) / de_max`` (clipped to [-1, 1]).

        Returns
        -------
        tuple of numpy.ndarray
            ``(e_n, de_n)`` clipped.

        Raises
        ------
        TypeError
            If an input is not numeric.
        SupervisorError
            If an input holds NaN.
        """
        e_n = _float_input("e_n", e_n)
        de_n = _float_input("de_n", de_n)
        if np.isnan(e_n).any() or np.isnan(de_n).any():
            raise SupervisorError("supervisor inputs e_n / de_n contain NaN")
        return np.clip(e_n, -1.0, 1.0), np.clip(de_n, -1.0, 1.0)

    def raw(self, e_n, de_n) -> tuple:
        """Defuzzified outputs ``(K'p, K'i, K'd)`` before rescaling (inputs clipped).

        Parameters
        ----------
        e_n : float or array_like
            Normalised error ``e / e_max`` (clipped to [-1, 1]).
        de_n : float or array_like
            Normalised error rate ``(de/dt) / de_max`` (clipped to [-1, 1]).

        Returns
        -------
        tuple of numpy.ndarray
        """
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

        Parameters
        ----------
        e_n : float or array_like
            Normalised error ``e / e_max`` (clipped to [-1, 1]).
        de_n : float or array_like
            Normalised error rate ``(de/dt) / de_max`` (clipped to [-1, 1]).
        clip : bool
            Clip the rescaled outputs to [0, 1] (against round-off).

        Returns
        -------
        tuple of numpy.ndarray
            ``(K'p, K'i, K'd)``, shapes of the broadcast inputs.

        Examples
        --------
        At zero error and zero change only the centre rule of Tables 5.1-5.3 fires
        (K'p B, K'i M, K'd B), so the rescaled outputs are 1, 1/2 and 1:

        >>> s = default_supervisor()
        >>> [round(float(k), 4) for k in s.evaluate(0.0, 0.0)]
        [1.0, 0.5, 1.0]
        """
        return tuple(self.rescaled(i, c, clip=clip) for i, c in enumerate(self.raw(e_n, de_n)))

    def rescaled(self, i: int, c, *, clip=True) -> np.ndarray:
        """Output ``i``'s raw centroid ``c`` as :meth:`evaluate` returns it (rescaled, clipped).

        ``K' = (c - c_S) / (c_B - c_S)`` clipped to [0, 1] (module docstring); ``c`` itself
        when the supervisor does not rescale.

        Parameters
        ----------
        i : int
            The output: 0, 1, 2 for K'p, K'i, K'd.
        c : float or array_like
            Raw centroids of that output.
        clip : bool
            Clip to [0, 1] (against round-off).
        """
        if not self.rescale:
            return c
        k = (np.asarray(c) - self._lo[i]) / (self._hi[i] - self._lo[i])
        return np.clip(k, 0.0, 1.0) if clip else k

    def lookup(self, k: int = 16) -> SupervisorTable:  # noqa: F821 (imported below)
        """The fast path: this supervisor tabulated on a term-aligned grid (cached per ``k``).

        Parameters
        ----------
        k : int
            Grid points per input term interval (2..512).

        Returns
        -------
        SupervisorTable
        """
        k = positive_int("k", k, minimum=2, maximum=512)
        cache = self.__dict__.setdefault("_tables", {})
        if k not in cache:
            # lookup.py builds on this module: a top-level import would be circular
            from .lookup import SupervisorTable

            cache[k] = SupervisorTable(self, k)
        return cache[k]

    def skfuzzy_evaluator(self, resolution=None):
        """The same supervisor driven through ``skfuzzy.control`` (slow; for checks and timing).

        Returns a callable ``(e_n, de_n) -> (3, ...)`` array like
        :meth:`SupervisorTable.evaluate`: the MIMO system rebuilt by
        :func:`lynxlab.fuzzy.skfuzzy_bridge.to_skfuzzy`, one ``compute()`` per
        point, rescaled like :meth:`evaluate`.

        Parameters
        ----------
        resolution : int, optional
            Samples of the output universes in the skfuzzy twin (default this supervisor's).

        Returns
        -------
        callable
            ``(e_n, de_n) -> numpy.ndarray`` of shape ``(3, ...)``.
        """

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
        """PID gains by eqs. (5.3)-(5.5) for normalised inputs and ``ranges``.

        Parameters
        ----------
        e_n : float or array_like
            Normalised error ``e / e_max`` (clipped to [-1, 1]).
        de_n : float or array_like
            Normalised error rate ``(de/dt) / de_max`` (clipped to [-1, 1]).
        ranges : Mapping
            ``"Kp"``, ``"Ki"``, ``"Kd"`` -> :class:`GainRange` or ``(Kmin, Kmax)``.

        Returns
        -------
        dict
            ``"Kp"``, ``"Ki"``, ``"Kd"`` -> the gains.

        Raises
        ------
        TypeError
            If ``ranges`` is not a mapping.
        SupervisorError
            If a gain is missing from ``ranges``.
        """
        if not hasattr(ranges, "__getitem__") or isinstance(ranges, (str, bytes)):
            raise TypeError(f"ranges must be a mapping 'Kp'/'Ki'/'Kd' -> GainRange, "
                            f"got {ranges!r}")
        missing = [k for k in OUTPUTS if k not in ranges]
        if missing:
            raise SupervisorError(f"ranges: missing {missing}; need {OUTPUTS}")
        k = self.evaluate(e_n, de_n)
        return {name: _as_range(ranges[name], name).gain(k[i]) for i, name in enumerate(OUTPUTS)}

    def structure(self) -> dict:
        """Plain data: form, variables with terms, the rule table, rescale bounds.

        Returns
        -------
        dict
        """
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

    Returns
    -------
    FuzzySupervisor
    """
    return FuzzySupervisor()

