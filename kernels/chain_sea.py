"""The sea a chain's floes feel (``kernels.chain``): the components' amplitude at a floe (attenuated,
or from a coupled-attenuation profile), the slope, water velocity and surface there, the floe's
acceleration under Eq. 5 (+ Eq. 15's drift) or the potential forcing, the in-step angle rotations
of a regular sea, and a spectral sea's moments about a floe (the shifted stages of its RK4)."""

import warp as wp

from .build_options import MODULE_OPTIONS
from .chain_state import ChainSea, FORCING_SLOPE, FloeForcing, Floes, NeighbourBrackets, QUARTER_PI
from .sliding import sigmoid_ramp, sliding_force
from .waves import C10, C12, C14, C2, C4, C6, C8, S11, S13, S3, S5, S7, S9, sin_cos, wave_envelope

f64 = wp.float64

wp.set_module_options(MODULE_OPTIONS)


@wp.func
def envelope_decay(t_s: wp.float64, beta: wp.float64, attenuation: wp.float64, origin: wp.float64, x: wp.float64,
                   t: wp.float64):
    """Transient envelope (t_s [s], β) × exponential attenuation [1/m] from origin [m], at x, t [-]."""
    scale = wave_envelope(t, f64(1.0), t_s, beta)
    if attenuation > f64(0.0):
        scale = scale * wp.exp(-attenuation * (x - origin))
    return scale


@wp.func
def sea_scale(forcing: FloeForcing, x: wp.float64, t: wp.float64):
    """Factor [-] on every component's amplitude at x, t: transient envelope × attenuation."""
    return envelope_decay(forcing.t_s, forcing.beta, forcing.attenuation, forcing.origin, x, t)


@wp.func
def component_amplitude(sea: ChainSea, chain: int, m: int, x: wp.float64):
    """Amplitude [m] of sea component m at x: its profile there (coupled attenuation) or a_m."""
    nodes = sea.profile_nodes[chain]
    if nodes < 2:
        return sea.amplitude[m]
    position = wp.clamp((x - sea.profile_start[chain]) / sea.profile_step[chain], f64(0.0), f64(nodes - 1))
    i = wp.min(int(wp.floor(position)), nodes - 2)
    w = position - f64(i)
    return sea.profile[m, i] * (f64(1.0) - w) + sea.profile[m, i + 1] * w


@wp.func
def sea_at(sea: ChainSea, forcing: FloeForcing, chain: int, x: wp.float64, t: wp.float64):
    """(surface slope ∂η/∂x [-], surface particle velocity V_w [m/s]) of the chain's sea at x, t:
    the sum over its components of Eqs. 6–7b, with envelope and attenuation."""
    scale = sea_scale(forcing, x, t)
    slope = f64(0.0)
    water_velocity = f64(0.0)
    start = sea.component_offset[chain]
    for m in range(start, start + sea.component_count[chain]):
        amplitude = scale * component_amplitude(sea, chain, m, x)
        sin_theta, cos_theta = sin_cos(sea.wavenumber[m] * x - sea.omega[m] * t + sea.phase[m])
        slope += amplitude * sea.wavenumber[m] * cos_theta
        water_velocity += sea.omega[m] * amplitude * sin_theta * sea.coth_kh[m]
    return slope, water_velocity


@wp.func
def acceleration_in_sea(forcing: FloeForcing, t: wp.float64, x: wp.float64, v: wp.float64,
                        slope: wp.float64, water_velocity: wp.float64):
    """Ẍ [m/s²] of a floe at x [m], v [m/s]: Eq. 5 from the sea's slope and surface velocity there,
    plus the drift force M_d σ(t) of Eq. 15."""
    force = sliding_force(forcing.mass, forcing.gravity, slope, forcing.water_density, forcing.c_d,
                          forcing.wetted_area, water_velocity, v, x - forcing.rest_position,
                          forcing.K, forcing.C)
    if forcing.M_d != f64(0.0):
        force += forcing.M_d * sigmoid_ramp(t, forcing.kappa, forcing.t_m)
    return force * forcing.inverse_inertia


@wp.func
def floe_acceleration(sea: ChainSea, forcing: FloeForcing, chain: int, t: wp.float64, x: wp.float64, v: wp.float64):
    """Ẍ [m/s²] of a floe under the chain's whole sea (every component) at x, t."""
    slope, water_velocity = sea_at(sea, forcing, chain, x, t)
    return acceleration_in_sea(forcing, t, x, v, slope, water_velocity)


