"""Argument checks shared by the parameter dataclasses (a clear error, never a silent NaN)."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["store_real_fields"]


def store_real_fields(obj, names, prefix: str = "") -> None:
    """Check that each field of a frozen dataclass is a finite real number; store it as float.

    Raises TypeError for a non-number (``bool`` included) and ValueError for NaN or inf,
    naming the field as ``prefix + name``.
    """
    for name in names:
        v = getattr(obj, name)
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise TypeError(f"{prefix}{name} must be a real number, got {v!r}")
        if not math.isfinite(float(v)):
            raise ValueError(f"{prefix}{name} must be finite, got {v!r}")
        object.__setattr__(obj, name, float(v))
