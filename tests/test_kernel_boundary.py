"""The boundary between the cases table and the two-disk kernel: one name per parameter from
the table to the kernel, shards that reassemble exactly, and the event log compacted on the
device."""

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest

import floewarp
from floewarp.cases import INPUT_COLUMNS, validate_cases, wave_quantities
from floewarp.engine import cost_order, pack_for_kernel, potential_forcing
from floewarp.kernels import two_disk
from floewarp.paper import paper_cases

#: How far two builds of the two-disk kernel may part on the same case. The CPU builds contract
#: multiply-adds (``kernels/build_options.py``), and the compiler fuses the same source
#: differently where it is inlined into different builds, so the builds differ in the last bits.
#: Under the slope forcing that stays rounding (below 1e-12 relative, measured); the potential and
#: pair forcings' running means and resting contacts carry it further (3e-5 relative under the
#: potential, 5e-3 in event velocities and a few step counts under the pair forcing, measured), so
#: those are held to issue 29's agreement instead: counts equal, event times within 1 ms, the rest
#: within 0.5 %.
ROUNDING = dict(rtol=1e-9, atol=1e-12, time_atol=1e-12, steps=True)
AGREEMENT = dict(rtol=5e-3, atol=1e-6, time_atol=1e-3, steps=False)


def assert_builds_agree(got: pd.DataFrame, expected: pd.DataFrame, rtol: float, atol: float, time_atol: float,
                        steps: bool) -> None:
    """Same columns and rows; every non-float value (collision counts, kinds, statuses, flags, and
    the step counts where ``steps``) exactly; event times ``t`` within time_atol [s]; an event's
    velocities going in, v1 and v2, within rtol of the larger of their own size and the contact's
    approach speed 2 V_col (one disk can meet the other almost at rest: its velocity's own size
    is no scale for it); every other float within rtol relative or atol absolute (NaN where NaN)."""
    got = got.reset_index(drop=True)
    expected = expected.reset_index(drop=True)
    assert list(got.columns) == list(expected.columns) and len(got) == len(expected)
    for column in expected.columns:
        if column.startswith("steps_") and not steps:
            continue
        if column in ("v1", "v2") and "v_col" in expected.columns:
            wanted = expected[column].to_numpy()
            scale = np.maximum(np.abs(wanted), 2.0 * expected["v_col"].to_numpy())
            off = np.abs(got[column].to_numpy() - wanted) > atol + rtol * scale
            assert not off.any(), f"{column}: {off.sum()} of {len(off)} events off by more than {rtol:g} of the approach speed"
        elif pd.api.types.is_float_dtype(expected[column]):
            tolerance = dict(rtol=0.0, atol=time_atol) if column == "t" else dict(rtol=rtol, atol=atol)
            np.testing.assert_allclose(got[column].to_numpy(), expected[column].to_numpy(), err_msg=column,
                                       **tolerance)
        else:
            pd.testing.assert_series_equal(got[column], expected[column], check_exact=True)


def test_packed_fields_are_the_struct_fields_under_the_table_names():
    """pack_cases gives exactly TwoDiskCases' fields; those copied from the table carry the
    table column's name and values (c_d stays c_d, K stays K), and the derived ones are the
    dispersion relation's and the geometry's (W = πD²/4, X2(0) = D + s0); without pair cases the
    pair forcing's 2-D table is one column of zeros per case (no case reads it)."""
    complete = validate_cases(paper_cases().head(5).assign(c_d=[0.1, 0.2, 0.3, 0.4, 0.5], K=[0.0, 1.0, 2.0, 3.0, 4.0]))
    waves = wave_quantities(complete)
    period = 1.0 / waves["frequency"]
    packed = two_disk.pack_cases(complete, waves["wavenumber"], waves["omega"], waves["coth_kh"],
                                 np.zeros(5), period, 1 / 16)
    assert list(packed) == list(two_disk.TwoDiskCases.vars)
    assert set(two_disk.CASE_COLUMNS) <= set(INPUT_COLUMNS)
    assert (set(two_disk.CASE_COLUMNS) | set(two_disk.DERIVED_FIELDS) | set(two_disk.POTENTIAL_FIELDS)
            | {"pair_table"} == set(two_disk.TwoDiskCases.vars))
    np.testing.assert_array_equal(packed["pair_table"], np.zeros((5, 1)))
    for name in two_disk.POTENTIAL_FIELDS:  # the slope forcing, unless the potential one is packed
        np.testing.assert_array_equal(packed[name], 0.0)
    for name in two_disk.CASE_COLUMNS:
        np.testing.assert_array_equal(packed[name], complete[name].to_numpy(dtype=float))
    np.testing.assert_allclose(packed["wetted_area"], np.pi * complete["diameter"] ** 2 / 4, rtol=1e-15)
    np.testing.assert_allclose(packed["rest_position_2"], complete["diameter"] + complete["s0"], rtol=1e-15)
    np.testing.assert_allclose(packed["max_step"], period / 16, rtol=1e-15)
    # The forcing struct the kernel loads uses the same names.
    for name in ("c_m", "c_d", "K", "C", "M_s", "M_d", "kappa", "t_m"):
        assert name in two_disk.DiskForcing.vars