@wp.func
def sincos_small(delta: wp.float64):
    """(sin δ, cos δ) for |δ| ≲ 0.4 by Taylor series to δ¹⁴ (truncation below 1e-17 there); below
    |δ| = 5e-4 (the usual in-step phase corrections) three terms reach the same accuracy."""
    d2 = delta * delta
    if wp.abs(delta) < f64(5.0e-4):
        return delta + delta * d2 * S3, f64(1.0) + d2 * (C2 + d2 * C4)
    s = delta + delta * d2 * (S3 + d2 * (S5 + d2 * (S7 + d2 * (S9 + d2 * (S11 + d2 * S13)))))
    c = f64(1.0) + d2 * (C2 + d2 * (C4 + d2 * (C6 + d2 * (C8 + d2 * (C10 + d2 * (C12 + d2 * C14))))))
    return s, c


@wp.func
def add_angle(sin_phase: wp.float64, cos_phase: wp.float64, sin_delta: wp.float64, cos_delta: wp.float64):
    """(sin, cos) of a phase advanced by an angle δ whose sin and cos are given (angle addition)."""
    return sin_phase * cos_delta + cos_phase * sin_delta, cos_phase * cos_delta - sin_phase * sin_delta


@wp.func
def rotate(sin_phase: wp.float64, cos_phase: wp.float64, delta: wp.float64):
    """(sin, cos) of the phase advanced by a small δ [rad]."""
    s, c = sincos_small(delta)
    return add_angle(sin_phase, cos_phase, s, c)


@wp.func
def running_mean_velocity(forcing: FloeForcing, t: wp.float64, v: wp.float64):
    """V̄ [m/s] at t inside a step: the mean at the step's start, moved by (t − t₀)(V − V̄)/τ."""
    lag = (t - forcing.mean_time) / forcing.radiation_memory
    return forcing.mean_velocity + lag * (v - forcing.mean_velocity)


@wp.func
def potential_acceleration(forcing: FloeForcing, t: wp.float64, x: wp.float64, v: wp.float64,
                           excitation: wp.float64, water_velocity: wp.float64):
    """Ẍ [m/s²] of a floe under the potential forcing: (m + A₁₁) Ẍ = excitation − B₁₁ (V − V̄) + drag
    + mooring + drift (Eq. 15; under the pair forcing the floe's own, ``chain_pair``), with A₁₁ in
    inverse_inertia and V̄ the floe's running mean velocity, which follows dV̄/dt = (V − V̄)/τ from
    the step's start."""
    force = sliding_force(forcing.mass, forcing.gravity, f64(0.0), forcing.water_density, forcing.c_d,
                          forcing.wetted_area, water_velocity, v, x - forcing.rest_position, forcing.K, forcing.C)
    force += excitation - forcing.radiation_damping * (v - running_mean_velocity(forcing, t, v))
    if forcing.M_d != f64(0.0):
        force += forcing.M_d * sigmoid_ramp(t, forcing.kappa, forcing.t_m)
    if forcing.pair_drift != f64(0.0):
        force += forcing.pair_drift
    return force * forcing.inverse_inertia


@wp.func
def regular_acceleration(forcing: FloeForcing, amplitude: wp.float64, wavenumber: wp.float64, omega: wp.float64,
                         coth_kh: wp.float64, t: wp.float64, x: wp.float64, v: wp.float64, sin_phase: wp.float64,
                         cos_phase: wp.float64):
    """Ẍ [m/s²] of a floe under one regular component (a_m [m], k [1/m], ω [rad/s], coth kh) whose
    phase sin/cos at (x, t) are given: ``floe_acceleration`` without the trigonometry."""
    scaled = sea_scale(forcing, x, t) * amplitude
    if forcing.forcing_model != FORCING_SLOPE:
        return potential_acceleration(forcing, t, x, v,
                                      scaled * (forcing.excitation_sin * sin_phase + forcing.excitation_cos * cos_phase),
                                      omega * scaled * sin_phase * coth_kh)
    return acceleration_in_sea(forcing, t, x, v, scaled * wavenumber * cos_phase, omega * scaled * sin_phase * coth_kh)


