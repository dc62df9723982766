#!/usr/bin/env python3
"""Monolithic scipy reference of the brake corner braking a quarter vehicle (docs/model.md §8).

The rig's flywheel becomes the wheel and hub (I2 = I_w), and the tire's torque on the wheel
drives it. One state vector holds both, so nothing is split across a connection: this is what
the co-simulations (examples/vehicle_coupling.rs, the masters) are measured against.

    y = [theta1, delta, omega1, omega2, kappa, v, x]
    corner: tests/python/scipy_stop.py (the independent reference of the rig) with I2 = I_w,
            plus T_wheel / I_w on omega2
    sigma kappa' = (r_w omega2 - v) - |v| kappa     transient slip, relaxation length sigma
    Fx = Fz D sin(C atan(B kappa)),  Fz = m g       Magic Formula
    m v' = Fx,  x' = v,  T_wheel = -r_w Fx           road's torque on the wheel, along the rotation

Contact switches are located exactly (method B, docs/model.md §2) with the DOP853 stepper
driven by hand: every step's dense output is also searched for extrema of delta, so an
excursion beyond |delta| = b and its return inside one step are both found. The run ends at the
rotor's standstill (omega1 = 0), where comparisons "over the stop" end (docs/model.md §3).

The regime table (docs/model.md §6a) is computed here as well, from 2048 Hz samples, so that
the reference does not lean on the Rust analysis either.

The second partner (--vehicle brush, docs/model.md §8): a lighter car on a brush tire,
    theta = C_x |kappa| / (3 mu Fz);  Fx = sign(kappa) mu Fz (1 - (1 - theta)^3) below theta = 1,
    sign(kappa) mu Fz above,
with the same transient slip and the same corner (src/vehicle/brush.rs has the Rust side).

CLI:
    python tests/python/vehicle_reference.py [--stiff | --vehicle brush] [--rtol 1e-9] [--json-out FILE]
prints a summary and writes it as JSON (default target/vehicle_reference.json,
target/vehicle_reference_stiff.json with --stiff, target/vehicle_reference_brush.json with
--vehicle brush): stop time, contact switches, v at 5/10/15 s, the regime table.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.integrate import DOP853
from scipy.optimize import brentq

sys.path.insert(0, str(Path(__file__).resolve().parent))
import scipy_stop as ss  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
# theta1 [rad], delta [rad], omega1, omega2 [rad/s], kappa [-], v [m/s], x [m]: delta must be
# located to ~1e-12 rad and kappa (~1e-2) resolved well below its own size.
ATOL_SCALE = (1.0, 1e-3, 1.0, 1.0, 1e-3, 1.0, 1.0)
THETA1, DELTA, OMEGA1, OMEGA2, KAPPA, V, X = range(7)
NODES_PER_STEP = 8  # dense-output nodes searched per step, besides the extrema of delta
MAX_STEPS = 2_000_000


# --------------------------------------------------------------------------------------------
# parameters


class _Vehicle:
    """What every quarter vehicle has: r_w, m, sigma, g (dataclass fields of the subclasses)."""

    @property
    def Fz(self) -> float:
        return self.m * self.g


@dataclass(frozen=True)
class Tire(_Vehicle):
    """The quarter vehicle of docs/model.md §8 (names as in its table)."""

    r_w: float = 0.30
    m: float = 0.0  # set by quarter_vehicle(): I_w + m r_w^2 = the rig's I2
    B: float = 10.0
    C: float = 1.9
    D: float = 1.0
    sigma: float = 0.3
    g: float = 9.81

    def force(self, kappa: float) -> float:
        return self.Fz * self.D * math.sin(self.C * math.atan(self.B * kappa))

    def slip_stiffness(self) -> float:
        """dFx/dkappa at kappa = 0."""
        return self.Fz * self.D * self.C * self.B


@dataclass(frozen=True)
class BrushTire(_Vehicle):
    """The second partner: a 140 kg corner on a brush tire (src/vehicle/brush.rs)."""

    r_w: float = 0.32
    m: float = 140.0
    C_x: float = 12.0 * 140.0 * 9.81  # slip stiffness dFx/dkappa at 0 [N]
    mu: float = 0.9
    sigma: float = 0.25
    g: float = 9.81

    def force(self, kappa: float) -> float:
        limit = self.mu * self.Fz
        theta = self.C_x * abs(kappa) / (3.0 * limit)
        magnitude = limit * (1.0 - (1.0 - theta) ** 3) if theta < 1.0 else limit
        return math.copysign(magnitude, kappa)

    def slip_stiffness(self) -> float:
        return self.C_x


I_W = 1.0  # wheel + hub inertia [kg m^2]: the corner's I2 in the coupled run
VEHICLES = ("magic-formula", "brush")


def quarter_vehicle(stiff: bool = False, params_path=None, vehicle: str = "magic-formula"):
    """The corner with the wheel as its flywheel, and the vehicle: by default the one whose mass
    makes up the rest of the rig's flywheel (stiff: the stiff-tire limit, B x 100, so B C D x 100;
    sigma = 3 mm), or the brush-tire vehicle."""
    with open(params_path or ss.default_params_path()) as f:
        raw = json.load(f)
    rig = ss.derive_params(raw)
    raw = dict(raw, inertia_ratio=I_W / rig.I1)
    corner = ss.derive_params(raw)
    if vehicle == "brush":
        return corner, BrushTire()
    tire = Tire(m=(rig.I2 - I_W) / Tire.r_w**2)
    if stiff:
        tire = dataclasses.replace(tire, B=100.0 * tire.B, sigma=0.003)
    return corner, tire


# --------------------------------------------------------------------------------------------
# model


def make_rhs(p: ss.Params, tire: Tire, c: int):
    """The coupled right-hand side in contact state c."""
    corner = ss.make_rhs(p, c)
    r_w, sigma, m, I_w = tire.r_w, tire.sigma, tire.m, p.I2

    def rhs(t, y):
        kappa, v = float(y[KAPPA]), float(y[V])
        Fx = tire.force(kappa)
        f = np.empty(7)
        f[:4] = corner(t, y[:4])
        f[OMEGA2] += -r_w * Fx / I_w
        f[KAPPA] = ((r_w * float(y[OMEGA2]) - v) - abs(v) * kappa) / sigma
        f[V] = Fx / m
        f[X] = v
        return f

    return rhs


def initial_state(p: ss.Params, tire: Tire) -> np.ndarray:
    """Mid-clearance, both bodies at Omega0, the vehicle rolling freely (v0 = r_w Omega0)."""
    return np.array([0.0, 0.0, p.Omega0, p.Omega0, 0.0, tire.r_w * p.Omega0, 0.0])


# --------------------------------------------------------------------------------------------
# integration with exact contact switching


@dataclass
class Run:
    p: ss.Params
    tire: Tire
    stop_time: float | None
    t_end: float
    events: list          # (t, c_from, c_to)
    steps: list           # (t_start, t_end, c, dense) of every accepted step, cut at events
    wall_s: float = 0.0

    def state_at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """States (7 x len(t)) and contact states at times inside [0, t_end]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        ends = np.array([s[1] for s in self.steps])
        # A step covers (t_start, t_end]; t = 0 belongs to the first.
        k = np.minimum(np.searchsorted(ends, t, side="left"), len(self.steps) - 1)
        Y = np.empty((7, t.size))
        c = np.empty(t.size)
        for j in np.unique(k):
            sel = k == j
            Y[:, sel] = self.steps[j][3](t[sel])
            c[sel] = self.steps[j][2]
        return Y, c


