"""Time profiles of prescribed speeds and torques (beltdrive.profiles.evaluate)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from beltdrive.model import Constant, Ramp, RampHarmonic, Sum, Table
from beltdrive.profiles import evaluate, final_value

EQ41 = Ramp(type="ramp", value=60.0, ramp_time_s=0.3)  # driver speed, Eq. (41)
EQ43 = RampHarmonic(type="ramp_harmonic", value=60.0, ramp_time_s=0.3, amplitude=10.0, frequency_hz=10.0)
TABLE = Table(type="table", time_s=[0.0, 0.1, 0.25, 0.5], value=[1.0, 3.0, -2.0, -2.0])


def eq41(t):
    return 60.0 * t / 0.3 if t <= 0.3 else 60.0


def eq43(t):
    return 60.0 * t / 0.3 if t <= 0.3 else 60.0 + 10.0 * math.sin(20.0 * math.pi * t)


def table(t):
    return float(np.interp(t, TABLE.time_s, TABLE.value))


SUM = Sum(type="sum", terms=[EQ43, TABLE, Constant(type="constant", value=-5.0)])

# (profile, independent closed form)
CASES = [
    (Constant(type="constant", value=-4.5), lambda t: -4.5),
    (EQ41, eq41),
    (Ramp(type="ramp", value=45.0, ramp_time_s=0.3, start=5.0), lambda t: 5.0 + 40.0 * t / 0.3 if t <= 0.3 else 45.0),
    (EQ43, eq43),
    (TABLE, table),
    (SUM, lambda t: eq43(t) + table(t) - 5.0),
]
IDS = ["constant", "ramp-eq41", "ramp-start", "ramp-harmonic-eq43", "table", "sum"]
# sample times avoiding the kinks (0.1, 0.25, 0.3, 0.5), where only one-sided derivatives exist
TIMES = [0.0123, 0.05, 0.17, 0.2999, 0.3001, 0.31, 0.42, 0.61, 1.234]


@pytest.mark.parametrize("profile, exact", CASES, ids=IDS)
def test_profile_values_and_derivatives(profile, exact):
    for t in TIMES:
        v, d = evaluate(profile, t)
        assert v == pytest.approx(exact(t), rel=1e-13, abs=1e-12)  # same arithmetic: round-off
        h = 1e-6
        fd = (exact(t + h) - exact(t - h)) / (2 * h)
        # central difference of the closed form: error h^2 f'''/6 <= 1e-12 * (20 pi)^3 * 10 / 6 ~ 4e-6
        # and round-off 1e-16 * 60 / 1e-6 ~ 1e-8; tolerance 1e-5 absolute
        assert d == pytest.approx(fd, abs=1e-5), t


def test_profile_details():
    # Eq. (41) and (43) agree during the ramp and join continuously at t = 0.3 s (sin(6 pi) = 0)
    assert evaluate(EQ41, 0.15) == (30.0, 200.0)
    assert evaluate(EQ43, 0.15) == (30.0, 200.0)
    assert evaluate(EQ43, 0.3)[0] == pytest.approx(60.0, abs=1e-12)
    assert evaluate(EQ43, 0.3 + 1e-9)[0] == pytest.approx(60.0, abs=1e-5)
    # derivative at a kink is the right-hand one
    assert evaluate(EQ41, 0.3)[1] == 0.0
    assert evaluate(TABLE, 0.1)[1] == pytest.approx((-2.0 - 3.0) / 0.15)
    # before t = 0 a ramp holds its start; outside a table the end values hold
    assert evaluate(EQ41, -0.1) == (0.0, 0.0)
    assert evaluate(TABLE, -1.0) == (1.0, 0.0) and evaluate(TABLE, 9.0) == (-2.0, 0.0)
    # steady values
    assert final_value(EQ41) == 60.0 and final_value(EQ43) == 60.0
    assert final_value(SUM) == pytest.approx(60.0 - 2.0 - 5.0)
