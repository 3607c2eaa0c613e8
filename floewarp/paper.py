"""The paper's 22 test conditions (Table I), what it reports about each, and how close its own
model came (the tolerances every comparison with the paper uses).

``paper_cases()`` returns a cases table ready for ``simulate``; its ``paper_...`` columns carry
the paper's observations and its basic model's outcome through to the summary. The envelope
(t_s, β, φ₀) and most per-test drag coefficients are not printed in the paper: the values
used here, and the reasoning behind them, are in docs/catalogue.md.

This module holds facts about the paper only: it imports nothing from floewarp, so that the
validation (``floewarp.validation``) and the calibration (``floewarp.calibration``) both build
on it. The calibrated paper cases are the calibration's: ``floewarp.calibrated_paper_cases()``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: Table I: frequencies [Hz] and wavelengths [m] of the tests.
TABLE_I_FREQUENCY = (0.5, 0.75, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5)
TABLE_I_WAVELENGTH = (4.91, 2.67, 1.56, 1.29, 1.08, 0.92, 0.80, 0.69)
#: Target amplitudes [m]; measured amplitudes a_m are on average 14 % below target (Sec. II A).
TARGET_AMPLITUDES = (0.010, 0.020, 0.040)
MEASURED_TO_TARGET = 0.86
#: Conditions of Table I not analysed (a = 40 mm at 1.2 and 1.5 Hz).
MISSING = {(0.040, 1.2), (0.040, 1.5)}

# Observed regimes (Sec. II D, IV A, Fig. 5) keyed by (target amplitude, frequency).
_OBSERVED = {
    0.010: {0.5: "I", 0.75: "I", 1.0: "I", 1.1: "III", 1.2: "II", 1.3: "II", 1.4: "I", 1.5: "I"},
    0.020: {0.5: "I", 0.75: "II", 1.0: "II", 1.1: "II", 1.2: "II", 1.3: "II", 1.4: "III", 1.5: "III"},
    0.040: {0.5: "II", 0.75: "II", 1.0: "II", 1.1: "II", 1.3: "III", 1.4: "III"},
}
# The paper's basic model (Sec. IV B, Fig. 12): right for λ/D > 2.3 except the 1.1 Hz,
# a/s0 = 0.5 single weak collision it misses by < 1 mm; at a/s0 ≥ 1 and short waves it gives
# more collisions than the tests (regime II where the tests show III).
_MODEL = {
    0.010: {**_OBSERVED[0.010], 1.1: "I"},
    0.020: {**_OBSERVED[0.020], 1.4: "II", 1.5: "II"},
    0.040: {**_OBSERVED[0.040], 1.3: "II", 1.4: "II"},
}
# Ranges the paper states for the measured regime II tests of each amplitude (Sec. IV A):
# (f_col min, f_col max) [Hz] and (V_col min, V_col max) [m/s].
_REGIME_II_RANGES = {
    0.010: ((0.14, 0.15), (0.0697, 0.0830)),
    0.020: ((0.13, 0.16), (0.0582, 0.1607)),
    0.040: ((0.15, 0.16), (0.0257, 0.1596)),
}
# Single values the paper prints: (target amplitude, frequency) -> (f_col [Hz], V_col [m/s]).
_REPORTED = {
    (0.010, 1.1): (0.0, 0.0120),
    (0.020, 0.75): (np.nan, 0.0582),
    (0.020, 1.0): (0.143, np.nan),
    (0.020, 1.2): (np.nan, 0.1607),
    (0.040, 0.5): (np.nan, 0.0257),
    (0.040, 1.0): (np.nan, 0.1596),
}
# Where the paper says how accurate its basic model is (Sec. IV B): relative differences of
# the model's f_col and V_col from the measured ones.
_MODEL_ACCURACY = {
    (0.010, 1.2): (0.098, 0.081),
    (0.010, 1.3): (0.034, 0.11),
}


def drag_catalogue(frequency, target_amplitude):
    """Drag coefficient c_d [-] for a test, following the trend of Fig. 10(c).

    c_d = 0.005 at f = 1 Hz, a = 20 mm (Fig. 10b), rising tenfold over 0.5–1.5 Hz and
    threefold over 10–40 mm (Sec. III C): c_d = 0.005 (f / 1 Hz)^2.1 (a / 20 mm)^0.79.
    """
    frequency = np.asarray(frequency, dtype=np.float64)
    target_amplitude = np.asarray(target_amplitude, dtype=np.float64)
    return 0.005 * frequency ** (np.log(10) / np.log(3)) * (target_amplitude / 0.020) ** (np.log(3) / np.log(4))


#: Per-test drag of the regime II tests, tuned as the paper tuned its own (Sec. III C: "for tests
#: in which multiple collisions occur, the drag coefficient is tuned"), here to the collision
#: statistics the paper reports, within a factor 10 of the trend law and nearest to it among
#: equally good values. Reproduced by ``python studies/calibrate_drag.py``; see docs/catalogue.md.
#: a = 20 mm, f = 1 Hz keeps the paper's own c_d = 0.005 (Fig. 10b).
TUNED_DRAG = {
    (0.010, 1.2): 0.0042,
    (0.010, 1.3): 0.00075,
    (0.020, 0.75): 0.0056,
    (0.020, 1.0): 0.005,
    (0.020, 1.1): 0.0056,
    (0.020, 1.2): 0.0133,
    (0.020, 1.3): 0.010,
    (0.040, 0.5): 0.00032,
    (0.040, 0.75): 0.0042,
    (0.040, 1.0): 0.010,
    (0.040, 1.1): 0.0018,
}

#: f_col tolerance: the paper's largest stated model–data difference in f_col is 9.8 % (Sec. IV B).
F_COL_TOLERANCE = 0.10
#: V_col tolerance: the paper's mean model–data difference in V_col reaches 23.2 % (a/s0 = 2).
V_COL_TOLERANCE = 0.25
#: Extended model (Sec. V, Fig. 13): steady separations within 15 %.
SEPARATION_TOLERANCE = 0.15
#: Fig. 10: the model with c_d = 0.005 is within 1 % of the measured 0.143 Hz; with c_d = 0.05 it
#: gives 0.125 Hz (a collision every 8 s).
FIG10_F_COL = {0.005: 0.143, 0.05: 0.125}
FIG10_TOLERANCE = 0.01
#: Fig. 10 test: λ/D = 3.9 (f = 1 Hz), a/s0 = 1 (a_m = 0.86 × 20 mm).
FIG10_CASE = dict(frequency=1.0, amplitude=MEASURED_TO_TARGET * 0.020)


def within_stated_range(value, low, high, tolerance):
    """True where ``value`` lies inside the paper's stated range [low, high], widened by the
    relative ``tolerance`` (the paper's own model error) at both ends; used by the validation
    and by the calibration's cross-validation."""
    return (value >= low * (1 - tolerance)) & (value <= high * (1 + tolerance))


#: Extended-model tests of Sec. V (Figs. 13–14): (target amplitude, frequency) -> (M_d, M_s) [N].
EXTENDED_FORCES = {
    (0.010, 1.4): (0.005, 0.002),
    (0.020, 1.5): (0.085, 0.03),
    (0.020, 1.4): (0.055, 0.007),
}
#: Drag of the extended-model runs: the middle of the 0.05–0.1 the paper required (Sec. V).
EXTENDED_DRAG = 0.075


def paper_cases() -> pd.DataFrame:
    """The 22 analysed conditions of Table I as a cases table for ``simulate``, with the
    hand-tuned inputs below (``floewarp.calibrated_paper_cases()`` gives the same conditions with
    every unmeasured input from the calibration).

    Inputs: ``frequency`` [Hz]; ``amplitude`` a_m [m] = 0.86 × target; ``c_d`` from
    ``TUNED_DRAG`` for the regime II tests and ``drag_catalogue`` otherwise; everything else
    the lab defaults (envelope t_s = 2 s, β = 2, φ₀ = 0). Carried ``paper_`` columns:
    paper_target_amplitude [m], paper_a_over_s0 (target), paper_wavelength [m] (Table I),
    paper_regime (observed), paper_model_regime (the paper's basic model),
    paper_f_col_min/max [Hz] and paper_v_col_min/max [m/s] (the ranges stated for the regime II
    tests of that amplitude), paper_f_col and paper_v_col [Hz, m/s] where a single value is
    printed, and paper_model_f_col_error / paper_model_v_col_error, the model–data
    differences the paper reports. Index: "a10_f1.2"-style labels.
    """
    rows = []
    for target in TARGET_AMPLITUDES:
        for frequency, wavelength in zip(TABLE_I_FREQUENCY, TABLE_I_WAVELENGTH):
            if (target, frequency) in MISSING:
                continue
            observed = _OBSERVED[target][frequency]
            f_range, v_range = _REGIME_II_RANGES[target] if observed == "II" else ((np.nan,) * 2, (np.nan,) * 2)
            f_col, v_col = _REPORTED.get((target, frequency), (np.nan, np.nan))
            f_error, v_error = _MODEL_ACCURACY.get((target, frequency), (np.nan, np.nan))
            rows.append({
                "label": f"a{round(target * 1000)}_f{frequency:g}",
                "frequency": frequency,
                "amplitude": MEASURED_TO_TARGET * target,
                "c_d": TUNED_DRAG.get((target, frequency), float(drag_catalogue(frequency, target))),
                "paper_target_amplitude": target,
                "paper_a_over_s0": target / 0.02,
                "paper_wavelength": wavelength,
                "paper_regime": observed,
                "paper_model_regime": _MODEL[target][frequency],
                "paper_f_col_min": f_range[0],
                "paper_f_col_max": f_range[1],
                "paper_v_col_min": v_range[0],
                "paper_v_col_max": v_range[1],
                "paper_f_col": f_col,
                "paper_v_col": v_col,
                "paper_model_f_col_error": f_error,
                "paper_model_v_col_error": v_error,
            })
    return pd.DataFrame(rows).set_index("label")


def extended_cases() -> pd.DataFrame:
    """The extended-model runs of Sec. V with the paper's M_d and M_s (Figs. 13a, 13b, 14),
    plus the basic-model comparison of Fig. 13(b) with c_d = 1.

    paper_ columns: paper_separation [m] and paper_midpoint [m] (steady values the paper
    reports), paper_regime (observed), paper_extended_regime (the paper's extended model).
    """
    rows = [
        dict(label="fig13a_extended", frequency=1.4, target=0.010, forces=(0.005, 0.002), c_d=EXTENDED_DRAG,
             paper_separation=0.034, paper_midpoint=np.nan, paper_regime="I", paper_extended_regime="I"),
        dict(label="fig13b_extended", frequency=1.5, target=0.020, forces=(0.085, 0.03), c_d=EXTENDED_DRAG,
             paper_separation=0.210, paper_midpoint=0.300, paper_regime="III", paper_extended_regime="I"),
        dict(label="fig14_extended", frequency=1.4, target=0.020, forces=(0.055, 0.007), c_d=EXTENDED_DRAG,
             paper_separation=np.nan, paper_midpoint=np.nan, paper_regime="III", paper_extended_regime="III"),
        dict(label="fig13b_basic_cd1", frequency=1.5, target=0.020, forces=(0.0, 0.0), c_d=1.0,
             paper_separation=np.nan, paper_midpoint=0.180, paper_regime="III", paper_extended_regime="II"),
    ]
    frame = pd.DataFrame([{
        "label": r["label"], "frequency": r["frequency"], "amplitude": MEASURED_TO_TARGET * r["target"],
        "c_d": r["c_d"], "M_d": r["forces"][0], "M_s": r["forces"][1],
        "paper_target_amplitude": r["target"], "paper_separation": r["paper_separation"],
        "paper_midpoint": r["paper_midpoint"], "paper_regime": r["paper_regime"],
        "paper_extended_regime": r["paper_extended_regime"],
    } for r in rows])
    return frame.set_index("label")
