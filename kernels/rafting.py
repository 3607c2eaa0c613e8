"""Rafting and overwash of thin floes without edge barriers: pose, corners, the contact's kind,
the friction of a rafted pair and the water over a floe's edge.

The seed paper's disks carried edge barriers "to prevent rafting" (Yiew et al. 2017, Sec. II A);
its authors' rafting variant treats each floe as a thin rectangle in the x–z plane whose lower
surface follows the wave (heave from the elevation, pitch from the local slope) and calls a
contact rafting when one floe's edge lies wholly above or below the other's (DESIGN.md, "Where
the model holds"). This module is that variant's pointwise geometry, and the parts floewarp adds:

- the pose of a floe: under the slope forcing the floe follows the surface (heave η at its
  centre, slope ∂η/∂x), under the potential forcing its linear heave and pitch RAOs;
- its cross-section's four corners (``floe_corners``), rotated rigidly about the waterline's
  centre, with the floe's draft d = m / (ρ W) below the waterline and its freeboard T − d above;
- the kind of a contact (``contact_kind``): the authors' edge test;
- the Coulomb friction between a rafted pair (``raft_friction_force``), Karnopp's stick band;
- the relative elevation of the water over a floe's edge (``edge_water_height``), the overwash
  test of Skene et al. (2015): water covers the floe where the surface relative to the floe's
  edge exceeds its freeboard (plus the barrier's height when it has one).

All quantities float64 SI (m, s, kg, N).
"""

import warp as wp

from .precision import real, vec2r

f64 = wp.float64

# The kind of a contact and, once rafted, which floe rides on top.
CONTACT_COLLISION = wp.constant(0)
RAFT_BACK_ON_TOP = wp.constant(1)
RAFT_FRONT_ON_TOP = wp.constant(2)

# Half-width [m/s] of the stick band of Karnopp's (1985) friction model: inside it the friction
# is whatever keeps the pair moving together, up to μN; outside it slides at μN. A band instead
# of a sign function keeps the equations non-stiff, and a rafted pair that sticks keeps its
# relative velocity below it.
RAFT_STICK_SPEED = wp.constant(real(1.0e-3))


@wp.func
def floe_pose(envelope: real, wavenumber: wp.float64, sin_phase: real, cos_phase: real,
              follows_surface: bool, heave_sin: real, heave_cos: real, pitch_sin: real,
              pitch_cos: real):
    """(heave ζ [m], slope tan Θ [-]) of a floe's waterline centre in the wave η = â sin θ.

    follows_surface (the slope forcing, the authors' variant): ζ = η = â sin θ and tan Θ = ∂η/∂x
    = â k cos θ. Otherwise (the potential forcing) the linear response per unit amplitude,
    ζ = â (H_s sin θ + H_c cos θ) and pitch ψ = â (P_s sin θ + P_c cos θ) [rad], with (H_s, H_c) and
    (P_s, P_c) the real and imaginary parts of the heave and pitch RAOs (as the excitation's,
    ``floewarp.hydrodynamics.excitation_sin_cos``). ψ is a rotation about +y, which lowers the
    down-wave (+x) side: tan Θ = −tan ψ.
    """
    if follows_surface:
        return envelope * sin_phase, envelope * real(wavenumber) * cos_phase
    pitch = envelope * (pitch_sin * sin_phase + pitch_cos * cos_phase)
    return envelope * (heave_sin * sin_phase + heave_cos * cos_phase), -wp.tan(pitch)


@wp.func
def floe_corners(x_centre: real, heave: real, slope: real, diameter: real,
                 thickness: real, draft: real):
    """The four corners (x, z) [m] of a floe's cross-section: a rectangle of length D and thickness
    T whose waterline centre is at (x_centre, heave), tilted to tan Θ = slope and rotated rigidly
    about that point; its bottom lies a draft d below the waterline, its top T − d (the freeboard)
    above. Returns (back_bottom, back_top, front_bottom, front_top), back the up-wave (−x) end."""
    cos_tilt = real(1.0) / wp.sqrt(real(1.0) + slope * slope)
    sin_tilt = slope * cos_tilt
    along = vec2r(cos_tilt, sin_tilt)
    normal = vec2r(-sin_tilt, cos_tilt)
    bottom_centre = vec2r(x_centre, heave) - draft * normal
    half = real(0.5) * diameter
    back_bottom = bottom_centre - half * along
    front_bottom = bottom_centre + half * along
    return back_bottom, back_bottom + thickness * normal, front_bottom, front_bottom + thickness * normal