@pytest.mark.parametrize("launch_order", ["cost", "table"])
def test_shards_reassemble_in_case_order_with_trajectories_in_list_order(launch_order):
    """64 cases in 4 CPU shards on 2 threads against each case run alone: every summary value,
    event and trajectory sample is bit for bit the same, including trajectories asked for in an
    order that is not the table's (each shard numbers its own rows), whether the cases are launched
    in the table's order or the cost order (``floewarp.engine.cost_order``, which takes them apart
    and puts them back)."""
    base = paper_cases()
    cases = base.iloc[np.arange(64) % len(base)].reset_index(drop=True)
    cases["phase"] = np.linspace(0, 6, 64)
    cases.index = [f"c{i:02d}" for i in range(64)]
    cases["duration"] = 8.0
    wanted = ["c05", "c50", "c02", "c33"]  # c05 and c02 share a shard, slots 0 and 2
    together = floewarp.simulate(cases, trajectories=wanted, threads=2, event_capacity=3, launch_order=launch_order)
    assert list(together.summary.index) == list(cases.index)
    for label in ["c02", "c05", "c33", "c50", "c63"]:
        alone = floewarp.simulate(cases.loc[[label]], trajectories=[label] if label in wanted else None, threads=1,
                                  event_capacity=3)
        pd.testing.assert_series_equal(together.summary.loc[label], alone.summary.loc[label], check_exact=True)
        pd.testing.assert_frame_equal(together.events[together.events["case"] == label].reset_index(drop=True),
                                      alone.events.reset_index(drop=True), check_exact=True)
        if label in wanted:
            pd.testing.assert_frame_equal(
                together.trajectories[together.trajectories["case"] == label].reset_index(drop=True),
                alone.trajectories.reset_index(drop=True), check_exact=True)


def _cuda_available() -> bool:
    from floewarp.device import warp
    return warp().is_cuda_available()


@pytest.mark.skipif(not _cuda_available(), reason="needs a CUDA device (CI has none; run it on the GPU machine)")
@pytest.mark.parametrize("launch_order", ["table", "cost"])
def test_gpu_chunks_give_the_tables_of_one_launch(launch_order):
    """On a GPU, 64 cases in 16 chunks (a progress bar splits a run so) against one launch of all
    64: the summary, the events and the traces are bit for bit the same. Each chunk is uploaded
    through pinned buffers reused two chunks later, behind the running kernel, and its tables are
    built while the next chunk runs (``engine._launch``); none of that may change a value."""
    base = paper_cases()
    cases = base.iloc[np.arange(64) % len(base)].reset_index(drop=True)
    cases["phase"] = np.linspace(0, 6, 64)
    cases.index = [f"c{i:02d}" for i in range(64)]
    cases["duration"] = 8.0
    wanted = ["c05", "c50", "c02", "c33"]
    chunked = floewarp.simulate(cases, device="cuda", trajectories=wanted, progress=True, event_capacity=3,
                                launch_order=launch_order)
    whole = floewarp.simulate(cases, device="cuda", trajectories=wanted, progress=False, event_capacity=3,
                              launch_order=launch_order)
    assert chunked.summary["n_collisions"].sum() > 0
    pd.testing.assert_frame_equal(chunked.summary, whole.summary, check_exact=True)
    pd.testing.assert_frame_equal(chunked.events, whole.events, check_exact=True)
    pd.testing.assert_frame_equal(chunked.trajectories, whole.trajectories, check_exact=True)