def _earliest_event(dense, ta, tb, c, b):
    """(t, next contact state) of the first event inside a step, None for none; the next state
    is None for the rotor's standstill."""
    ts = np.linspace(ta, tb, NODES_PER_STEP + 1)
    Y = dense(ts)
    rate = Y[OMEGA1] - Y[OMEGA2]
    # Extrema of delta between nodes (roots of delta' on the interpolant): an excursion and its
    # return inside one step leave no sign change at the nodes, only at the extremum.
    extrema = [brentq(lambda t: float(np.subtract(*dense(t)[[OMEGA1, OMEGA2]])), ts[i], ts[i + 1],
                      xtol=1e-15, rtol=4 * np.finfo(float).eps)
               for i in range(NODES_PER_STEP) if rate[i] != 0.0 and (rate[i] > 0.0) != (rate[i + 1] > 0.0)]
    t_delta = np.sort(np.concatenate([ts, extrema])) if extrema else ts
    delta = dense(t_delta)[DELTA]
    best = None
    for level, direction, c_next in ss.TRANSITIONS[c]:
        lev = level * b
        te = ss._first_crossing(t_delta, delta - lev, direction, lambda t: float(dense(t)[DELTA]) - lev)
        if te is not None and (best is None or te < best[0]):
            best = (te, c_next, lev, direction)
    te = ss._first_crossing(ts, Y[OMEGA1], -1, lambda t: float(dense(t)[OMEGA1]))
    if te is not None and (best is None or te <= best[0]):
        best = (te, None, None, None)
    return best


