"""The pair's potential flow (issue 28 §1), from the nodes studies/pair_table.py has solved and
written (studies/pair_table_nodes/): its identities and limits, checked on the data as shipped
(no BEM runs here)."""

import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from floewarp.pair_hydrodynamics import shipped_pair_table

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "studies"))
import pair_table  # noqa: E402  (its readers and the node layout)
from disk_bodies import maruo_coefficients  # noqa: E402  (the far field's constants)

NODES = sorted((ROOT / "studies" / "pair_table_nodes").glob("*.nc"))
#: Nodes of other drafts and depths, each set in a folder of its own (``pair_table.py --draft
#: --depth``): not in the table, checked beside it. The nodes of the refined mesh (``--refined``)
#: are the table's nodes solved again, checked against them (the last test).
#: The nodes of d/D 0.04 check the table's interpolation between its drafts
#: (studies/pair_draft_axis.py), on a coarser wall (MIDDLE_DRAFT_BOUNDS).
#: The shallow slice (the lab disks on h/D 0.6) is solved with capytaine's finite-depth Green
#: function where the water is not deep for every wave, and holds its identities less tightly
#: (SHALLOW_SLICE_BOUNDS).
MIDDLE_DRAFT_FOLDER = "d0.04_h2.08"
SHALLOW_FOLDER = "d0.0225_h0.6"
#: The thick floes on shallow water, the table's fourth slice (THICK_SHALLOW_BOUNDS).
THICK_SHALLOW_FOLDER = "d0.06_h0.6"
VARIANT_NODES = sorted(path for path in (ROOT / "studies" / "pair_table_nodes").glob("*/*.nc")
                       if not path.parent.name.endswith("_refined")
                       and path.parent.name not in (MIDDLE_DRAFT_FOLDER, SHALLOW_FOLDER, THICK_SHALLOW_FOLDER))
MIDDLE_DRAFT_NODES = sorted((ROOT / "studies" / "pair_table_nodes" / MIDDLE_DRAFT_FOLDER).glob("*.nc"))
SHALLOW_NODES = sorted((ROOT / "studies" / "pair_table_nodes" / SHALLOW_FOLDER).glob("*.nc"))
THICK_SHALLOW_NODES = sorted((ROOT / "studies" / "pair_table_nodes" / THICK_SHALLOW_FOLDER).glob("*.nc"))
REFINED_NODES = sorted((ROOT / "studies" / "pair_table_nodes").glob("*_refined/*.nc"))
#: What the issue measured with capytaine 3.0 on the same disks (d/D 0.0225, h/D 2.08, s/D 0.05):
#: kD (from its λ/D) -> (front's surge excitation over a lone disk's, back's).
ISSUE_SHELTER = {3.63: (0.34, 1.08), 2.32: (0.55, 0.96), 1.615: (0.68, 0.83), 0.942: (0.83, 0.84)}


def _node(path):
    return pair_table.parts_to_complex(xr.open_dataset(path)).isel(kD=0, gap_over_diameter=0)


@pytest.fixture(scope="module")
def nodes():
    if not NODES:
        pytest.fail("no solved nodes in studies/pair_table_nodes: run python studies/pair_table.py")
    return [_node(path) for path in NODES]