class _Recorder:
    """Stands in for ``engine._ResultAssembly`` in ``engine._launch``: keeps each shard's outputs."""

    def __init__(self):
        self.parts = []

    def derive(self):
        pass

    def add(self, start, stop, raw):
        self.parts.append((start, stop, raw))


def test_the_tables_do_not_depend_on_how_the_host_splits_its_work():
    """The host's tables from the same shard outputs, built in one block on one thread, and in
    blocks of 5 cases shared among 3 threads (as a GPU run builds them, ``engine.BLOCK_CASES``
    at a time on the host's cores), are bit for bit the same, and are ``simulate``'s: the cases
    written at their table rows in the cost order, the events scattered into the table's order."""
    from floewarp import engine
    base = paper_cases()
    cases = base.iloc[np.arange(300) % len(base)].reset_index(drop=True)
    cases["phase"] = np.linspace(0, 6, 300)
    cases.index = [f"c{i:03d}" for i in range(300)]
    cases["duration"] = 10.0
    options = engine.resolve_options(None, {"event_capacity": 4})
    complete, waves, _ = engine.check_cases(cases, options)
    potential = engine.potential_forcing(complete, waves)
    slot_of, slots, sample_count = engine._trajectory_slots(complete, ["c007", "c290"], options.sample_rate)
    packed, steady_start = engine.pack_for_kernel(complete, waves, potential, options)
    order = engine.cost_order(packed)
    assert order is not None
    recorder = _Recorder()
    engine._launch(packed, engine.resolve_device("cpu"), options, slots, sample_count, {}, 0.0, 2, recorder,
                   order=order)
    assert len(recorder.parts) > 1
    results = []
    for threads, block_cases in [(1, 10**9), (3, 5)]:
        with ThreadPoolExecutor(threads) as pool:
            assembly = engine._ResultAssembly(complete, waves, potential, steady_start, options.event_capacity, slots,
                                              sample_count, order, pool=pool if threads > 1 else None,
                                              block_cases=block_cases)
            for part in recorder.parts[::-1]:  # in any order the shards come back
                assembly.add(*part)
            results.append(assembly.finish(1.0 / options.sample_rate, slot_of, {}))
    direct = floewarp.simulate(cases, trajectories=["c007", "c290"], event_capacity=4)
    assert direct.summary["n_collisions"].sum() > 100
    for result in results:
        pd.testing.assert_frame_equal(result.summary, direct.summary, check_exact=True)
        pd.testing.assert_frame_equal(result.events, direct.events, check_exact=True)
        pd.testing.assert_frame_equal(result.trajectories, direct.trajectories, check_exact=True)


def test_event_log_is_compacted_to_the_logged_events():
    """With room for 2 events per case, each case's table rows are its first min(n_collisions, 2)
    collisions in time order (k = 0, 1), the rest counted as dropped, and a larger log gives the
    same first two."""
    cases = paper_cases().loc[["a20_f1", "a20_f1.3", "a10_f0.5"]].assign(duration=20.0)
    small = floewarp.simulate(cases, event_capacity=2)
    large = floewarp.simulate(cases, event_capacity=64)
    for label, row in small.summary.iterrows():
        logged = small.events[small.events["case"] == label]
        assert len(logged) == min(row["n_collisions"], 2) == row["events_logged"]
        assert row["events_dropped"] == max(row["n_collisions"] - 2, 0)
        first = large.events[large.events["case"] == label].head(2)
        np.testing.assert_array_equal(logged[["k", "t", "v1", "v2"]].to_numpy(), first[["k", "t", "v1", "v2"]].to_numpy())


