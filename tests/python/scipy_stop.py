#!/usr/bin/env python3
"""scipy reference implementation of the paper's full stop (method B, exact clearance switching).

Sen, Dreyer & Singh, J. Sound Vib. 331 (2012) 5040-5053; the model is docs/model.md §2–§4.

Used for two things:
  * the baseline of the engine benchmark (the Rust engine is timed against it in one invocation);
  * an independent cross-check of the Rust engine's numbers (stop time, contact switches, torque).

State y = [theta1, delta, omega1, omega2], delta = theta1 - theta2 integrated directly (SPEC 2),
contact state c in {-1, 0, +1}:
    c = -1: h = delta + b, g = 1      c = 0: h = 0, g = 0      c = +1: h = delta - b, g = 1
    I1 w1' = -C12 g delta' - K12 h - Tf        I2 w2' = C12 g delta' + K12 h - Td
    Tf = mu R (max(0, pr A + kp x + cp x') + max(0, pr A)),  x = sum X_n sin(n theta1 + phi_n)

Two event-location modes, both DOP853 and both restarting a fresh integrator from the located
state at every contact switch (directions exclude the root just left, nothing is nudged):
  * "ivp"    (default) scipy.integrate.solve_ivp with terminal events. solve_ivp compares event
             signs only at step ends, so an excursion beyond |delta| = b that starts and ends
             inside one step is missed (SPEC 2, method B).
  * "strict" the DOP853 stepper driven by hand; inside every step the dense output is searched
             for extrema of delta (roots of delta' = omega1 - omega2), so an excursion and its
             return inside one step are both found.

Tolerances: rtol as given (default 1e-9); atol per component = rtol * scale with
scale = [1 rad, 1e-3 rad, 1 rad/s, 1 rad/s] for [theta1, delta, omega1, omega2] unless --atol is
given, i.e. [1e-9, 1e-12, 1e-9, 1e-9] at rtol 1e-9. For theta1 (up to ~1100 rad) and the speeds
(~110 rad/s) the relative part dominates; delta (~b = 7e-3 rad) must be located to ~1e-12 rad,
so its floor sits three decades lower.

CLI:
    python tests/python/scipy_stop.py [--rtol 1e-9] [--atol A] [--mode ivp|strict] [--json]
        [--csv OUT.csv] [--events-out EVENTS.txt] [--repeat N] [--stop-time S] [--params FILE]
prints {"wall_s", "stop_time", "events", "steps", "rhs_evals", ...}; wall_s is the best of N
runs of the integration only (no parameter set-up, no sampling, no file output).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import DOP853, solve_ivp
from scipy.optimize import brentq

SAMPLE_RATE_HZ = 2048.0
ATOL_SCALE = (1.0, 1e-3, 1.0, 1.0)  # theta1 [rad], delta [rad], omega1, omega2 [rad/s]
MAX_SEGMENTS = 100_000  # guard against an event chatter loop


# --------------------------------------------------------------------------------------------
# parameters


def default_params_path() -> Path:
    env = os.environ.get("BRAKECORNER_PARAMS")
    if env:
        return Path(env)
    # The repository's copy, the one the Rust engine builds in.
    return Path(__file__).resolve().parents[2] / "data" / "paper-params.json"


@dataclass(frozen=True)
class Params:
    """Physical data from paper-params.json and the quantities derived from it (SPEC 4)."""

    K12: float
    I1: float
    I2: float
    C12: float
    m_rotor: float
    kp: float
    cp: float
    A: float
    mu: float
    R: float
    pr: float
    Trf: float  # 2 mu R pr A, drives the dynamics
    Tr: float   # mu R pr A, normalizes the torque
    Td: float
    b: float
    Omega0: float
    X: tuple
    phi: tuple

    @property
    def omega_n(self) -> float:
        return math.sqrt(self.K12 / self.I1)


def derive_params(raw: dict) -> Params:
    r = raw["shaft_radius"]
    J = math.pi * r**4 / 2.0
    K12 = raw["G_shaft"] * J / raw["shaft_length"]
    Rr = raw["rotor_radius"]
    m = raw["rho_rotor"] * math.pi * Rr**2 * raw["rotor_thickness"]
    I1 = 0.5 * m * Rr**2
    I2 = raw["inertia_ratio"] * I1
    C12 = 2.0 * raw["zeta1"] * math.sqrt(K12 * I1)
    kp = m * (2.0 * math.pi * raw["f_pad"]) ** 2
    cp = 2.0 * raw["zeta_pad"] * math.sqrt(kp * m)
    A = math.pi * raw["piston_radius"] ** 2
    mu, R, pr = raw["mu"], raw["R"], raw["pr"]
    Trf = 2.0 * mu * R * pr * A
    Tr = mu * R * pr * A
    Td = raw["Td_ratio"] * Trf
    b = math.radians(raw["backlash_deg"])
    Omega0 = raw["Omega0_rpm"] * 2.0 * math.pi / 60.0
    X = tuple(float(v) for v in raw["X"])
    phi = tuple(float(v) for v in raw["phi"])
    if len(X) != len(phi):
        raise ValueError("X and phi differ in length")
    return Params(K12=K12, I1=I1, I2=I2, C12=C12, m_rotor=m, kp=kp, cp=cp, A=A, mu=mu, R=R,
                  pr=pr, Trf=Trf, Tr=Tr, Td=Td, b=b, Omega0=Omega0, X=X, phi=phi)


def load_params(path: str | os.PathLike | None = None) -> Params:
    with open(path or default_params_path()) as f:
        return derive_params(json.load(f))


# --------------------------------------------------------------------------------------------
# model


def make_rhs(p: Params, c: int):
    """Right-hand side for contact state c (fixed within a segment)."""
    if c not in (-1, 0, 1):
        raise ValueError(c)
    I1, I2, K12, C12, Td = p.I1, p.I2, p.K12, p.C12, p.Td
    muR, prA, kp, cp = p.mu * p.R, p.pr * p.A, p.kp, p.cp
    piston = max(0.0, prA)  # piston-side pad: no distortion
    harm = tuple((float(n), Xn, ph) for n, (Xn, ph) in enumerate(zip(p.X, p.phi), start=1))
    sin, cos = math.sin, math.cos
    g = 0.0 if c == 0 else 1.0
    off = c * p.b  # h = delta - c*b in contact

    def rhs(t, y):
        th, d, w1, w2 = y.tolist()
        x = 0.0
        dxdth = 0.0
        for n, Xn, ph in harm:
            a = n * th + ph
            x += Xn * sin(a)
            dxdth += n * Xn * cos(a)
        finger = prA + kp * x + cp * w1 * dxdth
        Tf = muR * ((finger if finger > 0.0 else 0.0) + piston)
        dd = w1 - w2
        Ts = (K12 * (d - off) + C12 * dd) * g  # shaft torque on I2 (= -T)
        return np.array((w1, dd, (-Ts - Tf) / I1, (Ts - Td) / I2))

    return rhs


def shaft_torque_norm(p: Params, c: np.ndarray, delta: np.ndarray, ddelta: np.ndarray):
    """T/Tr with T = -(K12 h + C12 g delta'), the regime's own g and h (vectorized)."""
    g = (c != 0).astype(float)
    h = g * (delta - c * p.b)
    return -(p.K12 * h + p.C12 * g * ddelta) / p.Tr + 0.0  # + 0.0: no "-0" in files


# event table: for each contact state, (delta level, direction, next state)
TRANSITIONS = {
    0: ((+1, +1, +1), (-1, -1, -1)),   # delta - b rising -> +1; delta + b falling -> -1
    +1: ((+1, -1, 0),),                # delta - b falling -> 0
    -1: ((-1, +1, 0),),                # delta + b rising -> 0
}


# --------------------------------------------------------------------------------------------
# results


@dataclass
class StopResult:
    stop_time: float | None          # time of omega1 = 0 (None if ended by --stop-time)
    t_end: float
    events: list = field(default_factory=list)   # (t, c_from, c_to)
    steps: int = 0
    rhs_evals: int = 0
    segments: list = field(default_factory=list)  # (t0, t1, c, dense callable) if collected
    y_end: np.ndarray | None = None

    def event_times(self):
        return [e[0] for e in self.events]


def _atol_vector(rtol, atol):
    if atol is None:
        return np.array([rtol * s for s in ATOL_SCALE])
    a = np.atleast_1d(np.asarray(atol, dtype=float))
    return np.full(4, a[0]) if a.size == 1 else a


def _far_side(dense, te, lev, direction):
    """Event time on the far side of the crossing: the first t >= te (a few ulps at most) where
    delta - lev already has the sign of the direction of the crossing.

    brentq returns the root to ~4 ulp, on either side; restarting from a state still on the
    old side would hide the return crossing from a sign compare if the next regime's first
    step holds the whole excursion. This picks the bracket end, it does not move the state off
    the trajectory (the state is the interpolant at that time)."""
    dt = np.finfo(float).eps * max(1.0, abs(te))
    t = te
    for _ in range(48):
        y = dense(t)
        if direction * (float(y[1]) - lev) > 0.0:
            return t, np.asarray(y, dtype=float).reshape(4)
        t = te + dt
        dt *= 2.0
    y = dense(te)  # a touch that never gets across (tangency at round-off level)
    return te, np.asarray(y, dtype=float).reshape(4)


# --------------------------------------------------------------------------------------------
# mode "ivp": solve_ivp with terminal events


def _run_ivp(p, rtol, atol, t_stop, collect):
    b = p.b

    def ev_standstill(t, y):
        return y[2]
    ev_standstill.terminal = True
    ev_standstill.direction = -1

    def make_event(level, direction):
        lv = level * b

        def ev(t, y):
            return y[1] - lv
        ev.terminal = True
        ev.direction = direction
        return ev

    ev_tables = {c: [(make_event(lv, dr), nxt) for lv, dr, nxt in TRANSITIONS[c]]
                 for c in TRANSITIONS}
    rhs = {c: make_rhs(p, c) for c in TRANSITIONS}

    t0 = 0.0
    y0 = np.array([0.0, 0.0, p.Omega0, p.Omega0])
    c = 0
    res = StopResult(stop_time=None, t_end=0.0)
    for _ in range(MAX_SEGMENTS):
        evs = [e for e, _ in ev_tables[c]]
        sol = solve_ivp(rhs[c], (t0, t_stop), y0, method="DOP853", rtol=rtol, atol=atol,
                        events=evs + [ev_standstill], dense_output=True)
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp failed at t={sol.t[-1]}: {sol.message}")
        res.steps += len(sol.t) - 1
        res.rhs_evals += sol.nfev
        if collect:
            res.segments.append((t0, sol.t[-1], c, sol.sol))
        if sol.status == 0:  # reached t_stop
            res.t_end, res.y_end = sol.t[-1], sol.y[:, -1].copy()
            return res
        # terminal event: find which one (earliest; solve_ivp stops at the first terminal root)
        hit = None
        for k, te in enumerate(sol.t_events):
            if te.size and (hit is None or te[0] < hit[1]):
                hit = (k, te[0], sol.y_events[k][0])
        k, te, ye = hit
        if k == len(evs):  # omega1 = 0
            res.stop_time = res.t_end = float(te)
            res.y_end = ye.copy()
            return res
        lv, direction, c_new = TRANSITIONS[c][k]
        te, ye = _far_side(sol.sol, float(te), lv * b, direction)
        res.events.append((te, c, c_new))
        t0, y0, c = te, ye, c_new
    raise RuntimeError("too many segments")


# --------------------------------------------------------------------------------------------
# mode "strict": hand-driven DOP853 with in-step extremum search

N_SUB = 8  # dense-output nodes per step (plus the extrema of delta found between them)


def _ddelta(y):
    return float(y[2] - y[3])


def _first_crossing(ts, gs, direction, fun):
    """First crossing of fun(t) = 0 in the given direction over nodes ts with values gs.

    A node exactly on zero takes the sign of the node before it (a touch is no crossing)."""
    eps4 = 4 * np.finfo(float).eps
    last = None  # index of the last node with a non-zero value
    for i in range(len(ts)):
        gi = gs[i]
        if gi == 0.0:
            continue
        if last is not None:
            ga = gs[last]
            if (direction > 0 and ga < 0.0 < gi) or (direction < 0 and ga > 0.0 > gi):
                return brentq(fun, ts[last], ts[i], xtol=eps4, rtol=eps4)
        last = i
    return None


def _run_strict(p, rtol, atol, t_stop, collect):
    b = p.b
    rhs = {c: make_rhs(p, c) for c in TRANSITIONS}
    t0 = 0.0
    y0 = np.array([0.0, 0.0, p.Omega0, p.Omega0])
    c = 0
    res = StopResult(stop_time=None, t_end=0.0)
    frac = np.linspace(0.0, 1.0, N_SUB + 1)
    for _ in range(MAX_SEGMENTS):
        solver = DOP853(rhs[c], t0, y0, t_stop, rtol=rtol, atol=atol)
        seg_dense = [] if collect else None
        switched = False
        while solver.status == "running":
            msg = solver.step()
            if solver.status == "failed":
                raise RuntimeError(f"DOP853 failed at t={solver.t}: {msg}")
            res.steps += 1
            ta, tb = solver.t_old, solver.t
            dense = solver.dense_output()
            ts = ta + (tb - ta) * frac
            ts[-1] = tb
            Y = dense(ts)
            Y[:, -1] = solver.y
            d = Y[1]
            dd = Y[2] - Y[3]
            # extrema of delta between nodes: roots of delta' on the interpolant
            ext_t = []
            for i in range(N_SUB):
                if (dd[i] > 0.0) != (dd[i + 1] > 0.0) and dd[i] != 0.0:
                    ext_t.append(brentq(lambda t: _ddelta(dense(t)), ts[i], ts[i + 1],
                                        xtol=1e-15, rtol=4 * np.finfo(float).eps))
            if ext_t:
                ts_all = np.sort(np.concatenate([ts, ext_t]))
                d_all = dense(ts_all)[1]
                d_all[0], d_all[-1] = d[0], d[-1]
            else:
                ts_all, d_all = ts, d
            # earliest event among this regime's transitions and standstill
            best = None
            for lv, direction, nxt in TRANSITIONS[c]:
                lev = lv * b
                te = _first_crossing(ts_all, d_all - lev, direction,
                                     lambda t, lev=lev: float(dense(t)[1]) - lev)
                if te is not None and (best is None or te < best[0]):
                    best = (te, nxt, lev, direction)
            w1 = Y[2]
            if (w1 <= 0.0).any():
                te = _first_crossing(ts, w1, -1, lambda t: float(dense(t)[2]))
                if te is not None and (best is None or te <= best[0]):
                    best = (te, None, None, None)
            if best is None:
                if collect:
                    seg_dense.append((ta, tb, dense))
                continue
            te, nxt, lev, direction = best
            if nxt is None:
                ye = dense(te)
            else:
                te, ye = _far_side(dense, te, lev, direction)
            if collect:
                seg_dense.append((ta, te, dense))
                res.segments.append((t0, te, c, _PiecewiseDense(seg_dense)))
            if nxt is None:
                res.rhs_evals += solver.nfev
                res.stop_time = res.t_end = float(te)
                res.y_end = ye
                return res
            res.events.append((float(te), c, nxt))
            res.rhs_evals += solver.nfev
            t0, y0, c = float(te), ye, nxt
            switched = True
            break
        if not switched:  # reached t_stop
            res.rhs_evals += solver.nfev
            if collect:
                res.segments.append((t0, solver.t, c, _PiecewiseDense(seg_dense)))
            res.t_end, res.y_end = solver.t, solver.y.copy()
            return res
    raise RuntimeError("too many segments")


class _PiecewiseDense:
    """Callable over one segment's step interpolants, like scipy's OdeSolution."""

    def __init__(self, pieces):
        self.pieces = pieces
        self.t_hi = np.array([pc[1] for pc in pieces])

    def __call__(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        idx = np.minimum(np.searchsorted(self.t_hi, t, side="left"), len(self.pieces) - 1)
        out = np.empty((4, t.size))
        for k in np.unique(idx):
            sel = idx == k
            out[:, sel] = self.pieces[k][2](t[sel])
        return out


# --------------------------------------------------------------------------------------------
# public entry points


def run_stop(p: Params | None = None, rtol: float = 1e-9, atol=None, stop_time: float | None = None,
             mode: str = "ivp", collect: bool = False) -> StopResult:
    """Integrate the full stop (to omega1 = 0) or up to stop_time seconds.

    collect=True keeps the dense output of every segment (for sample_torque)."""
    p = p or load_params()
    atol_v = _atol_vector(rtol, atol)
    t_stop = float(stop_time) if stop_time is not None else 1e3  # standstill ends it long before
    if mode == "ivp":
        return _run_ivp(p, rtol, atol_v, t_stop, collect)
    if mode == "strict":
        return _run_strict(p, rtol, atol_v, t_stop, collect)
    raise ValueError(f"unknown mode {mode!r}")


def sample_torque(p: Params, res: StopResult, rate: float = SAMPLE_RATE_HZ):
    """Uniform samples t = k/rate in [0, t_end): columns t, T_norm, omega1, omega2, delta, c."""
    if not res.segments:
        raise ValueError("run with collect=True")
    t = np.arange(0.0, res.t_end, 1.0 / rate)
    cols = np.empty((6, t.size))
    cols[0] = t
    starts = np.array([s[0] for s in res.segments])
    seg_of = np.searchsorted(starts, t, side="right") - 1  # segment k covers [t0_k, t0_{k+1})
    for k in np.unique(seg_of):
        sel = seg_of == k
        t0, t1, c, sol = res.segments[k]
        Y = sol(t[sel])
        cols[2, sel], cols[3, sel], cols[4, sel], cols[5, sel] = Y[2], Y[3], Y[1], c
    cols[1] = shaft_torque_norm(p, cols[5], cols[4], cols[2] - cols[3])
    return cols


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rtol", type=float, default=1e-9)
    ap.add_argument("--atol", type=float, default=None,
                    help="scalar atol for all components (default rtol*[1, 1e-3, 1, 1])")
    ap.add_argument("--mode", choices=("ivp", "strict"), default="ivp",
                    help="ivp: solve_ivp events (sign at step ends); strict: also in-step extrema")
    ap.add_argument("--stop-time", type=float, default=None,
                    help="end at S seconds instead of at the rotor's standstill")
    ap.add_argument("--repeat", type=int, default=1, help="best-of-N wall time")
    ap.add_argument("--json", action="store_true", help="print JSON only (default: JSON too)")
    ap.add_argument("--csv", metavar="OUT.csv", help="write 2048 Hz samples of T_norm etc.")
    ap.add_argument("--events-out", metavar="FILE", help="write the event list (t c_from c_to)")
    ap.add_argument("--params", default=None, help="paper-params.json (default: found)")
    a = ap.parse_args(argv)
    p = load_params(a.params)

    best = math.inf
    res = None
    for _ in range(max(1, a.repeat)):
        t_start = time.perf_counter()
        res = run_stop(p, rtol=a.rtol, atol=a.atol, stop_time=a.stop_time, mode=a.mode)
        best = min(best, time.perf_counter() - t_start)

    out = {
        "wall_s": best,
        "stop_time": res.stop_time,
        "t_end": res.t_end,
        "events": len(res.events),
        "steps": res.steps,
        "rhs_evals": res.rhs_evals,
        "mode": a.mode,
        "method": "DOP853",
        "rtol": a.rtol,
        "atol": _atol_vector(a.rtol, a.atol).tolist(),
        "repeat": max(1, a.repeat),
    }
    if a.events_out:
        with open(a.events_out, "w") as f:
            f.write("# t_s c_from c_to\n")
            for t, c0, c1 in res.events:
                f.write(f"{t:.15f} {c0:+d} {c1:+d}\n")
    if a.csv:
        res_c = run_stop(p, rtol=a.rtol, atol=a.atol, stop_time=a.stop_time, mode=a.mode,
                         collect=True)
        cols = sample_torque(p, res_c)
        np.savetxt(a.csv, cols.T, delimiter=",", fmt=["%.9f", "%.12g", "%.12g", "%.12g",
                                                       "%.12g", "%d"],
                   header="t_s,T_norm,omega1_rad_s,omega2_rad_s,delta_rad,c", comments="")
    if a.json:
        print(json.dumps(out))
    else:
        print(json.dumps(out, indent=1))
        if not a.events_out:
            print("events:", " ".join(f"{t:.6f}" for t, _, _ in res.events), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
