"""The pair forcing (``forcing = "pair"``, issue 28 §2): each disk's own excitation, the coupled
radiation (2 × 2 surge added mass and damping) and each disk's drift from the shipped pair table.
Checked against an independent scipy reference of the coupled equations, against the lone-disk
potential forcing when the interaction is switched off, and on the table's own arithmetic."""

import dataclasses

import numpy as np
import pandas as pd
import pytest

import floewarp
import floewarp.pair_hydrodynamics as pair_module
from floewarp.cases import wave_quantities
from floewarp.hydrodynamics import RADIATION_MEMORY_PERIODS, TableRangeError, disk_hydrodynamics
from floewarp.pair_hydrodynamics import pair_hydrodynamics, shipped_pair_table
from scipy_reference import LAB, TabulatedPair, assert_events_match, reference_run, reference_runs


def _pair_of(case: pd.DataFrame) -> dict:
    """The pair's coefficients of one validated case, from the public function."""
    complete = floewarp.validate_cases(case)
    waves = wave_quantities(complete)
    row = complete.iloc[0]
    gap = row["s0"] if np.isnan(row["pair_gap"]) else row["pair_gap"]
    pair = pair_hydrodynamics(waves["wavenumber"], waves["omega"], row["depth"], row["diameter"], row["mass"],
                              row["thickness"], row["water_density"], row["gravity"], gap / row["diameter"],
                              row["K"], row["C"])
    return {name: value[0] for name, value in pair.items() if name != "lone"}


@pytest.fixture
def no_interaction(monkeypatch):
    """The shipped pair table with its interaction switched off: ratio 1, changes 0."""
    table = shipped_pair_table()
    neutral = dataclasses.replace(
        table, excitation_ratio=np.where(np.isfinite(table.excitation_ratio), 1.0 + 0j, np.nan),
        added_mass_change=np.where(np.isfinite(table.added_mass_change), 0.0, np.nan),
        damping_change=np.where(np.isfinite(table.damping_change), 0.0, np.nan),
        drift_change=np.where(np.isfinite(table.drift_change), 0.0, np.nan))
    monkeypatch.setattr(pair_module, "shipped_pair_table", lambda: neutral)
    return neutral


def test_pair_runs_match_an_independent_reference_of_the_coupled_equations():
    """Colliding disks under the pair forcing (Table I waves at the lab's 20 mm gap, a table node;
    ε = 1 and 0.6): the same collision count as scipy's DOP853 with exact events on
    (m I + A) Ẍ = Re[F̂_j η̂(X_j)] − B (V − V̄) + drag + mooring + each disk's drift, written with
    the 2 × 2 matrices (tests/scipy_reference.py), each collision time within 2 ms and V_col within
    1 %: the kernel's coupling G = (m + A₁₁)(M + A)⁻¹, its cross damping and its per-disk
    excitation are the equations the table gives."""
    cases = pd.DataFrame({"frequency": [0.75, 1.0, 1.0, 1.3], "amplitude": [0.02, 0.02, 0.04, 0.02],
                          "restitution": [1.0, 0.6, 1.0, 1.0], "forcing": "pair", "duration": 30.0, "pair_gap": 0.02},
                         index=["f0.75", "f1", "f1_a40", "f1.3"])
    result = floewarp.simulate(cases, rtol=1e-10, atol=1e-12)
    complete = floewarp.validate_cases(cases)
    references = []
    for label, row in complete.iterrows():
        pair = _pair_of(cases.loc[[label]])
        references.append({**{k: v for k, v in row.items() if k in LAB and k != "c_m"},
                           "surge_added_mass": 0.5 * (pair["surge_added_mass"] + pair["surge_added_mass"].T),
                           "surge_damping": 0.5 * (pair["surge_damping"] + pair["surge_damping"].T),
                           "surge_excitation": pair["folded_surge_excitation"],
                           "radiation_memory": RADIATION_MEMORY_PERIODS / row["frequency"]})
        # The cross terms are there: this checks the coupling, not two lone disks.
        assert abs(pair["surge_added_mass"][0, 1]) > 1e-3 * pair["surge_added_mass"][0, 0]
    references = reference_runs(references)
    assert_events_match(result.events, cases.index, references, 2e-3, 1e-2, least=10)


