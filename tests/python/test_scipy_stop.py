"""Fast self-checks of the scipy reference stop (tests/python/scipy_stop.py); < 30 s in all."""
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import scipy_stop as ss  # noqa: E402


@pytest.fixture(scope="module")
def p():
    return ss.load_params()


def test_derived_parameters_match_spec(p):
    # SPEC 4
    assert p.K12 == pytest.approx(3551.1, abs=0.05)
    assert p.m_rotor == pytest.approx(12.916, abs=5e-4)
    assert p.I1 == pytest.approx(0.16533, abs=5e-6)
    assert p.I2 == pytest.approx(100 * p.I1)
    assert p.C12 == pytest.approx(0.3877, abs=5e-5)
    assert p.kp == pytest.approx(6.170e6, rel=1e-4)
    assert p.cp == pytest.approx(107.1, abs=0.05)
    assert p.A == pytest.approx(5.067e-4, rel=1e-4)
    assert p.omega_n == pytest.approx(146.56, abs=5e-3)
    assert p.Trf == pytest.approx(2 * p.Tr)
    assert p.Td == pytest.approx(0.1 * p.Trf)
    assert p.b == pytest.approx(6.98e-3, abs=5e-6)
    assert p.Omega0 == pytest.approx(1050 * math.pi / 30)
    # b K12 / Trf = 0.30 (paper-params notes)
    assert p.b * p.K12 / p.Trf == pytest.approx(0.30, abs=0.005)


def test_rhs_regimes(p):
    y = np.array([0.3, 0.5 * p.b, 100.0, 100.5])
    f0 = ss.make_rhs(p, 0)(0.0, y)
    # free flight: no shaft torque, the flywheel only feels the drag
    assert f0[3] == pytest.approx(-p.Td / p.I2)
    assert f0[0] == 100.0 and f0[1] == pytest.approx(-0.5)
    yc = np.array([0.3, -2 * p.b, 100.0, 100.5])
    fm = ss.make_rhs(p, -1)(0.0, yc)
    Ts = p.K12 * (-p.b) + p.C12 * (-0.5)  # torque on I2 = -T
    assert fm[3] == pytest.approx((Ts - p.Td) / p.I2)
    # torques balance: I1 w1' + I2 w2' = -Tf - Td
    Tf = -(p.I1 * fm[2] + p.I2 * fm[3]) - p.Td
    assert Tf == pytest.approx(-p.I1 * f0[2], rel=1e-12)  # same theta1, omega1 -> same Tf


@pytest.mark.parametrize("mode", ["ivp", "strict"])
def test_startup_bounce(p, mode):
    r = ss.run_stop(p, rtol=1e-9, stop_time=0.3, mode=mode)
    # starts mid-clearance: first contact on the -b side after ~sqrt(2 b I1 / Trf)
    t_first = math.sqrt(2 * p.b * p.I1 / p.Trf)
    assert r.events[0][1:] == (0, -1)
    assert r.events[0][0] == pytest.approx(t_first, rel=0.05)
    # alternating contact / free flight on the braking side during the bounce
    for (t0, a0, b0), (t1, a1, b1) in zip(r.events, r.events[1:]):
        assert t1 > t0 and b0 == a1
    assert r.stop_time is None and r.t_end == 0.3


def test_modes_agree_and_strict_catches_the_short_excursion(p):
    # up to 6.1 s: the 1.5 ms free-flight excursion at ~6.018 s
    rs = ss.run_stop(p, rtol=1e-9, stop_time=6.1, mode="strict")
    ev = np.array([e[0] for e in rs.events])
    near = ev[(ev > 6.017) & (ev < 6.021)]
    assert len(near) == 2 and 1e-3 < near[1] - near[0] < 2e-3
    ri = ss.run_stop(p, rtol=1e-9, stop_time=6.0, mode="ivp")
    rs6 = [e for e in rs.events if e[0] < 6.0]
    assert [e[1:] for e in ri.events] == [e[1:] for e in rs6]
    assert max(abs(a[0] - b[0]) for a, b in zip(ri.events, rs6)) < 1e-9


def test_restart_state_is_on_the_new_side(p):
    r = ss.run_stop(p, rtol=1e-9, stop_time=1.0, mode="ivp", collect=True)
    for (t0, t1, c, sol) in r.segments[1:]:
        d = float(sol(t0)[1])
        if c == 0:
            assert -p.b < d < p.b
        elif c == 1:
            assert d > p.b
        else:
            assert d < -p.b


def test_torque_samples(p):
    r = ss.run_stop(p, rtol=1e-9, stop_time=3.0, mode="strict", collect=True)
    t, T, w1, w2, d, c = ss.sample_torque(p, r)
    assert t[1] - t[0] == pytest.approx(1 / 2048)
    assert np.all(T[c == 0] == 0.0)
    m = (t > 1.0) & (t < 3.0)
    assert np.all(c[m] == -1)  # full contact after the bounce
    assert T[m].mean() == pytest.approx(2.0, abs=0.1)
