"""Independent float64 reference of the two-disk model, written from the paper's equations.

Yiew et al. (2017): Eq. 5/14 (slope sliding with drag, mooring and the Eq. 15 forces), Eq. 6
(wave with the transient envelope of Sec. III A), Eq. 7 (relative velocity), Eqs. 9–10
(pitch-corrected edges) and Eq. 12 (restitution). It is integrated with scipy's solve_ivp
(DOP853 by default) and exact terminal events on the gap, restarting after each collision
as the paper's Sec. III B does. It shares no code with floewarp.
"""

from __future__ import annotations

import functools
import math
import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

LAB = dict(
    frequency=1.0, amplitude=0.02, phase=0.0, t_s=10.0, beta=2.0, depth=0.83, diameter=0.4,
    mass=1.2, c_m=0.1, c_d=0.005, K=0.32, C=0.5, restitution=1.0, s0=0.02, duration=60.0,
    M_s=0.0, M_d=0.0, kappa=10.0, t_m=None, water_density=1000.0, gravity=9.81,
)


class TabulatedPair:
    """A pair's coefficients on gap nodes, linear in log s/D between them and held beyond them:
    ``gaps`` s/D (G,), ``excitation`` (G, 2) complex, ``added`` and ``damping`` (G, 2, 2), ``M_s``
    and ``M_d`` (G,); called with s/D it returns (excitation, A, B, M_s, M_d), the
    ``pair_coefficients`` of ``reference_run`` (a class, so that it pickles to the workers)."""

    def __init__(self, gaps, excitation, added, damping, M_s, M_d):
        self.log_gaps = np.log(np.asarray(gaps, dtype=float))
        self.values = [np.asarray(v) for v in (excitation, added, damping, M_s, M_d)]

    def __call__(self, gap_over_diameter):
        x = math.log(max(gap_over_diameter, 1e-9))

        def at(table):
            flat = table.reshape(len(self.log_gaps), -1)
            out = np.array([np.interp(x, self.log_gaps, flat[:, j].real) + 1j * np.interp(x, self.log_gaps, flat[:, j].imag)
                            if np.iscomplexobj(flat) else np.interp(x, self.log_gaps, flat[:, j]) for j in range(flat.shape[1])])
            return out.reshape(table.shape[1:]) if table.ndim > 1 else out[0]
        return tuple(at(v) for v in self.values)