def test_a_pair_without_its_interaction_is_two_lone_disks(no_interaction):
    """With the table's interaction switched off (excitation ratio 1, no change of added mass,
    damping or drift), the pair forcing is the potential forcing with M_d = 'auto': the same
    collisions and drift forces, so every difference the shipped table makes is the pair's
    interaction. At a fixed gap (pair_gap) the step sequence is the potential forcing's: times
    within 1 µs, V_col within 1e-6. Following the mean gap, each step starts from a fresh
    evaluation (test_following_a_gap_that_does_not_change_the_interaction_changes_nothing says
    why that is not round-off): within 2 ms and 1e-3."""
    cases = floewarp.paper_cases().iloc[[9, 10, 16, 19]]
    lone = floewarp.simulate(cases.assign(forcing="potential", M_d="auto"))
    for gap, time_tolerance, speed_tolerance in ((0.02, 1e-6, 1e-6), (np.nan, 2e-3, 1e-3)):
        pair = floewarp.simulate(cases.assign(forcing="pair", pair_gap=gap))
        assert (pair.summary["n_collisions"] == lone.summary["n_collisions"]).all()
        assert pair.summary["n_collisions"].sum() >= 10
        np.testing.assert_allclose(pair.events["t"], lone.events["t"], rtol=0, atol=time_tolerance)
        np.testing.assert_allclose(pair.events["v_col"], lone.events["v_col"], rtol=speed_tolerance)
        np.testing.assert_allclose(pair.summary["drift_force_1"], lone.summary["drift_force_1"], rtol=1e-12)
        np.testing.assert_allclose(pair.summary["drift_force_2"], lone.summary["drift_force_2"], rtol=1e-12)


def test_the_pairs_fold_is_the_lone_disks_without_interaction(no_interaction):
    """The 6 × 6 pair's heave and pitch folded out of its surge equations (F*_s = F_s − Z_so ξ_o)
    is, with no interaction, each disk's 3 × 3 fold of floewarp.hydrodynamics to 1e-12: the same
    physics, block by block; the surge added mass is diagonal with A₁₁ on it."""
    case = pd.DataFrame({"frequency": [1.2]})
    pair = _pair_of(case)
    complete = floewarp.validate_cases(case)
    waves = wave_quantities(complete)
    row = complete.iloc[0]
    lone = disk_hydrodynamics(waves["wavenumber"], waves["omega"], row["depth"], row["diameter"], row["mass"],
                              row["thickness"], row["water_density"], row["gravity"], row["K"], row["C"])
    np.testing.assert_allclose(pair["folded_surge_excitation"], np.repeat(lone["folded_surge_excitation"], 2),
                               rtol=1e-12)
    np.testing.assert_allclose(pair["surge_added_mass"], np.diag(np.repeat(lone["surge_added_mass"], 2)), atol=1e-15)
    np.testing.assert_allclose(pair["response"][[0, 3]], np.repeat(lone["surge_rao"], 2), rtol=1e-12)