#: Haskind's relation and reciprocity, the BEM's own accuracy, on the thick slice (d/D 0.06) and
#: the nodes beside the table: the thick slice misses Haskind by up to 2.6 % (kD 5.4, s/D 0.02)
#: and reciprocity by 1.2e-3 (kD 4.8, s/D 0.1), the latter above the thin slice's 1e-3 (whose
#: nodes of kD 4.8, s/D ≤ 0.05 predate the checks).
BESIDE_TABLE_BOUNDS = {"haskind": 0.04, "lone_haskind": 0.01, "reciprocity": 1.5e-3}
TABLE_BOUNDS = {"haskind": 0.03, "lone_haskind": 0.01, "reciprocity": 1e-3}
#: The d/D 0.04 nodes: Haskind's relation misses by up to 7.0 % for the pair and 1.6 % for the
#: lone disk there, and reciprocity by 2.1 × 10⁻³ (kD 4.2 and 4.8, s/D 0.05): their excitations are
#: good to about 5 %. Not the wall's 2 panels (ceil(50 × 0.04); the d/D 0.06 disks got 4): on 4 it
#: misses by 9.9 % (docs/pair.md, "The d/D axis"); the cause is not found.
MIDDLE_DRAFT_BOUNDS = {"haskind": 0.075, "lone_haskind": 0.02, "reciprocity": 2.5e-3}
#: The lab disks on h/D 0.6 (90 nodes): the 6 × 6 matrices are reciprocal to 1.9 × 10⁻³ (kD 6.0,
#: s/D 0.1; 1.3 × 10⁻⁴ at kD 6.0 on h/D 2.08: the finite-depth Green function), Haskind's
#: relation holds within 3.8 % for the pair (kD 5.4) and 0.9 % for the lone disk (kD 6.0).
SHALLOW_SLICE_BOUNDS = {"haskind": 0.04, "lone_haskind": 0.01, "reciprocity": 2e-3}
#: The thick floes on h/D 0.6 (90 nodes): reciprocity grows with kD, 4.6 × 10⁻⁴ at kD 2.3, 1.7 ×
#: 10⁻³ at 3.6, 3.1 × 10⁻³ at 4.8, 5.7 × 10⁻³ at 6.0 (s/D 0.05, the slice's largest; 7.3 × 10⁻⁴
#: there on h/D 2.08), Haskind's relation within 3.1 % (pair, kD 5.4, s/D 0.02) and 0.97 % (lone
#: disk, kD 6.0): the finite-depth Green function, worse for the thicker hull. (Their drifts
#: needed a floor of 5 × 10⁻⁵ ρ g a² D while the pair's far field carried capytaine's constants;
#: with ``maruo_coefficients`` they meet the others' 2 × 10⁻⁵: at most 1.2 × 10⁻⁵ off, kD ≤ 1.6.)
THICK_SHALLOW_BOUNDS = {"haskind": 0.04, "lone_haskind": 0.01, "reciprocity": 6e-3}
#: ρ g a² D: below it a drift is smaller than the momentum-flux integrals resolve (long waves).
DRIFT_FLOOR = 2e-5


@pytest.fixture(scope="module", params=["table", "other drafts, depths and meshes", "the shallow slice",
                                        "thick floes on shallow water", "the middle draft's check"])
def solved(request, nodes):
    """The table's nodes, then the nodes beside it, the shallow slice and the thick floes on
    shallow water, then the d/D 0.04 nodes that check the interpolation between the
    table's drafts: the identities below hold for every solve. Returns (nodes, bounds of Haskind's
    relation and reciprocity)."""
    if request.param == "table":
        return nodes, TABLE_BOUNDS
    chosen, bounds = {"other drafts, depths and meshes": (VARIANT_NODES, BESIDE_TABLE_BOUNDS),
                      "the shallow slice": (SHALLOW_NODES, SHALLOW_SLICE_BOUNDS),
                      "thick floes on shallow water": (THICK_SHALLOW_NODES, THICK_SHALLOW_BOUNDS),
                      "the middle draft's check": (MIDDLE_DRAFT_NODES, MIDDLE_DRAFT_BOUNDS)}[request.param]
    if not chosen:
        pytest.fail(f"no nodes for '{request.param}' in studies/pair_table_nodes/*/: run pair_table.py --draft ...")
    return [_node(path) for path in chosen], bounds


def test_the_two_drifts_add_up_to_the_pairs_far_field_drift(solved):
    """Each disk's mean drift (momentum flux through a cylinder around it alone) summed over the
    pair equals the far-field (Maruo) drift of the pair, within 5 % (the issue's bound) or 2 × 10⁻⁵
    ρ g a² D where the drift itself is that small (long waves: kD ≤ 1.6, where the two drifts are up
    to ±1.4 × 10⁻³ and their sum 10⁻⁵). Measured: within 4.7 % on every node above the floor, at
    most 1.7 × 10⁻⁵ off below it. Every node's pair far field is of ``maruo_coefficients``
    (``pair_table.py --refresh-far-field --pair``): capytaine 3.0.0's own finite-depth constants put
    it below the momentum flux through any control surface by an error falling as e^{−2kh}, up to
    30 % at kD 2.3 on h/D 0.6 (docs/pair.md, "The h/D axis")."""
    nodes, bounds = solved
    for node in nodes:
        assert node.attrs.get("far_field_formula") == pair_table.FAR_FIELD_FORMULA, \
            (float(node.kD), float(node.gap_over_diameter), node.attrs.get("far_field_formula"))
        total, far = float(node["drift_force"].sum()), float(node["pair_far_field_drift"])
        assert abs(total - far) <= max(0.05 * abs(far), DRIFT_FLOOR), \
            (float(node.kD), float(node.gap_over_diameter), total, far)


