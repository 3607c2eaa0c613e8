"""Explicit Runge–Kutta steppers with dense output, generated for any right-hand side.

Dormand–Prince 5(4) (the scheme of MATLAB's ode45, which the paper used, Sec. III B) with its
free 4th-order continuous extension, and the classical fixed-step RK4 with cubic Hermite dense
output. Both return the step's dense output as polynomial coefficients in θ ∈ [0, 1],
y(t + θh) = y + θ(q1 + θ(q2 + θ(q3 + θ q4))), so contact can be located inside a step.

``make_steppers(rhs, system_type, state_type)`` builds the ``@wp.func`` steppers for a
right-hand side ``rhs(system, t, y) -> dy/dt``; the two-disk kernel uses them. The floe chains
step each floe with their own RK4 (``kernels/chain.py``), which reaches the later stages' wave
phases by rotations instead of evaluating the right-hand side from scratch.
"""

import warp as wp

from .precision import real, vec4r

f64 = wp.float64

# Dormand & Prince (1980) tableau, as in Hairer, Nørsett & Wanner, Solving ODEs I, Table 5.2.
C2 = wp.constant(f64(1.0 / 5.0))
C3 = wp.constant(f64(3.0 / 10.0))
C4 = wp.constant(f64(4.0 / 5.0))
C5 = wp.constant(f64(8.0 / 9.0))
A21 = wp.constant(real(1.0 / 5.0))
A31 = wp.constant(real(3.0 / 40.0))
A32 = wp.constant(real(9.0 / 40.0))
A41 = wp.constant(real(44.0 / 45.0))
A42 = wp.constant(real(-56.0 / 15.0))
A43 = wp.constant(real(32.0 / 9.0))
A51 = wp.constant(real(19372.0 / 6561.0))
A52 = wp.constant(real(-25360.0 / 2187.0))
A53 = wp.constant(real(64448.0 / 6561.0))
A54 = wp.constant(real(-212.0 / 729.0))
A61 = wp.constant(real(9017.0 / 3168.0))
A62 = wp.constant(real(-355.0 / 33.0))
A63 = wp.constant(real(46732.0 / 5247.0))
A64 = wp.constant(real(49.0 / 176.0))
A65 = wp.constant(real(-5103.0 / 18656.0))
B1 = wp.constant(real(35.0 / 384.0))
B3 = wp.constant(real(500.0 / 1113.0))
B4 = wp.constant(real(125.0 / 192.0))
B5 = wp.constant(real(-2187.0 / 6784.0))
B6 = wp.constant(real(11.0 / 84.0))
# Error weights b − b̂ (5th minus embedded 4th order).
E1 = wp.constant(real(71.0 / 57600.0))
E3 = wp.constant(real(-71.0 / 16695.0))
E4 = wp.constant(real(71.0 / 1920.0))
E5 = wp.constant(real(-17253.0 / 339200.0))
E6 = wp.constant(real(22.0 / 525.0))
E7 = wp.constant(real(-1.0 / 40.0))

# Continuous extension of order 4 (Shampine 1986), the one ode45 and scipy's RK45 use:
# b_i(θ) = Σ_j P[i][j] θ^(j+1); row i = stage i+1, column j = power j+1. Stage 2 has zero weights.
P11 = wp.constant(real(1.0))
P12 = wp.constant(real(-8048581381.0 / 2820520608.0))
P13 = wp.constant(real(8663915743.0 / 2820520608.0))
P14 = wp.constant(real(-12715105075.0 / 11282082432.0))
P32 = wp.constant(real(131558114200.0 / 32700410799.0))
P33 = wp.constant(real(-68118460800.0 / 10900136933.0))
P34 = wp.constant(real(87487479700.0 / 32700410799.0))
P42 = wp.constant(real(-1754552775.0 / 470086768.0))
P43 = wp.constant(real(14199869525.0 / 1410260304.0))
P44 = wp.constant(real(-10690763975.0 / 1880347072.0))
P52 = wp.constant(real(127303824393.0 / 49829197408.0))
P53 = wp.constant(real(-318862633887.0 / 49829197408.0))
P54 = wp.constant(real(701980252875.0 / 199316789632.0))
P62 = wp.constant(real(-282668133.0 / 205662961.0))
P63 = wp.constant(real(2019193451.0 / 616988883.0))
P64 = wp.constant(real(-1453857185.0 / 822651844.0))
P72 = wp.constant(real(40617522.0 / 29380423.0))
P73 = wp.constant(real(-110615467.0 / 29380423.0))
P74 = wp.constant(real(69997945.0 / 29380423.0))


