"""The cases table: one row per two-disk experiment, its columns, defaults and checks.

Every input column is optional and defaults to the laboratory set-up of Yiew et al. (2017),
Sec. II A and III A. Columns named ``paper_...`` are carried through untouched; any other
unknown column is an error. ``validate_cases`` raises ``ValueError`` naming the column, the
offending rows and the allowed range before anything is launched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .dispersion import angular_frequency, wavenumber_from_frequency
from .hydrodynamics import disk_draft, disk_hydrodynamics, mean_drift_force
from .options import FORCINGS
from .pair_hydrodynamics import eq15_forces, pair_hydrodynamics


@dataclass(frozen=True)
class InputColumn:
    """One input column of a cases or chains table: its default, unit, meaning and allowed values.

    ``low``/``high`` bound the values; ``low_open``/``high_open`` make a bound strict; ``choices``
    makes it a text column of those words; ``integer`` requires whole numbers. The two-disk
    cases (``INPUT_COLUMNS``) and the chains (``floewarp.CHAIN_COLUMNS``) share these entries.
    """

    default: float | str
    unit: str
    meaning: str
    low: float = -np.inf
    high: float = np.inf
    low_open: bool = False
    high_open: bool = False
    choices: tuple = ()
    integer: bool = False
    boolean: bool = False

    def describe_range(self) -> str:
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.boolean:
            return "True or False (or 1 or 0, or the words true/false, yes/no)"
        if self.low == -np.inf and self.high == np.inf:
            return "any finite value"
        left = "(" if self.low_open else "["
        low = "-inf" if self.low == -np.inf else f"{self.low:g}"
        high = "inf" if self.high == np.inf else f"{self.high:g}"
        whole = " (whole numbers)" if self.integer else ""
        right = "]" if np.isfinite(self.high) and not self.high_open else ")"
        return f"{left}{low}, {high}{right}{whole}"

    def out_of_range(self, values: np.ndarray) -> np.ndarray:
        """Mask of the finite ``values`` outside the allowed range (or not whole, for integers)."""
        below = values <= self.low if self.low_open else values < self.low
        above = values >= self.high if self.high_open else values > self.high
        bad = below | above
        if self.integer:
            bad |= values != np.round(values)
        return bad



LAB_DIAMETER = 0.4
LAB_S0 = 0.02

#: Input columns of ``simulate``, SI units, with the paper's laboratory defaults.
INPUT_COLUMNS: dict[str, InputColumn] = {
    "frequency": InputColumn(1.0, "Hz", "incident-wave frequency f (or give wavelength)", 0.0, low_open=True),
    "wavelength": InputColumn(np.nan, "m", "incident wavelength λ (instead of frequency)", 0.0, low_open=True),
    "amplitude": InputColumn(0.02, "m", "steady wave amplitude a_m (Eq. 6)", 0.0),
    "phase": InputColumn(0.0, "rad", "wave phase φ₀ at x = 0, t = 0 (Eq. 6)"),
    "t_s": InputColumn(2.0, "s", "end of the transient envelope â = α t^β (Sec. III A)", 0.0),
    "beta": InputColumn(2.0, "-", "exponent β of the transient envelope", 0.0),
    "depth": InputColumn(0.83, "m", "water depth h", 0.0, low_open=True),
    "diameter": InputColumn(LAB_DIAMETER, "m", "disk diameter D", 0.0, low_open=True),
    "thickness": InputColumn(0.015, "m", "disk thickness T (Eq. 5 uses the mass; the potential forcing the pitch inertia "
                                                "and centre of gravity of a uniform disk of this thickness)", 0.0, low_open=True),
    "mass": InputColumn(1.2, "kg", "disk mass m", 0.0, low_open=True),
    "c_m": InputColumn(0.1, "-", "added-mass coefficient", 0.0),
    "c_d": InputColumn(0.005, "-", "drag coefficient (Eq. 5)", 0.0),
    "K": InputColumn(0.32, "N/m", "mooring spring constant", 0.0),
    "C": InputColumn(0.5, "N s/m", "mooring damping constant", 0.0),
    "restitution": InputColumn(1.0, "-", "restitution coefficient ε (Eq. 11b)", 0.0, 1.0),
    "s0": InputColumn(LAB_S0, "m", "initial gap between the closest edges; below 0 (disks without barriers only) the "
                                   "pair starts rafted, disk 1 over disk 2 by −s0 < D"),
    "duration": InputColumn(60.0, "s", "length of the record", 0.0, low_open=True),
    "M_s": InputColumn(0.0, "N", "maximum scattering force (Eq. 15)"),
    "M_d": InputColumn(0.0, "N", "maximum drift force (Eq. 15), or 'auto': the potential-flow mean drift of the "
                                 "shipped table (floewarp.hydrodynamics)"),
    "kappa": InputColumn(10.0, "1/s", "sigmoid steepness κ (Eq. 15)", 0.0, low_open=True),
    "t_m": InputColumn(np.nan, "s", "sigmoid inflection time t_m (Eq. 15); default t_s / 2"),
    "initial_velocity_1": InputColumn(0.0, "m/s", "disk 1 velocity at t = 0 (Eq. 8: 0)"),
    "initial_velocity_2": InputColumn(0.0, "m/s", "disk 2 velocity at t = 0 (Eq. 8: 0)"),
    "water_density": InputColumn(1000.0, "kg/m^3", "water density ρ", 0.0, low_open=True),
    "gravity": InputColumn(9.81, "m/s^2", "gravitational acceleration g", 0.0, low_open=True),
    "edge_barrier": InputColumn(True, "-", "the disks carry edge barriers, as the paper's (Sec. II A): no rafting, and "
                                           "overwash only over the barrier; False: rafting and overwash "
                                           "(floewarp.kernels.rafting)", boolean=True),
    "barrier_height": InputColumn(0.05, "m", "height of the edge barriers above the disk's top (the paper's 50 mm); "
                                             "water must rise over it to overwash a disk with barriers", 0.0),
    "ice_density": InputColumn(np.nan, "kg/m^3", "density of the disks; derived from the mass, m / (π R² T), which is "
                                                 "primary: give it instead of the mass, or beside it (they must agree "
                                                 "within 1 %)", 0.0, low_open=True),
    "raft_friction": InputColumn(0.3, "-", "Coulomb friction coefficient μ between rafted disks: sea ice on sea ice "
                                           "0.1–0.6 (Schulson & Fortt 2012; Lishman et al. 2011), wet PVC on PVC "
                                           "about 0.2–0.4; docs/rafting.md", 0.0, 2.0),
    "overwash_damping": InputColumn(0.0, "-", "share of the wave's surge force an overwashed disk loses while water is "
                                              "over it (0: off, the default; docs/rafting.md)", 0.0, 1.0),
    "forcing": InputColumn("slope", "-", "surge model: 'slope' (Eq. 5, the paper's), 'potential' (linear potential "
                                        "flow of a lone disk, floewarp.hydrodynamics) or 'pair' (of the pair at its "
                                        "pair_gap: each disk's excitation, the coupled radiation and each disk's drift, "
                                        "floewarp.pair_hydrodynamics; M_s and M_d then come from it)",
                           choices=FORCINGS),
    "pair_gap": InputColumn(np.nan, "m", "gap between the edges at which forcing='pair' takes the pair's interaction "
                                         "(excitations, radiation, drifts), held fixed; NaN (the default): the pair's "
                                         "running-mean gap over 4 wave periods, from s0; clamped into the pair table's "
                                         "s/D range (docs/pair.md)", 0.0),
}
#: The word of a drift force M_d taken from the hydrodynamic table.
AUTO = "auto"

def default_t_m(t_s):
    """Default sigmoid inflection t_m [s] of Eq. 15: the middle of the transient, t_s / 2."""
    return 0.5 * np.asarray(t_s, dtype=np.float64)


def _bad_rows(frame: pd.DataFrame, mask: np.ndarray) -> str:
    labels = list(frame.index[mask])
    shown = ", ".join(repr(label) for label in labels[:10])
    more = f" and {len(labels) - 10} more" if len(labels) > 10 else ""
    return f"row(s) {shown}{more}"


def validate_cases(cases: pd.DataFrame) -> pd.DataFrame:
    """Check a cases table and return it completed with every input column (float64).

    Raises ``ValueError`` naming the column, the offending rows and the allowed range for an
    unknown column, a missing frequency/wavelength choice, NaN or inf, or a value out of range.
    The index labels of ``cases`` are kept; they name the cases in every output table.
    """
    if not isinstance(cases, pd.DataFrame):
        raise TypeError(f"cases must be a pandas DataFrame, got {type(cases).__name__}")
    if len(cases) == 0:
        raise ValueError("cases is empty: give at least one row")
    if not cases.index.is_unique:
        raise ValueError("cases index has duplicate labels; each case needs its own label (use reset_index())")
    unknown = [c for c in cases.columns if c not in INPUT_COLUMNS and not str(c).startswith("paper_")]
    if unknown:
        raise ValueError(
            f"unknown column(s) {unknown}; allowed: {sorted(INPUT_COLUMNS)} or names starting with 'paper_'"
        )
    if "frequency" in cases.columns and "wavelength" in cases.columns:
        raise ValueError("columns 'frequency' and 'wavelength' both given: give one of them")
    out = pd.DataFrame(index=cases.index)
    drift_auto = np.zeros(len(cases), dtype=bool)
    for name, column in INPUT_COLUMNS.items():
        if column.boolean and name in cases.columns:
            out[name] = boolean_column(cases, name, column)
            continue
        if column.choices and name in cases.columns:
            words = cases[name]
            bad = ~words.isin(list(column.choices)).to_numpy()
            if bad.any():
                raise ValueError(f"column '{name}' has {words[bad].iloc[0]!r} in {_bad_rows(cases, bad)}; "
                                 f"allowed: {column.describe_range()}")
            out[name] = words.astype(object).to_numpy()
            continue
        if name in cases.columns:
            given = cases[name]
            if name == "M_d" and given.dtype == object:
                drift_auto = given.astype(str).str.lower().eq(AUTO).to_numpy()
                given = given.where(~drift_auto, 0.0)
            numbers = pd.to_numeric(given, errors="coerce")
            words = numbers.isna().to_numpy() & given.notna().to_numpy()
            if words.any():
                allowed = f"a number [{column.unit}] or the word '{AUTO}' (the shipped table's drift)" if name == "M_d" \
                    else f"a number [{column.unit}]"
                raise ValueError(f"column '{name}' has {given[words].iloc[0]!r} in {_bad_rows(cases, words)}; "
                                 f"allowed: {allowed}")
            values = numbers.to_numpy(dtype=np.float64)
            bad = ~np.isfinite(values) & ~(np.isnan(values) & (name == "pair_gap"))
            if bad.any():
                default = "" if np.isnan(column.default) else f"; the default is {column.default:g}"
                raise ValueError(
                    f"column '{name}' has NaN or inf in {_bad_rows(cases, bad)}; "
                    f"allowed range {column.describe_range()} {column.unit}{default} "
                    f"(NaN often comes from concatenating tables with different columns)"
                )
            out[name] = values
        elif name == "wavelength" or (name == "frequency" and "wavelength" in cases.columns):
            continue
        else:
            out[name] = column.default
    for name, column in INPUT_COLUMNS.items():
        if name not in cases.columns or column.choices or column.boolean:
            continue  # defaults are in range; words and flags were checked above
        values = out[name].to_numpy()
        bad = column.out_of_range(values)
        if bad.any():
            hint = ""
            raise ValueError(
                f"column '{name}' out of range in {_bad_rows(cases, bad)} "
                f"(values {values[bad][:5].tolist()}); allowed range {column.describe_range()} {column.unit}{hint}"
            )
    if "t_m" not in cases.columns:
        out["t_m"] = default_t_m(out["t_s"].to_numpy())
    _check_floes(cases, out)
    if drift_auto.any():
        out["M_d"] = np.where(drift_auto, table_drift_force(out, drift_auto), out["M_d"].to_numpy())
    (pair,) = forcing_rows(out, "pair")
    if pair.any():
        out["M_s"], out["M_d"] = pair_drift_forces(cases, out, pair, drift_auto)
    for name in cases.columns:
        if str(name).startswith("paper_"):
            out[name] = cases[name]
    return out


def boolean_flag(value):
    """A flag's value as bool: True/False, 1/0, or the words true/false, yes/no, 1/0 (any case, as
    CSV and TOML files give them); None for anything else."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, float, np.integer, np.floating)) and value in (0, 1):
        return bool(value)
    if isinstance(value, str):
        return {"true": True, "false": False, "yes": True, "no": False, "1": True, "0": False}.get(value.strip().lower())
    return None


