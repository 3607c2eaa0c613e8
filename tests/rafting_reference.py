"""Independent float64 reference of a rafted pair of disks, written from docs/rafting.md's equations.

Two disks of the slope model (Yiew et al. 2017, Eq. 14: slope force, drag, mooring, Eq. 15's
scattering force) start rafted, disk 1 over disk 2, with overlap L = (D/2)(cos Θ1 + cos Θ2) −
(X2 − X1) (the pitch-corrected edges of Eqs. 9–10, cos Θ = 1 / sqrt(1 + (∂η/∂x)²)). While L > 0
the disks feel Coulomb friction with the rider's weight on the overlap, N = m g min(L/D, 1):
sliding, F1 = −μ N sign(V1 − V2); inside the stick band |V1 − V2| < 1e-3 m/s (Karnopp 1985),
the force that equalises the accelerations, m_e (a2 − a1)/2 for equal inertias m_e = m(1 + c_m),
clamped to ±μ N; F2 = −F1. Where L returns to zero the pair parts: the run goes on as two free
disks (no friction) until they touch again (L back above zero) or the record ends. scipy's
solve_ivp (DOP853) with terminal events on L; shares no code with floewarp.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

STICK_SPEED = 1.0e-3


def rafted_pair(case: dict, t_eval, rtol=1e-10, atol=1e-12, max_step=2e-3):
    """Integrate a rafted pair until its overlap returns to zero, then the parted disks until they
    touch again, or until the record ends.

    ``case``: frequency [Hz], amplitude [m], t_s [s], beta, depth [m], diameter [m], mass [kg],
    c_m, c_d, K [N/m], C [N s/m], M_s [N], kappa [1/s], t_m [s], s0 (< 0) [m], raft_friction,
    duration [s], water_density, gravity. Returns dict(t=t_eval up to the end, y=(X1, X2, V1, V2)
    at those times, raft_end=time [s] the overlap returned to zero or None, contact=time [s] the
    parted disks touched again or None, work=friction work [J]).
    """
    p = case
    g, h, D, m = p["gravity"], p["depth"], p["diameter"], p["mass"]
    omega = 2 * math.pi * p["frequency"]
    k = brentq(lambda kk: g * kk * math.tanh(kk * h) - omega**2, 1e-9, 1e4, xtol=1e-15, rtol=1e-15)
    coth = 1 / math.tanh(k * h)
    W = math.pi * D**2 / 4
    inertia = m * (1 + p["c_m"])
    rest = np.array([0.0, D + p["s0"]])

    def envelope(t):
        if p["t_s"] <= 0 or t >= p["t_s"]:
            return p["amplitude"]
        return p["amplitude"] * (max(t, 0.0) / p["t_s"]) ** p["beta"]

    def slope(t, x):
        return envelope(t) * k * math.cos(k * x - omega * t)

    def overlap(t, y):
        c1 = 1 / math.sqrt(1 + slope(t, y[0]) ** 2)
        c2 = 1 / math.sqrt(1 + slope(t, y[1]) ** 2)
        return 0.5 * D * (c1 + c2) - (y[1] - y[0])

    def free_force(t, x, v, rest_x, sign):
        a = envelope(t)
        theta = k * x - omega * t
        water = omega * a * math.sin(theta) * coth
        ramp = 1 / (1 + math.exp(-p["kappa"] * (t - p["t_m"])))
        return (-m * g * a * k * math.cos(theta) + p["water_density"] * p["c_d"] * W * abs(water - v) * (water - v)
                - p["K"] * (x - rest_x) - p["C"] * v + sign * p["M_s"] * ramp)

    def friction(t, y, f1, f2):
        normal = m * g * min(max(overlap(t, y) / D, 0.0), 1.0)
        limit = p["raft_friction"] * normal
        slip = y[2] - y[3]
        if abs(slip) >= STICK_SPEED:
            return -limit if slip > 0 else limit
        return min(max(0.5 * (f2 - f1), -limit), limit)

    def rhs(t, y, rafted=True):
        f1 = free_force(t, y[0], y[2], rest[0], -1.0)
        f2 = free_force(t, y[1], y[3], rest[1], 1.0)
        force = friction(t, y, f1, f2) if rafted else 0.0
        return [y[2], y[3], (f1 + force) / inertia, (f2 - force) / inertia, -force * (y[2] - y[3])]

    def parted(t, y):
        return overlap(t, y)

    parted.terminal = True
    parted.direction = -1

    def touched(t, y):
        return overlap(t, y)

    touched.terminal = True
    touched.direction = 1
    t_eval = np.asarray(t_eval, dtype=float)
    options = dict(method="DOP853", rtol=rtol, atol=atol, max_step=max_step, dense_output=True)
    rafted = solve_ivp(rhs, (0.0, p["duration"]), [rest[0], rest[1], 0.0, 0.0, 0.0], events=parted, **options)
    end = float(rafted.t_events[0][0]) if len(rafted.t_events[0]) else None
    pieces = [(rafted.sol, end if end is not None else p["duration"])]
    contact = None
    if end is not None:
        free = solve_ivp(lambda t, y: rhs(t, y, rafted=False), (end, p["duration"]), rafted.y[:, -1], events=touched,
                         **options)
        contact = float(free.t_events[0][0]) if len(free.t_events[0]) else None
        pieces.append((free.sol, contact if contact is not None else p["duration"]))
    kept = t_eval[t_eval <= pieces[-1][1]]
    y = np.where((kept <= pieces[0][1])[:, None], pieces[0][0](np.minimum(kept, pieces[0][1]))[:4].T,
                 pieces[-1][0](np.clip(kept, pieces[-1][0].t_min, pieces[-1][1]))[:4].T)
    return {"t": kept, "y": y, "raft_end": end, "contact": contact, "work": float(rafted.y[4, -1])}