def make_steppers(rhs, system_type, state_type):
    """Build ``(dopri5_step, rk4_step)`` ``@wp.func``s for ``rhs(system, t, y) -> dy/dt``.

    Both take ``(system, t, y, dydt_at_t, h)`` and return
    ``(y_new, dydt_at_t_plus_h, error, q1, q2, q3, q4)``: the new state, its derivative (reused
    as the next step's first stage), the local error estimate (zero for RK4) and the dense-output
    coefficients. Units follow the state; t and h in seconds.
    """

    @wp.func
    def dopri5_step(system: system_type, t: wp.float64, y: state_type, k1: state_type, h: wp.float64):
        # The stages' times are float64 (time, in either precision); their states are ``real``.
        step = real(h)
        k2 = rhs(system, t + C2 * h, y + step * (A21 * k1))
        k3 = rhs(system, t + C3 * h, y + step * (A31 * k1 + A32 * k2))
        k4 = rhs(system, t + C4 * h, y + step * (A41 * k1 + A42 * k2 + A43 * k3))
        k5 = rhs(system, t + C5 * h, y + step * (A51 * k1 + A52 * k2 + A53 * k3 + A54 * k4))
        k6 = rhs(system, t + h, y + step * (A61 * k1 + A62 * k2 + A63 * k3 + A64 * k4 + A65 * k5))
        y_new = y + step * (B1 * k1 + B3 * k3 + B4 * k4 + B5 * k5 + B6 * k6)
        k7 = rhs(system, t + h, y_new)
        error = step * (E1 * k1 + E3 * k3 + E4 * k4 + E5 * k5 + E6 * k6 + E7 * k7)
        q1 = step * (P11 * k1)
        q2 = step * (P12 * k1 + P32 * k3 + P42 * k4 + P52 * k5 + P62 * k6 + P72 * k7)
        q3 = step * (P13 * k1 + P33 * k3 + P43 * k4 + P53 * k5 + P63 * k6 + P73 * k7)
        q4 = step * (P14 * k1 + P34 * k3 + P44 * k4 + P54 * k5 + P64 * k6 + P74 * k7)
        return y_new, k7, error, q1, q2, q3, q4

    @wp.func
    def rk4_step(system: system_type, t: wp.float64, y: state_type, k1: state_type, h: wp.float64):
        half_time = f64(0.5) * h
        half = real(half_time)
        step = real(h)
        k2 = rhs(system, t + half_time, y + half * k1)
        k3 = rhs(system, t + half_time, y + half * k2)
        k4 = rhs(system, t + h, y + step * k3)
        y_new = y + real(h / f64(6.0)) * (k1 + real(2.0) * (k2 + k3) + k4)
        dydt_new = rhs(system, t + h, y_new)
        # Cubic Hermite through (y, k1) and (y_new, dydt_new): 4th-order accurate positions.
        change = y_new - y
        q1 = step * k1
        q2 = real(3.0) * change - step * (real(2.0) * k1 + dydt_new)
        q3 = real(-2.0) * change + step * (k1 + dydt_new)
        return y_new, dydt_new, y * real(0.0), q1, q2, q3, y * real(0.0)

    return dopri5_step, rk4_step


@wp.func
def dense_state(y: vec4r, q1: vec4r, q2: vec4r, q3: vec4r, q4: vec4r, theta: real):
    """Dense output y(t + θh) of a step from its polynomial coefficients (Horner form)."""
    return y + theta * (q1 + theta * (q2 + theta * (q3 + theta * q4)))


@wp.func
def scaled_error_norm(error: vec4r, y: vec4r, y_new: vec4r, atol: real, rtol: real):
    """RMS of error_i / (atol + rtol max(|y_i|, |y_new_i|)), as in ode45 and scipy's RK45."""
    total = real(0.0)
    for i in range(4):
        scale = atol + rtol * wp.max(wp.abs(y[i]), wp.abs(y_new[i]))
        ratio = error[i] / scale
        total += ratio * ratio
    return wp.sqrt(total / real(4.0))


@wp.func
def step_size_factor(error_norm: real, accepted: bool):
    """Step-size multiplier 0.9 err^(−1/5), clamped to [0.2, 10] (no growth right after a rejection),
    float64 (it scales the step, a time).

    The power is taken in float32, in either working precision: a float64 ``pow`` was the kernel's
    costliest library call on a CPU (about 9 % of the lean kernel's time in a ``perf`` profile of
    the paper's cases, against about 4 % for float32's), and on a GPU it is a long double-precision
    routine. The factor is a heuristic (its 0.9 is a safety margin); its float32 rounding, 6e-8,
    moves the steps by that fraction, and the results by that fraction of their local errors
    (2e-10 relative in the paper's event velocities, docs/speed.md). Out of float32's range the
    clamp still holds: an underflowed norm gives the largest factor, an overflowed one the smallest."""
    largest = f64(10.0)
    if not accepted:
        largest = f64(1.0)
    if error_norm <= real(0.0):
        return largest
    return wp.clamp(f64(0.9) * f64(wp.pow(wp.float32(error_norm), wp.float32(-0.2))), f64(0.2), largest)
