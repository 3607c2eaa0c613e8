"""Independent float64 reference of a short open chain of floes, written from the equations.

Each floe obeys Eq. 5 of Yiew et al. (2017) at its own position under a regular wave with the
transient envelope of Sec. III A (Eqs. 6–7), plus the drift force M_d σ(t) of Eq. 15. Edges are
pitched to the local slope (Eqs. 9–10). Neighbours collide by restitution with unequal masses
(momentum kept, separation speed ε times the approach speed, Eq. 11). It is integrated with
scipy's solve_ivp (DOP853) and exact terminal events on every pair's gap, restarting after each
collision, as the paper's Sec. III B does for two disks. It shares no code with floewarp.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def chain_reference(positions, diameters, masses, velocities, *, frequency, amplitude, depth=0.83, phase=0.0,
                    t_s=2.0, beta=2.0, c_m=0.1, c_d=0.005, restitution=1.0, M_d=0.0, kappa=10.0, t_m=1.0,
                    water_density=1000.0, gravity=9.81, duration=10.0, rtol=1e-11, atol=1e-13):
    """Integrate an open chain (floe 0 up-wave); returns dict(events=[(t, pair, v_back, v_front)],
    x, v: the final positions [m] and velocities [m/s])."""
    x0 = np.asarray(positions, float)
    D = np.asarray(diameters, float)
    m = np.asarray(masses, float)
    n = len(x0)
    omega = 2 * math.pi * frequency
    k = brentq(lambda q: gravity * q * math.tanh(q * depth) - omega**2, 1e-9, 1e4, xtol=1e-15, rtol=1e-15)
    coth = 1 / math.tanh(k * depth)
    W = math.pi * D**2 / 4
    inertia = m * (1 + c_m)

    def envelope(t):
        if t_s <= 0 or t >= t_s:
            return amplitude
        return amplitude * (max(t, 0.0) / t_s) ** beta

    def rhs(t, y):
        x, v = y[:n], y[n:]
        theta = k * x - omega * t + phase
        a = envelope(t)
        slope = a * k * np.cos(theta)
        relative = omega * a * coth * np.sin(theta) - v
        drift = M_d / (1 + math.exp(-kappa * (t - t_m)))
        force = -m * gravity * slope + water_density * c_d * W * np.abs(relative) * relative + drift
        return np.concatenate([v, force / inertia])

    def half_chords(t, x):
        slope = envelope(t) * k * np.cos(k * x - omega * t + phase)
        return D / (2 * np.sqrt(1 + slope**2))

    def pair_event(p):
        def gap(t, y):
            half = half_chords(t, y[:n])
            return (y[p + 1] - half[p + 1]) - (y[p] + half[p])
        gap.terminal, gap.direction = True, -1
        return gap

    events_of = [pair_event(p) for p in range(n - 1)]
    t, y = 0.0, np.concatenate([x0, np.asarray(velocities, float)])
    breaks = sorted({b for b in (t_s, duration) if 0 < b <= duration})
    events = []
    while t < duration - 1e-12:
        stop = next(b for b in breaks if b > t + 1e-12)
        sol = solve_ivp(rhs, (t, stop), y, method="DOP853", rtol=rtol, atol=atol, max_step=0.02, events=events_of)
        if sol.status == 1:
            hits = [(te[0], p) for p, te in enumerate(sol.t_events) if len(te)]
            tc, p = min(hits)
            yc = sol.y_events[p][0].copy()
            vb, vf = yc[n + p], yc[n + p + 1]
            if vb > vf:
                events.append((tc, p, vb, vf))
                momentum = m[p] * vb + m[p + 1] * vf
                total = m[p] + m[p + 1]
                yc[n + p] = (momentum - m[p + 1] * restitution * (vb - vf)) / total
                yc[n + p + 1] = (momentum + m[p] * restitution * (vb - vf)) / total
            t, y = tc, yc
        elif sol.status == 0:
            t, y = stop, sol.y[:, -1]
        else:
            raise RuntimeError(sol.message)
    return dict(events=events, x=y[:n], v=y[n:])


def rk4_step(acceleration, t, x, v, dt):
    """One classical RK4 step of ẍ = acceleration(t, x, v) in plain float64: the (x, v) after dt,
    the same stages as the chains' free flight (the lone-floe references of the chain tests)."""
    a1 = acceleration(t, x, v)
    a2 = acceleration(t + dt / 2, x + dt / 2 * v, v + dt / 2 * a1)
    a3 = acceleration(t + dt / 2, x + dt / 2 * (v + dt / 2 * a1), v + dt / 2 * a2)
    a4 = acceleration(t + dt, x + dt * (v + dt / 2 * a2), v + dt * a3)
    return (x + dt / 6 * (v + 2 * (v + dt / 2 * a1) + 2 * (v + dt / 2 * a2) + (v + dt * a3)),
            v + dt / 6 * (a1 + 2 * (a2 + a3) + a4))
