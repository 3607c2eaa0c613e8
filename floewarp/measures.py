"""The paper's measures of a two-disk record, one definition each, shared by the simulations
(``floewarp.simulate``'s summary) and the measurements (``floewarp.experiments``).

Arrays or scalars throughout (NumPy broadcasting); SI units.
"""

from __future__ import annotations

import numpy as np

#: Detections of one collision within this time [s] of the first are merged (Sec. II C: "collisions
#: within a 2 s radius interval are merged to identify a unique collision time").
MERGE_RADIUS = 2.0


def collision_frequency(n_collisions, t_first, t_last):
    """f_col [Hz] = 1 / mean interval between successive collisions = (n − 1) / (t_last − t_first)
    [s]; 0 with fewer than two collisions (Sec. IV)."""
    n = np.asarray(n_collisions)
    with np.errstate(invalid="ignore", divide="ignore"):
        interval = (np.asarray(t_last, dtype=float) - np.asarray(t_first, dtype=float)) / np.maximum(n - 1, 1)
        return np.where(n >= 2, 1.0 / interval, 0.0)


#: The regimes of Sec. II D by their number (``regime_code``).
REGIME_NAMES = ("I", "III", "II")


def regime_code(n_collisions):
    """The number in REGIME_NAMES of each collision count's regime (Sec. II D): 0 for 'I' (no
    collision), 1 for 'III' (1–3), 2 for 'II' (> 3); int8."""
    n = np.asarray(n_collisions)
    return np.where(n == 0, 0, np.where(n <= 3, 1, 2)).astype(np.int8)


def regime_of(n_collisions):
    """Collision regime of Sec. II D from collision counts: 'I' (0), 'III' (1–3), 'II' (> 3)."""
    return np.asarray(REGIME_NAMES)[regime_code(n_collisions)]


def surge_rao(surge_amplitude, wave_amplitude, wavenumber, depth):
    """Surge RAO a_surge tanh(kh) / a_m [-] (Eq. 1) of a surge amplitude [m] under a wave of
    amplitude a_m [m], wavenumber k [1/m] on depth h [m]; NaN where a_m = 0."""
    wave_amplitude = np.asarray(wave_amplitude, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (np.asarray(surge_amplitude) * np.tanh(np.asarray(wavenumber) * np.asarray(depth))
                / np.where(wave_amplitude > 0, wave_amplitude, np.nan))


def relative_surge(amplitude_1, phase_1, amplitude_2, phase_2):
    """ΔSurge = |ā (e^{iφ1} − e^{iφ2})| [m] (Eq. 4), ā the mean of the two surge amplitudes [m],
    φ the surge phases [rad]; evaluated as ā · 2 |sin((φ1 − φ2)/2)|, the same modulus without the
    two complex exponentials (and without their cancellation when the phases are close)."""
    mean = 0.5 * (np.asarray(amplitude_1) + np.asarray(amplitude_2))
    return mean * 2.0 * np.abs(np.sin(0.5 * (np.asarray(phase_1) - np.asarray(phase_2))))
