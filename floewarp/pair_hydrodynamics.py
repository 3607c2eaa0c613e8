"""Linear potential flow of a pair of floating disks in line with the wave, from the shipped pair table.

A floe beside another does not feel the waves as a floe alone: the up-wave (back) disk shelters
the down-wave (front) one, the radiated waves of each move the other (cross added mass and
damping), and each has its own mean drift (issue 28). ``studies/pair_table.py`` solves the
two-disk boundary-element problem with capytaine over d/D × h/D × kD × s/D (the lab's disks, d/D
0.0225, and thick floes, d/D 0.06, on the lab's h/D 2.08; the lab's disks on h/D 0.6) and
``--assemble`` writes ``floewarp/data/pair_table.nc``; this module reads and interpolates it
(h5py, as ``floewarp.hydrodynamics``).

The table enters as the pair's **interaction**, on top of a lone disk's coefficients at the case's
own kD, kh and d/D (``floewarp.hydrodynamics``), so that the pair forcing covers the lone table's
depths and drafts:

- each disk's complex excitation (surge, heave, pitch) is the lone disk's times the table's ratio
  pair / lone at (d/D, h/D, kD, s/D), each referred to the incident wave at its own centre;
- the 6 × 6 added mass and radiation damping (disk 1's surge, heave, pitch, then disk 2's) are the
  lone disk's on each diagonal block plus the table's change pair − lone (cross-disk terms whole);
- each disk's mean drift force is the lone disk's plus the table's change (ρ g a² D units).

The interaction is taken from disks of d/D 0.0225-0.06 on h/D 0.6-2.08: a draft or a depth
beyond those (a depth only where the water is not deep for the wave) carries the nearest slice's
interaction over unchanged: such a case's ``domain`` says ``pair_interaction_carried``
(``floewarp.validity.pair_interaction_carried``; docs/pair.md measures how far off it is). All
four (d/D, h/D) slices are solved; a file without one of them (thick floes on other water) has it
filled on reading, the thick floes' own slice moved by the thin disks' change with depth
(``PairTable.filled``, ``PairTable.refilled``; docs/pair.md checks the fill against the solves).

Interpolation is linear in d/D (clamped into the drafts' range), linear in tanh(kh/2) between
the depths (clamped into theirs), and bilinear in log kD and log s/D; solves between the slices check
the first two (docs/pair.md). The gap is clamped into the table's range: below
its first node (the BEM's closest, s/D 0.02, or a pair in contact or rafted) the first node's
interaction; beyond its last (s/D 6.4 at this writing) the last node's (the waves reflected between the disks have
not faded there; far apart pairs are better run as two lone disks). A kD outside the table's
nodes, or a cell with an unsolved node, is refused (TableRangeError).

The pair's response ξ = Z⁻¹ F (Z the 6 × 6 impedance −ω²(M + A) − iω(B + B_m) + C + K_m, with each
disk's mass matrix, hydrostatics and surge mooring as the lone disk's) folds heave and pitch out of
the surge equations: F*_s = F_s − Z_so ξ_o, so that the 2 × 2 surge system
(M + A_ss) Ẍ + (B_ss + C) Ẋ + K X = Re[F* a e^{−iωt}] has the pair's surges as its solution (what the
two-disk kernel integrates under ``forcing="pair"``).
"""

from __future__ import annotations

import dataclasses
import functools
from importlib import resources
from pathlib import Path

import h5py
import numpy as np

from .hydrodynamics import TableRangeError, _attribute, _cases, _corner_sum, disk_draft, disk_matrices, shipped_table

#: The shipped pair table, in the package's data folder.
PAIR_TABLE_FILE = "pair_table.nc"
#: Powers of D past D³ in the dimensionless added mass and damping of each dof pair (surge,
#: heave: 0; pitch: 1), as the two tables store them (added mass / (ρ D^{3+p_i+p_j})).
_PITCH_POWER = np.array([0, 0, 1])