def test_a_lone_disks_control_surface_drift_is_its_far_field_drift(solved):
    """The same momentum-flux integral around a lone disk gives the far-field drift within 5 % over
    kD, at every depth (the issue's bound; measured: 2.2 % at kD 3.0 on h/D 0.6, kh 1.8, where
    capytaine 3.0.0's own finite-depth constants left 7.8 %), or 2 × 10⁻⁵ ρ g a² D where the drift
    is that small: the control surface is a faithful near-body measure of drift. Every node's lone
    far field is of ``disk_bodies.maruo_coefficients`` (``pair_table.py --refresh-far-field``)."""
    nodes, bounds = solved
    for node in nodes:
        assert "maruo_coefficients" in node.attrs.get("far_field_formula", ""), float(node.kD)
        near, far = float(node["lone_drift_force"]), float(node["lone_far_field_drift"])
        assert abs(near - far) <= max(0.05 * abs(far), DRIFT_FLOOR), \
            (float(node.kD), float(node.attrs["depth_over_diameter"]), near, far)


def test_each_drift_does_not_depend_on_where_its_surface_runs(solved):
    """A disk's drift through a cylinder midway through the gap and through one a quarter of the
    gap from its edge agree (theory: exactly) within 10 % of the larger drift, or, where the drift
    is smaller than the integral resolves, within 2 × 10⁻⁵ (1 + s/D) ρ g a² D: the field in the gap
    is resolved well enough to split the pair's drift between its disks (but at the nodes of
    GAP_FIELD_UNRESOLVED, where it must still fail). The floor grows with the
    cylinders, whose radius is R + s/2: the drift is a small remainder of the momentum flux through
    the whole surface, and its absolute error grows with the surface (measured: 3.7 × 10⁻⁵ at kD 2.3,
    s/D 6.4, where the drifts are 1-4 × 10⁻⁵; at most 7.4 × 10⁻⁶ where the drift is that small at
    s/D ≤ 3.2)."""
    for node in solved[0]:
        mid, inner = node["drift_force"].values, node["drift_force_inner_surface"].values
        floor = 2e-5 * (1 + float(node.gap_over_diameter))
        resolved = np.abs(mid - inner).max() <= max(0.10 * np.abs(mid).max(), floor)
        where = (float(node.draft_over_diameter), float(node.attrs["depth_over_diameter"]), float(node.kD),
                 float(node.gap_over_diameter))
        assert resolved != (where in GAP_FIELD_UNRESOLVED), (where, mid, inner)


#: Nodes whose gap field the mesh does not resolve well enough to split the pair's drift (the
#: check above fails there, and is held to failing, so that a better solve removes them from this
#: list): (d/D, h/D, kD, s/D). The thick disks (d/D 0.06) at s/D 0.02, where the gap is a third of the
#: draft, in short waves: at kD 3.6 the two surfaces' drifts differ by 21 % of the larger one
#: (0.0072 and 0.0050 ρ g a² D through the midway cylinders, 0.0064 and 0.0065 through the inner
#: ones), at kD 5.4 by 12 % (0.140 and 0.215 against 0.113 and 0.204); the same row's kD 4.2, 4.8
#: and 6.0 are within 4.5, 2.9 and 8.8 %, the slice's other nodes within 5.2 % (kD 4.2, s/D 3.2;
#: where the drift is above the floor), the table's within 2 %.
#: On h/D 0.6 the thick disks' kD 3.6, s/D 0.02 node differs by 16 % (0.0075 and 0.0040 through the
#: midway cylinders, 0.0077 and 0.0028 through the inner ones); kD 4.2-6.0 there within 10 %.
GAP_FIELD_UNRESOLVED = {(0.06, 2.08, 3.6, 0.02), (0.06, 2.08, 5.4, 0.02), (0.06, 0.6, 3.6, 0.02)}


