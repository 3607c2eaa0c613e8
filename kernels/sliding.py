"""Surge of one floating disk: slope sliding (Eqs. 5, 14 and 15) or linear potential flow.

Slope forcing (the paper's model, the default):
m(1+c_m) Ẍ = −m g ∂η/∂x + ρ c_d W |V̂| V̂ − K (X − X(0)) − C V + F_s + F_d,
with V̂ = V_w − V (Eq. 7), W = πR², and the sigmoid scattering and drift forces of Eq. 15.
The extended forces vanish when M_s = M_d = 0, which is the paper's basic model (Eq. 5).

Potential forcing (``floewarp.hydrodynamics``): the wave force is the potential-flow excitation of
the case's frequency, with the pitch coupling folded in, and the radiation damping,
(m + A₁₁) Ẍ = â [F_s sin θ + F_c cos θ] − B₁₁ (V − V̄) + ρ c_d W |V̂| V̂ − K X̃ − C V + F_s + F_d,
θ = kX − ωt + φ₀; A₁₁ enters as c_m = A₁₁/m, and V̄ is the disk's running mean velocity over a few
wave periods, dV̄/dt = (V − V̄)/τ (a drifting body does not radiate). Every coefficient is a
constant of the case, packed with it: no table lookup in the kernel.

Pair forcing (``floewarp.pair_hydrodynamics``): the potential forcing with each disk's own
excitation (the up-wave disk shelters the other) and the pair's coupled radiation, the 2 × 2
surge added mass and damping with their cross-disk terms,
(M + A) Ẍ = F, F_j = â [F_s,j sin θ_j + F_c,j cos θ_j] − Σ_k B_jk (V_k − V̄_k) + (drag, mooring) + D_j σ(t),
solved per stage as Ẍ = G F / (m + A₁₁) with G = (m + A₁₁)(M + A)⁻¹ packed per case; each disk's
mean drift D_j enters through M_d ± M_s (Eq. 15's form, taken from the table, not given).
"""

import warp as wp

from .waves import sin_cos, surface_particle_velocity, surface_slope, wave_envelope, wave_phase

from .precision import real

f64 = wp.float64


@wp.struct
class DiskForcing:
    """Per-case constants of Eq. 14 for one experiment (all float64, SI).

    wavenumber [1/m], omega [rad/s], amplitude a_m [m], phase φ₀ [rad], t_s [s], beta [-],
    coth_kh [-], mass m [kg], added-mass coefficient c_m [-], drag coefficient c_d [-], wetted_area
    W = πR² [m²], water_density ρ [kg/m³], gravity g [m/s²], mooring stiffness K [N/m] and damping
    C [N s/m], scattering force M_s [N], drift force M_d [N], sigmoid rate κ [1/s] and midpoint t_m [s]
    (Eqs. 14-15). Each of those has the name of its column in the cases table, from the table to
    the kernel (CASE_COLUMNS). The potential forcing's: forcing_model (FORCING_SLOPE or
    FORCING_POTENTIAL), surge_damping B₁₁ [N s/m], the excitation's coefficients of â sin θ and
    â cos θ, excitation_sin and excitation_cos [N/m], and radiation_memory τ [s], the time over
    which a disk's mean velocity is taken (zero under the slope forcing). The pair forcing's
    (FORCING_PAIR; zero otherwise): disk 2's excitation, excitation_sin_2 and excitation_cos_2
    [N/m] (disk 1's is excitation_sin/cos), surge_damping_2 B₂₂ and surge_damping_cross B₁₂ = B₂₁
    [N s/m] (disk 1's is surge_damping), and the coupling G [-] of the surge accelerations,
    surge_coupling_11, _12, _22 (G = (m + A₁₁)(M + A)⁻¹, symmetric; the identity for a lone disk).
    """

    wavenumber: wp.float64
    omega: wp.float64
    amplitude: real
    phase: wp.float64
    t_s: wp.float64
    beta: wp.float64
    coth_kh: real
    mass: real
    c_m: real
    c_d: real
    wetted_area: real
    water_density: real
    gravity: real
    K: real
    C: real
    M_s: real
    M_d: real
    kappa: wp.float64
    t_m: wp.float64
    forcing_model: real
    surge_damping: real
    excitation_sin: real
    excitation_cos: real
    radiation_memory: wp.float64
    excitation_sin_2: real
    excitation_cos_2: real
    surge_damping_2: real
    surge_damping_cross: real
    surge_coupling_11: real
    surge_coupling_12: real
    surge_coupling_22: real


# The forcing models of a case (a float field, as every packed field is float64).
FORCING_SLOPE = wp.constant(real(0.0))
FORCING_POTENTIAL = wp.constant(real(1.0))
FORCING_PAIR = wp.constant(real(2.0))