@dataclasses.dataclass(frozen=True)
class PairTable:
    """The pair's interaction on its nodes: ``draft`` (d/D), ``depth`` (h/D), ``kd`` and ``gap``
    (s/D), increasing; per node ``excitation_ratio`` (draft, depth, kD, gap, disk, dof) complex,
    the pair's excitation over the lone disk's; ``added_mass_change`` and ``damping_change``
    (draft, depth, kD, gap, 6, 6), the pair's less the lone disk's on each diagonal block
    (dimensionless as the table stores them); ``drift_change`` (draft, depth, kD, gap, disk), each
    disk's mean drift less the lone disk's [ρ g a² D]; disk 0 is the back (up-wave) one. NaN at
    unsolved nodes. ``filled``: the (d/D, h/D) slices the file does not hold, filled on reading
    with the depth's change of the thinnest draft added to the slice's own draft at the deepest
    depth it holds (``_fill_slices``). ``attrs``: the file's metadata."""

    draft: np.ndarray
    depth: np.ndarray
    kd: np.ndarray
    gap: np.ndarray
    excitation_ratio: np.ndarray
    added_mass_change: np.ndarray
    damping_change: np.ndarray
    drift_change: np.ndarray
    attrs: dict
    filled: tuple = ()

    @classmethod
    def read(cls, path) -> "PairTable":
        """A table from the NetCDF-4 file ``studies/pair_table.py --assemble`` writes (a file of one
        depth, without that dimension, reads as a table of one depth node)."""
        with h5py.File(path, "r") as file:
            attrs = {key: _attribute(value) for key, value in file.attrs.items()}
            kd = np.asarray(file["kD"][...], dtype=np.float64)
            gap = np.asarray(file["gap_over_diameter"][...], dtype=np.float64)
            draft = np.asarray(file["draft_over_diameter"][...], dtype=np.float64)
            has_depth = "depth_over_diameter" in file
            depth = (np.asarray(file["depth_over_diameter"][...], dtype=np.float64) if has_depth
                     else np.array([float(attrs["depth_over_diameter"])]))

            def read(name, dims):
                data = file[name]
                order = [list(scale.keys())[0] for scale in data.dims]
                dims = ("draft_over_diameter",) + (("depth_over_diameter",) if has_depth else ()) + dims
                values = np.transpose(np.asarray(data[...], dtype=np.float64), [order.index(d) for d in dims])
                return values if has_depth else values[:, None]

            pair_dims = ("kD", "gap_over_diameter", "body", "dof")
            matrix_dims = pair_dims + ("other_body", "other_dof")
            lone_matrix_dims = ("kD", "gap_over_diameter", "dof", "other_dof")
            excitation = read("excitation_real", pair_dims) + 1j * read("excitation_imag", pair_dims)
            lone_excitation = read("lone_excitation_real", pair_dims[:2] + ("dof",)) \
                + 1j * read("lone_excitation_imag", pair_dims[:2] + ("dof",))
            shape = (len(draft), len(depth), len(kd), len(gap), 6, 6)

            def change(name):
                pair = read(name, matrix_dims).reshape(shape)
                lone = read(f"lone_{name}", lone_matrix_dims)
                return pair - np.einsum("ab,...ij->...aibj", np.eye(2), lone).reshape(shape)

            drift = read("drift_force", ("kD", "gap_over_diameter", "body"))
            lone_drift = read("lone_drift_force", ("kD", "gap_over_diameter"))
            added_mass_change, damping_change = change("added_mass"), change("radiation_damping")
        with np.errstate(invalid="ignore"):  # unsolved nodes: NaN / NaN
            ratio = excitation / lone_excitation[..., None, :]
        interaction = {"excitation_ratio": ratio, "added_mass_change": added_mass_change,
                       "damping_change": damping_change, "drift_change": drift - lone_drift[..., None]}
        filled = _fill_slices(interaction)
        return cls(draft=draft, depth=depth, kd=kd, gap=gap, attrs=attrs,
                   filled=tuple((float(draft[i]), float(depth[j])) for i, j in filled), **interaction)

    def refilled(self, draft_over_diameter: float, depth_over_diameter: float) -> "PairTable":
        """This table with its (d/D, h/D) slice ``(draft_over_diameter, depth_over_diameter)``
        (both nodes of its axes) taken out and filled from the others (``_fill_slices``), as a file
        without that slice reads: what the fill gives where the slice is solved, to measure it
        against the solves (studies/pair_draft_axis.py, docs/pair.md)."""
        i = int(np.argmin(np.abs(self.draft - draft_over_diameter)))
        j = int(np.argmin(np.abs(self.depth - depth_over_diameter)))
        if not (np.isclose(self.draft[i], draft_over_diameter) and np.isclose(self.depth[j], depth_over_diameter)):
            raise ValueError(f"(d/D {draft_over_diameter:g}, h/D {depth_over_diameter:g}) is not a slice of the "
                             f"table: d/D {self.draft.tolist()}, h/D {self.depth.tolist()}")
        if i == 0:
            raise ValueError(f"d/D {self.draft[0]:g} is the thinnest draft, which the fill takes its depth change from")
        interaction = {name: getattr(self, name).copy()
                       for name in ("excitation_ratio", "added_mass_change", "damping_change", "drift_change")}
        for values in interaction.values():
            values[i, j] = np.nan
        filled = _fill_slices(interaction)
        refilled = {(float(self.draft[a]), float(self.depth[b])) for a, b in filled}
        return dataclasses.replace(self, filled=tuple(sorted(set(self.filled) | refilled)), **interaction)

    def solved_nodes(self) -> int:
        """How many (d/D, h/D, kD, s/D) nodes the table has solved (the filled slices' not counted)."""
        solved = np.isfinite(self.drift_change).all(axis=-1)
        for draft, depth in self.filled:
            solved[np.searchsorted(self.draft, draft), np.searchsorted(self.depth, depth)] = False
        return int(solved.sum())

    def node_count(self) -> int:
        """How many nodes the table's axes span."""
        return self.draft.size * self.depth.size * self.kd.size * self.gap.size

    def interpolate(self, kd, gap_over_diameter, draft_over_diameter, depth_over_diameter) -> tuple[dict, np.ndarray]:
        """The interaction at points (kD, s/D, d/D, h/D) [-] (arrays broadcast): bilinear in log kD
        and log s/D, linear in d/D and, between the depth nodes, linear in tanh(kh/2) (kh = kD h/D;
        ``_depth_scale`` says why); s/D clamped into the table's range (module docstring),
        d/D into its drafts' and h/D into its depths' (beyond them the nearest slice's interaction,
        carried over). Returns (values, inside): NaN and ``inside`` False where kD lies outside its
        nodes or the cell has an unsolved node."""
        kd, gap, draft, depth = np.broadcast_arrays(*(np.asarray(value, dtype=np.float64) for value in (
            kd, gap_over_diameter, draft_over_diameter, depth_over_diameter)))
        gap = np.clip(np.nan_to_num(gap, nan=self.gap[0]), self.gap[0], self.gap[-1])
        inside = (kd >= self.kd[0]) & (kd <= self.kd[-1])
        corners = [_bracket(self.draft, draft), _bracket(self.depth, depth, _depth_scale(kd)),
                   _bracket(self.kd, kd, np.log), _bracket(self.gap, gap, np.log)]
        values = {name: _corner_sum(getattr(self, name), corners)
                  for name in ("excitation_ratio", "added_mass_change", "damping_change", "drift_change")}
        inside &= np.all(np.isfinite(values["added_mass_change"]), axis=(-1, -2)) & \
            np.all(np.isfinite(values["excitation_ratio"]), axis=(-1, -2)) & np.all(np.isfinite(values["drift_change"]), axis=-1)
        for name in values:
            mask = inside.reshape(inside.shape + (1,) * (values[name].ndim - inside.ndim))
            values[name] = np.where(mask, values[name], np.nan)
        return values, inside