def _beyond(dense, te, lev, direction):
    """The first time at or a few ulps after te where delta is on the new side of the boundary,
    and the state there (the restart must not stand on the old side)."""
    dt = np.finfo(float).eps * max(1.0, abs(te))
    t = te
    for _ in range(48):
        y = dense(t)
        if direction * (float(y[DELTA]) - lev) > 0.0:
            return t, np.asarray(y, dtype=float)
        t = te + dt
        dt *= 2.0
    return te, np.asarray(dense(te), dtype=float)


def run_coupled(stiff: bool = False, rtol: float = 1e-9, t_max: float = 60.0, params_path=None,
                vehicle: str = "magic-formula") -> Run:
    """The coupled stop from the paper's start to the rotor's standstill (or t_max)."""
    p, tire = quarter_vehicle(stiff, params_path, vehicle)
    rhs = {c: make_rhs(p, tire, c) for c in ss.TRANSITIONS}
    atol = rtol * np.array(ATOL_SCALE)
    t0, y0, c = 0.0, initial_state(p, tire), 0
    run = Run(p=p, tire=tire, stop_time=None, t_end=t_max, events=[], steps=[])
    wall = time.perf_counter()
    solver = DOP853(rhs[c], t0, y0, t_max, rtol=rtol, atol=atol)
    for _ in range(MAX_STEPS):
        msg = solver.step()
        if solver.status == "failed":
            raise RuntimeError(f"DOP853 failed at t = {solver.t}: {msg}")
        ta, tb, dense = solver.t_old, solver.t, solver.dense_output()
        hit = _earliest_event(dense, ta, tb, c, p.b)
        if hit is None:
            run.steps.append((ta, tb, c, dense))
            if solver.status == "finished":
                break
            continue
        te, c_next, lev, direction = hit
        if c_next is None:  # the rotor stands still: the stop is over
            run.steps.append((ta, te, c, dense))
            run.stop_time = run.t_end = float(te)
            break
        te, ye = _beyond(dense, te, lev, direction)
        run.steps.append((ta, te, c, dense))
        run.events.append((float(te), c, c_next))
        c = c_next
        solver = DOP853(rhs[c], te, ye, t_max, rtol=rtol, atol=atol)
    else:
        raise RuntimeError("too many steps")
    run.wall_s = time.perf_counter() - wall
    return run


def sample(run: Run, rate: float = ss.SAMPLE_RATE_HZ) -> dict:
    """Samples at t = k / rate, k = 0.. up to the end of the run: the columns of a recording."""
    t = np.arange(0.0, run.t_end, 1.0 / rate)
    Y, c = run.state_at(t)
    cols = {"time": t, "c": c}
    cols.update(zip(("theta1", "delta", "omega1", "omega2", "kappa", "v", "x"), Y))
    cols["T_norm"] = ss.shaft_torque_norm(run.p, c, Y[DELTA], Y[OMEGA1] - Y[OMEGA2])
    cols["Fx"] = np.array([run.tire.force(k) for k in Y[KAPPA]])
    return cols


# --------------------------------------------------------------------------------------------
# regime table (docs/model.md §6a)

CLUSTER_GAP = 1.0        # impact intervals closer than this form one regime [s]
DOUBLE_SIDED_TAIL = 5.0  # a shorter single-sided stretch right after a double-sided one is its tail
CORE_MARGIN = 1.7        # 2 / (zeta1 omega_n): full contact is read over [t0 + 1.7, t1 - 1.7]
SHORT_CORE = 0.5         # ... or over its central 0.5 s when shorter
SPEED_WINDOW = 0.25      # Omega1: rotor speed averaged over a centred 0.25 s window


def _runs(contact: np.ndarray, state: int) -> list:
    """Maximal index runs [first, last] of one contact state."""
    on = np.concatenate([[False], contact == state, [False]])
    edges = np.flatnonzero(on[1:] != on[:-1])
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


def _clusters(runs: list, t: np.ndarray, barriers: list = ()) -> list:
    """Groups index runs whose gaps are under CLUSTER_GAP; a gap holding one of the barrier
    spans (a double-sided regime) always separates them."""
    spans = []
    for a, b in runs:
        if (spans and t[a] - t[spans[-1][1]] < CLUSTER_GAP
                and not any(spans[-1][1] < s and e < a for s, e, *_ in barriers)):
            spans[-1][1] = b
        else:
            spans.append([a, b])
    return spans