def test_the_front_disk_is_sheltered_as_the_issue_measured(nodes):
    """At s/D 0.05 the down-wave (front) disk feels a fraction of a lone disk's surge excitation
    and the up-wave (back) one about a lone disk's: the ratios the issue measured with capytaine
    3.0 at λ/D 1.73, 2.71, 3.89 and 6.67, within 0.05, at the table's nearest kD nodes (within
    0.06 in kD)."""
    checked = 0
    for kd, (front, back) in ISSUE_SHELTER.items():
        near = [n for n in nodes if abs(float(n.gap_over_diameter) - 0.05) < 1e-9 and abs(float(n.kD) - kd) < 0.06]
        for node in near:
            lone = abs(complex(node["lone_excitation"].sel(dof="Surge")))
            ratio = {name: abs(complex(node["excitation"].sel(body=name, dof="Surge"))) / lone for name in ("front", "back")}
            assert ratio["front"] == pytest.approx(front, abs=0.05), (kd, ratio)
            assert ratio["back"] == pytest.approx(back, abs=0.05), (kd, ratio)
            checked += 1
    assert checked >= 1


def test_the_shelter_weakens_as_the_disks_part(nodes):
    """As the gap opens the front disk is less sheltered: at every kD solved at more than one gap,
    the magnitude of its surge excitation over a lone disk's grows from the smallest gap to the
    largest. (The complex excitation does not approach the lone disk's monotonically: the waves
    between the disks change phase with the gap, e.g. at kD 6 from s/D 0.05 to 0.2.)"""
    by_kd = {}
    for node in nodes:
        by_kd.setdefault(round(float(node.kD), 6), []).append(node)
    compared = 0
    for kd, group in by_kd.items():
        if len(group) < 2:
            continue
        group.sort(key=lambda n: float(n.gap_over_diameter))
        ratio = [abs(complex(n["excitation"].sel(body="front", dof="Surge"))) / abs(complex(n["lone_excitation"].sel(dof="Surge")))
                 for n in (group[0], group[-1])]
        assert ratio[0] < ratio[1], (kd, ratio)
        compared += 1
    assert compared >= 1


def test_haskinds_relation_holds_for_each_disk(solved):
    """Haskind's relation, per disk of the pair and for the lone disk: each dof's diffraction force
    from its radiation potential alone, −ρ ∫ φ_j ∂φ_0/∂n dS over both hulls, equals the
    diffraction problem's within 3 % of that dof's excitation for the pair (the error grows with
    kD, to 2.8 % at kD 5.4: the thin wall's panels; 4 % on the nodes beside the table, see
    BESIDE_TABLE_BOUNDS; 7.5 % on the d/D 0.04 nodes, MIDDLE_DRAFT_BOUNDS) and 1 % for the lone disk (2 %
    there). Two independent
    boundary-element solutions agree: the per-disk excitations are the pair's, not an artefact of
    one solve. Nodes solved before the check was added carry NaN and are skipped."""
    nodes, bounds = solved
    checked = 0
    for node in nodes:
        if "haskind_diffraction_force" not in node or not np.isfinite(node["haskind_diffraction_force"].values).all():
            continue
        pair = abs(node["haskind_diffraction_force"] - node["diffraction_force"]) / abs(node["excitation"])
        lone = abs(node["lone_haskind_diffraction_force"] - node["lone_diffraction_force"]) / abs(node["lone_excitation"])
        assert float(pair.max()) <= bounds["haskind"], (float(node.kD), float(node.gap_over_diameter), pair.values)
        assert float(lone.max()) <= bounds["lone_haskind"], (float(node.kD), lone.values)
        checked += 1
    assert checked >= min(9, len(nodes))


def test_the_coupled_radiation_is_reciprocal(solved):
    """The 6 × 6 added mass and radiation damping are symmetric (A_jk = A_kj, B_jk = B_kj:
    reciprocity), cross-disk terms included, within 10⁻³ of their largest entry (1.5 × 10⁻³ on the
    nodes beside the table, BESIDE_TABLE_BOUNDS)."""
    nodes, bounds = solved
    for node in nodes:
        for name in ("added_mass", "radiation_damping"):
            matrix = node[name].values.reshape(6, 6)
            assert np.abs(matrix - matrix.T).max() <= bounds["reciprocity"] * np.abs(matrix).max(), (name, float(node.kD))


