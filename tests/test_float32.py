"""The opt-in float32 build of the two-disk kernel (issue 29 §3): the same source files as the
float64 build, agreeing with float64 in distribution over a random ensemble, with the wave's phase
kept in float64, and refusing tolerances float32 cannot hold."""

import json
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import warp as wp

import floewarp
from floewarp.kernels import precision as float64_precision
from floewarp.kernels import two_disk
from floewarp.kernels.float32 import precision as float32_precision
from floewarp.kernels.float32 import two_disk as float32_two_disk
from floewarp.options import FLOAT32_TOLERANCES, SimulateOptions

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "studies"))
from float32_agreement import COMPARED, agreement, lab_ensemble  # noqa: E402

#: The ensemble's size (the issue's "at least 10⁴ random cases") and records: 40 s with a 20 s
#: steady window, the paper's 60 s and 30 s shortened to keep the suite's time.
ENSEMBLE_CASES = 10_000
ENSEMBLE_DURATION = 40.0


@pytest.fixture(scope="module")
def ensemble():
    """The seeded random lab ensemble (``studies/float32_agreement.py: lab_ensemble``, one pair in
    ten without barriers) in float64 at the default tolerances and in float32."""
    cases = lab_ensemble(ENSEMBLE_CASES, duration=ENSEMBLE_DURATION)
    window = ENSEMBLE_DURATION / 2
    reference = floewarp.simulate(cases, steady_window=window, progress=False).summary
    candidate = floewarp.simulate(cases, options=SimulateOptions.float32(steady_window=window), progress=False).summary
    return reference, candidate


def test_float32_is_the_float64_source_built_again():
    """One code path: the float32 kernel module is the float64 module's own file, imported under
    floewarp.kernels.float32, with float32 for positions, velocities and forces and float64 for
    time, the wave's phase inputs and the outputs."""
    assert Path(float32_two_disk.__file__) == Path(two_disk.__file__)
    assert float32_precision.real is wp.float32 and float64_precision.real is wp.float64
    fields = float32_two_disk.TwoDiskCase.vars
    assert fields["diameter"].type is wp.float32 and fields["duration"].type is wp.float64
    forcing = float32_two_disk.DiskForcing.vars
    assert forcing["omega"].type is wp.float64 and forcing["mass"].type is wp.float32
    assert two_disk.TwoDiskCase.vars["diameter"].type is wp.float64
    # The outputs leave the device as float64 in both builds (no conversion on the host).
    outputs = float32_two_disk.TwoDiskOutputs.vars
    assert outputs["v_col_sum"].type.dtype is wp.float64 and outputs["trajectory"].type.dtype is wp.vec4d


def test_float32_agrees_with_float64_in_distribution(ensemble):
    """Over 10⁴ random lab cases (a/s0 0.1–3, λ/D 1.5–15, random phase and restitution, a tenth
    without barriers), float32 at its tolerances against float64 at the defaults: the regime agrees
    in at least 99 % of the cases (the issue's bound), no more cases fail, and the distributions of
    n_collisions, f_col and the mean and largest V_col lie within a Kolmogorov–Smirnov distance of
    0.01 of float64's, with medians within 0.5 % and means within 1 %. Measured on the day it was
    written: 99.84 %, KS ≤ 0.002 (float64 at float32's tolerances does as well against the
    defaults: the tolerance, not the precision, sets the difference)."""
    reference, candidate = ensemble
    report = agreement(reference, candidate)
    assert report["regime_agreement"] >= 0.99, report
    assert report["failed_candidate"] <= report["failed_reference"] + 1e-3, report
    for column in COMPARED:
        numbers = report[column]
        assert numbers["ks"] <= 0.01, (column, numbers)
        assert numbers["median_candidate"] == pytest.approx(numbers["median_reference"], rel=5e-3), (column, numbers)
        assert numbers["mean_candidate"] == pytest.approx(numbers["mean_reference"], rel=1e-2), (column, numbers)
    assert (candidate["regime"].value_counts(normalize=True) - reference["regime"].value_counts(normalize=True)).abs().max() < 0.01
    # The ensemble covers what float32 must carry: every regime, rafting and collisions aplenty.
    assert set(reference["regime"]) >= {"I", "II", "III"}
    assert reference["n_rafting"].sum() > 0 and candidate["n_rafting"].sum() > 0
    assert candidate["n_rafting"].sum() == pytest.approx(reference["n_rafting"].sum(), rel=0.02)
    assert candidate["overwash_fraction"].mean() == pytest.approx(reference["overwash_fraction"].mean(), rel=0.02)
    assert candidate.select_dtypes("number").dtypes.map(lambda dtype: dtype != np.float32).all()


