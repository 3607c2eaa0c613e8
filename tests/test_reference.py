"""floewarp against an independent float64 scipy reference written from the paper's equations."""

import numpy as np
import pytest

import floewarp
from scipy_reference import reference_run

SAMPLE_RATE = 200.0


@pytest.fixture(scope="module")
def both(random_cases):
    result = floewarp.simulate(random_cases, trajectories=True, sample_rate=SAMPLE_RATE)
    references = {}
    for label, row in random_cases.iterrows():
        t_eval = np.arange(0.0, row["duration"] + 1e-9, 1.0 / SAMPLE_RATE)
        references[label] = reference_run(row.to_dict(), t_eval=t_eval)
    return result, references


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