def test_the_lean_kernel_gives_the_whole_kernels_results_on_the_cases_it_takes():
    """The lean build of the two-disk kernel (no rafting, no overwash damping, no potential or
    pair forcing: branches chosen at build time) is the whole kernel on the cases it takes. The
    paper's 22 conditions (edge barriers, the slope forcing) and two with barriers low enough to
    be overwashed (the overwash clock on), run alone, take the lean kernel; with one barrier-free case in the same shard, the whole one.
    Every collision and step count, event kind and status of the 24 is the same both ways, under
    dopri5 and under RK4, and every float (statistics, event times and velocities, trajectory
    samples) the same but for rounding (``ROUNDING``): no physics differs."""
    paper = paper_cases().assign(duration=20.0, edge_barrier=True, barrier_height=0.05)
    # Low barriers: water over them, so the overwash clock runs (the lean kernel keeps it).
    low = paper.loc[["a40_f1.3", "a40_f1"]].assign(barrier_height=0.002)
    low.index = ["low_barrier_1.3", "low_barrier_1"]
    paper = pd.concat([paper, low])
    free = paper.iloc[[15]].assign(edge_barrier=False)
    free.index = ["no_barrier"]
    mixed = pd.concat([paper, free])
    for table, lean in ((paper, True), (mixed, False)):
        complete = validate_cases(table)
        waves = wave_quantities(complete)
        packed = two_disk.pack_cases(complete, waves["wavenumber"], waves["omega"], waves["coth_kh"],
                                     np.zeros(len(table)), 1.0 / waves["frequency"], 1 / 16)
        assert two_disk.lean_cases(packed, slice(None)) is lean
        assert (two_disk.kernel_for(packed, slice(None)) is two_disk.integrate_two_disk_lean) is lean
    wanted = ["a20_f1.5", "a40_f1"]
    for method in ("dopri5", "rk4"):
        alone = floewarp.simulate(paper, method=method, trajectories=wanted, threads=1, event_capacity=8)
        beside = floewarp.simulate(mixed, method=method, trajectories=wanted, threads=1, event_capacity=8,
                                   launch_order="table")
        assert (alone.summary["n_collisions"] > 0).any()
        assert (alone.summary.loc[low.index, "overwash_fraction"] > 0.5).all()
        assert_builds_agree(beside.summary.loc[paper.index], alone.summary, **ROUNDING)
        assert_builds_agree(beside.events[beside.events["case"] != "no_barrier"], alone.events, **ROUNDING)
        assert_builds_agree(beside.trajectories, alone.trajectories, **ROUNDING)


def test_the_barrier_kernel_gives_the_whole_kernels_results_under_the_potential_forcings():
    """The barrier build (no rafting and no overwash damping, but the potential and pair forcings'
    running means and the pair table followed along the mean gap) is the whole kernel on the cases
    it takes: the paper's 22 conditions under the potential and the pair forcing, run alone, take it
    (and not the lean one); beside one barrier-free case in the same shard they take the whole
    kernel. Every collision count, kind and status is the same both ways, under dopri5 and RK4; event
    times agree within 1 ms and every other float within 0.5 % (``AGREEMENT``: the forcings carry
    the builds' different roundings further than the slope forcing does), and the potential cases,
    which carry it least, to 1e-4 relative (3e-5 measured, in min_gap)."""
    potential = paper_cases().assign(duration=20.0, forcing="potential")
    pair = paper_cases().assign(duration=20.0, forcing="pair")
    pair.index = [f"pair_{label}" for label in pair.index]
    cases = pd.concat([potential, pair]).assign(edge_barrier=True)
    # One barrier-free case at each end: the CPU's two shards of the 46 both hold one.
    free = cases.iloc[[5, 30]].assign(edge_barrier=False)
    free.index = ["no_barrier", "no_barrier_2"]
    mixed = pd.concat([free.iloc[:1], cases, free.iloc[1:]])
    complete = validate_cases(cases)
    waves = wave_quantities(complete)
    packed = two_disk.pack_cases(complete, waves["wavenumber"], waves["omega"], waves["coth_kh"], np.zeros(len(cases)),
                                 1.0 / waves["frequency"], 1 / 16, potential_forcing(complete, waves)["packed"])
    assert two_disk.barrier_cases(packed, slice(None)) and not two_disk.lean_cases(packed, slice(None))
    wanted = ["a20_f1.5", "pair_a40_f1"]
    for method in ("dopri5", "rk4"):
        alone = floewarp.simulate(cases, method=method, trajectories=wanted, threads=1, event_capacity=8)
        # In the table's order each of the shards holds a barrier-free case (in the cost order
        # they would share the first shard and leave the others to the barrier build).
        beside = floewarp.simulate(mixed, method=method, trajectories=wanted, threads=1, event_capacity=8,
                                   launch_order="table")
        assert (alone.summary["n_collisions"] > 0).sum() >= 10
        assert_builds_agree(beside.summary.loc[cases.index], alone.summary, **AGREEMENT)
        assert_builds_agree(beside.events[~beside.events["case"].isin(free.index)], alone.events, **AGREEMENT)
        assert_builds_agree(beside.trajectories, alone.trajectories, **AGREEMENT)
        assert_builds_agree(beside.summary.loc[potential.index], alone.summary.loc[potential.index],
                            **dict(AGREEMENT, rtol=1e-4, atol=1e-9))