def _fill_slices(interaction: dict) -> list:
    """Fill, in place, each (d/D, h/D) slice that holds no node with I(d, h) = I(d, h_d) + I(d₀, h)
    − I(d₀, h_d): d₀ the thinnest draft, h_d the deepest depth draft d holds. Between the four
    corners this is what bilinear interpolation gives when the depth's change does not depend on
    the draft, the thick floes' interaction on other water being their own on the deep slice
    moved by the thin disks' change with depth (docs/pair.md measures it against a solve). Returns
    the filled (draft, depth) indexes."""
    drift = interaction["drift_change"]
    held = np.isfinite(drift).any(axis=(2, 3, 4))  # (draft, depth): the slice holds nodes
    filled = []
    for i, j in zip(*np.nonzero(~held)):
        own = [q for q in range(held.shape[1]) if held[i, q]]
        if i == 0 or not own or not held[0, j]:
            continue
        q = max(own)
        for name, values in interaction.items():
            values[i, j] = values[i, q] + values[0, j] - values[0, q]
        filled.append((int(i), int(j)))
    return filled


def _depth_scale(kd):
    """The scale in which the depth is interpolated at points of kD ``kd``: h/D ↦ tanh(kD h/D / 2),
    so that the interaction is linear in tanh(kh/2).

    tanh(kh/2) goes as kh/2 in shallow water and as 1 − 2 e^{−kh} in deep water: the interaction's
    change with depth fades as e^{−kh}, as the wave's motion at the bed (1/cosh kh) does. Of five
    forms tried against solves on h/D 1.25 (kD 1.0-2.3; docs/pair.md, "The h/D axis"), it gave the
    smallest errors in the excitation ratios, 0.003-0.006 where the slices differ by 0.06-0.10
    (tanh kh: 0.009-0.019); four solves it was not chosen on (h/D 0.9 at kD 1.0 and 2.3, h/D 1.25
    at s/D 0.2) are within 0.0035-0.0057."""
    return lambda depth: np.tanh(0.5 * kd * depth)