@wp.func
def contact_kind(back_edge_bottom: vec2r, back_edge_top: vec2r, front_edge_bottom: vec2r,
                 front_edge_top: vec2r):
    """The kind of a contact from the two touching edge faces: the back (up-wave) floe's front
    face, from its bottom corner to its top one, and the front floe's back face.

    The authors' edge-intersection test (DESIGN.md): a collision (CONTACT_COLLISION) when the
    faces' vertical extents overlap; rafting when one face lies wholly above the other, the floe
    whose face is higher riding on top (RAFT_BACK_ON_TOP or RAFT_FRONT_ON_TOP). Touching extents
    count as a collision."""
    back_low = wp.min(back_edge_bottom[1], back_edge_top[1])
    back_high = wp.max(back_edge_bottom[1], back_edge_top[1])
    front_low = wp.min(front_edge_bottom[1], front_edge_top[1])
    front_high = wp.max(front_edge_bottom[1], front_edge_top[1])
    if back_low > front_high:
        return RAFT_BACK_ON_TOP
    if front_low > back_high:
        return RAFT_FRONT_ON_TOP
    return CONTACT_COLLISION


@wp.func
def raft_normal_force(rider_mass: real, gravity: real, overlap: real, diameter: real):
    """Weight [N] a rider of mass m puts on the floe beneath: m g L / D for an overlap L [m] of a
    floe of length D (the share of its footprint that rests on the other floe rather than the
    water, which loses its buoyancy there), clamped to [0, m g]."""
    share = wp.min(wp.max(overlap / diameter, real(0.0)), real(1.0))
    return rider_mass * gravity * share


@wp.func
def raft_friction_force(free_acceleration_back: real, free_acceleration_front: real,
                        velocity_back: real, velocity_front: real, inertia_back: real,
                        inertia_front: real, normal_force: real, friction: real):
    """Coulomb friction [N] on the back floe of a rafted pair (the front floe feels its opposite).

    Sliding (|V_b − V_f| ≥ RAFT_STICK_SPEED): −μ N sign(V_b − V_f). Inside the stick band
    (Karnopp 1985): the force that gives both floes the same acceleration, m_b m_f (a_f − a_b) /
    (m_b + m_f) from their accelerations a without it, clamped to ±μ N. inertia: m (1 + c_m) [kg];
    normal_force N [N]; friction μ [-]."""
    limit = friction * normal_force
    slip = velocity_back - velocity_front
    if wp.abs(slip) >= RAFT_STICK_SPEED:
        if slip > real(0.0):
            return -limit
        return limit
    needed = inertia_back * inertia_front * (free_acceleration_front - free_acceleration_back) / (
        inertia_back + inertia_front)
    return wp.min(wp.max(needed, -limit), limit)


@wp.func
def edge_water_height(surface: real, heave: real, slope: real, edge_offset: real):
    """Water surface η [m] at a floe's edge over the floe's waterline there, ζ + tan Θ × offset, for
    the edge at ``edge_offset`` [m] (horizontal, signed) from the floe's centre. Water washes over
    the edge where this exceeds the freeboard (plus any barrier): the relative-elevation test of
    Skene et al. (2015) and Nelli et al. (2017) for thin floating plates."""
    return surface - (heave + slope * edge_offset)


@wp.func
def edge_water(back_surface: real, front_surface: real, heave: real, slope: real,
               half_extent: real):
    """The higher of ``edge_water_height`` at a floe's two edges [m]: the back one at −half_extent
    with the surface η there back_surface, the front one at +half_extent with front_surface."""
    return wp.max(edge_water_height(back_surface, heave, slope, -half_extent),
                  edge_water_height(front_surface, heave, slope, half_extent))