#: Values per gap node of a component's row of a chain's pair table: the back disk's excitation
#: ratio (real, imaginary), the front disk's (real, imaginary), the back disk's and the front disk's
#: drift change [N/m², per a²] (``floewarp.chains.pair_coefficients``).
PAIR_INTERACTION_SLOTS = wp.constant(6)


@wp.func
def complex_product(a_re: wp.float64, a_im: wp.float64, b_re: wp.float64, b_im: wp.float64):
    """(real, imaginary) of (a_re + i a_im)(b_re + i b_im)."""
    return a_re * b_re - a_im * b_im, a_re * b_im + a_im * b_re


@wp.func
def interaction_slot(sea: ChainSea, component: int, nodes: int, lower: int, weight: wp.float64, slot: int):
    """Value ``slot`` (PAIR_INTERACTION_SLOTS) of component ``component``'s row of the pair table
    between gap node ``lower`` and the next, at ``weight`` [-] of the way (linear in log s/D)."""
    first = nodes + lower * PAIR_INTERACTION_SLOTS + slot
    low = sea.pair_table[component, first]
    return low + weight * (sea.pair_table[component, first + PAIR_INTERACTION_SLOTS] - low)


@wp.func
def with_neighbour(sea: ChainSea, component: int, nodes: int, lower: int, weight: wp.float64, ratio_slot: int,
                   drift_slot: int, ratio_re: wp.float64, ratio_im: wp.float64, drift: wp.float64):
    """(ratio re, ratio im, drift) times one neighbour's excitation ratio (slots ratio_slot and
    ratio_slot + 1 of component ``component``'s row, at the bracket lower, weight) and plus its drift
    change (slot drift_slot): the back disk's slots of a pair for the floe up-wave in it, the front
    disk's for the floe down-wave."""
    ratio_re, ratio_im = complex_product(ratio_re, ratio_im,
                                         interaction_slot(sea, component, nodes, lower, weight, ratio_slot),
                                         interaction_slot(sea, component, nodes, lower, weight, ratio_slot + 1))
    return ratio_re, ratio_im, drift + interaction_slot(sea, component, nodes, lower, weight, drift_slot)


@wp.func
def component_interaction(sea: ChainSea, chain: int, component: int, brackets: NeighbourBrackets,
                          drift: wp.float64):
    """(ratio re, ratio im [-], drift [N/m²]) of a floe among its neighbours at sea component
    ``component`` (``kernels.chain_pair``): the ratio (pair / lone) of its folded surge excitation,
    the front disk's of its up-wave pair times the back disk's of its down-wave pair, and
    ``drift`` (the lone floe's coefficient) plus the two pairs' changes of it, each at that pair's
    bracket (``brackets``). No neighbour: (1, 0, drift)."""
    nodes = sea.pair_nodes[chain]
    ratio_re = f64(1.0)
    ratio_im = f64(0.0)
    if brackets.up != 0:
        # The floe is the front (down-wave) disk of its up-wave pair: slots 2, 3 and 5.
        ratio_re, ratio_im, drift = with_neighbour(sea, component, nodes, brackets.up_lower, brackets.up_weight, 2, 5,
                                                   ratio_re, ratio_im, drift)
    if brackets.down != 0:
        # The floe is the back (up-wave) disk of its down-wave pair: slots 0, 1 and 4.
        ratio_re, ratio_im, drift = with_neighbour(sea, component, nodes, brackets.down_lower, brackets.down_weight, 0,
                                                   4, ratio_re, ratio_im, drift)
    return ratio_re, ratio_im, drift