def regime_table(t, T_norm, omega1, delta, b) -> dict:
    """Regimes (start-up apart) with speed band [rev/min], T_norm peak-to-peak and impacts,
    from uniform samples; ends at the first sample with omega1 <= 0."""
    t, T_norm, omega1, delta = (np.asarray(a, dtype=float) for a in (t, T_norm, omega1, delta))
    stopped = np.flatnonzero(omega1 <= 0.0)
    n = max(int(stopped[0]) + 1, 2) if stopped.size else t.size
    t, T_norm, omega1, delta = t[:n], T_norm[:n], omega1[:n], delta[:n]
    contact = np.where(delta > b, 1, np.where(delta < -b, -1, 0))
    half = SPEED_WINDOW / 2.0
    lo = np.searchsorted(t, t - half, side="left")
    hi = np.searchsorted(t, t + half, side="right")
    prefix = np.concatenate([[0.0], np.cumsum(omega1)])
    speed_rpm = (prefix[hi] - prefix[lo]) / (hi - lo) * 30.0 / math.pi

    impact = [(a, e, "double-sided") for a, e in _clusters(_runs(contact, 1), t)]
    flights = [(a, e) for a, e in _runs(contact, 0) if not any(a <= e2 and e >= a2 for a2, e2, _ in impact)]
    # Flights before and after a double-sided regime are two clusters, not one across it: the
    # later one is the double-sided regime's tail, the earlier one the single-sided regime.
    impact += [(a, e, "single-sided") for a, e in _clusters(flights, t, barriers=impact)]
    impact.sort()
    merged = []
    for a, e, kind in impact:
        if merged:
            a0, e0, k0 = merged[-1]
            tail = (k0 == "double-sided" and kind == "single-sided" and t[a] - t[e0] < CLUSTER_GAP
                    and t[e] - t[a] < DOUBLE_SIDED_TAIL)
            if tail or e0 >= a:
                merged[-1] = (a0, max(e0, e), k0)
                continue
        merged.append((a, e, kind))
    # Full contact fills the gaps; one shorter than the clustering gap after an impact regime
    # is the end of that regime.
    spans = []
    free_from = 0
    for a, e, kind in merged:
        if a > free_from:
            if spans and spans[-1][2] != "full contact" and t[a] - t[spans[-1][1]] < CLUSTER_GAP:
                spans[-1][1] = a - 1
            else:
                spans.append([free_from, a - 1, "full contact"])
        spans.append([a, e, kind])
        free_from = e + 1
    if free_from < n:
        spans.append([free_from, n - 1, "full contact"])

    rows = []
    for a, e, kind in spans:
        t0, t1 = t[a], t[e]
        if kind == "full contact":
            if t1 - t0 - 2 * CORE_MARGIN >= SHORT_CORE:
                w0, w1 = t0 + CORE_MARGIN, t1 - CORE_MARGIN
            else:
                w0, w1 = (t0 + t1 - SHORT_CORE) / 2, (t0 + t1 + SHORT_CORE) / 2
            window = T_norm[(t >= w0) & (t <= w1)]
        else:
            window = T_norm[a:e + 1]
        last = min(e + 1, n - 1)
        entries = int(np.count_nonzero((contact[a + 1:last + 1] != 0) & (contact[a:last] == 0)))
        rows.append({
            "kind": kind, "t_start": float(t0), "t_end": float(t1),
            "rpm_start": float(speed_rpm[a]), "rpm_end": float(speed_rpm[e]),
            "t_norm_pp": float(window.max() - window.min()) if window.size else 0.0,
            "impacts": entries, "startup": False,
        })
    if rows and rows[0]["kind"] != "full contact":
        rows[0]["startup"] = True  # the run starts mid-clearance
    return {"rows": rows, "t_end": float(t[-1]),
            "contact_switches": int(np.count_nonzero(contact[1:] != contact[:-1]))}


def table_of(run: Run, cols: dict | None = None) -> dict:
    cols = cols or sample(run)
    return regime_table(cols["time"], cols["T_norm"], cols["omega1"], cols["delta"], run.p.b)