def test_the_mirrored_pair_has_the_rotation_meshs_panels_and_keeps_its_symmetry():
    """The y-mirror build (studies/disk_bodies.mirrored_body) solves the same panels as the disk's
    rotation mesh: the half y > 0 and its mirror image hold every face centre, area and normal of
    the full mesh (to 1e-12), and the two disks joined along x stay one ReflectionSymmetricMesh, so
    the BEM solves two half-size systems (capytaine builds no BEM matrix here)."""
    import capytaine as cpt

    import disk_bodies

    lone, *_ = disk_bodies.disk_body(pair_table.DRAFT, pair_table.QUICK["mesh"], pair_table.DENSITY_RATIO)
    mirrored = disk_bodies.mirrored_body(lone)
    for full, half in ((lone.mesh.merged(), mirrored.mesh.merged()), (lone.lid_mesh.merged(), mirrored.lid_mesh.merged())):
        assert half.nb_faces == full.nb_faces
        key = np.lexsort(np.round(full.faces_centers, 9).T)
        other = np.lexsort(np.round(half.faces_centers, 9).T)
        np.testing.assert_allclose(half.faces_centers[other], full.faces_centers[key], atol=1e-12)
        np.testing.assert_allclose(half.faces_areas[other], full.faces_areas[key], rtol=1e-12)
        np.testing.assert_allclose(half.faces_normals[other], full.faces_normals[key], atol=1e-12)
    pair, *_ = pair_table.pair_bodies(0.2, pair_table.QUICK["mesh"])
    assert isinstance(pair.mesh, cpt.ReflectionSymmetricMesh) and pair.mesh.plane == "xOz"


def test_the_interaction_moves_with_the_draft_and_with_the_depth_where_the_water_is_not_deep():
    """What carrying the thin slice's interaction to other floes and water leaves out, measured on
    the nodes solved beside it (``pair_table.compare_with_table``, s/D 0.05): on h/D 0.6 instead of
    2.08 the excitation ratios pair/lone move by under 0.02 at kD 4.8 (kh 2.9, nearly deep) but by
    over 0.05 at kD 2.3 (kh 1.4); for disks of d/D 0.06 instead of 0.0225 the front disk's surge
    ratio at kD 4.8 moves by over 0.1 (less sheltered) and the two disks' drift changes differ by
    over twice the thin slice's. Hence the table's d/D and h/D axes, and a pair case's
    'pair_interaction_carried' (floewarp.validity) on other water."""
    table_folder = ROOT / "studies" / "pair_table_nodes"
    at_gap = lambda table: table[np.isclose(table["s_over_D"], 0.05)].set_index("kD")  # noqa: E731 (the slices solve more gaps)

    def compare(folder):  # the s/D 0.05 nodes only: the slices hold 90 nodes each
        return at_gap(pair_table.compare_with_table(table_folder / folder, table_folder, pattern="*_gap0.050.nc"))
    deeper = compare("d0.0225_h0.6")
    thick = compare("d0.06_h2.08")
    assert deeper.loc[4.8, "max |d ratio|"] < 0.02 and deeper.loc[2.3, "max |d ratio|"] > 0.05, deeper["max |d ratio|"]
    assert thick.loc[4.8, "F1_front/lone"] - thick.loc[4.8, "table F1_front/lone"] > 0.1
    spread = thick.loc[4.8, "drift_change_front"] - thick.loc[4.8, "drift_change_back"]
    table_spread = thick.loc[4.8, "table drift_change_front"] - thick.loc[4.8, "table drift_change_back"]
    assert spread > 2 * table_spread > 0, (spread, table_spread)


def test_the_tables_mesh_is_converged_where_the_shelter_is_strongest():
    """The table's node at kD 4.8, s/D 0.05 (the barrier-free campaign's short waves, the paper's
    gap: the strongest shelter) solved again on the refined mesh (disk_bodies.REFINED_MESH, 24 ×
    96 panels and 4 wall panels a disk against 16 × 64 and 2; 1 519 s on one core against the
    table's 171 s): each disk's excitation, the 6 × 6 added mass and damping change by under
    0.5 % of their largest entry, each disk's drift and the pair's far-field drift by under 2 %.
    (Haskind's residual there grows on the refined mesh, to 6.6 % in the front disk's surge and
    1.3 % in a lone disk's, while the forces it checks converge: it grows with the thin wall
    panels at the bottom corner, on which the check itself loses accuracy; docs/pair.md.)"""
    if not REFINED_NODES:
        pytest.fail("no refined nodes in studies/pair_table_nodes/*_refined/: run pair_table.py --refined --kd 4.8 --gap 0.05")
    table_folder = ROOT / "studies" / "pair_table_nodes"
    for path in REFINED_NODES:
        fine = _node(path)
        coarse = _node(table_folder / path.name)
        for name, bound in (("excitation", 0.005), ("added_mass", 0.005), ("radiation_damping", 0.005),
                            ("lone_excitation", 0.005), ("drift_force", 0.02), ("pair_far_field_drift", 0.02),
                            ("lone_drift_force", 0.02)):
            a, b = np.asarray(fine[name].values), np.asarray(coarse[name].values)
            change = np.max(np.abs(a - b)) / np.max(np.abs(a))
            assert change <= bound, (path.name, name, change)


