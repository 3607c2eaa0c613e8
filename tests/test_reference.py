"""floewarp against an independent float64 scipy reference written from the paper's equations."""

import numpy as np
import pandas as pd
import pytest

import floewarp
from scipy_reference import reference_run_pressed, reference_runs

SAMPLE_RATE = 200.0


@pytest.fixture(scope="module")
def both(random_cases):
    result = floewarp.simulate(random_cases, trajectories=True, sample_rate=SAMPLE_RATE)
    durations = set(random_cases["duration"])
    assert len(durations) == 1
    t_eval = np.arange(0.0, durations.pop() + 1e-9, 1.0 / SAMPLE_RATE)
    runs = reference_runs([row.to_dict() for _, row in random_cases.iterrows()], t_eval=t_eval)
    return result, dict(zip(random_cases.index, runs))


def test_random_cases_cover_collisions(both):
    """The random set exercises the contact code: most cases collide, several many times."""
    _, references = both
    counts = [len(r["events"]) for r in references.values()]
    assert sum(c > 0 for c in counts) >= 12
    assert max(counts) >= 4


def test_same_number_of_collisions(both):
    """Eq. 5/14 with Eq. 12: the same collision count as scipy's solve_ivp with exact events, case by case."""
    result, references = both
    for label, reference in references.items():
        assert result.summary.loc[label, "n_collisions"] == len(reference["events"]), label


def test_collision_times_and_velocities(both):
    """Each collision time within 2 ms and each V_col (Eq. 13) within 1 % of the reference."""
    result, references = both
    for label, reference in references.items():
        events = result.events[result.events["case"] == label]
        if not reference["events"]:
            continue
        times = np.array([e[0] for e in reference["events"]])
        v_col = np.array([0.5 * abs(e[1] - e[2]) for e in reference["events"]])
        np.testing.assert_allclose(events["t"].to_numpy(), times, rtol=0, atol=2e-3, err_msg=label)
        np.testing.assert_allclose(events["v_col"].to_numpy(), v_col, rtol=1e-2, err_msg=label)


def test_positions_before_first_collision(both):
    """Disk positions sampled at 200 Hz agree within 0.1 mm with the reference up to the first collision."""
    result, references = both
    for label, reference in references.items():
        trajectory = result.trajectories[result.trajectories["case"] == label]
        n = len(reference["t"])
        assert n > 0
        np.testing.assert_allclose(trajectory["t"].to_numpy()[:n], reference["t"], atol=1e-12)
        for column, row in (("X1", 0), ("X2", 1)):
            np.testing.assert_allclose(trajectory[column].to_numpy()[:n], reference["y"][row], rtol=0, atol=1e-4,
                                       err_msg=f"{label} {column}")


STEP_COUNT_CASES = ["a10_f0.5", "a10_f1", "a20_f1", "a40_f0.5", "a20_f1.5", "a10_f1.3"]


def test_step_counts_match_scipy_rk45_at_the_same_tolerance():
    """The adaptive integrator is Dormand–Prince 5(4) with ode45's error norm and step control, so on
    paper conditions (with and without collisions) at the default rtol = 1e-8, atol = 1e-10 and
    step cap T/16 it accepts within 3 % of the steps scipy's RK45 (the same pair) accepts, and
    rejects within 20 % (or 10 steps) of its rejections. A wrong tableau or error weight still
    converges but takes far more steps (a typo in one error weight: 458×)."""
    cases = floewarp.validate_cases(floewarp.paper_cases()).loc[STEP_COUNT_CASES]
    summary = floewarp.simulate(cases).summary
    inputs = [{k: v for k, v in row.items() if not k.startswith("paper_")} for _, row in cases.iterrows()]
    references = reference_runs(inputs, rtol=1e-8, atol=1e-10, method="RK45", max_step_periods=1 / 16)
    for label, reference in zip(cases.index, references):
        # scipy evaluates the right-hand side 6 times per attempted step (FSAL) and twice per restart
        # (start of each segment between the transient's end, the collisions and the record's end).
        segments = len(reference["events"]) + 2
        attempted = (reference["evaluations"] - 2 * segments) / 6
        rejected = attempted - reference["steps_accepted"]
        assert summary.loc[label, "n_collisions"] == len(reference["events"]), label
        np.testing.assert_allclose(summary.loc[label, "steps_accepted"], reference["steps_accepted"], rtol=0.03, err_msg=label)
        assert abs(summary.loc[label, "steps_rejected"] - rejected) <= max(10, 0.2 * rejected), (label, rejected)


def test_pressed_disks_come_to_resting_contact():
    """Disks pressed together by a steady force (a negative scattering force of Eq. 15 pushing disk 1
    down-wave and disk 2 up-wave, against their moorings; a drift force M_d as well) on a flat sea,
    with ε = 0: after the one real collision they rest in contact, each step's contact applied as a
    resting impulse. Against the scipy reference that moves the pressed pair as one body until its
    contact force vanishes: the same single collision (time within 2 ms, V_col within 1 %), the
    positions at 200 Hz within 0.05 mm over the whole record, and the overlap never more than one
    step's free flight allows, ½ |ΔẌ| h² < 0.1 mm (without the correction it grows to 2 cm)."""
    cases = pd.DataFrame({"amplitude": 0.0, "restitution": 0.0, "M_s": [-0.02, -0.02], "M_d": [0.01, 0.0],
                          "K": [0.32, 0.6], "t_s": 2.0, "t_m": [1.0, 15.0], "kappa": [10.0, 0.5], "duration": 30.0},
                         index=["pressed", "slowly_pressed"])
    result = floewarp.simulate(cases, trajectories=True, sample_rate=SAMPLE_RATE)
    summary = result.summary
    assert (summary["resting_contacts"] > 100).all()
    assert (summary["n_collisions"] == 1).all()
    assert (summary["min_gap"] > -1e-4).all(), summary["min_gap"]
    t_eval = np.arange(0.0, 30.0 + 1e-9, 1.0 / SAMPLE_RATE)
    for label, row in cases.iterrows():
        reference = reference_run_pressed(row.to_dict(), t_eval)
        (t_ref, v1_ref, v2_ref), = reference["events"]
        event = result.events[result.events["case"] == label].iloc[0]
        assert abs(event["t"] - t_ref) < 2e-3
        np.testing.assert_allclose(event["v_col"], 0.5 * (v1_ref - v2_ref), rtol=1e-2)
        trajectory = result.trajectories[result.trajectories["case"] == label]
        for column, index in (("X1", 0), ("X2", 1)):
            np.testing.assert_allclose(trajectory[column].to_numpy(), reference["y"][index], rtol=0, atol=5e-5,
                                       err_msg=f"{label} {column}")
        steady = reference["t"] >= summary.loc[label, "steady_start"]
        gap = reference["y"][1] - reference["y"][0] - 0.4
        np.testing.assert_allclose(summary.loc[label, "separation_mean"], gap[steady].mean(), atol=5e-5)