def reference_run(case: dict, rtol=1e-11, atol=1e-13, method="DOP853", max_step_periods=1 / 32, t_eval=None):
    """Integrate one case; returns dict(events=[(t, v1, v2)], t=..., y=...) at ``t_eval``.

    ``case`` takes the input columns of floewarp (missing keys get the lab values above).
    Trajectory samples are only returned up to the first collision (for position checks).
    With ``surge_excitation`` (complex force per unit amplitude [N/m], capytaine's convention:
    F(t) = Re[F̂ η̂ e^{−iωt}] for the elevation η = Re[η̂ e^{−iωt}] at the disk's centre),
    ``surge_added_mass`` A₁₁ [kg] and ``surge_damping`` B₁₁ [N s/m], the wave force is the linear
    potential-flow one, (m + A₁₁) Ẍ = Re[F̂ η̂(X, t)] − B₁₁ (V − V̄) + drag + mooring + Eq. 15, with
    η = â sin(kX − ωt + φ₀) = Re[−i â e^{i(kX − ωt + φ₀)}] and V̄ the disk's running mean velocity,
    dV̄/dt = (V − V̄)/τ over ``radiation_memory`` τ [s] (two more states; collisions leave V̄ as is).
    The pair's potential flow: ``surge_excitation`` a pair of complex forces (disk 1's, disk 2's,
    each referred to the wave at its own centre), ``surge_added_mass`` and ``surge_damping`` 2 × 2
    matrices; then (m I + A) Ẍ = Re[F̂_j η̂(X_j, t)] − B (V − V̄) + ..., solved for Ẍ at each
    evaluation. With ``pair_coefficients``, a function of s/D returning (excitations, A, B, M_s,
    M_d), they are taken at the pair's running-mean gap ḡ, dḡ/dt = ((X₂ − X₁ − D) − ḡ)/τ from
    ḡ(0) = s0 (one more state).
    """
    p = {**LAB, **case}
    if p["t_m"] is None:
        p["t_m"] = 0.5 * p["t_s"]
    g, h = p["gravity"], p["depth"]
    omega = 2 * math.pi * p["frequency"]
    k = brentq(lambda kk: g * kk * math.tanh(kk * h) - omega**2, 1e-9, 1e4, xtol=1e-15, rtol=1e-15)
    coth = 1 / math.tanh(k * h)
    m, D = p["mass"], p["diameter"]
    W = math.pi * D**2 / 4
    X0 = np.array([0.0, D + p["s0"]])
    sign = np.array([-1.0, 1.0])
    follows = "pair_coefficients" in p
    potential = "surge_excitation" in p or follows

    def envelope(t):
        if p["t_s"] <= 0 or t >= p["t_s"]:
            return p["amplitude"]
        return p["amplitude"] * (max(t, 0.0) / p["t_s"]) ** p["beta"]

    def rhs(t, y):
        X, V = y[:2], y[2:4]
        a = envelope(t)
        arg = k * X - omega * t + p["phase"]
        slope = a * k * np.cos(arg)
        vhat = omega * a * np.sin(arg) * coth - V
        ramp = 1 / (1 + math.exp(-p["kappa"] * (t - p["t_m"])))
        scattering, drift = p["M_s"], p["M_d"]
        if follows:
            excitation, added, damping, scattering, drift = p["pair_coefficients"](y[6] / D)
        elif potential:
            excitation, added, damping = p["surge_excitation"], p["surge_added_mass"], p["surge_damping"]
        if potential:
            mean = y[4:6]
            damping, added = np.asarray(damping), np.asarray(added)
            radiation = damping @ (V - mean) if damping.ndim == 2 else damping * (V - mean)
            wave = np.real(np.asarray(excitation) * (-1j * a) * np.exp(1j * arg)) - radiation
            inertia = m * np.eye(2) + added if added.ndim == 2 else m + added
        else:
            wave = -m * g * slope
            inertia = m * (1 + p["c_m"])
        force = (wave + p["water_density"] * p["c_d"] * W * np.abs(vhat) * vhat
                 - p["K"] * (X - X0) - p["C"] * V + (sign * scattering + drift) * ramp)
        if potential:
            acceleration = np.linalg.solve(inertia, force) if np.ndim(inertia) == 2 else force / inertia
            states = [V, acceleration, (V - mean) / p["radiation_memory"]]
            if follows:
                states.append([((X[1] - X[0] - D) - y[6]) / p["radiation_memory"]])
            return np.concatenate(states)
        return np.concatenate([V, force / inertia])

    def gap(t, y):
        a = envelope(t)
        slope = a * k * np.cos(k * y[:2] - omega * t + p["phase"])
        half = D / (2 * np.sqrt(1 + slope**2))
        return (y[1] - half[1]) - (y[0] + half[0])

    gap.terminal = True
    gap.direction = -1

    eps = p["restitution"]
    T_end = p["duration"]
    breaks = sorted({b for b in (p["t_s"], T_end) if 0 < b <= T_end})
    max_step = max_step_periods / p["frequency"]
    t, y = 0.0, np.array([X0[0], X0[1], 0.0, 0.0] + ([0.0, 0.0] if potential else []) + ([p["s0"]] if follows else []))
    events = []
    samples_t, samples_y = [], []
    first = True
    last_sample = -np.inf
    accepted = evaluations = 0
    while t < T_end - 1e-12:
        stop = next(b for b in breaks if b > t + 1e-12)
        sample = t_eval is not None and first
        sol = solve_ivp(rhs, (t, stop), y, method=method, rtol=rtol, atol=atol, max_step=max_step,
                        events=gap, dense_output=sample)
        accepted += len(sol.t) - 1
        evaluations += sol.nfev
        if sample:
            end = sol.t_events[0][0] if sol.status == 1 else stop
            times = t_eval[(t_eval > last_sample) & ((t_eval < end) if sol.status == 1 else (t_eval <= end))]
            if len(times):
                samples_t.append(times)
                samples_y.append(sol.sol(times)[:4].reshape(4, -1))
                last_sample = times[-1]
        if sol.status == 1:
            tc = sol.t_events[0][0]
            yc = sol.y_events[0][0].copy()
            v1, v2 = yc[2], yc[3]
            if v1 > v2:
                events.append((tc, v1, v2))
                yc[2] = ((1 - eps) * v1 + (1 + eps) * v2) / 2
                yc[3] = ((1 + eps) * v1 + (1 - eps) * v2) / 2
                first = False
            t, y = tc, yc
        elif sol.status == 0:
            t, y = stop, sol.y[:, -1]
        else:
            raise RuntimeError(sol.message)
    # Steps attempted: an explicit RK method evaluates the right-hand side once per stage of every
    # attempted step, plus twice per restart to choose its first step (scipy's select_initial_step).
    out = dict(events=events, steps_accepted=accepted, evaluations=evaluations)
    if t_eval is not None:
        out["t"] = np.concatenate(samples_t) if samples_t else np.zeros(0)
        out["y"] = np.concatenate(samples_y, axis=1) if samples_y else np.zeros((4, 0))
    return out


