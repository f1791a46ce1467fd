"""Evaluation of time profiles (prescribed speeds and torques).

Profiles are data (see :mod:`beltdrive.model`); this module turns them into
value and time derivative at a time t.  Nothing is ever ``eval``-ed.
"""

from __future__ import annotations

import math

import numpy as np

from .model import Constant, Ramp, RampHarmonic, Sum, Table

__all__ = ["evaluate", "final_value"]


def evaluate(profile, t: float) -> tuple[float, float]:
    """Value and time derivative of ``profile`` at time ``t`` [s].

    For piecewise profiles the derivative is the right-hand one at a kink.
    """
    if isinstance(profile, Constant):
        return profile.value, 0.0
    if isinstance(profile, Ramp):
        return _ramp(profile.start, profile.value, profile.ramp_time_s, t)
    if isinstance(profile, RampHarmonic):
        v, d = _ramp(profile.start, profile.value, profile.ramp_time_s, t)
        if t > profile.ramp_time_s:
            w = 2.0 * math.pi * profile.frequency_hz
            v += profile.amplitude * math.sin(w * t + profile.phase_rad)
            d += profile.amplitude * w * math.cos(w * t + profile.phase_rad)
        return v, d
    if isinstance(profile, Table):
        ts = profile.time_s
        vs = profile.value
        if t < ts[0]:
            return vs[0], 0.0
        if t >= ts[-1]:
            return vs[-1], 0.0
        k = int(np.searchsorted(ts, t, side="right")) - 1
        slope = (vs[k + 1] - vs[k]) / (ts[k + 1] - ts[k])
        return vs[k] + slope * (t - ts[k]), slope
    if isinstance(profile, Sum):
        v = d = 0.0
        for term in profile.terms:
            a, b = evaluate(term, t)
            v += a
            d += b
        return v, d
    raise TypeError(f"unknown profile {profile!r}")


def _ramp(start: float, value: float, t_ramp: float, t: float) -> tuple[float, float]:
    if t < t_ramp:
        slope = (value - start) / t_ramp
        return start + slope * max(t, 0.0), slope if t >= 0 else 0.0
    return value, 0.0


def final_value(profile) -> float:
    """Steady value of a profile: its value after all ramps (the mean for a harmonic)."""
    if isinstance(profile, (Constant, Ramp, RampHarmonic)):
        return profile.value
    if isinstance(profile, Table):
        return profile.value[-1]
    if isinstance(profile, Sum):
        return sum(final_value(p) for p in profile.terms)
    raise TypeError(f"unknown profile {profile!r}")
