"""The paper's reported results ("What the paper reports" in DESIGN.md), pinned.

Tolerances are the model–data differences the paper states for its own basic model
(Sec. IV B): f_col within 10 % of the measured range, V_col within 25 %.
"""

import numpy as np
import pandas as pd
import pytest

import floewarp
from floewarp.paper import (F_COL_TOLERANCE, FIG10_CASE, SEPARATION_TOLERANCE, V_COL_TOLERANCE, extended_cases,
                            paper_cases)
from floewarp.validation import compare_with_paper

REGIME_II = [label for label, row in paper_cases().iterrows() if row["paper_regime"] == "II"]
# Known misses of this model with the catalogue defaults; each is reported in the validation table.
KNOWN_MISSES = {
    ("a20_f0.75", "v_col"): "V_col 38 mm/s against the measured 58.2 mm/s: no drag coefficient in 1e-4..0.1 "
                            "brings the mean above 38 mm/s with the t_s = 2 s envelope",
    ("a40_f0.5", "f_col"): "f_col 0.131 Hz against the measured 0.15-0.16 Hz (13 % low); the paper's model "
                           "is 8.9 % off on average at a/s0 = 2",
}


# Observed regimes as Sec. IV A states them, keyed (a/s0, f [Hz]): a/s0 = 0.5: II only at 1.2 and
# 1.3 Hz, a single weak collision at 1.1 Hz; a/s0 = 1: II for 0.75–1.3 Hz, III at 1.4 and 1.5 Hz,
# I at 0.5 Hz; a/s0 = 2: II for 0.5–1.1 Hz, III at 1.3 and 1.4 Hz.
SEC_IV_A_REGIMES = {
    (0.5, 0.5): "I", (0.5, 0.75): "I", (0.5, 1.0): "I", (0.5, 1.1): "III", (0.5, 1.2): "II", (0.5, 1.3): "II",
    (0.5, 1.4): "I", (0.5, 1.5): "I",
    (1.0, 0.5): "I", (1.0, 0.75): "II", (1.0, 1.0): "II", (1.0, 1.1): "II", (1.0, 1.2): "II", (1.0, 1.3): "II",
    (1.0, 1.4): "III", (1.0, 1.5): "III",
    (2.0, 0.5): "II", (2.0, 0.75): "II", (2.0, 1.0): "II", (2.0, 1.1): "II", (2.0, 1.3): "III", (2.0, 1.4): "III",
}


def test_paper_cases_table():
    """Table I: 22 analysed conditions (a = 40 mm lacks 1.2 and 1.5 Hz), wavelengths as printed,
    measured amplitudes 14 % below target (Sec. II A), and each condition's observed regime as
    Sec. IV A states it, carried through to the summary."""
    cases = paper_cases()
    assert len(cases) == 22
    observed = {(row["paper_a_over_s0"], row["frequency"]): row["paper_regime"] for _, row in cases.iterrows()}
    assert observed == SEC_IV_A_REGIMES
    np.testing.assert_allclose(cases["amplitude"], 0.86 * cases["paper_a_over_s0"] * 0.02)
    summary = floewarp.simulate(cases.iloc[:3]).summary
    assert list(summary["paper_regime"]) == list(cases["paper_regime"].iloc[:3])
    waves = floewarp.wavenumber_from_frequency(cases["frequency"].to_numpy(), 0.83)
    np.testing.assert_allclose(2 * np.pi / waves, cases["paper_wavelength"], atol=0.006)


def test_fig10_collision_frequency_pair():
    """Fig. 10: λ/D = 3.9, a/s0 = 1: c_d = 0.005 gives f_col within 1 % of the measured 0.143 Hz;
    c_d = 0.05 gives the paper's 0.125 Hz (a collision every 8 s), here within 1 %."""
    cases = pd.DataFrame([{**FIG10_CASE, "c_d": 0.005}, {**FIG10_CASE, "c_d": 0.05}], index=["small", "large"])
    summary = floewarp.simulate(cases).summary
    np.testing.assert_allclose(summary.loc["small", "f_col"], 0.143, rtol=0.01)
    np.testing.assert_allclose(summary.loc["large", "f_col"], 0.125, rtol=0.01)


def test_basic_model_regimes_on_all_22_conditions(paper_result):
    """Sec. IV B / Fig. 12: the basic model's regime on every condition equals the paper's basic model:
    right for λ/D > 2.3, missing the 1.1 Hz, a/s0 = 0.5 single collision, and too many collisions
    (regime II) for the short waves at a/s0 ≥ 1."""
    table = compare_with_paper(paper_result.summary)
    wrong = table[~table["regime_ok"]]
    assert wrong.empty, wrong[["paper_model_regime", "model_regime", "n_collisions"]]