def boolean_column(table: pd.DataFrame, name: str, column: InputColumn) -> np.ndarray:
    """A flag column of a cases or chains table as bool (``boolean_flag``); ValueError naming the
    column, the rows and what is allowed otherwise."""
    given = table[name]
    flags = [boolean_flag(value) for value in given]
    bad = np.array([value is None for value in flags])
    if bad.any():
        raise ValueError(f"column '{name}' has {given[bad].iloc[0]!r} in {_bad_rows(table, bad)}; "
                         f"allowed: {column.describe_range()}")
    return np.array(flags, dtype=bool)


def _check_floes(cases: pd.DataFrame, out: pd.DataFrame) -> None:
    """The checks that tie columns together, in place on the completed table ``out``: the mass
    (primary) and ice_density (derived, or the mass from it when only it is given); the initial gap
    (s0 > 0 with barriers, s0 ≠ 0 and −s0 < D without); a disk that floats and stays afloat in the
    wave's trough (``check_floating``)."""
    volume = np.pi * out["diameter"].to_numpy() ** 2 / 4.0 * out["thickness"].to_numpy()
    derived = out["mass"].to_numpy() / volume
    if "ice_density" in cases.columns:
        given = out["ice_density"].to_numpy()
        if "mass" in cases.columns:
            bad = np.abs(given - derived) > 0.01 * derived
            if bad.any():
                raise ValueError(
                    f"columns 'mass' and 'ice_density' disagree in {_bad_rows(cases, bad)}: mass / (π R² T) = "
                    f"{np.round(derived[bad][:5], 1).tolist()} kg/m^3 against ice_density {given[bad][:5].tolist()} "
                    "kg/m^3 (allowed: within 1 %); the mass is primary, give one of them")
        else:
            out["mass"] = given * volume
            derived = given
    out["ice_density"] = derived
    s0 = out["s0"].to_numpy()
    barrier = out["edge_barrier"].to_numpy(dtype=bool)
    bad = barrier & (s0 <= 0)
    if bad.any():
        raise ValueError(f"column 's0' out of range in {_bad_rows(cases, bad)} (values {s0[bad][:5].tolist()}); "
                         "allowed range (0, inf) m for disks with edge barriers: s0 <= 0 would start them overlapping "
                         "(s0 < 0 starts a rafted pair, without barriers only)")
    bad = ~barrier & ((s0 == 0) | (s0 <= -out["diameter"].to_numpy()))
    if bad.any():
        raise ValueError(f"column 's0' out of range in {_bad_rows(cases, bad)} (values {s0[bad][:5].tolist()}); "
                         "allowed range (−D, 0) ∪ (0, inf) m for disks without barriers: below 0 the pair starts "
                         "rafted by −s0, which must stay under the diameter D")
    mass_columns = "columns 'ice_density' and 'thickness'" if "ice_density" in cases.columns and "mass" not in cases.columns \
        else "columns 'mass', 'diameter' and 'thickness'"
    check_floating(lambda mask: _bad_rows(cases, mask), out["mass"].to_numpy(), out["diameter"].to_numpy(),
                   out["thickness"].to_numpy(), out["water_density"].to_numpy(), out["depth"].to_numpy(),
                   out["amplitude"].to_numpy(), mass_columns=mass_columns, trough_column="amplitude")


