"""Where each case's physics holds: the wave's steepness, Miche's breaking limit, the floe's size
against the wavelength, and the assumptions a case violates.

The seed paper's surge model (slope sliding, Eq. 5) predicts a disk's surge only for wavelengths
longer than about three diameters (Sec. II B and III A: λ/D > 3; its basic model is right for
λ/D > 2.3, Sec. IV B), and its waves are weakly nonlinear above ka ≈ 0.21; at 1.5 Hz and 40 mm
(ka ≈ 0.36) they broke, and those tests were not analysed (Sec. II A). Every summary row says
which of these limits its case passes, so that a map or a chain beyond them is read as such.

Arrays broadcast; SI units.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: Miche's limit of a wave's steepness: a wave of height H breaks once H / λ > 0.142 tanh(kh)
#: (Miche 1944; 1/7 in deep water).
MICHE_STEEPNESS = 0.142
#: The shortest wavelength, in disk diameters, for which slope sliding (Eq. 5) predicts a disk's
#: surge (Sec. II B, III A: λ > 3D).
SLOPE_SHORTEST_WAVELENGTH = 3.0
#: The violations a case's ``domain`` can name, and what each means.
VIOLATIONS = {
    "breaking": "the wave is steeper than Miche's limit, H / λ > 0.142 tanh(kh): it breaks, and no model here holds",
    "slope_short_wave": "λ < 3 D under the slope forcing (Eq. 5): slope sliding does not predict the surge of "
                        "floes this long against the wave",
    "table_edge": "sea components past the potential forcing's hydrodynamic table (kD above its last node): a chain "
                  "gives them no excitation, the short-wave limit (cases outside the table otherwise are refused)",
}


def physics_domain(amplitude, wavenumber, depth, diameter, height=None, slope_forcing=True) -> dict:
    """Where a case's physics holds, for waves of amplitude a [m] (or height H [m], default 2a:
    a JONSWAP sea's significant height), wavenumber k [1/m] on depth h [m], and floes of diameter
    D [m]; ``slope_forcing`` (bool, broadcast) is True where the case's surge model is slope
    sliding (Eq. 5), whose λ > 3 D limit does not bind the potential forcing. Returns arrays:
    ``steepness`` ka [-], ``breaking`` (H / λ > 0.142 tanh kh), ``d_over_lambda`` D / λ [-] and
    ``domain``, the violations joined by "|" ("" when none)."""
    amplitude = np.asarray(amplitude, dtype=float)
    wavenumber = np.asarray(wavenumber, dtype=float)
    height = 2 * amplitude if height is None else np.asarray(height, dtype=float)
    wavelength = 2 * np.pi / wavenumber
    breaking = height / wavelength > MICHE_STEEPNESS * np.tanh(wavenumber * np.asarray(depth, dtype=float))
    d_over_lambda = np.asarray(diameter, dtype=float) / wavelength
    short = (d_over_lambda > 1 / SLOPE_SHORTEST_WAVELENGTH) & np.asarray(slope_forcing, dtype=bool)
    breaking, short = np.broadcast_arrays(breaking, short)
    # Two flags make four words: each case's is picked from them, not joined row by row (10⁶ cases a run).
    domain = np.array(["", "slope_short_wave", "breaking", "breaking|slope_short_wave"], dtype=object)[
        2 * breaking.astype(int) + short.astype(int)]
    return {"steepness": amplitude * wavenumber, "breaking": breaking, "d_over_lambda": d_over_lambda, "domain": domain}


def outside_domain(domain, violation: str | None = None) -> np.ndarray:
    """True where a ``domain`` value (one string, or a column of them) names ``violation``, or any
    violation when None."""
    # A column holds few distinct domains: each is tested once.
    codes, distinct = pd.factorize(np.atleast_1d(np.asarray(domain, dtype=object)))
    hits = np.array([bool(value) if violation is None else violation in str(value).split("|") for value in distinct]
                    + [False], dtype=bool)  # the last: a missing value (code −1) violates nothing
    return hits[codes]


def water_can_reach_edge(surface, heave, tilt, diameter, lowest_freeboard) -> np.ndarray:
    """Whether the water at a floe's edge can rise over the floe's plane there by more than
    ``lowest_freeboard`` [m] (its lowest freeboard, plus any barrier) at all: the water over an edge
    at x ± (D/2) cos Θ is η(x_e) − ζ − tan Θ Δx, at most ``surface`` + ``heave`` + ``tilt`` D/2 for a
    surface |η| ≤ surface [m], a heave |ζ| ≤ heave [m] and a tilt |tan Θ| ≤ tilt [-]. Where False,
    no overwash is possible and its sampling can be skipped (``kernels.rafting``)."""
    return np.asarray(surface) + np.asarray(heave) + 0.5 * np.asarray(diameter) * np.asarray(tilt) > lowest_freeboard