def _bracket(nodes, point, scale=np.asarray):
    """Each point's lower node (index) and its weight toward the next one, the point clamped into
    the nodes' range and the weight linear in ``scale`` of the values (increasing; it may depend on
    the point, its arrays broadcasting with the point's: ``_depth_scale``); one node: index 0,
    weight 0. Where a cell's two nodes are equal to round-off in that scale (both deep water), the
    lower one."""
    if len(nodes) == 1:
        return np.zeros(point.shape, dtype=np.intp), np.zeros(point.shape)
    clamped = np.clip(point, nodes[0], nodes[-1])
    lower = np.clip(np.searchsorted(nodes, clamped, side="right") - 1, 0, len(nodes) - 2)
    low, high, at = scale(nodes[lower]), scale(nodes[lower + 1]), scale(clamped)
    with np.errstate(invalid="ignore", divide="ignore"):
        weight = np.where(high > low, (at - low) / (high - low), 0.0)
    weight = np.where(clamped >= nodes[lower + 1], 1.0, np.clip(weight, 0.0, 1.0))
    # A point on a node up to round-off (s0 / D = 0.02 / 0.4) is on it: the cell's far side
    # (which may be unsolved) gets no weight.
    return lower, np.where(weight < 1e-9, 0.0, np.where(weight > 1 - 1e-9, 1.0, weight))


def eq15_forces(drift) -> tuple[np.ndarray, np.ndarray]:
    """(M_s, M_d) [N] of Eq. 15 that give each disk its own mean drift, ``drift`` [N] shape (..., 2)
    (disk 1, disk 2): disk j feels (−1)^j M_s + M_d, so M_d = (D₁ + D₂)/2 and M_s = (D₂ − D₁)/2."""
    drift = np.asarray(drift, dtype=np.float64)
    return 0.5 * (drift[..., 1] - drift[..., 0]), 0.5 * (drift[..., 0] + drift[..., 1])


@functools.lru_cache(maxsize=1)
def shipped_pair_table() -> PairTable:
    """The pair table shipped in ``floewarp/data`` (read once per process)."""
    with resources.as_file(resources.files("floewarp") / "data" / PAIR_TABLE_FILE) as path:
        return PairTable.read(Path(path))