def check_floating(where, mass, diameter, thickness, water_density, depth, trough, *, mass_columns: str,
                   trough_column: str) -> np.ndarray:
    """Refuse floes that cannot float; returns their drafts d = m / (ρ_w π R²) [m] otherwise.

    A floe floats where its draft is below its thickness, d < T (its density m / (π R² T) below
    the water's), and it stays afloat in the wave's trough where the water is deeper than the
    draft by the trough's depth below still water: h − a > d (the margin is the trough, a, the
    lowest the surface falls in linear waves; a floe's heave follows it in long waves). Arrays of
    one shape: mass [kg], diameter, thickness, depth, trough [m], water_density [kg/m^3].
    ``where(mask)`` names the offending rows; mass_columns and trough_column name the inputs in
    the message, which gives the draft against what was needed and what to change."""
    mass, diameter, thickness, water_density, depth, trough = np.broadcast_arrays(
        *(np.asarray(v, dtype=np.float64) for v in (mass, diameter, thickness, water_density, depth, trough)))
    draft = disk_draft(mass, diameter, water_density)
    sinks = draft >= thickness
    if sinks.any():
        floating_mass = water_density * np.pi * diameter**2 / 4 * thickness
        raise ValueError(
            f"{mass_columns} give a floe that sinks in {where(sinks)}: its draft m / (ρ_w π R²) = "
            f"{_mm(draft[sinks])} mm is not below its thickness {_mm(thickness[sinks])} mm (density m / (π R² T) = "
            f"{_shown((mass / (np.pi * diameter**2 / 4 * thickness))[sinks], 1)} kg/m^3 against water_density "
            f"{_shown(water_density[sinks], 1)} kg/m^3); a floe floats only below the water's density: lower the mass "
            f"below {_shown(floating_mass[sinks], 4)} kg or ice_density below {_shown(water_density[sinks], 1)} kg/m^3, "
            "or make it thicker than its draft")
    aground = depth - trough <= draft
    if aground.any():
        raise ValueError(
            f"columns 'depth' and '{trough_column}' leave the floe no water under it in {where(aground)}: depth − "
            f"{trough_column} = {_mm((depth - trough)[aground])} mm is not above its draft {_mm(draft[aground])} mm "
            f"(allowed: depth − {trough_column} > draft, the floe's bottom above the bed in the wave's trough); deepen the water beyond "
            f"{_mm((draft + trough)[aground])} mm, or lower the {trough_column} or the mass")
    return draft


