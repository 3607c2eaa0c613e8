"""Linear water-wave dispersion on finite depth: ω² = g k tanh(k h)."""

import numpy as np


def wavenumber_from_frequency(frequency, depth, gravity=9.81):
    """Wavenumber k [1/m] of waves of frequency f [Hz] on depth h [m] (ω² = g k tanh kh).

    Newton iteration from the deep-water guess, in float64; arrays broadcast.
    """
    omega = 2.0 * np.pi * np.asarray(frequency, dtype=np.float64)
    depth = np.asarray(depth, dtype=np.float64)
    gravity = np.asarray(gravity, dtype=np.float64)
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
    k = np.asarray(wavenumber, dtype=np.float64)
    return np.sqrt(gravity * k * np.tanh(k * np.asarray(depth, dtype=np.float64))) / (2.0 * np.pi)
