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

Each sea component has its own row of the pair table, the interaction at its kD
(``chain_sea.component_interaction``; ``ChainSea``): under a regular wave one, under a JONSWAP sea
one per component, each component's excitation changed by its own ratios and the floe's mean
drift the sum of the components' drifts. The gap is the centre distance less the two radii (the
pair's rest gap, not the pitched edges'), and is clamped into the table's nodes, as the two-disk
kernel's pair forcing. A floe's two brackets (``NeighbourBrackets``) are found once per step and
serve every component: each component's row has the chain's gap nodes.
"""

import warp as wp

from .build_options import MODULE_OPTIONS
from .chain_sea import complex_product, component_amplitude, component_interaction, sea_scale
from .chain_state import ChainLayout, ChainSea, FloeForcing, Floes, NeighbourBrackets, pair_of, previous_floe
from .sliding import gap_bracket

f64 = wp.float64

wp.set_module_options(MODULE_OPTIONS)

@wp.func
def mean_gap_bracket(sea: ChainSea, chain: int, gap_over_diameter: wp.float64):
    """(lower gap node, weight [-] of the node above) of the gap s/D [-] among the chain's gap nodes
    (its first component's row of the pair table; every component's has them): linear in log s/D
    between the two nodes that bracket it, held at the first or last node beyond them (contact,
    rafting and overlap take the closest)."""
    log_gap = wp.log(wp.max(gap_over_diameter, f64(1.0e-9)))
    return gap_bracket(sea.pair_table, sea.component_offset[chain], sea.pair_nodes[chain], log_gap)


@wp.func
def neighbour_brackets(sea: ChainSea, layout: ChainLayout, floes: Floes, chain: int, f: int, row: int):
    """Floe f's NeighbourBrackets from the running-mean gaps of its two pairs in state row ``row``
    (the step's start)."""
    brackets = NeighbourBrackets()
    diameter = floes.diameter[f]
    previous = previous_floe(layout, f)
    if previous >= 0:
        # f is the front (down-wave) disk of the pair (previous, f).
        lower, weight = mean_gap_bracket(sea, chain, floes.mean_gap[row, previous] / diameter)
        brackets.up = 1
        brackets.up_lower = lower
        brackets.up_weight = weight
    j, _wrap, _parity = pair_of(layout, f)
    if j >= 0:
        # f is the back (up-wave) disk of the pair (f, j).
        lower, weight = mean_gap_bracket(sea, chain, floes.mean_gap[row, f] / diameter)
        brackets.down = 1
        brackets.down_lower = lower
        brackets.down_weight = weight
    return brackets


@wp.func
def pair_floe_forcing(sea: ChainSea, layout: ChainLayout, floes: Floes, forcing: FloeForcing, chain: int, f: int,
                      row: int, x: wp.float64, t: wp.float64):
    """``forcing`` of floe f at x [m], t [s] (the step's start; state row ``row``) under the pair
    forcing and a regular wave: its excitation coefficients [N/m] (excitation_sin + i
    excitation_cos, the lone floe's) times the front-disk ratio at its up-wave pair's mean gap and
    the back-disk ratio at its down-wave pair's, and pair_drift [N] = (lone drift coefficient + the
    two pairs' changes) × (local amplitude)², the amplitude with the envelope and attenuation at x,
    t (a mean drift goes as the square of the wave that makes it). Held over the step: the gaps'
    means move over the memory τ, many steps."""
    brackets = neighbour_brackets(sea, layout, floes, chain, f, row)
    m = sea.component_offset[chain]
    ratio_re, ratio_im, drift = component_interaction(sea, chain, m, brackets, sea.drift_coefficient[m])
    excitation_sin, excitation_cos = complex_product(forcing.excitation_sin, forcing.excitation_cos, ratio_re, ratio_im)
    out = forcing
    out.excitation_sin = excitation_sin
    out.excitation_cos = excitation_cos
    amplitude = sea_scale(forcing, x, t) * component_amplitude(sea, chain, m, x)
    out.pair_drift = drift * amplitude * amplitude
    return out


@wp.func
def spectral_pair_drift(sea: ChainSea, forcing: FloeForcing, chain: int, brackets: NeighbourBrackets, x: wp.float64,
                        t: wp.float64):
    """A floe's own mean drift force [N] among its neighbours under a sea of many components, at x
    [m], t [s] (the step's start; held over the step): Σ_m (lone drift coefficient + the two pairs'
    changes, at component m's kD) × (its local amplitude)², each amplitude with the envelope and
    attenuation at x, t. The mean of a quadratic force in such a sea is the sum of each component's;
    the slow drift of their differences is left out."""
    scale = sea_scale(forcing, x, t)
    drift = f64(0.0)
    start = sea.component_offset[chain]
    for m in range(start, start + sea.component_count[chain]):
        _ratio_re, _ratio_im, coefficient = component_interaction(sea, chain, m, brackets, sea.drift_coefficient[m])
        amplitude = scale * component_amplitude(sea, chain, m, x)
        drift += coefficient * amplitude * amplitude
    return drift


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
