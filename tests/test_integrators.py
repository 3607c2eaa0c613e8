"""Integrator properties: RK4 convergence order, step-size independence of contacts,
batch independence and bit-for-bit reruns."""

import numpy as np
import pandas as pd

import floewarp

NO_COLLISION = dict(frequency=1.0, amplitude=0.0086, c_d=0.003, duration=10.0)  # a10_f1: regime I


def _final_state(result):
    return result.trajectories.iloc[-1][["X1", "X2", "V1", "V2"]].to_numpy(dtype=float)


def test_rk4_converges_at_fourth_order():
    """Fixed-step RK4 end-state errors fall by ~2^4 per halving of dt (observed order 3.6–4.4),
    measured against tight Dormand–Prince on a collision-free 10 s record."""
    cases = pd.DataFrame([NO_COLLISION], index=["c"])
    exact = _final_state(floewarp.simulate(cases, rtol=1e-13, atol=1e-15, trajectories=True, sample_rate=10))
    errors = []
    for dt in (0.02, 0.01, 0.005):
        approx = _final_state(floewarp.simulate(cases, method="rk4", dt=dt, trajectories=True, sample_rate=10))
        errors.append(np.max(np.abs(approx - exact)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.6) & (orders < 4.4)), (errors, orders)


def test_dopri5_error_follows_tolerance():
    """Tightening rtol by 1000× cuts the Dormand–Prince end-state error by at least 10× (with the
    step cap loose, so the error control, not the cap, sets the steps)."""
    cases = pd.DataFrame([NO_COLLISION], index=["c"])
    options = dict(trajectories=True, sample_rate=10, max_step_periods=0.25)
    exact = _final_state(floewarp.simulate(cases, rtol=1e-13, atol=1e-15, **options))
    loose = _final_state(floewarp.simulate(cases, rtol=1e-4, atol=1e-7, **options))
    tight = _final_state(floewarp.simulate(cases, rtol=1e-7, atol=1e-10, **options))
    assert np.max(np.abs(tight - exact)) * 10 < np.max(np.abs(loose - exact))


def test_contacts_do_not_depend_on_step_size(paper_result):
    """Contact is located inside the step: collision times and V_col barely move when the step cap
    shrinks 8×, and fixed-step RK4 finds the same collisions (no collision stepped over or counted twice)."""
    from floewarp.paper import paper_cases

    cases = paper_cases().loc[["a20_f1", "a40_f1.1", "a20_f1.5"]]
    fine = floewarp.simulate(cases, max_step_periods=1 / 128)
    rk4 = floewarp.simulate(cases, method="rk4", dt=2e-4)
    def ordered(events):
        return events[events["case"].isin(cases.index)].sort_values(["case", "k"]).reset_index(drop=True)

    base = ordered(paper_result.events)
    assert len(base) > 20
    for other in (fine.events, rk4.events):
        other = ordered(other)
        assert list(other["case"]) == list(base["case"])
        np.testing.assert_allclose(other["t"], base["t"], atol=2e-3)
        np.testing.assert_allclose(other["v_col"], base["v_col"], rtol=1e-2)


def test_batch_member_equals_case_run_alone(random_cases):
    """Member k of a batch gives exactly (bit for bit) the result of that case run alone."""
    batch = floewarp.simulate(random_cases)
    for label in random_cases.index[[3, 10, 17]]:
        alone = floewarp.simulate(random_cases.loc[[label]])
        pd.testing.assert_frame_equal(alone.summary, batch.summary.loc[[label]])
        pd.testing.assert_frame_equal(alone.events.reset_index(drop=True),
                                      batch.events[batch.events["case"] == label].reset_index(drop=True))


def test_rerun_is_bit_identical(random_cases):
    """Two runs of the same table on the same device give identical bits."""
    first = floewarp.simulate(random_cases, trajectories=list(random_cases.index[:2]))
    second = floewarp.simulate(random_cases, trajectories=list(random_cases.index[:2]))
    pd.testing.assert_frame_equal(first.summary, second.summary, check_exact=True)
    pd.testing.assert_frame_equal(first.events, second.events, check_exact=True)
    pd.testing.assert_frame_equal(first.trajectories, second.trajectories, check_exact=True)


def test_cpu_thread_shards_give_the_same_bits(random_cases):
    """Sharding the batch over CPU threads (one Warp launch per shard) changes no bit of the tables."""
    cases = pd.concat([random_cases] * 3)
    cases.index = [f"{label}_{i}" for i, label in enumerate(cases.index)]
    chosen = list(cases.index[[5, 40, 70]])
    one = floewarp.simulate(cases, threads=1, trajectories=chosen, sample_rate=20)
    two = floewarp.simulate(cases, threads=2, trajectories=chosen, sample_rate=20)
    assert one.timings["threads"] == 1 and two.timings["threads"] == 2
    pd.testing.assert_frame_equal(one.summary, two.summary, check_exact=True)
    pd.testing.assert_frame_equal(one.events, two.events, check_exact=True)
    pd.testing.assert_frame_equal(one.trajectories, two.trajectories, check_exact=True)
