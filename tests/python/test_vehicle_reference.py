"""The monolithic reference of the corner braking a quarter vehicle (tests/python/vehicle_reference.py)
against docs/model.md §8, and the Rust Gauss–Seidel co-simulation against it; ≈ 25 s of CPU in all,
the stiff-tire run alone ≈ 12 s (its ≈ 1e4 rad/s wheel-tire loop bounds the explicit steps)."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import scipy_stop as ss  # noqa: E402
import vehicle_reference as vr  # noqa: E402


def paper_rows(table):
    return [r for r in table["rows"] if not r["startup"]]


@pytest.fixture(scope="module")
def coupled():
    return vr.summary(vr.run_coupled())


@pytest.fixture(scope="module")
def rig():
    return vr.rig_table()


def test_parameters():
    p, tire = vr.quarter_vehicle()
    rig = ss.load_params()
    assert p.I2 == pytest.approx(vr.I_W)
    assert p.I2 / p.I1 == pytest.approx(6.0485, abs=5e-4)
    assert tire.m == pytest.approx(172.6, abs=0.05)
    # The wheel and the vehicle together weigh what the rig's flywheel does.
    assert p.I2 + tire.m * tire.r_w**2 == pytest.approx(rig.I2, rel=1e-12)
    # Only the flywheel changed: the corner's other parameters, Td included, are the paper set's.
    assert (p.K12, p.I1, p.Trf, p.Td, p.b, p.Omega0) == (rig.K12, rig.I1, rig.Trf, rig.Td, rig.b, rig.Omega0)
    stiff = vr.quarter_vehicle(stiff=True)[1]
    assert stiff.slip_stiffness() == pytest.approx(100 * tire.slip_stiffness())
    assert stiff.sigma == 0.003


def test_rhs_free_rolling_and_braking():
    p, tire = vr.quarter_vehicle()
    y = vr.initial_state(p, tire)
    f = vr.make_rhs(p, tire, 0)(0.0, y)
    assert y[vr.V] == tire.r_w * y[vr.OMEGA2]
    assert f[vr.KAPPA] == 0.0 and f[vr.V] == 0.0 and f[vr.X] == y[vr.V]
    # No slip, no tire torque: the corner alone with I2 = I_w.
    assert np.array_equal(f[:4], ss.make_rhs(p, 0)(0.0, y[:4]))

    # Braking: the wheel turns slower than the road under it.
    y = np.array([0.3, -2 * p.b, 100.0, 99.0, -0.01, 30.0, 5.0])
    f = vr.make_rhs(p, tire, -1)(0.0, y)
    Fx = tire.force(-0.01)
    assert Fx < 0.0 and f[vr.V] == pytest.approx(Fx / tire.m)
    assert f[vr.KAPPA] == pytest.approx(((tire.r_w * 99.0 - 30.0) - 30.0 * -0.01) / tire.sigma)
    # The road's torque -r_w Fx drives the wheel forward; it only moves momentum between wheel
    # and vehicle: I1 w1' + I_w w2' + m r_w v' = -Tf - Td.
    corner = ss.make_rhs(p, -1)(0.0, y[:4])
    assert f[vr.OMEGA2] - corner[3] == pytest.approx(-tire.r_w * Fx / p.I2)
    tf = -(p.I1 * corner[2] + p.I2 * corner[3]) - p.Td
    assert p.I1 * f[vr.OMEGA1] + p.I2 * f[vr.OMEGA2] + tire.m * tire.r_w * f[vr.V] == pytest.approx(-tf - p.Td)


def test_regime_table_of_the_rig(rig):
    # docs/model.md §6a: the rig's stop with paper-params.json.
    kinds = [r["kind"] for r in paper_rows(rig)]
    assert kinds == ["full contact", "single-sided", "double-sided", "full contact", "single-sided", "full contact"]
    pp = [r["t_norm_pp"] for r in paper_rows(rig)]
    assert pp == pytest.approx([1.31, 4.85, 14.59, 2.23, 4.31, 1.48], rel=5e-3)
    assert rig["rows"][0]["startup"]


def test_coupled_stop(coupled):
    # docs/model.md §8
    assert coupled["stop_time"] == pytest.approx(20.150, abs=1e-3)
    assert coupled["contact_switches"] == 137
    assert coupled["v"] == pytest.approx([24.82, 16.62, 8.44], abs=0.01)
    assert coupled["inertia_ratio"] == pytest.approx(6.0485, abs=5e-4)
    # The vehicle is nearly at rest when the rotor stops (the wheel locks a moment before).
    assert abs(coupled["v_stop"]) < 0.05


def test_coupled_regime_table(coupled):
    table = coupled["regime_table"]
    rows = paper_rows(table)
    assert [r["kind"] for r in rows] == ["full contact", "single-sided", "double-sided", "full contact"]
    assert [r["t_norm_pp"] for r in rows] == pytest.approx([1.29, 4.96, 5.29, 2.29], rel=0.01)
    # The bands' inner boundaries, rev/min.
    bounds = [r["rpm_end"] for r in rows[:3]]
    assert bounds == pytest.approx([795, 721, 681], abs=1.0)
    startup = table["rows"][0]
    assert startup["startup"] and startup["impacts"] == 1
    # The order-3 impact regime of the rig is gone.
    assert rows[-1]["t_start"] < 8.0 and rows[-1]["t_end"] > 20.0


def test_stiff_tire_approaches_the_rig(rig, coupled):
    stiff = vr.summary(vr.run_coupled(stiff=True))
    assert stiff["stop_time"] == pytest.approx(20.188, abs=1e-3)
    errors = vr.pp_errors(stiff["regime_table"], rig)
    assert errors is not None, "the stiff-tire run has the rig's regime sequence"
    assert max(abs(e) for e in errors) < 0.03
    # r_w w_w -> v: a hundredfold slip stiffness leaves a few hundredths of the slip (the
    # torque swings are larger than with the soft tire: the rig's double-sided impacts are back).
    assert stiff["kappa_abs_max"] < 0.05 * coupled["kappa_abs_max"]


def test_rust_gauss_seidel_coupling_matches_the_reference(coupled, tmp_path):
    # examples/vehicle_coupling.rs couples brake_corner's Simulation and QuarterVehicle; at
    # h = 2^-11 s it must be within 1 % per regime and 1e-3 m/s of this reference.
    reference = tmp_path / "vehicle_reference.json"
    reference.write_text(json.dumps(coupled))
    subprocess.run(["cargo", "build", "--release", "--example", "vehicle_coupling"], cwd=vr.ROOT, check=True,
                   capture_output=True)
    out = subprocess.run([str(vr.ROOT / "target" / "release" / "examples" / "vehicle_coupling"), "--reference",
                          str(reference), "--scheme", "gs", "--h", "2^-11", "--check"],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "check passed" in out.stdout


def test_the_brush_tire_vehicle():
    # The second partner (docs/model.md §8): slope C_x at 0, saturation at mu Fz with zero slope.
    p, tire = vr.quarter_vehicle(vehicle="brush")
    assert (tire.force(1e-7) - tire.force(-1e-7)) / 2e-7 == pytest.approx(tire.C_x, rel=1e-6)
    sliding = 3 * tire.mu * tire.Fz / tire.C_x
    assert tire.force(2 * sliding) == tire.mu * tire.Fz and tire.force(-sliding) == -tire.mu * tire.Fz
    assert tire.force(0.99 * sliding) == pytest.approx(tire.mu * tire.Fz, rel=1e-5)
    assert vr.initial_state(p, tire)[vr.V] == tire.r_w * p.Omega0
    brush = vr.summary(vr.run_coupled(vehicle="brush"))
    assert brush["vehicle"] == "brush"
    rows = paper_rows(brush["regime_table"])
    assert [r["kind"] for r in rows] == ["full contact", "single-sided", "double-sided", "full contact"]
    # Another partner, another stop: the double-sided impacts are stronger than with the Magic Formula.
    assert brush["stop_time"] == pytest.approx(18.710, abs=1e-3)
    assert [r["t_norm_pp"] for r in rows] == pytest.approx([1.22, 4.89, 8.37, 2.87], rel=0.01)
