"""Defuzzification (thesis Sec. 4.3.4 and Appendix C.2), vectorised.

Five methods on a sampled fuzzy set ``mfx`` over a universe ``x``:
centroid (eq. C.1 / eq. 4.24), bisector, mean of maximum (eq. C.2),
smallest of maximum and largest of maximum. The sampled set is read as the
piecewise-linear curve through its samples -- the same reading as
``skfuzzy.defuzz`` -- so the centroid and the bisector are exact for that
curve. Unlike ``skfuzzy.defuzz`` these work on a stack of sets at once
(``mfx`` of shape ``(..., N)``), and an empty set (all zeros) is either an
error (``empty=None``) or replaced by a value you choose.
"""

from __future__ import annotations

from types import MappingProxyType

import numpy as np

__all__ = ["METHODS", "defuzz", "centroid", "bisector", "mom", "som", "lom", "segment_moments"]


def _prep(x, mfx):
    for name, v in (("x", x), ("mfx", mfx)):
        if v is None or isinstance(v, (str, bytes)):
            raise TypeError(f"{name} must be an array of real numbers, got {v!r}")
    try:
        x = np.asarray(x, dtype=float)
        mfx = np.asarray(mfx, dtype=float)
    except (TypeError, ValueError):
        raise TypeError("x and mfx must be arrays of real numbers") from None
    if x.ndim != 1 or x.size < 1:
        raise ValueError(f"universe x must be a non-empty 1-D array, got shape {x.shape}")
    if mfx.shape[-1:] != x.shape:
        raise ValueError(f"mfx last axis {mfx.shape} does not match universe {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("universe x must be finite (no NaN or inf)")
    if x.size > 1 and np.any(np.diff(x) < 0):
        raise ValueError("universe x must be sorted ascending")
    if np.isnan(mfx).any():
        raise ValueError("mfx contains NaN")
    if not np.all(np.isfinite(mfx)) or np.any(mfx < 0):
        raise ValueError("mfx must hold finite memberships >= 0 (a fuzzy set), got values "
                         f"in [{mfx.min():.3g}, {mfx.max():.3g}]")
    return x, mfx


def segment_moments(x, mfx):
    """Area and first moment of the piecewise-linear set, per segment.

    Returns ``(area, moment)`` of shape ``(..., N-1)``: for the trapezoid
    between ``(x0, y0)`` and ``(x1, y1)``, ``area = dx (y0 + y1) / 2`` and
    ``moment = dx (y0 (2 x0 + x1) + y1 (x0 + 2 x1)) / 6``.

    Parameters
    ----------
    x : numpy.ndarray, shape (N,)
        The universe, sorted ascending.
    mfx : numpy.ndarray, shape (..., N)
        Memberships (already checked).

    Returns
    -------
    tuple of numpy.ndarray
        ``(area, moment)``, each of shape ``(..., N-1)``.
    """
    x0, x1 = x[:-1], x[1:]
    y0, y1 = mfx[..., :-1], mfx[..., 1:]
    dx = x1 - x0
    area = 0.5 * dx * (y0 + y1)
    moment = dx / 6.0 * (y0 * (2 * x0 + x1) + y1 * (x0 + 2 * x1))
    return area, moment


def _fill(value, empty, ok, name):
    if np.all(ok):
        return value
    if empty is None:
        raise ValueError(f"{name}: the fuzzy set is empty (all memberships zero)")
    try:
        empty = np.asarray(empty, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"empty must be a number, an array or None, got {empty!r}") from None
    if not np.isfinite(empty).all():
        raise ValueError("empty must be finite (a defuzzified value is never NaN or inf)")
    return np.where(ok, value, empty)


def _single_point(x, mfx, empty, name):
    """An area method on a one-point universe: that point wherever the set is non-empty."""
    ok = mfx[..., 0] > 0
    return _fill(np.broadcast_to(x[0], ok.shape) * 1.0, empty, ok, name)


def centroid(x, mfx, empty=None):
    """Centre of area, eq. (C.1) / (4.24): ``int mu x dx / int mu dx``.

    Parameters
    ----------
    x : array_like, shape (N,)
        The universe, sorted ascending (the output's unit, e.g. V).
    mfx : array_like, shape (..., N)
        Membership of each universe point, in [0, 1] (a stack of sets along the leading
        axes).
    empty : float, array_like or None
        Value returned where a set is empty (all zeros); ``None`` raises ValueError.

    Returns
    -------
    numpy.ndarray, shape (...)
        One crisp value per set, in the unit of ``x``.

    Raises
    ------
    TypeError
        If ``x``/``mfx`` is not numeric.
    ValueError
        For a bad universe (not 1-D, unsorted, not finite), memberships that are NaN or
        negative, or an empty set with ``empty=None``.

    Examples
    --------
    The centroid of a triangle is the mean of its vertices, ``(0 + 0.15 + 0.4)/3``:

    >>> import numpy as np
    >>> from lynxlab.fuzzy.membership import trimf
    >>> x = np.linspace(0.0, 1.0, 2001)
    >>> print(f"{float(centroid(x, trimf(x, 0.0, 0.15, 0.4))):.4f}")
    0.1833
    """
    return _centroid(*_prep(x, mfx), empty)


def _centroid(x, mfx, empty):
    if x.size == 1:
        return _single_point(x, mfx, empty, "centroid")
    area, moment = segment_moments(x, mfx)
    A = area.sum(-1)
    ok = A > 0
    val = moment.sum(-1) / np.where(ok, A, 1.0)
    return _fill(val, empty, ok, "centroid")


def bisector(x, mfx, empty=None):
    """Bisector of area: the ``x`` splitting the area under the set in two halves.

    Parameters
    ----------
    x : array_like, shape (N,)
        The universe, sorted ascending (the output's unit, e.g. V).
    mfx : array_like, shape (..., N)
        Membership of each universe point, in [0, 1] (a stack of sets along the leading
        axes).
    empty : float, array_like or None
        Value returned where a set is empty (all zeros); ``None`` raises ValueError.

    Returns
    -------
    numpy.ndarray, shape (...)
        One crisp value per set, in the unit of ``x``.

    Raises
    ------
    TypeError
        If ``x``/``mfx`` is not numeric.
    ValueError
        For a bad universe (not 1-D, unsorted, not finite), memberships that are NaN or
        negative, or an empty set with ``empty=None``.
    """
    return _bisector(*_prep(x, mfx), empty)


def _bisector(x, mfx, empty):
    if x.size == 1:
        return _single_point(x, mfx, empty, "bisector")
    area, _ = segment_moments(x, mfx)
    cum = np.cumsum(area, axis=-1)
    A = cum[..., -1]
    ok = A > 0
    half = 0.5 * A
    k = np.argmax(cum >= half[..., None], axis=-1)  # first segment reaching half
    # gathers along the last axis by flat index (what take_along_axis does, without its
    # per-call index building)
    n = x.size
    base = np.arange(0, k.size * n, n).reshape(k.shape)
    before = np.where(k > 0, cum.reshape(-1)[base - base // n + np.maximum(k - 1, 0)], 0.0)
    sub = half - before
    x0, dx = x[:-1][k], np.diff(x)[k]
    flat_mfx = mfx.reshape(-1)
    y0 = flat_mfx[base + k]
    y1 = flat_mfx[base + k + 1]
    m = (y1 - y0) / dx
    flat = np.abs(m) < 1e-300
    root = np.sqrt(np.maximum(y0 * y0 + 2.0 * m * sub, 0.0))
    d_slope = np.where(flat, 0.0, (root - y0) / np.where(flat, 1.0, m))
    d_flat = sub / np.where(y0 > 0, y0, 1.0)
    val = x0 + np.where(flat, d_flat, d_slope)
    return _fill(val, empty, ok, "bisector")


def _max_mask(mfx):
    mx = mfx.max(-1, keepdims=True)
    return mfx == mx, mx[..., 0] > 0


def mom(x, mfx, empty=None):
    """Mean of maximum, eq. (C.2): mean of the ``x`` where the set is highest.

    Parameters
    ----------
    x : array_like, shape (N,)
        The universe, sorted ascending (the output's unit, e.g. V).
    mfx : array_like, shape (..., N)
        Membership of each universe point, in [0, 1] (a stack of sets along the leading
        axes).
    empty : float, array_like or None
        Value returned where a set is empty (all zeros); ``None`` raises ValueError.

    Returns
    -------
    numpy.ndarray, shape (...)
        One crisp value per set, in the unit of ``x``.

    Raises
    ------
    TypeError
        If ``x``/``mfx`` is not numeric.
    ValueError
        For a bad universe (not 1-D, unsorted, not finite), memberships that are NaN or
        negative, or an empty set with ``empty=None``.
    """
    return _mom(*_prep(x, mfx), empty)


def _mom(x, mfx, empty, max_mask=None):
    mask, ok = _max_mask(mfx) if max_mask is None else max_mask
    val = (mask * x).sum(-1) / mask.sum(-1)
    return _fill(val, empty, ok, "mom")


def som(x, mfx, empty=None):
    """Smallest of maximum.

    Parameters
    ----------
    x : array_like, shape (N,)
        The universe, sorted ascending (the output's unit, e.g. V).
    mfx : array_like, shape (..., N)
        Membership of each universe point, in [0, 1] (a stack of sets along the leading
        axes).
    empty : float, array_like or None
        Value returned where a set is empty (all zeros); ``None`` raises ValueError.

    Returns
    -------
    numpy.ndarray, shape (...)
        One crisp value per set, in the unit of ``x``.

    Raises
    ------
    TypeError
        If ``x``/``mfx`` is not numeric.
    ValueError
        For a bad universe (not 1-D, unsorted, not finite), memberships that are NaN or
        negative, or an empty set with ``empty=None``.
    """
    return _som(*_prep(x, mfx), empty)


def _som(x, mfx, empty, max_mask=None):
    mask, ok = _max_mask(mfx) if max_mask is None else max_mask
    return _fill(np.where(mask, x, np.inf).min(-1), empty, ok, "som")


def lom(x, mfx, empty=None):
    """Largest of maximum.

    Parameters
    ----------
    x : array_like, shape (N,)
        The universe, sorted ascending (the output's unit, e.g. V).
    mfx : array_like, shape (..., N)
        Membership of each universe point, in [0, 1] (a stack of sets along the leading
        axes).
    empty : float, array_like or None
        Value returned where a set is empty (all zeros); ``None`` raises ValueError.

    Returns
    -------
    numpy.ndarray, shape (...)
        One crisp value per set, in the unit of ``x``.

    Raises
    ------
    TypeError
        If ``x``/``mfx`` is not numeric.
    ValueError
        For a bad universe (not 1-D, unsorted, not finite), memberships that are NaN or
        negative, or an empty set with ``empty=None``.
    """
    return _lom(*_prep(x, mfx), empty)


def _lom(x, mfx, empty, max_mask=None):
    mask, ok = _max_mask(mfx) if max_mask is None else max_mask
    return _fill(np.where(mask, x, -np.inf).max(-1), empty, ok, "lom")


#: method name -> function (read-only)
METHODS = MappingProxyType(
    {"centroid": centroid, "bisector": bisector, "mom": mom, "som": som, "lom": lom})
#: method name -> its body without the input checks (``_defuzz_trusted``)
_TRUSTED = MappingProxyType(
    {"centroid": _centroid, "bisector": _bisector, "mom": _mom, "som": _som, "lom": _lom})


def defuzz(x, mfx, method="centroid", empty=None):
    """Defuzzify ``mfx`` (shape ``(..., N)``) over universe ``x`` (``N``,).

    Parameters
    ----------
    x : array_like, shape (N,)
        The universe, sorted ascending.
    mfx : array_like, shape (..., N)
        Memberships in [0, 1] (a stack of sets along the leading axes).
    method : {"centroid", "bisector", "mom", "som", "lom"}
        Appendix C.2's five methods.
    empty : float or array or None
        Value returned where the set is empty; ``None`` raises ValueError.

    Returns
    -------
    numpy.ndarray, shape (...)

    Raises
    ------
    ValueError
        For an unknown ``method``, and as the method does.

    Examples
    --------
    A set whose top is flat from 0.4 to 0.7 gives Appendix C.2's printed smallest, mean and
    largest of maximum (``thesis.APPENDIX_C2``: 0.4, 0.55, 0.7):

    >>> import numpy as np
    >>> from lynxlab.fuzzy.membership import trapmf
    >>> x = np.linspace(0.0, 1.0, 1001)
    >>> mu = np.round(trapmf(x, 0.1, 0.4, 0.7, 1.0), 12)  # 1 at 0.7 up to rounding counts
    >>> print([round(float(defuzz(x, mu, m)), 4) for m in ("som", "mom", "lom")])
    [0.4, 0.55, 0.7]
    """
    try:
        fn = METHODS[method]
    except (KeyError, TypeError):
        raise ValueError(
            f"defuzz method must be one of {sorted(METHODS)}, got {method!r}"
        ) from None
    return fn(x, mfx, empty=empty)


def _defuzz_trusted(x, mfx, method, empty):
    """:func:`defuzz` without its checks, for internal callers whose arrays are already valid.

    ``x`` a float 1-D universe, sorted and finite; ``mfx`` a float array ``(..., x.size)`` of
    finite memberships >= 0; ``method`` a key of :data:`METHODS`; ``empty`` a finite number
    or ``None``. The same arithmetic as the public functions, so the same bits; nothing is
    checked (the per-call checks cost as much as the defuzzification of a few dozen sets).
    """
    return _TRUSTED[method](x, mfx, empty)


def _max_methods_trusted(x, mfx, empty, parts):
    """mom, som and lom of the rows of ``mfx``, sharing one pass for the highest plateau.

    ``parts`` maps a method of ``("mom", "som", "lom")`` to the row indices it is asked
    for; returns ``{method: values of those rows}``. Unchecked, as :func:`_defuzz_trusted`;
    each row's value is the one the public function gives it (rows are independent).
    """
    mask, ok = _max_mask(mfx)
    fns = {"mom": _mom, "som": _som, "lom": _lom}
    return {m: fns[m](x, None, empty, (mask[rows], ok[rows])) for m, rows in parts.items()}