def test_the_cost_order_groups_the_builds_and_puts_the_costly_cases_first():
    """``cost_order`` launches the whole build's cases first, then the barrier build's, then the
    lean build's, each group in decreasing fewest steps (duration over the step cap) and, among
    equals, decreasing steepness a k; a table already in that order is launched as it is (None)."""
    paper = paper_cases().assign(duration=20.0, edge_barrier=True, forcing="slope")
    free = paper.iloc[[3, 17]].assign(edge_barrier=False)
    free.index = ["free_3", "free_17"]
    potential = paper.iloc[[2, 9, 20]].assign(forcing="potential")
    potential.index = ["potential_2", "potential_9", "potential_20"]
    long = paper.iloc[[0]].assign(duration=100.0)  # 50 periods at 0.5 Hz; the others at most 30
    long.index = ["long_0"]
    table = pd.concat([paper, free, potential, long])
    complete = validate_cases(table)
    waves = wave_quantities(complete)
    packed, _ = pack_for_kernel(complete, waves, potential_forcing(complete, waves), floewarp.SimulateOptions())
    order = cost_order(packed)
    builds = two_disk.case_builds(packed)[order]
    assert list(builds) == sorted(builds)  # whole, then barrier, then lean
    assert set(complete.index[order[:2]]) == {"free_3", "free_17"}
    assert set(complete.index[order[2:5]]) == set(potential.index)
    assert complete.index[order[5]] == "long_0"  # the most steps of the lean cases
    fewest = (packed["duration"] / packed["max_step"])[order]
    steep = (packed["amplitude"] * packed["wavenumber"])[order]
    for group in (builds == two_disk.BUILD_LEAN, builds == two_disk.BUILD_BARRIERS):
        assert np.all(np.diff(fewest[group]) <= 0)
        ties = np.diff(fewest[group]) == 0
        assert np.all(np.diff(steep[group])[ties] <= 0)
    assert cost_order({name: values[order] for name, values in packed.items()}) is None


def test_the_launch_order_changes_no_case():
    """A table of every kind of case (the paper's, barrier-free ones that raft, the potential and
    pair forcings, overwash damping, a few traced), shuffled, run in the table's order and in the
    cost order on 2 CPU threads: the same collision counts, kinds, steps and statuses, and every
    float the same to rounding (``ROUNDING``) under the slope forcing and within ``AGREEMENT``
    under the others: in the cost order a case may run a leaner build of the same kernel than the
    shard of the table's order gave it, no other physics. The tables keep the table's order."""
    paper = paper_cases().assign(duration=15.0, edge_barrier=True, forcing="slope", overwash_damping=0.0, phase=0.0)
    free = paper.iloc[[4, 12, 19]].assign(edge_barrier=False)
    free.index = [f"free_{label}" for label in free.index]
    damped = paper.iloc[[15, 21]].assign(edge_barrier=False, overwash_damping=0.5)
    damped.index = [f"damped_{label}" for label in damped.index]
    potential = paper.iloc[[10, 14]].assign(forcing="potential")
    potential.index = [f"potential_{label}" for label in potential.index]
    pair = paper.iloc[[11, 18]].assign(forcing="pair")
    pair.index = [f"pair_{label}" for label in pair.index]
    shifted = paper.assign(phase=1.0)
    shifted.index = [f"shifted_{label}" for label in shifted.index]
    table = pd.concat([paper, shifted, free, damped, potential, pair])
    table = table.iloc[np.random.default_rng(7).permutation(len(table))]
    wanted = ["pair_a40_f1", "a40_f1.3", "free_a40_f1.1"]
    runs = {order: floewarp.simulate(table, trajectories=wanted, threads=2, event_capacity=16, launch_order=order)
            for order in ("table", "cost")}
    cost, plain = runs["cost"], runs["table"]
    assert list(cost.summary.index) == list(table.index)
    # Three shards: in the table's order each holds a barrier-free case and runs the whole build;
    # in the cost order those share the first, and the other two run the lean build.
    complete = validate_cases(table)
    waves = wave_quantities(complete)
    packed, _ = pack_for_kernel(complete, waves, potential_forcing(complete, waves), floewarp.SimulateOptions())
    bounds = np.linspace(0, len(table), 4).astype(int)
    order = cost_order(packed)
    shards = list(zip(bounds[:-1], bounds[1:]))
    assert [two_disk.kernel_for(packed, slice(a, b)) for a, b in shards] == [two_disk.integrate_two_disk] * 3
    assert [two_disk.kernel_for(packed, order[a:b]) for a, b in shards] == [
        two_disk.integrate_two_disk, two_disk.integrate_two_disk_lean, two_disk.integrate_two_disk_lean]
    slope = ~table.index.str.startswith(("potential_", "pair_"))
    assert not cost.summary[slope].equals(plain.summary[slope])  # other builds: not the same bits
    assert_builds_agree(cost.summary[slope], plain.summary[slope], **ROUNDING)
    assert_builds_agree(cost.summary, plain.summary, **AGREEMENT)
    assert_builds_agree(cost.events, plain.events, **AGREEMENT)
    assert_builds_agree(cost.trajectories, plain.trajectories, **AGREEMENT)