def test_the_table_interpolates_between_its_slices_as_solves_there_say():
    """The shipped table interpolated to nodes solved between its slices (studies/pair_draft_axis.py,
    the same comparison): between its depths (h/D 0.9 and 1.25, lab disks; linear in tanh(kh/2))
    every excitation ratio pair/lone within 0.01 of the solve, where the two depths differ by up to
    0.10 (measured: 0.006), and the drift changes within 5 × 10⁻⁴ ρ g a² D; between the drafts (d/D
    0.04) within 0.01 in the ratios (0.009; the drafts up to 0.14 apart) but only 0.07 in the drift
    changes (0.067 at kD 5.4, s/D 0.4, the drafts 0.234 apart: the drift is not linear in d/D). The
    fill a table without its thick floes on shallow water would take (``PairTable.refilled``: their
    deep slice moved by the thin disks' change with depth) against that slice's 90 solves: the
    ratios within 0.015 (0.0138 at kD 5.4, s/D 0.2), the drift changes only within 0.0015 + 30 % of
    the solved change (0.0040 at kD 1.0, s/D 0.02, where the solve's is 0.0094; 0.0071 at kD 5.4,
    s/D 0.02, of 0.061: the thick floes' drift split grows on shallow water, the thin disks' does
    not, and the fill takes the thin disks'). Each interpolation is also closer to the solve in the
    ratios than the bracketing slices are to each other."""
    import pair_draft_axis

    shipped = shipped_pair_table()
    assert not shipped.filled
    # folder: (the table, ratio bound, drift bound, drift bound's share of the solved change)
    folders = {"d0.0225_h0.9": (shipped, 0.01, 5e-4, 0.0), "d0.0225_h1.25": (shipped, 0.01, 5e-4, 0.0),
               THICK_SHALLOW_FOLDER: (shipped.refilled(0.06, 0.6), 0.015, 0.0015, 0.3),
               MIDDLE_DRAFT_FOLDER: (shipped, 0.01, 0.07, 0.0)}
    for folder, (table, ratio_bound, drift_floor, drift_share) in folders.items():
        check = pair_draft_axis.interpolation_check(ROOT / "studies" / "pair_table_nodes" / folder, table)
        assert len(check) >= 2, folder
        solved_change = check["drift change back, front solved"].map(lambda pair: max(abs(v) for v in pair))
        assert (check["max |ratio error|"] <= ratio_bound).all(), (folder, check["max |ratio error|"].tolist())
        assert (check["max |drift error|"] <= drift_floor + drift_share * solved_change).all(), \
            (folder, check["max |drift error|"].tolist())
        assert (check["max |ratio error|"] < check["slices' max |ratio difference|"]).all(), folder


