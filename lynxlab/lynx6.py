"""The Lynx6 case study of Chapter 6 and the claims of Chapter 7, recomputed.

What this module holds:

* :func:`fsc_controller` -- the fuzzy supervisory PID of Chapter 5 for any set
  of joints, its gain ranges set around Ziegler-Nichols gains (eq. 3.7) of
  each joint's motor, or around the course's PID gains;
* :func:`case_study` -- home -> ``DESIRED_DEG`` on all five joints with PID,
  FLC and FSC through :func:`lynxlab.ijc.run_ijc`, plus the PID with and
  without feedforward under a load step; :func:`case_study_table` puts our
  figures beside Tables 6.3 / 6.4;
* :func:`motor5_study` -- §6.2's motor-5 study: a step on eq. (6.1), a
  -0.5 N*m load at t = 1 s, classical tuning against the FSC, the gain
  trajectories (Fig. 6.18), and :func:`table_6_5` beside the thesis;
* :func:`check_claims` -- every summary claim of Chapters 6-7 with the
  thesis's number, what the thesis's own tables give, our number, and a
  verdict (confirmed / refuted / not reproducible) with the reason.

Units. We measure overshoot in percent of the step, rise time in seconds
and the steady-state error in degrees (the thesis's SIMULINK model is fed in
degrees, Appendix D). The thesis prints overshoot and SSE with no unit; the
claims about *reductions* are unit-free ratios and are judged as such.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import thesis

__all__ = [
    "CONTROLLERS", "fsc_ranges", "fsc_controller", "CaseStudy", "case_study",
    "case_study_table", "Motor5Study", "motor5_study", "table_6_5", "Claim", "Verdict",
    "CLAIMS", "judge", "check_claims", "claims_table", "metrics_row", "load_deviation_deg",
]

#: The controllers of the case study, in display order.
CONTROLLERS = ("PID", "FLC", "FSC")
#: Verdict words.
CONFIRMED, REFUTED, NOT_REPRODUCIBLE = "confirmed", "refuted", "not reproducible"


# ---------------------------------------------------------------------------
# controllers
# ---------------------------------------------------------------------------
def fsc_ranges(motors, *, around="zn", spread=0.5) -> dict:
    """Per-joint ``[K_min, K_max]`` for the FSC (eqs. 5.3-5.5), as GainRange arrays.

    ``around="zn"``: Ziegler-Nichols ultimate-gain tuning (eq. 3.7) of each
    motor's TF (the thesis, Sec. 5.3: "determine the fixed PID parameters ...
    using Z-N tuning method, then choose values around it"). ``around="course"``:
    the course's per-joint PID (:func:`lynxlab.ijc.thesis_pid_gains`).
    ``spread`` as in :func:`lynxlab.supervisory.gain_ranges_around`.
    """
    from .motor import DCMotor
    from .supervisory import gain_ranges_around

    motors = (motors,) if isinstance(motors, DCMotor) else tuple(motors)
    if around == "zn":
        from .tuning import ziegler_nichols_ultimate

        g = np.array([ziegler_nichols_ultimate(m.tf()).gains for m in motors]).T
    elif around == "course":
        from .ijc import thesis_pid_gains

        pg = thesis_pid_gains(motors)
        g = np.array([pg.Kp, pg.Ki, pg.Kd])
    else:
        raise ValueError(f"around must be 'zn' or 'course', got {around!r}")
    return gain_ranges_around(g[0], g[1], g[2], spread=spread)


def fsc_controller(motors, *, around="zn", spread=0.5, supervisor=None, **kw):
    """A :class:`~lynxlab.supervisory.FuzzySupervisoryPID` for ``motors`` (:func:`fsc_ranges`)."""
    from .supervisory import FuzzySupervisoryPID

    r = fsc_ranges(motors, around=around, spread=spread)
    return FuzzySupervisoryPID(r["Kp"], r["Ki"], r["Kd"], supervisor=supervisor, **kw)


def _controller(name, motors, fsc_kw):
    if name == "PID":
        from .ijc import thesis_pid

        return thesis_pid(motors)
    if name == "FLC":
        from .fuzzy import thesis_flc

        return thesis_flc()
    if name == "FSC":
        return fsc_controller(motors, **fsc_kw)
    raise ValueError(f"controller must be one of {CONTROLLERS}, got {name!r}")


# ---------------------------------------------------------------------------
# metrics helpers
# ---------------------------------------------------------------------------
def metrics_row(m) -> tuple:
    """``(overshoot %, rise time s, SSE deg)`` of a StepMetrics whose ``sse`` is in rad."""
    return (m.overshoot_pct, m.rise_time, math.degrees(m.sse))


# ---------------------------------------------------------------------------
# the case study (Tables 6.3, 6.4; Figs. 6.5-6.15)
# ---------------------------------------------------------------------------
@dataclass
class CaseStudy:
    """Results of :func:`case_study`: SimResults and per-joint metrics per controller."""

    results: dict
    metrics: dict  # name -> list[StepMetrics] (one per joint)
    disturbance: dict = field(default_factory=dict)  # name -> SimResult (load runs)
    settings: dict = field(default_factory=dict)

    def array(self, name) -> np.ndarray:
        """(5, 3): overshoot %, rise time s, SSE deg per joint for one controller."""
        return np.array([metrics_row(m) for m in self.metrics[name]], dtype=float)

    def averages(self, name) -> np.ndarray:
        """Mean over the joints of (overshoot %, rise time s, SSE deg)."""
        return np.nanmean(self.array(name), axis=0)


def case_study(controllers=CONTROLLERS, *, t_end=3.0, dt=1e-3, fsc=None, load_torque=-0.5,
               load_time=None) -> CaseStudy:
    """Chapter 6's test move with each controller, plus the feedforward study.

    Parameters
    ----------
    controllers : sequence of {"PID", "FLC", "FSC"}
    t_end, dt : float
        Record length and sample time, s (thesis: 1 kHz is our choice).
    fsc : dict, optional
        Keyword arguments of :func:`fsc_controller` (default: around ZN, +-50 %).
    load_torque, load_time : float
        The PID / PID+feedforward disturbance runs (Figs. 6.8-6.11): a step of
        ``load_torque`` N*m on every joint at ``load_time`` (default the
        thesis's 1.5 s). The thesis does not print the torque; -0.5 N*m is the
        value of its motor-5 study. ``load_torque=None`` skips these runs.
    """
    from .feedforward import LoadFeedforward
    from .ijc import ijc_metrics, run_ijc
    from .motor import LYNX6_MOTORS
    from .simulate import LoadStep

    motors = LYNX6_MOTORS
    fsc = {} if fsc is None else dict(fsc)
    results, metrics = {}, {}
    for name in controllers:
        res = run_ijc(_controller(name, motors, fsc), motors, t_end=t_end, dt=dt)
        results[name] = res
        metrics[name] = ijc_metrics(res)
    dist = {}
    if load_torque is not None:
        lt = thesis.CH6_DISTURBANCE["load_time_s"] if load_time is None else float(load_time)
        loads = [LoadStep(lt, float(load_torque))]
        for label, ff in (("PID", None), ("PID+ff", LoadFeedforward(motors))):
            dist[label] = run_ijc(_controller("PID", motors, fsc), motors, t_end=t_end, dt=dt,
                                  loads=loads, feedforward=ff)
        if "FSC" in controllers:
            dist["FSC"] = run_ijc(_controller("FSC", motors, fsc), motors, t_end=t_end,
                                  dt=dt, loads=loads)
    return CaseStudy(results, metrics, dist,
                     {"t_end": t_end, "dt": dt, "fsc": fsc, "load_torque": load_torque})


def load_deviation_deg(res, t_load) -> np.ndarray:
    """Largest ``|theta - r|`` after the load step, per joint, degrees."""
    m = res.t >= t_load
    return np.degrees(np.max(np.abs(res.theta[m] - res.r[m]), axis=0))


def case_study_table(study: CaseStudy, name: str):
    """Our figures for one controller beside Table 6.3 (PID) or 6.4 (FLC)."""
    from .metrics import compare_table

    ref = {"PID": thesis.TABLE_6_3, "FLC": thesis.TABLE_6_4}.get(name)
    ours = study.array(name)
    rows = []
    labels = ("overshoot", "rise time [s]", "SSE")
    for j in range(ours.shape[0]):
        for q in range(3):
            th = None if ref is None else ref[j + 1][q]
            note = ("ours: fraction of the step; thesis: no unit" if q == 0 else
                    "ours: degrees at t_end; thesis: no unit" if q == 2 else "")
            val = ours[j, q] / 100.0 if q == 0 else ours[j, q]
            rows.append((f"motor {j + 1} {labels[q]}", val, th, note))
    tname = {"PID": "Table 6.3", "FLC": "Table 6.4"}.get(name, "no thesis table")
    return compare_table(rows=rows, title=f"{name}: ours vs {tname}")


# ---------------------------------------------------------------------------
# the motor-5 study (Figs. 6.16-6.18, Table 6.5)
# ---------------------------------------------------------------------------
@dataclass
class Motor5Study:
    """Results of :func:`motor5_study`."""

    results: dict  # "classical", "fsc" -> SimResult
    metrics: dict  # -> dict of figures
    gains: dict  # "classical" -> (Kp, Ki, Kd); "fsc" -> ranges
    settings: dict


def _m5_figures(res, step, t_load):
    from .metrics import step_metrics

    pre = res.t < t_load
    m = step_metrics(res.t[pre], res.theta[pre, 0], step, stable=res.stable, reason=res.reason)
    post = ~pre
    dev = float(np.max(np.abs(res.theta[post, 0] - step))) if post.any() else float("nan")
    return {
        "overshoot_pct": m.overshoot_pct, "rise_time": m.rise_time,
        "settling_time": m.settling_time,
        "sse_before_load_deg": math.degrees(m.sse),
        "sse_end_deg": math.degrees(abs(step - res.theta[-1, 0])),
        "load_peak_deviation_deg": math.degrees(dev),
        "reason": m.reason,
    }


def motor5_study(*, step_rad=1.0, t_end=2.0, dt=1e-3, classical="zn", around=None, spread=0.5,
                 load=None, supervisor=None, fsc_kw=None) -> Motor5Study:
    """Eq. (6.1) under a step then a load step; classical PID against the FSC.

    Parameters
    ----------
    step_rad : float
        Step size, rad. The thesis says "the step"; 1 (SIMULINK's default step) is used.
    classical : {"zn", "course"}
        The fixed-gain PID: Ziegler-Nichols eq. (3.7) on eq. (6.1), or the
        course's root-locus gains for joint 5.
    around : {"zn", "course"}, optional
        Centre of the FSC's gain ranges (default: the same as ``classical``).
    load : (time, torque), optional
        Default :data:`lynxlab.thesis.CH6_MOTOR5_LOAD` (-0.5 N*m at 1 s).
    """
    from .motor import MOTOR5
    from .pid import PID
    from .simulate import LoadStep, simulate

    around = classical if around is None else around
    if load is None:
        load = (thesis.CH6_MOTOR5_LOAD["time_s"], thesis.CH6_MOTOR5_LOAD["torque_Nm"])
    t_load, torque = float(load[0]), float(load[1])
    step_rad = float(step_rad)
    if not (math.isfinite(step_rad) and step_rad != 0):
        raise ValueError(f"step_rad must be finite and non-zero, got {step_rad}")
    loads = [LoadStep(t_load, torque)]
    if classical == "zn":
        from .tuning import ziegler_nichols_ultimate

        g = ziegler_nichols_ultimate(MOTOR5.tf()).gains
    elif classical == "course":
        from .ijc import thesis_pid_gains

        pg = thesis_pid_gains((MOTOR5,))
        g = (float(pg.Kp[0]), float(pg.Ki[0]), float(pg.Kd[0]))
    else:
        raise ValueError(f"classical must be 'zn' or 'course', got {classical!r}")
    ranges = fsc_ranges((MOTOR5,), around=around, spread=spread)
    from .supervisory import FuzzySupervisoryPID

    fsc = FuzzySupervisoryPID(ranges["Kp"], ranges["Ki"], ranges["Kd"], supervisor=supervisor,
                              **(fsc_kw or {}))
    res = {
        "classical": simulate(MOTOR5, PID(*g), [step_rad], t_end=t_end, dt=dt, loads=loads),
        "fsc": simulate(MOTOR5, fsc, [step_rad], t_end=t_end, dt=dt, loads=loads),
    }
    mets = {k: _m5_figures(v, step_rad, t_load) for k, v in res.items()}
    return Motor5Study(res, mets, {"classical": tuple(float(x) for x in g), "fsc": ranges},
                       {"step_rad": step_rad, "t_end": t_end, "dt": dt, "load": (t_load, torque),
                        "classical": classical, "around": around, "spread": spread})


def table_6_5(study: Motor5Study):
    """Our motor-5 figures beside Table 6.5."""
    from .metrics import compare_table

    rows = []
    for key, label in (("classical", "classical tuning"), ("fsc", "FSC")):
        th = thesis.TABLE_6_5[key]
        m = study.metrics[key]
        rows += [
            (f"{label}: overshoot", m["overshoot_pct"] / 100.0, th[0],
             "ours: fraction of the step; thesis: no unit"),
            (f"{label}: rise time [s]", m["rise_time"], th[1], ""),
            (f"{label}: SSE at the end", m["sse_end_deg"], th[2], "ours: degrees, after the load"),
            (f"{label}: SSE before the load", m["sse_before_load_deg"], None, "degrees"),
            (f"{label}: peak load deviation", m["load_peak_deviation_deg"], None, "degrees"),
        ]
    return compare_table(rows=rows, title="Motor 5: ours vs Table 6.5")


# ---------------------------------------------------------------------------
# Chapter 7 (and Chapter 6) claims
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Claim:
    """One printed claim.

    ``kind``: "reduction" (B is ``value`` % smaller than A), "absolute" (a
    printed figure), "count" (a number of rules), "spec" (a specification the
    results are said to meet). ``tables`` is what the thesis's own tables give
    for the same quantity (None if they do not bear on it).
    """

    key: str
    where: str
    text: str
    kind: str
    value: float
    tables: float | None = None


@dataclass(frozen=True)
class Verdict:
    """A claim, our figure, and the verdict with its reason."""

    claim: Claim
    ours: float
    verdict: str
    reason: str
    consistent: bool | None  # does the printed value agree with the thesis's own tables?


def _red(a, b):
    return 100.0 * (1.0 - b / a)


def _tables_figures():
    P, F = thesis.table_array(thesis.TABLE_6_3), thesis.table_array(thesis.TABLE_6_4)
    m5c, m5f = thesis.TABLE_6_5["classical"], thesis.TABLE_6_5["fsc"]
    return P, F, m5c, m5f


def _claims():
    c = thesis.CH7_CLAIMS
    c6 = thesis.CH6_FLC_CLAIMS
    P, F, m5c, m5f = _tables_figures()
    Pm, Fm = P.mean(axis=0), F.mean(axis=0)
    return (
        Claim("flc_avg_sse", "Ch. 7", "average SSE of the five motors with the FLC is 0.0105",
              "absolute", c["flc_avg_sse"], float(Fm[2])),
        Claim("pid_avg_sse", "Ch. 7", "average SSE of the five motors with the PID is 0.042",
              "absolute", c["pid_avg_sse"], float(Pm[2])),
        Claim("flc_sse_reduction", "Ch. 7",
              f"FLC SSE is '{c['flc_sse_reduction_text']}' than the PID's (read as 75 %: "
              "0.0105 / 0.042 = 0.25)", "reduction",
              _red(c["pid_avg_sse"], c["flc_avg_sse"]), _red(Pm[2], Fm[2])),
        Claim("flc_rise_reduction", "Ch. 7", "FLC rise time 49.6 % shorter than the PID's",
              "reduction", c["flc_rise_time_reduction_pct"], _red(Pm[1], Fm[1])),
        Claim("flc_os_reduction", "Ch. 7", "FLC overshoot 73 % smaller than the PID's",
              "reduction", c["flc_overshoot_reduction_pct"], _red(Pm[0], Fm[0])),
        Claim("m1_sse_reduction", "Ch. 6", "motor one: FLC SSE 80 % less than the PID's",
              "reduction", c6["sse_reduction_pct"], _red(P[0, 2], F[0, 2])),
        Claim("m1_rise_reduction", "Ch. 6", "motor one: FLC rise time 45 % less",
              "reduction", c6["rise_time_reduction_pct"], _red(P[0, 1], F[0, 1])),
        Claim("m1_os_reduction", "Ch. 6", "motor one: FLC overshoot 46 % less",
              "reduction", c6["overshoot_reduction_pct"], _red(P[0, 0], F[0, 0])),
        Claim("m5_sse_reduction", "Ch. 7", "motor 5: FSC takes the SSE from 0.03 to 0.001",
              "reduction", _red(*c["fsc_m5_sse"]), _red(m5c[2], m5f[2])),
        Claim("m5_os_reduction", "Ch. 7", "motor 5: FSC takes the overshoot from 0.08 to 0.001",
              "reduction", _red(*c["fsc_m5_overshoot"]), _red(m5c[0], m5f[0])),
        Claim("m5_rise_reduction", "Ch. 7", "motor 5: FSC rise time 50 % shorter than the PID's",
              "reduction", c["fsc_m5_rise_time_reduction_pct"], _red(m5c[1], m5f[1])),
        Claim("flc_rules", "Ch. 7", "the FLC uses 30 rules", "count",
              float(thesis.CH7_FLC_RULE_COUNT), float(len(thesis.TABLE_C_2))),
        Claim("fsc_rules", "Ch. 7", "the FSC uses 49 rules", "count", 49.0,
              float(len(thesis.TABLE_C_3))),
        Claim("spec_overshoot", "Ch. 6.3", "all controllers: overshoot below 5 %", "spec",
              thesis.CH6_SPECS["overshoot_pct_max"], None),
        Claim("spec_rise", "Ch. 6.3", "all controllers: rise time below 2 s", "spec",
              thesis.CH6_SPECS["rise_time_s_max"], None),
    )


#: The claims checked (Ch. 7 summary, Ch. 6 motor-one text, Ch. 6.3 specifications).
CLAIMS = _claims()


def judge(claim: Claim, ours, *, before_after=None, tol=0.5, floor=1e-9) -> Verdict:
    """Verdict on one claim given our figure.

    Rules (documented in the book):

    * reduction: ``before_after = (A, B)`` our figures; ours = 100 (1 - B/A).
      Not reproducible if A or B is NaN or A <= ``floor`` (nothing to reduce);
      confirmed if ours >= ``tol`` x the claimed reduction (same direction, at
      least half the size); otherwise refuted.
    * absolute: our figure (same quantity, our units); confirmed within a factor
      of 2; otherwise not reproducible (the thesis states neither the unit nor
      how the figure was read, and the value depends on gains it does not print).
    * count: confirmed iff equal.
    * spec: ``ours`` = the worst value over controllers and joints; confirmed
      iff it meets the bound.
    """
    consistent = None
    if claim.tables is not None and math.isfinite(claim.tables):
        atol = 0.1 if claim.kind == "reduction" else 0.0
        consistent = bool(abs(claim.tables - claim.value) <= 0.02 * abs(claim.value) + atol)
    if claim.kind == "reduction":
        if before_after is None:
            raise ValueError(f"claim {claim.key!r}: a reduction needs before_after=(A, B)")
        a, b = (float(x) for x in before_after)
        if not (math.isfinite(a) and math.isfinite(b)):
            return Verdict(claim, float("nan"), NOT_REPRODUCIBLE,
                           "one of our figures is not measurable (NaN)", consistent)
        if a <= floor:
            return Verdict(claim, float("nan"), NOT_REPRODUCIBLE,
                           f"our baseline figure is {a:.3g}: nothing to reduce", consistent)
        r = _red(a, b)
        if r >= tol * claim.value:
            return Verdict(claim, r, CONFIRMED,
                           f"ours {r:.1f} % vs claimed {claim.value:.1f} % ({a:.3g} -> {b:.3g})",
                           consistent)
        how = "worse, not better" if r < 0 else "less than half the claimed reduction"
        return Verdict(claim, r, REFUTED,
                       f"ours {r:.1f} % vs claimed {claim.value:.1f} % ({a:.3g} -> {b:.3g}): "
                       f"{how}", consistent)
    ours = float(ours)
    if claim.kind == "absolute":
        if math.isfinite(ours) and ours > 0 and abs(math.log(ours / claim.value)) <= math.log(2):
            return Verdict(claim, ours, CONFIRMED, "within a factor of 2", consistent)
        return Verdict(claim, ours, NOT_REPRODUCIBLE,
                       f"ours {ours:.3g}: the thesis gives no unit, no gains and no read-out "
                       "time for this figure", consistent)
    if claim.kind == "count":
        ok = ours == claim.value
        return Verdict(claim, ours, CONFIRMED if ok else REFUTED,
                       f"counted {ours:g} rules" + ("" if ok else f", not {claim.value:g}"),
                       consistent)
    if claim.kind == "spec":
        if not math.isfinite(ours):
            return Verdict(claim, ours, NOT_REPRODUCIBLE, "a figure is not measurable", None)
        ok = ours < claim.value
        return Verdict(claim, ours, CONFIRMED if ok else REFUTED,
                       f"worst case ours {ours:.3g} vs bound {claim.value:g}", None)
    raise ValueError(f"claim {claim.key!r}: unknown kind {claim.kind!r}")


def check_claims(study: CaseStudy, m5: Motor5Study, *, tol=0.5) -> list:
    """All :data:`CLAIMS` judged against a :func:`case_study` and a :func:`motor5_study`."""
    from .fuzzy.inference import rules_from_table

    P, F = study.array("PID"), study.array("FLC")
    Pm, Fm = np.nanmean(P, axis=0), np.nanmean(F, axis=0)
    c5, f5 = m5.metrics["classical"], m5.metrics["fsc"]
    fsc_rules = None
    if "FSC" in study.results:
        from .supervisory import rule_table

        fsc_rules = len(rule_table())
    worst = {n: np.max(study.array(n)[:, :2], axis=0) for n in study.metrics}
    worst_os = float(np.max([w[0] for w in worst.values()]))
    worst_tr = float(np.max([w[1] for w in worst.values()]))
    ours = {
        "flc_avg_sse": (Fm[2], None),
        "pid_avg_sse": (Pm[2], None),
        "flc_sse_reduction": (None, (Pm[2], Fm[2])),
        "flc_rise_reduction": (None, (Pm[1], Fm[1])),
        "flc_os_reduction": (None, (Pm[0], Fm[0])),
        "m1_sse_reduction": (None, (P[0, 2], F[0, 2])),
        "m1_rise_reduction": (None, (P[0, 1], F[0, 1])),
        "m1_os_reduction": (None, (P[0, 0], F[0, 0])),
        "m5_sse_reduction": (None, (c5["sse_end_deg"], f5["sse_end_deg"])),
        "m5_os_reduction": (None, (c5["overshoot_pct"], f5["overshoot_pct"])),
        "m5_rise_reduction": (None, (c5["rise_time"], f5["rise_time"])),
        "flc_rules": (len(rules_from_table(thesis.TABLE_C_2)), None),
        "fsc_rules": (float("nan") if fsc_rules is None else fsc_rules, None),
        "spec_overshoot": (worst_os, None),
        "spec_rise": (worst_tr, None),
    }
    out = []
    for claim in CLAIMS:
        val, ba = ours[claim.key]
        v = judge(claim, val, before_after=ba, tol=tol)
        if claim.kind == "spec":
            q = 0 if claim.key == "spec_overshoot" else 1
            per = ", ".join(f"{n} {w[q]:.3g}" for n, w in worst.items())
            v = Verdict(claim, v.ours, v.verdict, f"{v.reason} (worst per controller: {per})",
                        None)
        out.append(v)
    return out


def claims_table(verdicts):
    """The verdicts as a :class:`lynxlab.metrics.CompareTable` (claim, ours, thesis, verdict)."""
    from .metrics import compare_table

    rows = []
    for v in verdicts:
        c = v.claim
        tab = "" if c.tables is None else f"; thesis tables give {c.tables:.3g}"
        cons = "" if v.consistent is None else (" (consistent)" if v.consistent
                                                else " (inconsistent with its tables)")
        rows.append((f"{c.where}: {c.text}", v.ours, c.value,
                     f"{v.verdict.upper()}: {v.reason}{tab}{cons}"))
    return compare_table(rows=rows, title="Chapter 6-7 claims, checked",
                         headers=("claim", "ours", "thesis", "diff", "verdict and reason"))