def rig_table(rtol: float = 1e-9) -> dict:
    """The rig's stop (scipy_stop.py, strict events) through the same regime table."""
    p = ss.load_params()
    res = ss.run_stop(p, rtol=rtol, mode="strict", collect=True)
    t, T, w1, _, d, _ = ss.sample_torque(p, res)
    table = regime_table(t, T, w1, d, p.b)
    table["stop_time"] = res.stop_time
    return table


def pp_errors(table: dict, reference: dict) -> list:
    """Relative T_norm peak-to-peak error per regime after the start-up (None if the regime
    sequences differ)."""
    rows = [r for r in table["rows"] if not r["startup"]]
    ref = [r for r in reference["rows"] if not r["startup"]]
    if [r["kind"] for r in rows] != [r["kind"] for r in ref]:
        return None
    return [r["t_norm_pp"] / q["t_norm_pp"] - 1.0 for r, q in zip(rows, ref)]


# --------------------------------------------------------------------------------------------
# summary


SPEED_TIMES = (5.0, 10.0, 15.0)


def summary(run: Run, rate: float = ss.SAMPLE_RATE_HZ) -> dict:
    """The run's numbers, its regime table from samples at `rate` (a co-simulation sampled at its
    communication points is compared with the reference sampled at the same rate)."""
    cols = sample(run, rate)
    Y, _ = run.state_at(np.array(SPEED_TIMES))
    if np.min(cols["omega2"]) <= 0.0:
        # The drag Td is written for a forward-turning wheel (scipy_stop's rhs).
        raise RuntimeError("the wheel turned backwards before the rotor stopped")
    y_end, _ = run.state_at(np.array([run.t_end]))
    return {
        "vehicle": "brush" if isinstance(run.tire, BrushTire) else "magic-formula",
        "stiff_tire": isinstance(run.tire, Tire) and run.tire.B != Tire.B,
        "tire": dataclasses.asdict(run.tire),
        "inertia_ratio": run.p.I2 / run.p.I1,
        "stop_time": run.stop_time,
        "contact_switches": len(run.events),
        "speed_times": list(SPEED_TIMES),
        "v": [float(v) for v in Y[V]],
        "x_stop": float(y_end[X, 0]),
        "v_stop": float(y_end[V, 0]),
        "kappa_abs_max": float(np.max(np.abs(cols["kappa"]))),
        "steps": len(run.steps),
        "wall_s": run.wall_s,
        "sample_rate": rate,
        "regime_table": table_of(run, cols),
    }


def format_table(table: dict) -> str:
    lines = [f"{'regime':<22} {'speed [rev/min]':>17} {'T_norm pp':>10} {'impacts':>8}"]
    for r in table["rows"]:
        name = "start-up" if r["startup"] else r["kind"]
        lines.append(f"{name:<22} {r['rpm_start']:>7.0f} -> {r['rpm_end']:>6.1f} {r['t_norm_pp']:>10.3f} "
                     f"{r['impacts']:>8}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--stiff", action="store_true", help="stiff-tire limit (B x 100, sigma = 3 mm)")
    ap.add_argument("--vehicle", choices=VEHICLES, default="magic-formula",
                    help="the partner: the Magic-Formula vehicle (default) or the brush-tire one")
    ap.add_argument("--rtol", type=float, default=1e-9)
    ap.add_argument("--rate", type=float, default=ss.SAMPLE_RATE_HZ, help="sample rate of the regime table [Hz]")
    ap.add_argument("--json-out", default=None, help="default: target/vehicle_reference[_stiff|_brush].json")
    a = ap.parse_args(argv)
    if a.stiff and a.vehicle == "brush":
        ap.error("--stiff is the Magic-Formula tire's limit")
    out = summary(run_coupled(stiff=a.stiff, rtol=a.rtol, vehicle=a.vehicle), a.rate)
    suffix = "_stiff" if a.stiff else "_brush" if a.vehicle == "brush" else ""
    path = Path(a.json_out or ROOT / "target" / f"vehicle_reference{suffix}.json")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"rotor standstill at {out['stop_time']:.6f} s after {out['contact_switches']} contact switches "
          f"({out['steps']} steps, {out['wall_s']:.1f} s)")
    print("v = " + " / ".join(f"{v:.4f}" for v in out["v"]) + " m/s at "
          + " / ".join(f"{t:g}" for t in SPEED_TIMES) + " s; "
          f"stopping distance so far {out['x_stop']:.2f} m, v = {out['v_stop']:.3f} m/s at standstill")
    print(format_table(out["regime_table"]))
    print(f"written to {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