def test_an_unknown_launch_order_is_refused_before_anything_runs():
    """simulate and check_simulation refuse a launch order they do not know, naming the option and
    the allowed orders."""
    cases = paper_cases().head(2)
    for call in (floewarp.simulate, floewarp.check_simulation):
        with pytest.raises(ValueError, match=r"option 'launch_order' = 'fastest' unknown; allowed \['cost', 'table'\]"):
            call(cases, launch_order="fastest")


def test_the_tracker_only_observes():
    """The simulated tracker measures and never steers: with it off (tracking_rate 0, its ring one
    column instead of one per case) the paper's cases give the same bits in every other output and
    event, and no tracked V_col (NaN); with it on, each case with collisions has one."""
    cases = paper_cases().assign(duration=20.0)
    on = floewarp.simulate(cases, threads=2, event_capacity=8)
    off = floewarp.simulate(cases, threads=2, event_capacity=8, tracking_rate=0.0)
    tracked = ["v_col_tracked_mean", "v_col_tracked_max"]
    pd.testing.assert_frame_equal(off.summary.drop(columns=tracked), on.summary.drop(columns=tracked), check_exact=True)
    pd.testing.assert_frame_equal(off.events, on.events, check_exact=True)
    assert off.summary[tracked].isna().all().all()
    collided = on.summary["n_collisions"] > 0
    assert collided.sum() >= 10 and on.summary.loc[collided, tracked].notna().all().all()


#: Run in a fresh process (``test_threads_load_each_kernel_module_once``): Warp's first load of a
#: module is made slow (0.3 s), so that two threads making their first launches into it at once
#: would both load it, and every load is recorded by module name.
FIRST_LAUNCHES_IN_THREADS = r"""
import json, sys, time
import pandas as pd
from warp._src import context
import floewarp

loads = []
original_load = context.Module.load

def recorded_load(self, device, *args, **kwargs):
    if not self.execs:  # no build of this module loaded yet: this call loads one
        loads.append(self.name)
        time.sleep(0.3)
    return original_load(self, device, *args, **kwargs)

context.Module.load = recorded_load
which = sys.argv[1]
if which == "chains":
    chains = pd.DataFrame(dict(floe_count=[10_000, 10_000], boundary="periodic", frequency=1.0, amplitude=0.01,
                               concentration=0.9, duration=0.01))
    floewarp.simulate_chains(chains, threads=2)
else:
    cases = pd.concat([floewarp.paper_cases().assign(duration=2.0)] * 8, ignore_index=True)  # 11 shards
    floewarp.simulate(cases, threads=2)
print(json.dumps(loads))
"""


@pytest.mark.parametrize("which, module", [("chains", "floewarp.kernels.chain"), ("two_disk", "floewarp.kernels.two_disk")])
def test_threads_load_each_kernel_module_once(which, module, tmp_path):
    """Claim: on a multi-core CPU, the threads of one call (the chain groups of simulate_chains,
    the shards of simulate) launch into a kernel module that is loaded once, before them. Warp
    loads a module at its first launch without a lock; when two threads each loaded it, the second
    load freed the first's code under its running kernel and the process died (a segmentation
    fault in 11 of 15 fresh processes of ``studies/chain_benchmark.py --forcing-ratio --quick``).
    In a fresh process whose first loads are slowed down, each module is loaded exactly once."""
    import json
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", FIRST_LAUNCHES_IN_THREADS, which], capture_output=True, text=True,
                          timeout=240, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    loads = json.loads(done.stdout.strip().splitlines()[-1])
    assert loads.count(module) == 1, loads