def assert_events_match(events, labels, references, time_tolerance: float, speed_tolerance: float,
                        least: int) -> None:
    """floewarp's event table ``events`` against ``reference_run`` results, case by case in the
    order of ``labels``: the same number of collisions, each time within ``time_tolerance`` [s] and
    V_col within ``speed_tolerance`` (relative), and at least ``least`` collisions in all (the
    check compares something)."""
    assert sum(len(r["events"]) for r in references) >= least
    for label, reference in zip(labels, references):
        mine = events[events["case"] == label]
        assert len(mine) == len(reference["events"]), label
        if reference["events"]:
            times = np.array([e[0] for e in reference["events"]])
            v_col = np.array([0.5 * abs(e[1] - e[2]) for e in reference["events"]])
            np.testing.assert_allclose(mine["t"], times, rtol=0, atol=time_tolerance, err_msg=str(label))
            np.testing.assert_allclose(mine["v_col"], v_col, rtol=speed_tolerance, err_msg=str(label))


def reference_runs(cases: list[dict], **options) -> list[dict]:
    """``reference_run`` of each case, in order, spread over the machine's cores (the reference is
    plain Python, one core each; the cases are independent). ``options`` as for ``reference_run``."""
    workers = min(len(cases), os.cpu_count() or 1)
    if workers <= 1:
        return [reference_run(case, **options) for case in cases]
    # fork: the workers need nothing but this module, which the parent has imported already
    context = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")
    with ProcessPoolExecutor(workers, mp_context=context) as pool:
        return list(pool.map(functools.partial(reference_run, **options), cases))