def test_the_table_returns_its_nodes_and_clamps_the_gap():
    """Interpolation returns a node's values at the node (to round-off) in each of the table's
    (d/D, h/D) slices, is linear in d/D between the drafts (a quarter of the way: 3/4 of the thin
    slice and 1/4 of the thick one, to round-off) and linear in tanh(kh/2) between the depths
    (h/D 1.25 at kD 1.0, where the two depths differ: the weight (t(1.25) − t(0.6)) / (t(2.08) −
    t(0.6)), t(h/D) = tanh(kD h/D / 2)), takes the nearest draft's or depth's beyond them; a gap below
    the first node or beyond the last takes that node's interaction (the contact clamp), and a kD
    outside the nodes is refused. Every slice is solved (none filled); a table without its slice of
    thick floes on shallow water (``refilled``, as a file without it reads) fills it with the thick
    floes' deep slice moved by the thin disks' change with depth, and keeps the other slices."""
    table = shipped_pair_table()
    assert table.draft.size >= 2 and table.depth.size >= 2
    names = ("excitation_ratio", "added_mass_change", "damping_change", "drift_change")
    solved = np.argwhere(np.isfinite(table.drift_change).all(axis=-1).all(axis=(0, 1)))
    i, j = solved[len(solved) // 2]
    for a, draft in enumerate(table.draft):
        for b, depth in enumerate(table.depth):
            values, inside = table.interpolate(table.kd[i], table.gap[j], draft, depth)
            assert inside
            np.testing.assert_allclose(values["drift_change"], table.drift_change[a, b, i, j], rtol=1e-12, atol=1e-15)
            np.testing.assert_allclose(values["excitation_ratio"], table.excitation_ratio[a, b, i, j], rtol=1e-12)
    deep = table.depth[-1]
    quarter, _ = table.interpolate(table.kd[i], table.gap[j], 0.75 * table.draft[0] + 0.25 * table.draft[1], deep)
    for name in names:
        node = getattr(table, name)
        np.testing.assert_allclose(quarter[name], 0.75 * node[0, -1, i, j] + 0.25 * node[1, -1, i, j], rtol=1e-12, atol=1e-15)
    k = int(np.argmin(abs(table.kd - 1.0)))
    kd = table.kd[k]
    def t(depth):
        return np.tanh(0.5 * kd * depth)
    weight = (t(1.25) - t(table.depth[0])) / (t(deep) - t(table.depth[0]))
    assert 0.3 < weight < 0.9
    middle, _ = table.interpolate(kd, table.gap[j], table.draft[0], 1.25)
    for name in names:
        node = getattr(table, name)
        np.testing.assert_allclose(middle[name], (1 - weight) * node[0, 0, k, j] + weight * node[0, 1, k, j],
                                   rtol=1e-12, atol=1e-15)
    assert np.abs(table.excitation_ratio[0, 0, k, j] - table.excitation_ratio[0, 1, k, j]).max() > 0.01
    thinner, _ = table.interpolate(table.kd[i], table.gap[j], 0.5 * table.draft[0], deep)
    thicker, _ = table.interpolate(table.kd[i], table.gap[j], 2.0 * table.draft[-1], deep)
    np.testing.assert_array_equal(thinner["drift_change"], table.drift_change[0, -1, i, j])
    np.testing.assert_array_equal(thicker["drift_change"], table.drift_change[-1, -1, i, j])
    shallower, _ = table.interpolate(kd, table.gap[j], table.draft[0], 0.5 * table.depth[0])
    deeper, _ = table.interpolate(kd, table.gap[j], table.draft[0], 3.0 * deep)
    np.testing.assert_array_equal(shallower["drift_change"], table.drift_change[0, 0, k, j])
    np.testing.assert_array_equal(deeper["drift_change"], table.drift_change[0, -1, k, j])
    first = solved[solved[:, 1] == 0]
    if len(first):
        i0 = first[0, 0]
        below, _ = table.interpolate(table.kd[i0], 0.2 * table.gap[0], table.draft[0], deep)
        np.testing.assert_array_equal(below["drift_change"], table.drift_change[0, -1, i0, 0])
    _, outside = table.interpolate(table.kd[-1] * 1.5, table.gap[j], table.draft[0], deep)
    assert not outside
    assert table.filled == ()
    refilled = table.refilled(float(table.draft[-1]), float(table.depth[0]))
    assert refilled.filled == ((float(table.draft[-1]), float(table.depth[0])),)
    assert refilled.solved_nodes() == table.solved_nodes() - table.kd.size * table.gap.size
    for name in names:
        node, solved_slices = getattr(refilled, name), getattr(table, name)
        np.testing.assert_allclose(node[-1, 0], node[-1, -1] + node[0, 0] - node[0, -1], rtol=1e-12, atol=1e-15)
        assert not np.array_equal(node[-1, 0], solved_slices[-1, 0])
        for a, b in ((0, 0), (0, 1), (1, 1)):
            np.testing.assert_array_equal(node[a, b], solved_slices[a, b])
    with pytest.raises(ValueError, match="thinnest draft"):
        table.refilled(float(table.draft[0]), float(table.depth[0]))
    with pytest.raises(ValueError, match="not a slice"):
        table.refilled(0.04, float(table.depth[0]))


def test_floes_of_each_draft_and_water_take_that_slice_of_the_pair_table():
    """pair_hydrodynamics takes each case's draft from its mass (d = m / (ρ π R²)) and its h/D from
    its depth to the pair table: floes of the thick slice's d/D (0.06) get that slice's drift
    changes, the lab-thin disks of d/D 0.0225 the thin slice's, on h/D 2.08 and on h/D 0.6, at a
    node (kD 4.8, s/D 0.05, where the two drafts differ by 0.076 ρ g a² D; and kD 2.3, where the
    two depths differ), to round-off: each disk's drift less a lone disk's of the same floe is
    ρ g D × the slice's change."""
    table = shipped_pair_table()
    diameter, rho, g = 0.4, 1000.0, 9.81
    j = int(np.argmin(abs(table.gap - 0.05)))
    for kd in (4.8, 2.3):
        i = int(np.argmin(abs(table.kd - kd)))
        wavenumber = table.kd[i] / diameter
        for b, depth_over_diameter in enumerate(table.depth):
            depth = depth_over_diameter * diameter
            omega = np.sqrt(g * wavenumber * np.tanh(wavenumber * depth))
            for a, draft in enumerate(table.draft):
                mass = rho * np.pi * (diameter / 2) ** 2 * draft * diameter
                pair = pair_hydrodynamics(np.array([wavenumber]), np.array([omega]), depth, diameter, mass,
                                          2.5 * draft * diameter, rho, g, table.gap[j])
                change = (pair["drift_coefficient"][0] - pair["lone"]["drift_coefficient"][0]) / (rho * g * diameter)
                np.testing.assert_allclose(change, table.drift_change[a, b, i, j], rtol=1e-10, atol=1e-14)
    i = int(np.argmin(abs(table.kd - 4.8)))
    assert abs(table.drift_change[1, -1, i, j] - table.drift_change[0, -1, i, j]).max() > 0.05
    i = int(np.argmin(abs(table.kd - 2.3)))
    assert np.abs(table.excitation_ratio[0, 0, i, j] - table.excitation_ratio[0, -1, i, j]).max() > 0.05


def test_the_drift_forces_are_the_pairs_outputs():
    """Under the pair forcing Eq. 15's M_d and M_s are the pair's: M_d − M_s and M_d + M_s are the
    table's per-disk drifts ρ g a² D × coefficient at the start's gap, and the sheltered pair's
    drifts differ. The summary's drift_force_1, drift_force_2 are those at pair_gap where it is
    given, and at the steady window's mean separation where the pair followed its mean gap. A
    case that gives M_s or M_d itself is refused, naming the column and the row."""
    case = pd.DataFrame({"frequency": [1.4], "amplitude": [0.03], "forcing": "pair", "duration": 2.0})
    complete = floewarp.validate_cases(case)
    pair = _pair_of(case)
    drifts = pair["drift_coefficient"] * 0.03**2
    assert complete["M_d"].iloc[0] - complete["M_s"].iloc[0] == pytest.approx(drifts[0], rel=1e-12)
    assert complete["M_d"].iloc[0] + complete["M_s"].iloc[0] == pytest.approx(drifts[1], rel=1e-12)
    assert abs(drifts[1] - drifts[0]) > 0.05 * np.abs(drifts).max()
    fixed = floewarp.simulate(case.assign(pair_gap=0.02)).summary
    np.testing.assert_allclose(fixed[["drift_force_1", "drift_force_2"]].to_numpy()[0], drifts, rtol=1e-12)
    following = floewarp.simulate(case.assign(duration=10.0)).summary
    at_mean = _pair_of(case.assign(pair_gap=following["separation_mean"].iloc[0]))
    np.testing.assert_allclose(following[["drift_force_1", "drift_force_2"]].to_numpy()[0],
                               at_mean["drift_coefficient"] * 0.03**2, rtol=1e-12)
    with pytest.raises(ValueError, match="column 'M_s' is \\[0.01\\] N in row\\(s\\) 0 under forcing='pair'"):
        floewarp.validate_cases(case.assign(M_s=0.01))


def test_a_pair_outside_the_table_is_refused_before_anything_runs():
    """A pair whose kD lies beyond the pair table but inside the lone disk's (the lab disks in 2 Hz
    waves, kD 6.5 > 6) is refused by TableRangeError naming the case, its kD and s/D, and the way
    out."""
    case = pd.DataFrame({"frequency": [2.0], "forcing": "pair"}, index=["short"])
    with pytest.raises(TableRangeError, match="case\\(s\\) 'short' lie outside the pair table.*s/D = \\[0.05\\].*or solve the missing"):
        floewarp.simulate(case)


def _tabulated(case: pd.DataFrame) -> TabulatedPair:
    """The pair's coefficients of one case at every gap node of the shipped pair table, from the
    public function, for the reference."""
    complete = floewarp.validate_cases(case)
    waves = wave_quantities(complete)
    row = complete.iloc[0]
    gaps = shipped_pair_table().gap
    pair = pair_hydrodynamics(np.full(gaps.size, waves["wavenumber"][0]), waves["omega"][0], row["depth"],
                              row["diameter"], row["mass"], row["thickness"], row["water_density"], row["gravity"],
                              gaps, row["K"], row["C"])
    drift = pair["drift_coefficient"] * row["amplitude"] ** 2

    def symmetric(matrix):
        return 0.5 * (matrix + np.swapaxes(matrix, -1, -2))
    return TabulatedPair(gaps, pair["folded_surge_excitation"], symmetric(pair["surge_added_mass"]),
                         symmetric(pair["surge_damping"]), 0.5 * (drift[:, 1] - drift[:, 0]),
                         0.5 * (drift[:, 0] + drift[:, 1]))


def test_a_pair_following_its_mean_gap_matches_the_reference():
    """By default (pair_gap NaN) the pair forcing follows the pair's running-mean gap through the
    table (linear in log s/D, the same memory τ = 4 T as the radiation damping's mean velocity,
    the interaction moved to it after every accepted step). Against scipy's DOP853 on the same equations with the
    mean gap as a continuous state, dḡ/dt = ((X₂ − X₁ − D) − ḡ)/τ, and the coefficients
    interpolated from the public pair_hydrodynamics at the table's nodes
    (tests/scipy_reference.py: TabulatedPair): the same collision count; the first two collisions
    of each case within 2 ms and 1 % in V_col, every one within 10 ms and 5 %, the positions before
    the first contact within 50 µm. The kernel moves
    the interaction at each step's end, the reference continuously, and each collision hands the
    difference on, grown: measured, the first collisions within 0.1 ms, the second within 1.5 ms,
    the fifth of the 1 Hz case 6.3 ms and 3.9 % off (a 0.5 % heavier disk gives 2.3 ms there and
    12 ms at the 1.2 Hz case's fourth). The cases' first contacts are firm (over 60 mm/s): a grazing or slowly drifting
    first contact is decided by sub-millimetre details (a 1.4 Hz, 30 mm run at s0 50 mm first
    touches at 5.7 s moving the interaction every step, at 7.1 s moving it every T/8)."""
    cases = pd.DataFrame({"frequency": [1.0, 1.2, 1.4], "amplitude": [0.04, 0.03, 0.04], "forcing": "pair",
                          "duration": 30.0, "s0": 0.03}, index=["f1", "f1.2", "f1.4"])
    result = floewarp.simulate(cases, rtol=1e-10, atol=1e-12, trajectories=True)
    complete = floewarp.validate_cases(cases)
    trace = result.trajectories
    references = reference_runs([
        {**{k: v for k, v in row.items() if k in LAB and k not in ("c_m", "M_s", "M_d")},
         "pair_coefficients": _tabulated(cases.loc[[label]]), "radiation_memory": RADIATION_MEMORY_PERIODS / row["frequency"]}
        for label, row in complete.iterrows()], t_eval=np.sort(trace["t"].unique()))
    # Before the first contact the two trajectories, sampled alike, agree within 50 µm (21 µm
    # measured, against surges of 37-51 mm peak to peak).
    for label, reference in zip(cases.index, references):
        samples = reference["y"].shape[1]
        assert samples > 100, label
        mine = trace[trace["case"] == label].set_index("t").loc[reference["t"][:samples]]
        np.testing.assert_allclose(mine["X1"].to_numpy(), reference["y"][0], rtol=0, atol=5e-5, err_msg=str(label))
        np.testing.assert_allclose(mine["X2"].to_numpy(), reference["y"][1], rtol=0, atol=5e-5, err_msg=str(label))
    assert_events_match(result.events, cases.index, references, 1e-2, 5e-2, least=8)
    for label, reference in zip(cases.index, references):
        first = result.events[result.events["case"] == label].iloc[:2]
        np.testing.assert_allclose(first["t"], [event[0] for event in reference["events"][:2]], rtol=0, atol=2e-3)
        np.testing.assert_allclose(first["v_col"], [0.5 * abs(event[1] - event[2]) for event in reference["events"][:2]],
                                   rtol=1e-2)


def test_following_a_gap_that_does_not_change_the_interaction_changes_nothing(monkeypatch):
    """With a table whose every gap node holds the same interaction (the rest gap's), following the
    mean gap gives what the fixed rest gap gives: the same collisions, within 2 ms and 1e-3 in
    V_col (0.5 mm/s for the grazing contacts of these runs, 8-36 mm/s after 50 s). Not to
    round-off: each
    step that follows the gap starts from a fresh evaluation, which takes the radiation damping's
    running mean V̄ as updated at the step's end rather than as the last stage's in-step estimate,
    a difference of O((h/τ)²) per step (0.9 ms after 59 s). So the only effect of following the
    gap beyond that is the interaction's change with it."""
    table = shipped_pair_table()
    node = int(np.argmin(abs(table.gap - 0.05)))

    def flat(values):
        return np.repeat(values[:, :, :, node:node + 1], table.gap.size, axis=3)
    monkeypatch.setattr(pair_module, "shipped_pair_table", lambda: dataclasses.replace(
        table, excitation_ratio=flat(table.excitation_ratio), added_mass_change=flat(table.added_mass_change),
        damping_change=flat(table.damping_change), drift_change=flat(table.drift_change)))
    cases = floewarp.paper_cases().iloc[[10, 12, 19]].assign(forcing="pair")
    following = floewarp.simulate(cases)
    fixed = floewarp.simulate(cases.assign(pair_gap=0.02))
    assert following.summary["n_collisions"].sum() >= 10
    assert (following.summary["n_collisions"] == fixed.summary["n_collisions"]).all()
    np.testing.assert_allclose(following.events["t"], fixed.events["t"], rtol=0, atol=2e-3)
    np.testing.assert_allclose(following.events["v_col"], fixed.events["v_col"], rtol=1e-3, atol=5e-4)


def test_a_pair_far_apart_follows_the_reference_between_the_table_s_last_nodes():
    """The kernel brackets the running-mean gap among all the table's gap nodes, the last interval
    included: a pair at rest s/D 5 (between the last two nodes, 3.2 and 6.4), never in contact,
    follows the scipy reference of the coupled equations (coefficients interpolated in log s/D
    from the public pair_hydrodynamics at the nodes, the mean gap a continuous state) within
    0.1 mm over 12 s (21 µm measured: the kernel moves the interaction at each step's end, the
    reference continuously), against a surge of 11 cm peak to peak; the interaction bracketed by
    the two nodes below (the mutation pair-gap-bracket-short) puts it 19 mm off."""
    case = pd.DataFrame({"frequency": [1.2], "amplitude": [0.03], "forcing": "pair", "duration": 12.0, "s0": 2.0},
                        index=["far"])
    result = floewarp.simulate(case, rtol=1e-10, atol=1e-12, trajectories=True, sample_rate=50.0)
    complete = floewarp.validate_cases(case)
    row = complete.iloc[0]
    trace = result.trajectories
    reference = reference_run({**{k: v for k, v in row.items() if k in LAB and k not in ("c_m", "M_s", "M_d")},
                               "pair_coefficients": _tabulated(case),
                               "radiation_memory": RADIATION_MEMORY_PERIODS / row["frequency"]},
                              t_eval=trace["t"].to_numpy())
    assert result.summary["n_collisions"].iloc[0] == 0 and not reference["events"]
    assert np.ptp(trace["X1"]) > 0.05
    np.testing.assert_allclose(trace["X1"].to_numpy(), reference["y"][0], rtol=0, atol=1e-4)
    np.testing.assert_allclose(trace["X2"].to_numpy(), reference["y"][1], rtol=0, atol=1e-4)