def test_the_far_fields_finite_depth_constants_are_the_green_functions():
    """disk_bodies.maruo_coefficients, the far-field drift's two constants: in water of depth h the
    interference term's is 2πρ g k / ω (the incident potential g a/ω, the scattered wave's
    amplitude and the depth integral of their product), the scattered waves' 2πρ k C₀ cosh² kh,
    with C₀ = (k² − ν²)/(h(k² − ν²) + ν), ν = ω²/g, John's constant of the finite-depth Green
    function's far field, 2πi C₀ cosh k(z+h) cosh k(ζ+h) H₀(kR) (an independent form of the same
    algebra); in deep water capytaine's own 2πρω and 2πρk², which they tend to continuously. In
    water that is not deep they are not capytaine 3.0.0's 2πρω and 2πρk² tanh kh / (2n): at kh 1.8
    the scattered waves' constant is tanh⁻² kh = 1.12 times it (docs/pair.md, "The h/D axis")."""
    rho, g = 1000.0, 9.81
    for k, depth in ((3.0, 0.6), (1.0, 2.08), (0.5, 0.6), (4.2, 0.6)):
        omega = np.sqrt(g * k * np.tanh(k * depth))
        nu = omega**2 / g
        john = (k**2 - nu**2) / (depth * (k**2 - nu**2) + nu)
        c1, c2 = maruo_coefficients(omega, k, depth, rho)
        np.testing.assert_allclose(c1, 2 * np.pi * rho * g * k / omega, rtol=1e-12)
        np.testing.assert_allclose(c2, 2 * np.pi * rho * k * john * np.cosh(k * depth)**2, rtol=1e-10)
    k = 3.0
    deep = maruo_coefficients(np.sqrt(g * k), k, np.inf, rho)
    assert deep == (2 * np.pi * rho * np.sqrt(g * k), 2 * np.pi * rho * k**2)
    near_deep = maruo_coefficients(np.sqrt(g * k * np.tanh(19.9)), k, 19.9 / k, rho)
    np.testing.assert_allclose(near_deep, deep, rtol=1e-12)
    kh = 1.8
    omega = np.sqrt(g * k * np.tanh(kh))
    twice_n = 1 + 2 * kh / np.sinh(2 * kh)
    _, c2 = maruo_coefficients(omega, k, kh / k, rho)
    np.testing.assert_allclose(c2 / (2 * np.pi * rho * k**2 * np.tanh(kh) / twice_n), np.tanh(kh)**-2, rtol=1e-12)


def test_refreshing_a_nodes_far_field_rewrites_only_its_far_field_drifts(tmp_path, monkeypatch):
    """``pair_table.py --refresh-far-field --pair`` (``refresh_far_field``) rewrites a stored node's
    two far-field drifts and its ``far_field_formula``, and nothing else bit for bit; a node whose
    lone far field is already of ``maruo_coefficients`` keeps it, and one whose two far fields are
    is left alone, so a killed run resumes. (The BEM solve is stood in for by fixed drifts: this
    checks what is written where, not capytaine.)"""
    source = sorted((ROOT / "studies" / "pair_table_nodes" / "d0.06_h2.08").glob("*.nc"))[-1]
    original = xr.open_dataset(source).load()
    rho_g = pair_table.WATER_DENSITY * pair_table.GRAVITY
    monkeypatch.setattr(pair_table, "disk_body", lambda *args: ("lone",) * 5)
    monkeypatch.setattr(pair_table, "pair_bodies", lambda *args: ("pair",) * 4)
    monkeypatch.setattr(pair_table, "solve", lambda bodies, *args: (bodies, None, None))
    monkeypatch.setattr(pair_table, "far_field_drift",
                        lambda results, motion: rho_g * {"lone": 0.125, "pair": 0.25}[results])
    for formula, lone_kept in ((None, False), (pair_table.LONE_FAR_FIELD_REFRESHED, True)):
        folder = tmp_path / str(lone_kept)
        folder.mkdir()
        old = original.copy()
        old.attrs.pop("far_field_formula", None)
        old.attrs.pop("far_field_solved_on", None)
        if formula:
            old.attrs["far_field_formula"] = formula
        old.to_netcdf(folder / source.name, engine="h5netcdf")
        assert pair_table.refresh_far_field(folder, pair=True) == 1
        new = xr.open_dataset(folder / source.name).load()
        assert float(new["pair_far_field_drift"].values.ravel()[0]) == 0.25
        lone = float(new["lone_far_field_drift"].values.ravel()[0])
        assert lone == (float(old["lone_far_field_drift"].values.ravel()[0]) if lone_kept else 0.125)
        assert new.attrs["far_field_formula"] == pair_table.FAR_FIELD_FORMULA and "far_field_solved_on" in new.attrs
        for name in set(old.data_vars) - {"pair_far_field_drift", "lone_far_field_drift"}:
            assert np.array_equal(new[name].values, old[name].values, equal_nan=True), name
        assert {key: value for key, value in new.attrs.items() if not key.startswith("far_field")} == \
            {key: value for key, value in old.attrs.items() if not key.startswith("far_field")}
        assert pair_table.refresh_far_field(folder, pair=True) == 0  # both far fields refreshed: resumes