@wp.func
def sigmoid_ramp(t: wp.float64, rate: wp.float64, midpoint: wp.float64):
    """σ(t) = 1 / (1 + exp(−κ (t − t_m))) [-] of Eq. 15 (a function of time: float64, returned as ``real``)."""
    exponent = rate * (t - midpoint)
    # Past κ (t − t_m) = 40, exp(−40) = 4e-18 is below half an ulp of 1, so σ is 1.0 to the last bit
    # without the exp: most of a record, where the pair forcing's drifts take this ramp at every
    # stage of both disks. A NaN still gives NaN.
    ramp = f64(1.0)
    if not (exponent >= f64(40.0)):
        ramp = f64(1.0) / (f64(1.0) + wp.exp(-exponent))
    return real(ramp)


@wp.func
def sliding_force(
    mass: real,
    gravity: real,
    slope: real,
    water_density: real,
    drag: real,
    wetted_area: real,
    water_velocity: real,
    velocity: real,
    displacement: real,
    mooring_stiffness: real,
    mooring_damping: real,
):
    """Right-hand side of Eq. 5 [N]: −m g ∂η/∂x + ρ c_d W |V̂| V̂ − K X̃ − C V, with V̂ = V_w − V.

    slope ∂η/∂x [-] and water_velocity V_w [m/s] at the floe; displacement X̃ = X − X(0) [m].
    Shared by the two-disk kernel and the floe chains.
    """
    relative_velocity = water_velocity - velocity
    force = -mass * gravity * slope
    force += water_density * drag * wetted_area * wp.abs(relative_velocity) * relative_velocity
    force -= mooring_stiffness * displacement + mooring_damping * velocity
    return force


@wp.func
def potential_wave_force(envelope: real, sin_phase: real, cos_phase: real,
                         excitation_sin: real, excitation_cos: real, radiation_force: real):
    """Linear potential-flow wave force on a disk [N]: the excitation â (F_s sin θ + F_c cos θ),
    with F_s, F_c [N/m] the real and imaginary parts of the complex excitation per unit amplitude
    (``floewarp.hydrodynamics.excitation_sin_cos``), less the radiation damping force [N],
    B₁₁ (V − V̄) for a lone disk (``radiation_damping_force``)."""
    return envelope * (excitation_sin * sin_phase + excitation_cos * cos_phase) - radiation_force


@wp.func
def radiation_damping_force(damping: real, velocity: real, mean_velocity: real):
    """B (V − V̄) [N]: a body radiates waves at the wave frequency, not while it drifts
    (B(ω→0) = 0), so the damping B [N s/m] acts on the velocity V less its running mean V̄ over a
    few periods [m/s]."""
    return damping * (velocity - mean_velocity)


#: A pair case's row of the pair table: its gap nodes log(s/D) [-], then per node these
#: coefficients of DiskForcing, in this order (``pair_forcing_at``).
PAIR_SLOTS_NAMES = ("excitation_sin", "excitation_cos", "excitation_sin_2", "excitation_cos_2", "surge_damping",
                    "surge_damping_2", "surge_damping_cross", "surge_coupling_11", "surge_coupling_12",
                    "surge_coupling_22", "M_s", "M_d")
PAIR_SLOTS = wp.constant(12)


@wp.func
def gap_node_below(table: wp.array2d(dtype=real), row: int, node_count: int, log_gap: real):
    """The lower node of the bracket of log_gap among the first node_count values of a row of a
    pair table (its gap nodes log s/D, increasing): the last node in [1, node_count − 2] at or below
    log_gap, else node 0 (a NaN compares false, so it takes node 0). By bisection: a table of up to
    a hundred nodes, where a scan of every node read them all at every step (``gap_bracket``)."""
    lower = int(0)
    upper = node_count - 2
    while lower < upper:
        middle = (lower + upper + 1) // 2
        if log_gap >= table[row, middle]:
            lower = middle
        else:
            upper = middle - 1
    return lower


@wp.func
def gap_bracket(table: wp.array2d(dtype=real), row: int, node_count: int, log_gap: real):
    """(lower node, weight [-] of the node above it) of log_gap among the gap nodes of a row of a
    pair table (``gap_node_below``): linear in log s/D between the two nodes, the weight clamped to
    [0, 1] beyond them (held at the first or last node: the contact clamp). Shared by the two-disk
    pair forcing and the chains' (``kernels.chain_pair``)."""
    lower = gap_node_below(table, row, node_count, log_gap)
    low = table[row, lower]
    weight = wp.min(wp.max((log_gap - low) / (table[row, lower + 1] - low), real(0.0)), real(1.0))
    return lower, weight