def _mm(values: np.ndarray):
    """``values`` [m] in mm for a message (``_shown``, to 0.1 mm)."""
    return _shown(1000 * np.asarray(values), 1)


def _shown(values: np.ndarray, digits: int):
    """``values`` for a message, rounded to ``digits``: one number where they are all alike (a
    chain of equal floes), else the first five."""
    values = np.round(np.asarray(values, dtype=np.float64), digits)
    return float(values[0]) if np.all(values == values[0]) else values[:5].tolist()


def table_drift_force(complete: pd.DataFrame, rows: np.ndarray) -> np.ndarray:
    """M_d [N] of the ``rows`` (a mask) whose M_d is 'auto': the free disk's potential-flow mean
    drift force at the case's wave, ρ g a² D × the shipped table's coefficient
    (``floewarp.hydrodynamics``), zero elsewhere. TableRangeError names a case outside the table."""
    chosen = complete.loc[rows]
    waves = wave_quantities(chosen)
    coefficients = disk_hydrodynamics(waves["wavenumber"], waves["omega"], chosen["depth"], chosen["diameter"],
                                      chosen["mass"], chosen["thickness"], chosen["water_density"], chosen["gravity"],
                                      labels=chosen.index)
    force = np.zeros(len(complete))
    force[rows] = mean_drift_force(chosen["amplitude"].to_numpy(), coefficients["drift_coefficient"])
    return force


