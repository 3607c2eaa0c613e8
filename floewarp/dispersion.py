"""Linear water-wave dispersion on finite depth, ω² = g k tanh(k h), and the group velocity: the
one place floewarp turns frequencies into wavenumbers and back."""

import numpy as np
import pandas as pd


#: Above this many values, ``wavenumber_from_frequency`` solves each distinct (f, h, g) once.
DISTINCT_FROM = 4096


def wavenumber_from_frequency(frequency, depth, gravity=9.81):
    """Wavenumber k [1/m] of waves of frequency f [Hz] on depth h [m] (ω² = g k tanh kh).

    Newton iteration from the deep-water guess, in float64; arrays broadcast. A large table
    (a grid, a tiled ensemble) holds few distinct (f, h, g): each is solved once, which gives the
    same bits (the iteration stops when its slowest value has converged, and that value is among
    the distinct ones).
    """
    frequency, depth, gravity = np.broadcast_arrays(np.asarray(frequency, dtype=np.float64),
                                                    np.asarray(depth, dtype=np.float64),
                                                    np.asarray(gravity, dtype=np.float64))
    if frequency.size > DISTINCT_FROM:
        found = _distinct_rows(frequency.ravel(), depth.ravel(), gravity.ravel(), most=frequency.size // 2)
        if found is not None:
            first, inverse = found
            distinct = _newton_wavenumber(frequency.ravel()[first], depth.ravel()[first], gravity.ravel()[first])
            return distinct[inverse].reshape(frequency.shape)
    return _newton_wavenumber(frequency, depth, gravity)


def _distinct_rows(*columns, most: int):
    """(the first row of each distinct row of ``columns``, each row's number among them), by hashing
    (pandas.factorize, NaN a value of its own), without a sort; None as soon as there are ``most``
    or more (a table of random frequencies: solving every row costs less than finding them)."""
    sample = columns[0][:: max(1, len(columns[0]) // 4096)]
    if len(np.unique(sample)) * len(columns[0]) >= most * len(sample):
        return None  # as many distinct values in an even sample of the first column
    key = np.zeros(len(columns[0]), dtype=np.int64)
    for column in columns:
        codes, uniques = pd.factorize(column, use_na_sentinel=False)
        key, distinct = pd.factorize(key * len(uniques) + codes)  # renumbered each time: below rows², no overflow
        if len(distinct) >= most:
            return None
    inverse, distinct = np.asarray(key), np.arange(int(key.max()) + 1 if len(key) else 0)
    first = np.empty(len(distinct), dtype=np.int64)
    first[inverse[::-1]] = np.arange(len(key) - 1, -1, -1)
    return first, inverse


def _newton_wavenumber(frequency, depth, gravity):
    omega = 2.0 * np.pi * frequency
    k = np.maximum(omega**2 / gravity, np.sqrt(omega**2 / (gravity * depth)))
    for _ in range(60):
        tanh_kh = np.tanh(k * depth)
        residual = gravity * k * tanh_kh - omega**2
        slope = gravity * (tanh_kh + k * depth * (1.0 - tanh_kh**2))
        step = residual / slope
        k = k - step
        if np.all(np.abs(step) <= 1e-15 * np.abs(k)):
            break
    return k


def frequency_from_wavenumber(wavenumber, depth, gravity=9.81):
    """Frequency f [Hz] of waves of wavenumber k [1/m] on depth h [m]."""
    return angular_frequency(wavenumber, depth, gravity) / (2.0 * np.pi)


def angular_frequency(wavenumber, depth, gravity=9.81):
    """Angular frequency ω [rad/s] of waves of wavenumber k [1/m] on depth h [m]: ω = √(g k tanh kh)."""
    k = np.asarray(wavenumber, dtype=np.float64)
    return np.sqrt(np.asarray(gravity, dtype=np.float64) * k * np.tanh(k * np.asarray(depth, dtype=np.float64)))


def group_velocity(omega, wavenumber, depth):
    """Group velocity c_g [m/s] = ½ (ω/k) (1 + 2kh / sinh 2kh) of waves of angular frequency ω
    [rad/s] and wavenumber k [1/m] on depth h [m] (→ ½ ω/k in deep water, where sinh is capped)."""
    kh = wavenumber * depth
    return 0.5 * omega / wavenumber * (1 + 2 * kh / np.sinh(np.minimum(2 * kh, 700)))
