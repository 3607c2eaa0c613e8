"""A chain floe among its neighbours (``kernels.chain``, the pair forcing): each floe takes the lone
floe's potential forcing, changed by the floe up-wave of it and by the floe down-wave of it, each
through the pair table at the running-mean gap of that pair (``floewarp.pair_hydrodynamics``,
issue 28 §4).

The two interactions compose by nearest neighbours: floe i's folded surge excitation is the lone
floe's times the ratio (pair / lone) of the front disk of the pair (i − 1, i) and the ratio of the
back disk of the pair (i, i + 1), and its mean drift is the lone floe's plus the two pairs' changes
of it. Two floes away and beyond, nothing: the table holds pairs, not chains, and multiple
scattering along the chain is left out. The pairs' cross added mass and damping are left out too
(each floe keeps the lone A₁₁ and B₁₁ of the potential forcing): they would couple the floes'
accelerations into one tridiagonal solve per RK4 stage.

Row layout of a chain's ``pair_table`` (``ChainSea``): pair_nodes values log(s/D) of the gap nodes,
increasing, then per node PAIR_INTERACTION_SLOTS values: the back disk's excitation ratio (real,
imaginary), the front disk's (real, imaginary), the back disk's and the front disk's drift change
[N/m², per a²]. The gap is the centre distance less the two radii (the pair's rest gap, not the
pitched edges'), and is clamped into the table's nodes, as the two-disk kernel's pair forcing.
"""

import warp as wp

from .build_options import MODULE_OPTIONS
from .chain_sea import component_amplitude, sea_scale
from .chain_state import ChainLayout, ChainSea, FloeForcing, Floes, pair_of, previous_floe
from .sliding import gap_node_below

f64 = wp.float64

wp.set_module_options(MODULE_OPTIONS)

PAIR_INTERACTION_SLOTS = wp.constant(6)


@wp.func
def neighbour_interaction(sea: ChainSea, chain: int, gap_over_diameter: wp.float64):
    """(back ratio re, im; front ratio re, im [-]; back drift change, front drift change [N/m²]) of
    the chain's pair table at the gap s/D [-]: linear in log s/D between the two nodes that bracket
    it, held at the first or last node beyond them (contact, rafting and overlap take the closest)."""
    nodes = sea.pair_nodes[chain]
    log_gap = wp.log(wp.max(gap_over_diameter, f64(1.0e-9)))
    lower = gap_node_below(sea.pair_table, chain, nodes, log_gap)
    low = sea.pair_table[chain, lower]
    weight = wp.min(wp.max((log_gap - low) / (sea.pair_table[chain, lower + 1] - low), f64(0.0)), f64(1.0))
    first = nodes + lower * PAIR_INTERACTION_SLOTS
    second = first + PAIR_INTERACTION_SLOTS
    values = wp.vector(dtype=wp.float64, length=6)
    for slot in range(6):
        a = sea.pair_table[chain, first + slot]
        values[slot] = a + weight * (sea.pair_table[chain, second + slot] - a)
    return values


@wp.func
def complex_product(a_re: wp.float64, a_im: wp.float64, b_re: wp.float64, b_im: wp.float64):
    """(real, imaginary) of (a_re + i a_im)(b_re + i b_im)."""
    return a_re * b_re - a_im * b_im, a_re * b_im + a_im * b_re


@wp.func
def pair_floe_forcing(sea: ChainSea, layout: ChainLayout, floes: Floes, forcing: FloeForcing, chain: int, f: int,
                      row: int, x: wp.float64, t: wp.float64):
    """``forcing`` of floe f at x [m], t [s] (the step's start; state row ``row``) under the pair
    forcing: its excitation coefficients [N/m] (excitation_sin + i excitation_cos, the lone floe's)
    times the front-disk ratio at its up-wave pair's mean gap and the back-disk ratio at its
    down-wave pair's, and pair_drift [N] = (lone drift coefficient + the two pairs' changes)
    × (local amplitude)², the amplitude with the envelope and attenuation at x, t (a mean drift goes
    as the square of the wave that makes it). Held over the step: the gaps' means move over the
    memory τ, many steps."""
    ratio_re = f64(1.0)
    ratio_im = f64(0.0)
    drift = sea.drift_coefficient[chain]
    diameter = floes.diameter[f]
    previous = previous_floe(layout, f)
    if previous >= 0:
        # f is the front (down-wave) disk of the pair (previous, f).
        up = neighbour_interaction(sea, chain, floes.mean_gap[row, previous] / diameter)
        ratio_re, ratio_im = complex_product(ratio_re, ratio_im, up[2], up[3])
        drift += up[5]
    j, _wrap, _parity = pair_of(layout, f)
    if j >= 0:
        # f is the back (up-wave) disk of the pair (f, j).
        down = neighbour_interaction(sea, chain, floes.mean_gap[row, f] / diameter)
        ratio_re, ratio_im = complex_product(ratio_re, ratio_im, down[0], down[1])
        drift += down[4]
    excitation_sin, excitation_cos = complex_product(forcing.excitation_sin, forcing.excitation_cos, ratio_re, ratio_im)
    out = forcing
    out.excitation_sin = excitation_sin
    out.excitation_cos = excitation_cos
    amplitude = sea_scale(forcing, x, t) * component_amplitude(sea, chain, sea.component_offset[chain], x)
    out.pair_drift = drift * amplitude * amplitude
    return out


@wp.func
def follow_mean_gap(layout: ChainLayout, floes: Floes, f: int, start: int, end: int, weight: wp.float64):
    """Move the running-mean gap [m] of the pair whose back floe is f from row ``start`` into row
    ``end``, fed the pair's centre gap at the step's start with the running mean's weight
    1 − exp(−dt/τ) (as the mean velocity)."""
    j, wrap, _parity = pair_of(layout, f)
    if j >= 0:
        gap = floes.position[start, j] + wrap - floes.position[start, f] - f64(0.5) * (floes.diameter[f] + floes.diameter[j])
        mean = floes.mean_gap[start, f]
        floes.mean_gap[end, f] = mean + weight * (gap - mean)