def reference_run_pressed(case: dict, t_eval, rtol=1e-11, atol=1e-13, method="DOP853", max_step_periods=1 / 32):
    """Integrate one case on a flat sea (amplitude 0) in which steady forces may press the disks
    together, with a resting-contact mode; returns dict(events=[(t, v1, v2)], t=t_eval, y=(4, n)).

    Free flight is Eq. 14 for each disk. At a contact (gap X2 − X1 − D = 0 while closing) the
    restitution law of Eq. 12 applies; if afterwards the pair is still pressed together (relative
    velocity zero and the free accelerations closing, as after ε = 0), it moves as one body with
    X2 = X1 + D: (m'1 + m'2) A = F1 + F2, m' = m (1 + c_m), F_j every force of Eq. 14 on disk j at
    its own position and the common velocity. The contact force on disk 2, N = F1 − m'1 A, is
    compressive while positive; the pair separates where N falls to zero. Only collisions faster
    than ``resting_speed`` [m/s] are events. On a flat sea the edges are not pitched (Eq. 9 with
    Θ = 0), so the contact constraint is linear in the centres.
    """
    p = {**LAB, **case}
    if p["amplitude"] != 0:
        raise ValueError("the pressed-contact reference needs a flat sea (amplitude 0)")
    if p["t_m"] is None:
        p["t_m"] = 0.5 * p["t_s"]
    m, D = p["mass"], p["diameter"]
    inertia = m * (1 + p["c_m"])
    W = math.pi * D**2 / 4
    X0 = np.array([0.0, D + p["s0"]])
    sign = np.array([-1.0, 1.0])
    eps = p["restitution"]
    resting_speed = p.get("resting_speed", 1e-6)

    def forces(t, X, V):
        ramp = 1 / (1 + math.exp(-p["kappa"] * (t - p["t_m"])))
        vhat = -V
        return (p["water_density"] * p["c_d"] * W * np.abs(vhat) * vhat - p["K"] * (X - X0) - p["C"] * V
                + (sign * p["M_s"] + p["M_d"]) * ramp)

    def free(t, y):
        return np.concatenate([y[2:], forces(t, y[:2], y[2:]) / inertia])

    def stuck(t, z):  # z = (X1, V)
        X = np.array([z[0], z[0] + D])
        F = forces(t, X, np.array([z[1], z[1]]))
        return np.array([z[1], F.sum() / (2 * inertia)])

    def gap(t, y):
        return y[1] - y[0] - D

    gap.terminal, gap.direction = True, -1

    def contact_force(t, z):
        X = np.array([z[0], z[0] + D])
        F = forces(t, X, np.array([z[1], z[1]]))
        return F[0] - inertia * F.sum() / (2 * inertia)

    contact_force.terminal, contact_force.direction = True, -1

    max_step = max_step_periods / p["frequency"]
    T_end = p["duration"]
    t, y, pressed = 0.0, np.array([X0[0], X0[1], 0.0, 0.0]), False
    events, times, states = [], [], []
    while t < T_end - 1e-12:
        if pressed:
            sol = solve_ivp(stuck, (t, T_end), [y[0], y[2]], method=method, rtol=rtol, atol=atol, max_step=max_step,
                            events=contact_force, dense_output=True)
            end = sol.t_events[0][0] if sol.status == 1 else T_end
            keep = (t_eval >= t) & (t_eval < end if sol.status == 1 else t_eval <= end)
            z = sol.sol(t_eval[keep])
            times.append(t_eval[keep])
            states.append(np.stack([z[0], z[0] + D, z[1], z[1]]))
            z_end = sol.y[:, -1]
            t, y, pressed = end, np.array([z_end[0], z_end[0] + D, z_end[1], z_end[1]]), False
            continue
        sol = solve_ivp(free, (t, T_end), y, method=method, rtol=rtol, atol=atol, max_step=max_step, events=gap,
                        dense_output=True)
        end = sol.t_events[0][0] if sol.status == 1 else T_end
        keep = (t_eval >= t) & (t_eval < end if sol.status == 1 else t_eval <= end)
        times.append(t_eval[keep])
        states.append(sol.sol(t_eval[keep]))
        if sol.status != 1:
            break
        yc = sol.y_events[0][0].copy()
        v1, v2 = yc[2], yc[3]
        if 0.5 * (v1 - v2) >= resting_speed:
            events.append((end, v1, v2))
        yc[2] = ((1 - eps) * v1 + (1 + eps) * v2) / 2
        yc[3] = ((1 + eps) * v1 + (1 - eps) * v2) / 2
        accelerations = forces(end, yc[:2], yc[2:]) / inertia
        pressed = abs(yc[2] - yc[3]) <= resting_speed and accelerations[0] > accelerations[1]
        t, y = end, yc
    return dict(events=events, t=np.concatenate(times), y=np.concatenate(states, axis=1))