def interaction_gap(complete: pd.DataFrame) -> np.ndarray:
    """The gap [m] the pair forcing takes its interaction at before the run: ``pair_gap`` where
    given, else the rest gap s0 (from which the kernel follows the pair's running-mean gap)."""
    gap = complete["pair_gap"].to_numpy(dtype=np.float64)
    return np.where(np.isnan(gap), complete["s0"].to_numpy(dtype=np.float64), gap)


def pair_drift_forces(cases: pd.DataFrame, out: pd.DataFrame, rows: np.ndarray, drift_auto: np.ndarray):
    """(M_s, M_d) [N] of the completed table ``out`` with those of the ``rows`` (a mask) under the
    pair forcing taken from the pair's potential flow: each disk's mean drift at the case's wave and
    ``interaction_gap`` (``pair_gap``, or the rest gap s0 where the kernel follows the mean gap), D_j = ρ g a² D × the pair table's coefficient (``floewarp.pair_hydrodynamics``), as
    Eq. 15's M_d = (D₁ + D₂)/2 and M_s = (D₂ − D₁)/2 (disk 1 feels M_d − M_s). ValueError where such
    a row gives M_s or M_d itself (they are the pair's outputs there); TableRangeError outside the
    tables."""
    for name in ("M_s", "M_d"):
        given = rows & (out[name].to_numpy() != 0.0)
        if name == "M_d":
            given &= ~drift_auto
        if given.any():
            raise ValueError(f"column '{name}' is {out[name].to_numpy()[given][:5].tolist()} N in {_bad_rows(cases, given)} "
                             "under forcing='pair', which takes each disk's drift from the pair's potential flow: "
                             f"leave '{name}' out (or 0{' or auto' if name == 'M_d' else ''}) there, or choose "
                             "forcing='potential' to give the Eq. 15 forces yourself")
    chosen = out.loc[rows]
    waves = wave_quantities(chosen)
    pair = pair_hydrodynamics(waves["wavenumber"], waves["omega"], chosen["depth"], chosen["diameter"], chosen["mass"],
                              chosen["thickness"], chosen["water_density"], chosen["gravity"],
                              interaction_gap(chosen) / chosen["diameter"], chosen["K"], chosen["C"], labels=chosen.index)
    scattering, mean = out["M_s"].to_numpy().copy(), out["M_d"].to_numpy().copy()
    scattering[rows], mean[rows] = eq15_forces(mean_drift_force(chosen["amplitude"].to_numpy()[:, None],
                                                                pair["drift_coefficient"]))
    return scattering, mean