def _potential_sums(pair: bool):
    """``(sea_at, stage)``, the potential forcing's direct sums over a chain's sea components, built
    without (``pair`` False) or with (True) each component's interaction among a floe's neighbours:
    two builds, so that the potential forcing's spectral kernel does not hold what the pair's needs
    (on a GPU its stack grew from 32 to 240 B with both in one)."""

    @wp.func
    def sea_at(sea: ChainSea, forcing: FloeForcing, chain: int, x: wp.float64, t: wp.float64,
               brackets: NeighbourBrackets):
        """(excitation [N], surface slope ∂η/∂x [-], water velocity V_w [m/s]) of the chain's sea at
        x, t under the potential forcing: Σ_m a_m (F_s,m sin θ_m + F_c,m cos θ_m) with each
        component's own coefficients, and the slope and V_w of Eqs. 6–7b (the pitched edges and the
        drag), envelope and attenuation included. In the pair forcing's build each component's
        coefficients are the floe's own among the neighbours of ``brackets`` at that component's kD
        (``component_interaction``; unused in the other build)."""
        scale = sea_scale(forcing, x, t)
        excitation = f64(0.0)
        slope = f64(0.0)
        water_velocity = f64(0.0)
        start = sea.component_offset[chain]
        for m in range(start, start + sea.component_count[chain]):
            amplitude = scale * component_amplitude(sea, chain, m, x)
            sin_theta, cos_theta = sin_cos(sea.wavenumber[m] * x - sea.omega[m] * t + sea.phase[m])
            excitation_sin = sea.excitation_sin[m]
            excitation_cos = sea.excitation_cos[m]
            if wp.static(pair):
                ratio_re, ratio_im, _drift = component_interaction(sea, chain, m, brackets, f64(0.0))
                excitation_sin, excitation_cos = complex_product(excitation_sin, excitation_cos, ratio_re, ratio_im)
            excitation += amplitude * (excitation_sin * sin_theta + excitation_cos * cos_theta)
            slope += amplitude * sea.wavenumber[m] * cos_theta
            water_velocity += sea.omega[m] * amplitude * sin_theta * sea.coth_kh[m]
        return excitation, slope, water_velocity

    @wp.func
    def stage(sea: ChainSea, forcing: FloeForcing, chain: int, t: wp.float64, x: wp.float64, v: wp.float64,
              brackets: NeighbourBrackets):
        """Ẍ [m/s²] of a floe under the potential forcing at one RK4 stage (t, x, v): a direct sum."""
        excitation, _slope, water_velocity = sea_at(sea, forcing, chain, x, t, brackets)
        return potential_acceleration(forcing, t, x, v, excitation, water_velocity)

    return sea_at, stage


#: The potential forcing's sums (``brackets`` unused), and the pair forcing's in a sea of many components.
potential_sea_at, potential_stage = _potential_sums(pair=False)
pair_sea_at, pair_stage = _potential_sums(pair=True)


# Largest in-step phase shift k_m E [rad] for which the moment series (through E³) of SeaMoments
# is used: its first neglected term is (k E)⁴ / 24 < 5e-18 of the sum's scale.
MOMENT_SHIFT_LIMIT = wp.constant(f64(1.0e-4))


@wp.struct
class SeaMoments:
    """One pass over a many-component sea for one floe and step (before envelope × attenuation).

    slope_start, water_start: Σ a_m k_m cos θ_m and Σ w_m sin θ_m at the start, θ_m = k_m x − ω_m t + φ_m,
    w_m = ω_m a_m coth(k_m h) (Eqs. 6–7b). mid_* about θ_m + δ_m, δ_m = ½dt (k_m v − ω_m) (the
    phase of RK4 stage 2), end_* about θ_m + 2δ_m (stage 4 and the step's end, less their shift):
    slope moments [Σ a k cos, Σ a k² sin, Σ a k³ cos, Σ a k⁴ sin], water moments [Σ w sin,
    Σ w k cos, Σ w k² sin, Σ w k³ cos]. largest_wavenumber [1/m] bounds the series' error."""

    slope_start: wp.float64
    water_start: wp.float64
    mid_slope: wp.vec4d
    mid_water: wp.vec4d
    end_slope: wp.vec4d
    end_water: wp.vec4d
    largest_wavenumber: wp.float64


@wp.func
def add_moments(slope: wp.vec4d, water: wp.vec4d, amplitude: wp.float64, wavenumber: wp.float64, weight: wp.float64,
                sin_phase: wp.float64, cos_phase: wp.float64):
    """Add one component (a_m, k_m, w_m) at a phase to the slope and water-velocity moments."""
    k2 = wavenumber * wavenumber
    ak = amplitude * wavenumber
    wk = weight * wavenumber
    slope = slope + wp.vec4d(ak * cos_phase, ak * wavenumber * sin_phase, ak * k2 * cos_phase, ak * k2 * wavenumber * sin_phase)
    water = water + wp.vec4d(weight * sin_phase, wk * cos_phase, wk * wavenumber * sin_phase, wk * k2 * cos_phase)
    return slope, water