def test_float32_keeps_the_wave_phase_in_float64():
    """Over a 3 000 s record (ωt up to 2.8 × 10⁴ rad) two moored disks that never touch follow
    float64's trajectory within 1 µm in float32, as closely at the end as at the start: the phase
    kx − ωt + φ₀ is formed and reduced in float64. Formed in float32 instead, it is off by up to
    10⁻³ rad by the end, and the trajectories part by 15–160 µm, growing with time (measured)."""
    cases = floewarp.paper_cases().loc[["a10_f0.5", "a10_f1.5"]].assign(duration=3000.0)
    options = SimulateOptions.float32(sample_rate=1.0)
    single = floewarp.simulate(cases, options=options, trajectories=True).trajectories
    double = floewarp.simulate(cases, options=options.replace(precision="float64"), trajectories=True).trajectories
    assert len(single) == len(double) == 2 * 3001
    for column in ("X1", "X2"):
        difference = np.abs(single[column].to_numpy() - double[column].to_numpy())
        assert difference.max() < 1e-6, (column, difference.max())
        assert np.ptp(double[column]) > 0.02  # the disks do surge by centimetres


def test_float32_refuses_tolerances_below_its_resolution():
    """float32 resolves about 6e-8 of a value: rtol below 1e-6 or atol below 1e-8 would ask the
    error control for less than the round-off, so the option record refuses them, naming the option
    and the allowed range; SimulateOptions.float32() gives the tightest it holds."""
    with pytest.raises(ValueError, match=r"option 'rtol' = 1e-08 is below what precision='float32' resolves; "
                                         r"allowed \[1e-06, 0.01\]"):
        SimulateOptions(precision="float32")
    with pytest.raises(ValueError, match=r"option 'atol'"):
        SimulateOptions(precision="float32", rtol=1e-6)
    with pytest.raises(ValueError, match=r"option 'precision' = 'float16' unknown; allowed \['float64', 'float32'\]"):
        SimulateOptions(precision="float16")
    options = SimulateOptions.float32()
    assert (options.precision, options.rtol, options.atol) == ("float32", FLOAT32_TOLERANCES["rtol"],
                                                               FLOAT32_TOLERANCES["atol"])
    with pytest.raises(ValueError, match="option 'rtol'"):
        floewarp.simulate(floewarp.paper_cases().head(1), precision="float32")


@pytest.mark.parametrize("forcing", ["potential", "pair"])
def test_float32_follows_float64_under_the_potential_forcings(forcing):
    """The potential and pair forcings (radiation damping on running means, the pair table followed
    along the mean gap) in float32 against float64 at the same tolerances, on the paper's 22
    conditions: the same regimes and collision counts, and, on the conditions whose answer those
    tolerances settle, mean V_col within 1 %, the mean separation within 1 mm and disk 1's surge
    RAO within 1 % (measured: 0.9 %, 0.8 mm, 0.06 % under the potential forcing, 0.01 %, 0.03 mm,
    0.002 % under the pair forcing). A condition is settled where float64 gives the
    same collision count at float32's tolerances and at its own defaults. One is not: under the pair
    forcing the 1.3 Hz, 40 mm test collides 8 times at float32's tolerances and 7 at the defaults,
    and its mean V_col moves by 11 % in float32 and 0.1 % in float64 when the step controller's
    factor changes by its last bits. Against float64 at its default tolerances the difference is
    the tolerances' (up to 14 % in V_col here, as much in float64 at float32's tolerances)."""
    cases = floewarp.paper_cases().assign(forcing=forcing)
    options = SimulateOptions.float32()
    single = floewarp.simulate(cases, options=options).summary
    double = floewarp.simulate(cases, options=options.replace(precision="float64")).summary
    default = floewarp.simulate(cases, options=SimulateOptions()).summary
    assert (single["status"] == "ok").all()
    assert (single["regime"] == double["regime"]).all()
    assert (single["n_collisions"] == double["n_collisions"]).all()
    settled = double["n_collisions"] == default["n_collisions"]
    assert settled.sum() >= 20
    colliding = settled & (double["n_collisions"] > 0)
    assert colliding.sum() >= 10
    np.testing.assert_allclose(single["v_col_mean"][colliding], double["v_col_mean"][colliding], rtol=0.01)
    np.testing.assert_allclose(single["separation_mean"][settled], double["separation_mean"][settled], atol=1e-3)
    np.testing.assert_allclose(single["surge_rao_1"][settled], double["surge_rao_1"][settled], rtol=0.01)


def test_the_written_tables_say_which_precision_made_them(tmp_path):
    """A run's files record its settings (``floewarp_settings`` in the Parquet metadata): a float32
    table is never mistaken for a float64 one, nor one tolerance for another."""
    result = floewarp.simulate(floewarp.paper_cases().head(2), options=SimulateOptions.float32())
    paths = result.to_files(tmp_path)
    for path in [p for p in paths if p.suffix == ".parquet"]:
        settings = json.loads(pq.read_schema(path).metadata[b"floewarp_settings"])
        assert (settings["precision"], settings["rtol"], settings["atol"]) == ("float32", 1e-6, 1e-8), path