def test_near_miss_at_1_1_hz(paper_result):
    """Sec. IV B: at 1.1 Hz, a/s0 = 0.5 the model misses the test's single weak collision narrowly
    (the paper: by < 1 mm; here the closest approach is below 3 mm, against s0 = 20 mm)."""
    row = paper_result.summary.loc["a10_f1.1"]
    assert row["n_collisions"] == 0
    assert 0 < row["min_gap"] < 0.003


@pytest.mark.parametrize("quantity", ["f_col", "v_col"])
@pytest.mark.parametrize("label", REGIME_II)
def test_regime_ii_statistics_in_paper_ranges(paper_result, label, quantity, request):
    """Sec. IV A: for the regime II conditions, f_col and V_col fall inside the ranges the paper
    states for the measurements of that amplitude, widened by the paper's own model error."""
    if (label, quantity) in KNOWN_MISSES:
        request.applymarker(pytest.mark.xfail(reason=KNOWN_MISSES[(label, quantity)], strict=True))
    row = paper_result.summary.loc[label]
    value = row["f_col"] if quantity == "f_col" else row["v_col_mean"]
    low, high = row[f"paper_{quantity}_min"], row[f"paper_{quantity}_max"]
    tolerance = F_COL_TOLERANCE if quantity == "f_col" else V_COL_TOLERANCE
    assert low * (1 - tolerance) <= value <= high * (1 + tolerance), (value, low, high)


@pytest.fixture(scope="module")
def extended_result():
    return floewarp.simulate(extended_cases())


def test_extended_model_fig13_separations(extended_result):
    """Sec. V, Fig. 13: with the paper's M_d and M_s, the steady separations are within 15 % of
    34 mm (λ/D = 2, a/s0 = 0.5) and 210 mm (λ/D = 1.7, a/s0 = 1)."""
    summary = extended_result.summary
    for label in ("fig13a_extended", "fig13b_extended"):
        np.testing.assert_allclose(summary.loc[label, "separation_mean"], summary.loc[label, "paper_separation"],
                                   rtol=SEPARATION_TOLERANCE)


def test_extended_model_fig13b_drift_and_regime(extended_result):
    """Sec. V, Fig. 13b: the midpoint settles about 300 mm down the tank (here within 15 %) and the
    disks do not collide repeatedly (not regime II); the basic model separates far less."""
    summary = extended_result.summary
    row = summary.loc["fig13b_extended"]
    np.testing.assert_allclose(row["midpoint_drift"], 0.300, rtol=0.15)
    assert row["regime"] != "II"
    assert summary.loc["fig13b_basic_cd1", "separation_mean"] < 0.5 * row["separation_mean"]


def test_extended_model_fig13a_no_collision(extended_result):
    """Fig. 13a: with weak drift and scattering the disks never collide (regime I), as in the test."""
    assert extended_result.summary.loc["fig13a_extended", "regime"] == "I"


def test_the_dispersion_relation_of_a_large_table_is_solved_once_per_distinct_row():
    """ω² = g k tanh kh for 10⁴ rows of a few distinct (f, h, g): solving each distinct row once
    (as the solver does for a large table) gives the bits of the Newton iteration over every row,
    holds to 1e-13, and goes to the deep-water limit k = ω²/g where kh is large."""
    from floewarp import dispersion
    rng = np.random.default_rng(7)
    frequency = rng.choice([0.5, 0.75, 1.0, 1.3, 2.0], 10_000)
    depth = rng.choice([0.5, 0.83, 40.0], 10_000)
    gravity = np.full(10_000, 9.81)
    k = floewarp.wavenumber_from_frequency(frequency, depth, gravity)
    np.testing.assert_array_equal(k, dispersion._newton_wavenumber(frequency, depth, gravity))
    omega = 2 * np.pi * frequency
    np.testing.assert_allclose(gravity * k * np.tanh(k * depth), omega**2, rtol=1e-13)
    deep = depth * k > 20
    assert deep.any()
    np.testing.assert_allclose(k[deep], omega[deep] ** 2 / gravity[deep], rtol=1e-12)
    # A table of random frequencies is solved row by row (finding its distinct rows would cost more).
    scattered = rng.uniform(0.3, 2.5, 10_000)
    np.testing.assert_array_equal(floewarp.wavenumber_from_frequency(scattered, depth, gravity),
                                  dispersion._newton_wavenumber(scattered, depth, gravity))
