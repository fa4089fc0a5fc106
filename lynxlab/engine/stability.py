"""What "stable" means for a simulated run: the one rule of the package.

A control engineer calls a closed-loop run stable when it is **bounded** and **settling**:
it did not blow up, stayed where the mechanism can go, and its error is dying out rather
than ringing on. A loop in a sustained oscillation (a limit cycle) is bounded but *not*
stable in this sense, and neither is one whose error still grows at the end of the run.
:func:`run_verdict` applies the rule below to a record; :class:`lynxlab.engine.RunResult`
applies it at construction (``RunResult.stable`` / ``.verdict``), and the live tuners' status
lines and :meth:`RunResult.metrics` read it from there.

**The rule.** A run is stable when all four parts hold:

1. *finite and bounded* -- the engine ran to the end (it stops, with ``stable=False`` and
   its reason, when a state is not finite or ``|theta|`` exceeds its divergence bound), and
   every recorded angle and error is finite;
2. *inside the joint limits*, when limits are given: every angle within
   ``[lo - tol, hi + tol]`` (``tol`` = :data:`LIMIT_TOL_RAD`);
3. *no sustained oscillation*, and 4. *the error does not grow* -- judged per joint on the
   error ``e = r - theta`` over the **last third of the final segment** (the segment starts
   after the last change of the reference or the load, so a late load step is judged on
   its own recovery). That window is split in two halves, A then B. With the joint's band
   ``b = max(BAND_FRACTION * step, BAND_FLOOR_RAD)`` (``step`` = the largest
   ``|r - theta(0)|`` of the joint; 5 %, the wider of the two usual settling bands -- a
   ripple that stays inside it is a practically settled response, and the verdict's
   ``note`` names it; the settling *time* of :mod:`lynxlab.metrics` keeps its 2 %):

   * *sustained oscillation*: in B the error swings by a half peak-to-peak amplitude
     ``a_B > b``, it has not decayed (``a_B >= DECAY_RATIO * a_A``, ``a_A`` the same in A),
     and over the window A + B it crosses its mean at least :data:`MIN_SWINGS` times
     beyond a hysteresis of ``a_B / 2`` (an oscillation -- one full period at least --
     not a drift);
   * *growing error*: ``max|e|`` over B exceeds ``b`` and ``GROWTH_RATIO`` times both its
     value over A and its largest value in the segment before A, and it is not slowing
     down (its rise from A to B is at least its rise over the sixth before A): the loop is
     moving away from the reference, faster and faster, by more than the step or load it
     started from. An overshoot still building (a decelerating transient) does not count.

   A monotone approach to the reference (a slow integral tail, a ramp tracked with a
   constant lag) is settling: it neither oscillates nor grows. A final segment shorter than
   :data:`MIN_WINDOW` samples per half is too short to judge parts 3-4; the verdict then
   rests on parts 1-2 and says so in :attr:`StabilityVerdict.note`.

The verdict is per joint (:attr:`StabilityVerdict.joints` lists every joint that fails a
part; the run is stable when none does). The thresholds (module constants) are deliberately
loose: a ringing that loses 20 % of its amplitude over a sixth of the segment is decaying,
and a ripple inside 5 % of the step is tolerated; they decide "limit cycle or growth"
against "transient or ripple", not a settling time. Example: the thesis FLC on the arm
keeps joint 5 in a ripple of about +-0.6 deg on its 15 deg step (3.9 %): stable, with a
note; the FSC tuner's +-105 deg cycle about a 57 deg step is not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["StabilityVerdict", "run_verdict", "BAND_FRACTION", "BAND_FLOOR_RAD",
           "DECAY_RATIO", "GROWTH_RATIO", "MIN_SWINGS", "MIN_WINDOW", "LIMIT_TOL_RAD"]

#: Band of a tolerated ripple, as a fraction of the joint's step (the 5 % settling band).
BAND_FRACTION = 0.05
#: Smallest band, rad (0.057 deg): below it an oscillation is numerical chatter.
BAND_FLOOR_RAD = 1e-3
#: An oscillation whose amplitude in B is at least this fraction of A's is not decaying.
DECAY_RATIO = 0.8
#: An error whose peak in B exceeds this many times A's is growing.
GROWTH_RATIO = 1.05
#: Mean crossings (with hysteresis) over A + B that make an oscillation (one full period).
MIN_SWINGS = 2
#: Fewest samples per half-window for parts 3-4 to be judged.
MIN_WINDOW = 5
#: Tolerance on the joint limits, rad.
LIMIT_TOL_RAD = 1e-9


@dataclass(frozen=True)
class StabilityVerdict:
    """The verdict of :func:`run_verdict` on one run.

    Parameters
    ----------
    stable : bool
        All four parts of the rule hold.
    part : str
        The first part that failed: ``""`` (none), ``"bounded"``, ``"limits"``,
        ``"oscillation"`` or ``"growth"``.
    reason : str
        What failed, for a person (``""`` when stable).
    joints : tuple of int
        Every joint (0-based column) that fails any part (all of them when the run was
        stopped early).
    note : str
        What could not be judged (e.g. a final segment too short), else ``""``.
    """

    stable: bool
    part: str = ""
    reason: str = ""
    joints: tuple = ()
    note: str = ""

    def __bool__(self) -> bool:
        return self.stable


def _who(j: int, n: int) -> str:
    """How a reason names column ``j`` of ``n``: "the joint" for a one-joint run."""
    return "the joint" if n == 1 else f"joint {j + 1}"


#: Elements per block of rows when a record is scanned (a few hundred kB: the scan's
#: temporaries stay in cache instead of being (T, n) arrays of a whole batch).
_BLOCK = 1 << 15


def _rows(a: np.ndarray) -> int:
    """Rows of ``a`` per block of a scan."""
    return max(1, _BLOCK // max(1, int(np.prod(a.shape[1:], dtype=np.int64))))


def _segment_start(r: np.ndarray, d: np.ndarray | None) -> int:
    """Index of the first sample after the last change of the reference or the load.

    Scanned backwards in blocks of rows: it stops at the last block holding a change.
    """
    if d is not None and d.shape != r.shape:
        d = None
    step = _rows(r)
    hi = r.shape[0] - 1  # the changes between samples k and k + 1, k < hi
    while hi > 0:
        lo = max(0, hi - step)
        changed = np.any(np.abs(np.diff(r[lo:hi + 1], axis=0)) > 1e-12, axis=1)
        if d is not None:
            changed |= np.any(np.abs(np.diff(d[lo:hi + 1], axis=0)) > 1e-12, axis=1)
        idx = np.flatnonzero(changed)
        if idx.size:
            return lo + int(idx[-1]) + 1
        hi = lo
    return 0


def _blocks(T: int, step: int):
    """``slice`` objects covering rows ``0 .. T-1`` in blocks of ``step``."""
    return (slice(k, min(T, k + step)) for k in range(0, T, step))


def _all_finite(a: np.ndarray) -> bool:
    """``np.all(np.isfinite(a))``, a block of rows at a time."""
    if a.ndim < 2:
        return bool(np.all(np.isfinite(a)))
    return all(np.isfinite(a[b]).all() for b in _blocks(a.shape[0], _rows(a)))


def _peak(r: np.ndarray, theta: np.ndarray, lo: int, hi: int) -> np.ndarray:
    """``np.abs(r[lo:hi] - theta[lo:hi]).max(axis=0)`` (``r`` and ``theta`` of one shape),
    a block of rows at a time (max is exact: the same numbers)."""
    out = None
    for b in _blocks(hi - lo, _rows(theta)):
        sl = slice(lo + b.start, lo + b.stop)
        m = np.abs(r[sl] - theta[sl]).max(axis=0)
        out = m if out is None else np.maximum(out, m, out=out)
    return out


def _swings(x: np.ndarray, h: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """For columns ``cols``: how many times ``x`` passes from above ``mean + h`` to below
    ``mean - h`` or back (crossings of its mean with hysteresis ``h``, per column)."""
    out = np.zeros(x.shape[1], dtype=int)
    for j in cols:
        dev = x[:, j] - x[:, j].mean()
        state = np.where(dev > h[j], 1, np.where(dev < -h[j], -1, 0))
        state = state[state != 0]
        out[j] = int(np.count_nonzero(np.diff(state)))
    return out


def run_verdict(t, r, theta, *, d=None, limits=None, ran: bool = True,
                why: str = "") -> StabilityVerdict:
    """Apply the package's stability rule (module docstring) to one record.

    Parameters
    ----------
    t : ndarray (T,)
        Sample times, s.
    r, theta : ndarray (T, n)
        Reference and joint angle, rad.
    d : ndarray (T, n), optional
        Load torque, N*m (its last change starts the judged segment).
    limits : (lo, hi) of arrays (n,), optional
        Joint limits, rad (``+-inf`` where a joint has none).
    ran : bool
        False when the engine stopped the run early (diverged).
    why : str
        The engine's reason when it stopped early.

    Returns
    -------
    StabilityVerdict

    Examples
    --------
    A decaying response is stable; a sustained oscillation around the same reference is
    not:

    >>> import numpy as np
    >>> t = np.linspace(0.0, 3.0, 3001)
    >>> r = np.ones((t.size, 1))
    >>> decaying = 1 - np.exp(-2 * t) * np.cos(10 * t)
    >>> bool(run_verdict(t, r, decaying[:, None]))
    True
    >>> v = run_verdict(t, r, (1 + 0.5 * np.sin(10 * t))[:, None])
    >>> v.stable, v.part
    (False, 'oscillation')
    """
    theta = np.asarray(theta, dtype=float)
    r = np.asarray(r, dtype=float)
    n = theta.shape[1] if theta.ndim == 2 else 0
    if not ran:
        return StabilityVerdict(False, "bounded", why or "the run was stopped early",
                                tuple(range(n)))
    if not (_all_finite(theta) and _all_finite(r)):
        return StabilityVerdict(False, "bounded", "the record holds NaN or inf",
                                tuple(range(n)))
    fails = {}  # part -> (joints, reason of the first)
    if limits is not None:
        lo, hi = (np.broadcast_to(np.asarray(b, dtype=float), (n,)) for b in limits)
        lo_t, hi_t = lo - LIMIT_TOL_RAD, hi + LIMIT_TOL_RAD
        left = np.zeros(n, dtype=bool)
        for b in _blocks(theta.shape[0], _rows(theta)):
            left |= np.any((theta[b] < lo_t) | (theta[b] > hi_t), axis=0)
        out = np.flatnonzero(left)
        if out.size:
            j = int(out[0])
            fails["limits"] = (out, (
                f"{_who(j, n)} left its limits [{np.degrees(lo[j]):.4g}, "
                f"{np.degrees(hi[j]):.4g}] deg (reached {np.degrees(theta[:, j].min()):.4g}"
                f"..{np.degrees(theta[:, j].max()):.4g} deg)"))
    T = theta.shape[0]
    note = ""
    s0 = _segment_start(r, None if d is None else np.asarray(d, dtype=float)) if T else 0
    third = (T - s0) // 3
    if T < 2 or n == 0 or third < 2 * MIN_WINDOW:
        note = "the final segment is too short to judge settling"
    else:
        half = third // 2
        w0 = T - 3 * half  # e = r - theta is needed in full over the last 3 halves only
        same = r.shape == theta.shape
        e = r[w0:] - theta[w0:] if same else (r - theta)[w0:]
        A, B = e[half:2 * half], e[2 * half:]
        t_win = float(t[T - 2 * half])
        step = (_peak(r, np.broadcast_to(theta[0], r.shape), 0, T) if same
                else np.max(np.abs(r - theta[0]), axis=0))
        band = np.maximum(BAND_FRACTION * step, BAND_FLOOR_RAD)
        a_A = 0.5 * (A.max(axis=0) - A.min(axis=0))
        a_B = 0.5 * (B.max(axis=0) - B.min(axis=0))
        persists = a_B >= DECAY_RATIO * a_A
        swings = _swings(e[half:], 0.5 * a_B,
                         np.flatnonzero(persists & (a_B > BAND_FLOOR_RAD)))
        cycling = persists & (swings >= MIN_SWINGS)
        osc = np.flatnonzero(cycling & (a_B > band))
        if osc.size:
            j = int(osc[0])
            fails["oscillation"] = (osc, (
                f"{_who(j, n)} is in a sustained oscillation: +-{np.degrees(a_B[j]):.3g} deg "
                f"about {np.degrees(np.mean(theta[T - half:, j])):.4g} deg at the end, not "
                f"decaying (its amplitude went {np.degrees(a_A[j]):.3g} -> "
                f"{np.degrees(a_B[j]):.3g} deg over the two sixths of the final segment "
                f"from t = {t_win:.3g} s)"))
        ripple = np.flatnonzero(cycling & (a_B > BAND_FLOOR_RAD) & (a_B <= band))
        if ripple.size:
            j = int(ripple[0])
            note = (f"{_who(j, n)} keeps a ripple of +-{np.degrees(a_B[j]):.3g} deg "
                    f"({100 * a_B[j] / max(step[j], 1e-300):.2g} % of its step, inside the "
                    f"{100 * BAND_FRACTION:g} % band)")
        peak_pre = (_peak(r, theta, s0, T - 2 * half) if same
                    else np.abs((r - theta)[s0:T - 2 * half]).max(axis=0))
        peak_0 = np.abs(e[:half]).max(axis=0)
        peak_A, peak_B = np.abs(A).max(axis=0), np.abs(B).max(axis=0)
        grow = np.flatnonzero((peak_B > band) & (peak_B > GROWTH_RATIO * peak_A)
                              & (peak_B > GROWTH_RATIO * peak_pre)
                              & (peak_B - peak_A >= peak_A - peak_0))
        if grow.size:
            j = int(grow[0])
            fails["growth"] = (grow, (
                f"the error of {_who(j, n)} is growing away at the end of the record: max "
                f"|e| {np.degrees(peak_0[j]):.3g} -> {np.degrees(peak_A[j]):.3g} -> "
                f"{np.degrees(peak_B[j]):.3g} deg over the last three sixths of the final "
                f"segment (to t = {float(t[-1]):.3g} s), beyond the "
                f"{np.degrees(peak_pre[j]):.3g} deg it started from"))
    if not fails:
        return StabilityVerdict(True, note=note)
    part = next(iter(fails))
    joints = sorted({int(j) for js, _ in fails.values() for j in js})
    return StabilityVerdict(False, part, fails[part][1], tuple(joints), note)