@wp.func
def sea_moments(sea: ChainSea, chain: int, x: wp.float64, v: wp.float64, t: wp.float64, half: wp.float64):
    """The SeaMoments of the chain's sea for a floe at x [m] with velocity v [m/s] at t [s], step 2 half."""
    moments = SeaMoments()
    moments.slope_start = f64(0.0)
    moments.water_start = f64(0.0)
    moments.largest_wavenumber = f64(0.0)
    mid_slope = wp.vec4d()
    mid_water = wp.vec4d()
    end_slope = wp.vec4d()
    end_water = wp.vec4d()
    start = sea.component_offset[chain]
    for m in range(start, start + sea.component_count[chain]):
        k = sea.wavenumber[m]
        # Profiles vary over many floe diameters: their value at the step's start serves every stage.
        amplitude = component_amplitude(sea, chain, m, x)
        weight = sea.omega[m] * amplitude * sea.coth_kh[m]
        s0, c0 = sin_cos(k * x - sea.omega[m] * t + sea.phase[m])
        moments.slope_start += amplitude * k * c0
        moments.water_start += weight * s0
        sin_delta, cos_delta = sincos_small(half * (k * v - sea.omega[m]))
        s2, c2 = add_angle(s0, c0, sin_delta, cos_delta)
        mid_slope, mid_water = add_moments(mid_slope, mid_water, amplitude, k, weight, s2, c2)
        s22, c22 = add_angle(s2, c2, sin_delta, cos_delta)
        end_slope, end_water = add_moments(end_slope, end_water, amplitude, k, weight, s22, c22)
        moments.largest_wavenumber = wp.max(moments.largest_wavenumber, k)
    moments.mid_slope = mid_slope
    moments.mid_water = mid_water
    moments.end_slope = end_slope
    moments.end_water = end_water
    return moments


@wp.func
def shifted_slope(moments: wp.vec4d, shift: wp.float64):
    """Σ a_m k_m cos(b_m + k_m E) from slope moments about b_m, for the shift E [m] (through E³)."""
    return moments[0] - shift * (moments[1] + shift * (f64(0.5) * moments[2] - shift * moments[3] / f64(6.0)))


@wp.func
def shifted_water(moments: wp.vec4d, shift: wp.float64):
    """Σ w_m sin(b_m + k_m E) from water-velocity moments about b_m, for the shift E [m] (through E³)."""
    return moments[0] + shift * (moments[1] - shift * (f64(0.5) * moments[2] + shift * moments[3] / f64(6.0)))


@wp.func
def shifted_acceleration(sea: ChainSea, forcing: FloeForcing, chain: int, largest_wavenumber: wp.float64,
                         slope_moments: wp.vec4d, water_moments: wp.vec4d, shift: wp.float64,
                         t: wp.float64, x: wp.float64, v: wp.float64):
    """Ẍ [m/s²] at an RK4 stage (t, x, v) whose phases are the moments' base phases shifted by k_m E,
    E = ``shift`` [m]: from the moments while the series holds, else by the direct sum."""
    if largest_wavenumber * wp.abs(shift) < MOMENT_SHIFT_LIMIT:
        scale = sea_scale(forcing, x, t)
        return acceleration_in_sea(forcing, t, x, v, scale * shifted_slope(slope_moments, shift),
                                   scale * shifted_water(water_moments, shift))
    return floe_acceleration(sea, forcing, chain, t, x, v)


@wp.func
def surface_at(sea: ChainSea, chain: int, x: wp.float64, t: wp.float64):
    """(elevation η [m], slope ∂η/∂x [-]) of the chain's sea at x, t: the sum over its components of
    Eq. 6, with envelope and attenuation (the pose of a floe that follows the surface)."""
    scale = envelope_decay(sea.t_s[chain], sea.beta[chain], sea.attenuation[chain], sea.origin[chain], x, t)
    elevation = f64(0.0)
    slope = f64(0.0)
    start = sea.component_offset[chain]
    for m in range(start, start + sea.component_count[chain]):
        amplitude = scale * component_amplitude(sea, chain, m, x)
        sin_theta, cos_theta = sin_cos(sea.wavenumber[m] * x - sea.omega[m] * t + sea.phase[m])
        elevation += amplitude * sin_theta
        slope += amplitude * sea.wavenumber[m] * cos_theta
    return elevation, slope


@wp.func
def floe_draft(sea: ChainSea, floes: Floes, chain: int, f: int):
    """Draft d = m / (ρ π R²) [m] of floe f."""
    return floes.mass[f] / (sea.water_density[chain] * QUARTER_PI * floes.diameter[f] * floes.diameter[f])