@wp.func
def pair_forcing_at(forcing: DiskForcing, table: wp.array2d(dtype=real), row: int, node_count: int,
                    log_gap: real):
    """``forcing`` with the pair forcing's coefficients at the gap s/D = exp(log_gap) [-]: linear in
    log s/D between the two nodes of the case's row of the pair table that bracket it
    (``gap_bracket``; row layout: node_count node positions log s/D, then node_count blocks of
    PAIR_SLOTS coefficients in the order of PAIR_SLOTS_NAMES), held at the first or last node
    beyond them (the contact clamp)."""
    lower, weight = gap_bracket(table, row, node_count, log_gap)
    first = node_count + lower * PAIR_SLOTS
    second = first + PAIR_SLOTS
    out = forcing
    out.excitation_sin = table[row, first] + weight * (table[row, second] - table[row, first])
    out.excitation_cos = table[row, first + 1] + weight * (table[row, second + 1] - table[row, first + 1])
    out.excitation_sin_2 = table[row, first + 2] + weight * (table[row, second + 2] - table[row, first + 2])
    out.excitation_cos_2 = table[row, first + 3] + weight * (table[row, second + 3] - table[row, first + 3])
    out.surge_damping = table[row, first + 4] + weight * (table[row, second + 4] - table[row, first + 4])
    out.surge_damping_2 = table[row, first + 5] + weight * (table[row, second + 5] - table[row, first + 5])
    out.surge_damping_cross = table[row, first + 6] + weight * (table[row, second + 6] - table[row, first + 6])
    out.surge_coupling_11 = table[row, first + 7] + weight * (table[row, second + 7] - table[row, first + 7])
    out.surge_coupling_12 = table[row, first + 8] + weight * (table[row, second + 8] - table[row, first + 8])
    out.surge_coupling_22 = table[row, first + 9] + weight * (table[row, second + 9] - table[row, first + 9])
    out.M_s = table[row, first + 10] + weight * (table[row, second + 10] - table[row, first + 10])
    out.M_d = table[row, first + 11] + weight * (table[row, second + 11] - table[row, first + 11])
    return out


@wp.func
def pair_coupling(forcing: DiskForcing, acceleration_1: real, acceleration_2: real):
    """The pair's surge accelerations (Ẍ1, Ẍ2) [m/s²] from each disk's force over m + A₁₁
    (``disk_acceleration`` under the pair forcing): G (F1, F2) / (m + A₁₁), the cross added mass
    A₁₂ coupling the two (G = (m + A₁₁)(M + A)⁻¹)."""
    return (forcing.surge_coupling_11 * acceleration_1 + forcing.surge_coupling_12 * acceleration_2,
            forcing.surge_coupling_12 * acceleration_1 + forcing.surge_coupling_22 * acceleration_2)


@wp.func
def mean_velocity_weight(step: wp.float64, memory: wp.float64):
    """Weight 1 − exp(−h/τ) [-] of a step of h [s] in a running mean over τ [s] (an exponential
    low-pass, V̄ += w (V − V̄), exact for a velocity constant over the step)."""
    return real(f64(1.0) - wp.exp(-step / memory))


@wp.func
def disk_acceleration(
    forcing: DiskForcing,
    t: wp.float64,
    position: real,
    velocity: real,
    rest_position: real,
    scattering_sign: real,
    excitation_sin: real,
    excitation_cos: real,
    radiation_force: real,
    wave_factor: real,
):
    """Acceleration Ẍ_j [m/s²] of disk j from Eq. 14 (Eq. 5 when M_s = M_d = 0).

    ``scattering_sign`` is (−1)^j: −1 for disk 1 (wave side), +1 for disk 2 (beach side), so the
    scattering force pushes the disks apart while the drift force pushes both down-wave.
    ``excitation_sin``, ``excitation_cos`` [N/m]: the disk's potential-flow excitation per unit
    amplitude, and ``radiation_force`` [N] its radiation damping force, Σ_k B_jk (V_k − V̄_k)
    (unused under the slope forcing). ``wave_factor`` [-] scales the wave's surge force (the slope
    term, or the potential excitation): 1 but while the option ``overwash_damping`` finds water
    over the disk (``kernels.rafting``). Under the pair forcing the result is the disk's force over
    m + A₁₁, which ``pair_coupling`` turns into the pair's accelerations.
    """
    envelope = wave_envelope(t, forcing.amplitude, forcing.t_s, forcing.beta)
    theta = wave_phase(position, t, forcing.wavenumber, forcing.omega, forcing.phase)
    # The slope needs cos θ and the water velocity sin θ of the same phase: one reduction and two
    # polynomials (sin_cos) cost less than two libm calls, at every one of the seven stages of a
    # step, for both disks.
    sin_theta, cos_theta = sin_cos(theta)
    slope = surface_slope(envelope, forcing.wavenumber, cos_theta) * wave_factor
    if forcing.forcing_model != FORCING_SLOPE:
        # No slope: the excitation and the radiation damping take the place of −m g ∂η/∂x.
        slope = real(0.0)
    force = sliding_force(
        forcing.mass,
        forcing.gravity,
        slope,
        forcing.water_density,
        forcing.c_d,
        forcing.wetted_area,
        surface_particle_velocity(envelope, forcing.omega, forcing.coth_kh, sin_theta),
        velocity,
        position - rest_position,
        forcing.K,
        forcing.C,
    )
    if forcing.forcing_model != FORCING_SLOPE:
        force += potential_wave_force(envelope * wave_factor, sin_theta, cos_theta, excitation_sin, excitation_cos,
                                      radiation_force)
    # Most cases have no Eq. 15 forces; the exp of the ramp is then skipped (adding 0 changes nothing).
    if forcing.M_s != real(0.0) or forcing.M_d != real(0.0):
        ramp = sigmoid_ramp(t, forcing.kappa, forcing.t_m)
        force += (scattering_sign * forcing.M_s + forcing.M_d) * ramp
    return force / (forcing.mass * (real(1.0) + forcing.c_m))
