"""The incident sea of a chain of floes: its components, one function for the chain runs
(``floewarp.chains``) and the attenuation solve (``floewarp.attenuation``), so that both see the
same sea.

A regular sea is one component; a JONSWAP sea (Hasselmann et al. 1973) is split into components
of equal frequency width, with random phases from the chain's seed. On a periodic line of
length L, every wavenumber is rounded to a whole number of waves in L (ω then follows from k),
so that the sea is periodic too.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .dispersion import angular_frequency, wavenumber_from_frequency

#: The random stream of a chain's JONSWAP phases: ``numpy.random.default_rng([seed, SEA_STREAM])``.
SEA_STREAM = 11


class SeaComponents(NamedTuple):
    """A sea as components: amplitude [m], wavenumber [1/m], angular frequency ω [rad/s] and phase at
    x = 0, t = 0 [rad], each of shape (components,)."""

    amplitude: np.ndarray
    wavenumber: np.ndarray
    omega: np.ndarray
    phase: np.ndarray


def _on_periodic_line(wavenumber: np.ndarray, period_length: float | None) -> np.ndarray:
    """The wavenumbers rounded to whole numbers of waves (at least one) on a periodic line of
    length ``period_length`` [m]; unchanged without one."""
    if period_length is None:
        return wavenumber
    return np.maximum(np.round(wavenumber * period_length / (2 * np.pi)), 1) * 2 * np.pi / period_length


def jonswap_components(hs, tp, gamma, count, depth, gravity, rng, period_length=None) -> SeaComponents:
    """A JONSWAP sea of significant height ``hs`` [m], peak period ``tp`` [s] and peak enhancement
    ``gamma`` split into ``count`` components on depth [m]: frequencies evenly spaced over 0.5–3 f_p,
    amplitudes a_m = sqrt(2 S(f_m) Δf) scaled so that 4 sqrt(Σ a_m²/2) = H_s, phases uniform from
    ``rng``, k from finite-depth dispersion (``period_length``: rounded onto a periodic line)."""
    fp = 1.0 / tp
    frequencies = np.linspace(0.5 * fp, 3.0 * fp, count) if count > 1 else np.array([fp])
    width = frequencies[1] - frequencies[0] if count > 1 else fp
    sigma = np.where(frequencies <= fp, 0.07, 0.09)
    shape = frequencies**-5 * np.exp(-1.25 * (fp / frequencies) ** 4) * gamma ** np.exp(-((frequencies - fp) ** 2) / (2 * sigma**2 * fp**2))
    amplitude = np.sqrt(2 * shape * width)
    amplitude *= hs / (4 * np.sqrt(np.sum(amplitude**2) / 2))
    phase = rng.uniform(0, 2 * np.pi, count)
    wavenumber = _on_periodic_line(wavenumber_from_frequency(frequencies, depth, gravity), period_length)
    return SeaComponents(amplitude, wavenumber, angular_frequency(wavenumber, depth, gravity), phase)


def sea_components(row, period_length: float | None = None) -> SeaComponents:
    """The sea of one chain (a row of a completed chains table, ``floewarp.chains.validate_chains``):
    one component for ``sea = "regular"`` (frequency, amplitude, phase), a JONSWAP split for
    ``"jonswap"`` (hs, tp, gamma, components, phases from the chain's seed); on the chain's depth
    and gravity, rounded onto a periodic line of ``period_length`` [m] if given."""
    if row["sea"] == "jonswap":
        rng = np.random.default_rng([int(row["seed"]), SEA_STREAM])
        return jonswap_components(row["hs"], row["tp"], row["gamma"], int(row["components"]), row["depth"],
                                  row["gravity"], rng, period_length)
    wavenumber = _on_periodic_line(np.atleast_1d(wavenumber_from_frequency(row["frequency"], row["depth"], row["gravity"])),
                                   period_length)
    return SeaComponents(np.array([float(row["amplitude"])]), wavenumber,
                         angular_frequency(wavenumber, row["depth"], row["gravity"]), np.array([float(row["phase"])]))