def forcing_rows(table: pd.DataFrame, *forcings: str) -> tuple[np.ndarray, ...]:
    """Boolean masks, shape (cases,), of the rows of ``table`` whose ``forcing`` is each of
    ``forcings``, from one factorization of the column (string comparisons one by one took a tenth
    of a second per forcing for 10⁶ cases)."""
    codes, names = pd.factorize(table["forcing"])
    return tuple(codes == (names.get_loc(name) if name in names else -2) for name in forcings)


def wave_quantities(complete: pd.DataFrame) -> dict[str, np.ndarray]:
    """Wavenumber k [1/m], angular frequency ω [rad/s], frequency [Hz], wavelength [m] and
    coth(kh) of a validated cases table, from the finite-depth dispersion relation."""
    depth = complete["depth"].to_numpy()
    gravity = complete["gravity"].to_numpy()
    if "wavelength" in complete.columns:
        wavenumber = 2.0 * np.pi / complete["wavelength"].to_numpy()
        omega = angular_frequency(wavenumber, depth, gravity)
    else:
        omega = 2.0 * np.pi * complete["frequency"].to_numpy()
        wavenumber = wavenumber_from_frequency(complete["frequency"].to_numpy(), depth, gravity)
    return {
        "wavenumber": wavenumber,
        "omega": omega,
        "frequency": omega / (2.0 * np.pi),
        "wavelength": 2.0 * np.pi / wavenumber,
        "coth_kh": 1.0 / np.tanh(wavenumber * depth),
    }


def grid(**axes_and_fixed) -> pd.DataFrame:
    """Cartesian product of the axes given, as a cases table.

    Each keyword is an input column (or ``a_over_s0``, amplitude/s0, or ``wavelength_over_D``,
    wavelength/diameter). A list or array is an axis; a scalar is held fixed. Axis order is
    the keyword order; the last axis varies fastest. Example::

        grid(a_over_s0=[0.5, 1, 2], wavelength_over_D=np.linspace(1.5, 15, 64), c_d=0.005)
    """
    axes = {}
    fixed = {}
    for name, value in axes_and_fixed.items():
        if name not in INPUT_COLUMNS and name not in ("a_over_s0", "wavelength_over_D"):
            raise ValueError(
                f"grid: unknown column '{name}'; allowed: {sorted(INPUT_COLUMNS)}, 'a_over_s0', 'wavelength_over_D'"
            )
        if np.ndim(value) == 0:
            fixed[name] = value
        else:
            values = np.asarray(value)
            if values.size == 0:
                raise ValueError(f"grid: axis '{name}' is empty")
            axes[name] = values
    if axes:
        mesh = np.meshgrid(*axes.values(), indexing="ij")
        frame = pd.DataFrame({name: m.ravel() for name, m in zip(axes, mesh)})
    else:
        frame = pd.DataFrame(index=[0])
    for name, value in fixed.items():
        frame[name] = value
    return dimensional_wave(frame)


def dimensional_wave(frame: pd.DataFrame) -> pd.DataFrame:
    """Replace ``a_over_s0`` by ``amplitude`` [m] = a_over_s0 × s0 and ``wavelength_over_D`` by
    ``wavelength`` [m] = wavelength_over_D × diameter (the frame's s0 and diameter, or the lab
    defaults), in place; giving both forms of the same quantity is an error. Returns the frame."""
    s0 = frame["s0"] if "s0" in frame else INPUT_COLUMNS["s0"].default
    diameter = frame["diameter"] if "diameter" in frame else INPUT_COLUMNS["diameter"].default
    if "a_over_s0" in frame:
        if "amplitude" in frame:
            raise ValueError("give 'amplitude' or 'a_over_s0', not both")
        frame["amplitude"] = frame.pop("a_over_s0") * s0
    if "wavelength_over_D" in frame:
        if "wavelength" in frame or "frequency" in frame:
            raise ValueError("give 'wavelength_over_D' or a dimensional wave, not both")
        frame["wavelength"] = frame.pop("wavelength_over_D") * diameter
    return frame