def pair_hydrodynamics(wavenumber, omega, depth, diameter, mass, thickness, water_density, gravity,
                       gap_over_diameter, mooring_stiffness=0.0, mooring_damping=0.0,
                       table=None, pair_table: PairTable | None = None, labels=None) -> dict:
    """The pair's potential-flow coefficients and response in regular waves, per case.

    The arguments of ``floewarp.hydrodynamics.disk_hydrodynamics`` (arrays broadcast, SI), and the
    gap s/D [-] at which the pair's interaction is taken. Returns arrays, disk 1 (back, up-wave)
    then disk 2 (front) along the last axis: ``folded_surge_excitation`` F*_j [N/m] (complex, per
    unit amplitude, referred to the wave at each disk's centre), shape (..., 2);
    ``surge_added_mass`` and ``surge_damping``, the 2 × 2 surge blocks [kg], [N s/m], shape
    (..., 2, 2); ``drift_coefficient`` [N/m²], each free disk's mean drift per a², shape (..., 2);
    ``response`` ξ per unit amplitude (surge [m/m], heave [m/m], pitch [rad/m] of disk 1, then of
    disk 2), shape (..., 6); ``lone``: ``disk_hydrodynamics``'s dict for the same cases.
    TableRangeError names the cases outside either table."""
    pair_table = shipped_pair_table() if pair_table is None else pair_table
    table = shipped_table() if table is None else table
    lone = disk_matrices(wavenumber, omega, depth, diameter, mass, thickness, water_density, gravity,
                         mooring_stiffness, mooring_damping, table=table, labels=labels)
    k, D, rho, g = lone["wavenumber"], lone["diameter"], lone["water_density"], lone["gravity"]
    omega = lone["omega"]
    kd = k * D
    draft_over_diameter = disk_draft(mass, D, rho) / D
    interaction, inside = pair_table.interpolate(kd, np.asarray(gap_over_diameter, dtype=np.float64),
                                                 draft_over_diameter, lone["depth"] / D)
    if not inside.all():
        outside = ~inside
        gap = np.broadcast_to(np.asarray(gap_over_diameter, dtype=np.float64), kd.shape)
        raise TableRangeError(
            f"{_cases(labels, outside)} lie outside the pair table of the pair forcing (kD = "
            f"{np.round(kd[outside][:3], 4).tolist()}, s/D = {np.round(gap[outside][:3], 4).tolist()}): it covers kD "
            f"in [{pair_table.kd[0]:g}, {pair_table.kd[-1]:g}] and s/D at its nodes {pair_table.gap.tolist()} (clamped "
            f"beyond them), where solved ({pair_table.solved_nodes()} of {pair_table.node_count()} "
            "nodes); use forcing='potential' or 'slope' there, or solve the missing nodes (studies/pair_table.py)")
    pair_power = np.tile(_PITCH_POWER[:, None] + _PITCH_POWER[None, :], (2, 2))
    dimension = D[..., None, None] ** (3 + pair_power)
    two = np.eye(2)
    added = np.einsum("ab,...ij->...aibj", two, lone["added"]).reshape(k.shape + (6, 6)) \
        + interaction["added_mass_change"] * rho[..., None, None] * dimension
    damping = np.einsum("ab,...ij->...aibj", two, lone["damping"]).reshape(k.shape + (6, 6)) \
        + interaction["damping_change"] * (rho * omega)[..., None, None] * dimension
    inertia = np.einsum("ab,...ij->...aibj", two, lone["inertia"]).reshape(k.shape + (6, 6))
    stiffness = np.einsum("ab,...ij->...aibj", two, lone["stiffness"]).reshape(k.shape + (6, 6))
    mooring = np.einsum("ab,...ij->...aibj", two, lone["mooring_damping"]).reshape(k.shape + (6, 6))
    excitation = (lone["excitation"][..., None, :] * interaction["excitation_ratio"]).reshape(k.shape + (6,))
    w2, iw = (omega**2)[..., None, None], (1j * omega)[..., None, None]
    impedance = -w2 * (inertia + added) - iw * (damping + mooring) + stiffness
    response = np.linalg.solve(impedance, excitation[..., None])[..., 0]
    surge, other = [0, 3], [1, 2, 4, 5]
    folded = excitation[..., surge] - np.einsum("...ij,...j->...i", impedance[..., surge, :][..., other],
                                                response[..., other])
    drift = lone["drift_coefficient"][..., None] + interaction["drift_change"] * (rho * g * D)[..., None]
    return {
        "folded_surge_excitation": folded,
        "surge_added_mass": added[..., surge, :][..., surge],
        "surge_damping": damping[..., surge, :][..., surge],
        "drift_coefficient": drift,
        "response": response,
        "lone": lone["summary"],
    }
