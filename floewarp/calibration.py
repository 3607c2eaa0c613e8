"""Calibration of what the paper did not measure, once, jointly, against everything it reports.

The unmeasured inputs (``PARAMETERS``): the transient envelope (t_s, β) and the wave phase at the
disks φ₀; a drag law c_d(f, a) = c0 (f / 1 Hz)^p (a / 20 mm)^q in place of per-test values; the
restitution ε; the mooring constants K and C within their stated uncertainty; and, for short waves
(λ/D < 2.3), the drift and scattering forces of Eq. 15 as laws of the wavelength and amplitude,
M_d = m_d (a / 20 mm)² (2 / (λ/D))^s_d and M_s = m_s (a / 20 mm)² (2 / (λ/D))^s_s (second order in the
wave, growing as the waves shorten; zero for λ/D ≥ 2.3, where the paper's basic model is right).

Against (``observations``): the 22 observed regimes (Table I, Fig. 5); the f_col and V_col ranges
the paper states for the regime II tests of each amplitude and its single printed values (Sec.
IV A), with V_col as the experiments measure it (``v_col_tracked_mean``: 10-sample fits of 200 Hz
tracks); the Fig. 10 collision frequency (0.143 Hz at 1 Hz, a/s0 = 1); and Fig. 13's steady
separations (34 mm at 1.4 Hz, a/s0 = 0.5; 210 mm at 1.5 Hz, a/s0 = 1) and midpoint drift (300 mm).

Method: approximate Bayesian computation by sequential Monte Carlo (ABC-SMC, the population Monte
Carlo form of Beaumont, Cornuet, Marin & Robert 2009, Biometrika 96, 983): a population of
parameter sets is run as one ensemble (every paper condition for every particle in one
``simulate`` call), accepted below a shrinking discrepancy threshold, resampled with importance
weights and perturbed with a Gaussian kernel of twice the population's weighted covariance. The
first population is a scrambled Sobol design over the prior (``scipy.stats.qmc``). It is written
here rather than taken from an ABC package (pyabc, ELFI) because those evaluate one particle at
a time, and floewarp's point is to run a population as one ensemble on every core or a GPU.

One wave for every forcing (issue 28 §3): the envelope (t_s, β) and the phase φ₀ describe the
basin's wave, not the floe model, so only the paper's own model (the slope forcing, Eq. 5) fits
them, jointly with its floe's parameters; every other forcing is calibrated with them held at that
fit's point estimate (``shared_wave``) and fits its floe's parameters alone. The pair forcing
takes M_d and M_s from its table (``floewarp.pair_hydrodynamics``), so the drift and scattering
laws are not its parameters (``UNUSED_PARAMETERS``: held at zero).

Cross-validation reuses the simulations: for each frequency group left out, the particles are
reweighted by rejection on the discrepancy without that group (importance weights of the prior
over each particle's proposal), and the held-out conditions are predicted from that posterior.
"""

from __future__ import annotations

import importlib.util
import json
import math
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from . import figures
from .cases import INPUT_COLUMNS, validate_cases, wave_quantities
from .dispersion import wavenumber_from_frequency
from .engine import simulate
from .options import CALIBRATION_FORCINGS
from .paper import F_COL_TOLERANCE, SEPARATION_TOLERANCE, V_COL_TOLERANCE, paper_cases, within_stated_range
from .tables import write_table

SHORT_WAVES = 2.3  # λ/D below which the paper's basic model fails and Eq. 15's forces act (Sec. IV B, V)
LAB_DIAMETER = 0.4


@dataclass(frozen=True)
class Parameter:
    """An unmeasured input: its uniform prior on [low, high] (on log10 of the value if ``log``),
    unit and the reason for the prior."""

    low: float
    high: float
    unit: str
    reason: str
    log: bool = False


PARAMETERS = {
    "t_s": Parameter(0.5, 10.0, "s", "end of the transient envelope: the wavemaker ramps up over one to ten periods "
                                    "(the paper fits it to its probes without printing it)"),
    "beta": Parameter(1.0, 3.0, "-", "shape of the ramp â = α t^β; the paper's Sec. III A fits β per test"),
    "phase": Parameter(0.0, 2 * math.pi, "rad", "wave phase at the disks at t = 0: unknown, uniform"),
    "c0": Parameter(-4.0, -1.0, "-", "log10 of c_d at 1 Hz and 20 mm: the paper's 0.005 (Fig. 10b) within a "
                                     "decade and a half either way", log=True),
    "p": Parameter(0.0, 4.0, "-", "frequency exponent of c_d: the paper's tuned c_d rise about tenfold over "
                                  "0.5-1.5 Hz (p ≈ 2.1), with room either side"),
    "q": Parameter(-0.5, 2.0, "-", "amplitude exponent of c_d: about threefold over 10-40 mm (q ≈ 0.8)"),
    "restitution": Parameter(0.5, 1.0, "-", "the paper uses ε = 1; light plastic disks with foam edge barriers "
                                            "are unlikely to be elastic"),
    "K": Parameter(0.27, 0.37, "N/m", "mooring spring, 0.32 ± 0.05 N/m (Sec. III A)"),
    "C": Parameter(0.4, 0.6, "N s/m", "mooring damping, 0.5 ± 0.1 N s/m (Sec. III A)"),
    "drift": Parameter(0.0, 0.15, "N", "M_d at λ/D = 2 and a = 20 mm: the paper's values span 0.005-0.085 N (Sec. V)"),
    "drift_exponent": Parameter(0.0, 6.0, "-", "growth of M_d as λ/D falls below 2"),
    "scattering": Parameter(0.0, 0.05, "N", "M_s at λ/D = 2 and a = 20 mm: the paper's values span 0.002-0.03 N"),
    "scattering_exponent": Parameter(0.0, 6.0, "-", "growth of M_s as λ/D falls below 2"),
}
NAMES = tuple(PARAMETERS)
#: The wave's parameters: fitted once, under the slope forcing, and shared by every other (``shared_wave``).
WAVE_PARAMETERS = ("t_s", "beta", "phase")
#: The forcing whose calibration fits the wave: the paper's own model.
WAVE_FORCING = "slope"
#: Parameters a forcing does not use, held at these values under it: the pair forcing's drift and
#: scattering forces are its table's (Eqs. 14-15's M_d, M_s as outputs), so their laws are zero.
UNUSED_PARAMETERS = {"pair": {"drift": 0.0, "drift_exponent": 0.0, "scattering": 0.0, "scattering_exponent": 0.0}}

# The tolerances of the comparisons (F_COL_TOLERANCE, V_COL_TOLERANCE, SEPARATION_TOLERANCE) are
# the paper's (floewarp.paper): the model–data differences it states for its own model.


def inputs_from_parameters(parameters: pd.DataFrame, frequency, amplitude, wavelength_over_d) -> pd.DataFrame:
    """The simulate inputs (t_s, beta, phase, c_d, restitution, K, C, M_d, M_s) that parameter rows
    give for conditions of frequency [Hz], measured amplitude a_m [m] and λ/D (arrays of the rows'
    length): the drag law and the short-wave force laws of the module docstring."""
    frequency = np.asarray(frequency, float)
    amplitude = np.asarray(amplitude, float)
    ratio = np.asarray(wavelength_over_d, float)
    c0 = 10.0 ** parameters["c0"].to_numpy()
    drag = c0 * frequency ** parameters["p"].to_numpy() * (amplitude / 0.020) ** parameters["q"].to_numpy()
    short = ratio < SHORT_WAVES
    scale = (amplitude / 0.020) ** 2
    shortness = 2.0 / np.maximum(ratio, 1e-9)
    drift = np.where(short, parameters["drift"].to_numpy() * scale * shortness ** parameters["drift_exponent"].to_numpy(), 0.0)
    scattering = np.where(short, parameters["scattering"].to_numpy() * scale
                          * shortness ** parameters["scattering_exponent"].to_numpy(), 0.0)
    return pd.DataFrame({"t_s": parameters["t_s"].to_numpy(), "beta": parameters["beta"].to_numpy(),
                         "phase": parameters["phase"].to_numpy(), "c_d": drag,
                         "restitution": parameters["restitution"].to_numpy(), "K": parameters["K"].to_numpy(),
                         "C": parameters["C"].to_numpy(), "M_d": drift, "M_s": scattering}, index=parameters.index)


def observations() -> pd.DataFrame:
    """What the paper reports, one row per paper condition (``paper_cases``): observed regime, the
    stated f_col and V_col ranges (regime II tests), printed single values, and Fig. 13's separation
    and midpoint where the paper gives them; group = the condition's frequency (the CV groups)."""
    cases = paper_cases()
    table = cases[["frequency", "amplitude", "paper_a_over_s0", "paper_regime", "paper_f_col_min", "paper_f_col_max",
                   "paper_v_col_min", "paper_v_col_max", "paper_f_col", "paper_v_col"]].copy()
    table["paper_separation"] = np.nan
    table["paper_midpoint"] = np.nan
    table.loc["a10_f1.4", "paper_separation"] = 0.034
    table.loc["a20_f1.5", ["paper_separation", "paper_midpoint"]] = (0.210, 0.300)
    table["group"] = table["frequency"]
    return table


def synthetic_observations(truth: pd.Series, device="cpu", threads=None) -> pd.DataFrame:
    """``observations()`` as the model itself reports them at known parameters ``truth`` (one value
    per name of NAMES): its regimes, its f_col and V_col (as single values and as zero-width
    ranges where the paper states ranges), its separations and midpoint drift where the paper
    gives them. Calibrating against these must recover ``truth`` (the coverage check)."""
    observed = observations()
    simulated = simulate_particles(pd.DataFrame([truth[list(NAMES)]]), observed, device, threads).set_index("condition")
    synthetic = observed.copy()
    synthetic["paper_regime"] = simulated["regime"]
    for low, high, column in (("paper_f_col_min", "paper_f_col_max", "f_col"),
                              ("paper_v_col_min", "paper_v_col_max", "v_col_tracked_mean")):
        stated = np.isfinite(observed[low]) & (synthetic["paper_regime"] == "II") & np.isfinite(simulated[column])
        synthetic[low] = np.where(stated, simulated[column], np.nan)
        synthetic[high] = np.where(stated, simulated[column], np.nan)
    for target, column in (("paper_f_col", "f_col"), ("paper_v_col", "v_col_tracked_mean"),
                           ("paper_separation", "separation_mean"), ("paper_midpoint", "midpoint_drift")):
        given = np.isfinite(observed[target]) & np.isfinite(simulated[column])
        synthetic[target] = np.where(given, simulated[column], np.nan)
    return synthetic


def condition_cases(parameters: pd.DataFrame, conditions: pd.DataFrame, forcing: str = "slope") -> pd.DataFrame:
    """Every condition for every parameter row, particle-major: labels 'particle/condition';
    ``forcing``: the surge model of every case ("slope", Eq. 5, or "potential")."""
    n, m = len(parameters), len(conditions)
    k = wavenumber_from_frequency(conditions["frequency"].to_numpy(), 0.83)
    ratio = 2 * np.pi / k / LAB_DIAMETER
    rows = parameters.iloc[np.repeat(np.arange(n), m)].reset_index(drop=True)
    inputs = inputs_from_parameters(rows, np.tile(conditions["frequency"].to_numpy(), n),
                                    np.tile(conditions["amplitude"].to_numpy(), n), np.tile(ratio, n))
    inputs["frequency"] = np.tile(conditions["frequency"].to_numpy(), n)
    inputs["amplitude"] = np.tile(conditions["amplitude"].to_numpy(), n)
    if forcing != "slope":  # the slope forcing is the default: its tables stay as they were
        inputs["forcing"] = forcing
    inputs.index = [f"{p}/{c}" for p in range(n) for c in conditions.index]
    return inputs


def simulate_particles(parameters: pd.DataFrame, conditions: pd.DataFrame, device="cpu", threads=None,
                       forcing: str = "slope") -> pd.DataFrame:
    """Summary statistics of every condition under every parameter row: one row per (particle,
    condition) with particle, condition, n_collisions, regime, f_col, v_col_tracked_mean,
    separation_mean, midpoint_drift (failed cases as NaN)."""
    cases = condition_cases(parameters, conditions, forcing)
    summary = simulate(cases, device=device, event_capacity=0, threads=threads, progress=False).summary
    out = summary[["n_collisions", "regime", "f_col", "v_col_tracked_mean", "separation_mean", "midpoint_drift"]].copy()
    out["particle"] = np.repeat(np.arange(len(parameters)), len(conditions))
    out["condition"] = np.tile(conditions.index.to_numpy(), len(parameters))
    return out.reset_index(drop=True)


def discrepancies(simulated: pd.DataFrame, observed: pd.DataFrame, particles: int) -> np.ndarray:
    """Per particle and condition, the squared discrepancy between model and paper, shape
    (particles, conditions): 1 for a wrong regime; for each stated range, the distance outside
    it in units of the tolerance (10 % f_col, 25 % V_col), squared; for each printed value, the
    relative error over the tolerance, squared; Fig. 13's separations and midpoint likewise (15 %).
    A failed simulation counts 10."""
    conditions = len(observed)
    s = {name: simulated[name].to_numpy().reshape(particles, conditions) for name in
         ("n_collisions", "f_col", "v_col_tracked_mean", "separation_mean", "midpoint_drift")}
    regime = simulated["regime"].to_numpy().reshape(particles, conditions)
    d = np.zeros((particles, conditions))
    observed_regime = observed["paper_regime"].to_numpy()
    d += (regime != observed_regime[None, :]).astype(float)

    def outside(value, low, high, tolerance):
        below = np.maximum(low * (1 - tolerance) - value, 0.0) / (tolerance * low)
        above = np.maximum(value - high * (1 + tolerance), 0.0) / (tolerance * high)
        return np.where(np.isfinite(value), (below + above) ** 2, 0.0)

    for name, low, high, tolerance in (("f_col", "paper_f_col_min", "paper_f_col_max", F_COL_TOLERANCE),
                                       ("v_col_tracked_mean", "paper_v_col_min", "paper_v_col_max", V_COL_TOLERANCE)):
        applies = (observed["paper_regime"] == "II").to_numpy() & np.isfinite(observed[low].to_numpy())
        lo = np.where(applies, observed[low].to_numpy(), 1.0)
        hi = np.where(applies, observed[high].to_numpy(), 1.0)
        d += np.where(applies[None, :], outside(s[name], lo[None, :], hi[None, :], tolerance), 0.0)
    for name, column, tolerance in (("f_col", "paper_f_col", F_COL_TOLERANCE), ("v_col_tracked_mean", "paper_v_col", V_COL_TOLERANCE),
                                    ("separation_mean", "paper_separation", SEPARATION_TOLERANCE),
                                    ("midpoint_drift", "paper_midpoint", SEPARATION_TOLERANCE)):
        target = observed[column].to_numpy()
        applies = np.isfinite(target) & (target > 0)
        safe = np.where(applies, target, 1.0)
        value = np.nan_to_num(s[name], nan=0.0)
        d += np.where(applies[None, :], ((value - safe[None, :]) / (tolerance * safe[None, :])) ** 2, 0.0)
    failed = ~np.isfinite(s["n_collisions"].astype(float))
    d[failed] = 10.0
    return d


def _prior_sample(count: int, rng, names=NAMES) -> pd.DataFrame:
    """A scrambled Sobol design of ``count`` points over the prior box of ``names``."""
    from scipy.stats import qmc  # scipy.stats costs 0.8 s to import: only the calibration's draws need it

    # The first ``count`` points of a 2^m design (m the smallest with 2^m ≥ count): the balance of
    # Sobol' points holds for whole powers of two, and a population need not be one.
    design = qmc.Sobol(d=len(names), scramble=True, seed=rng)
    unit = design.random_base2(max(int(math.ceil(math.log2(max(count, 2)))), 1))[:count]
    return _from_unit(unit, names)


def _from_unit(unit: np.ndarray, names=NAMES) -> pd.DataFrame:
    lows = np.array([PARAMETERS[n].low for n in names])
    highs = np.array([PARAMETERS[n].high for n in names])
    return pd.DataFrame(lows + unit * (highs - lows), columns=list(names))


def _in_prior(values: np.ndarray, names=NAMES) -> np.ndarray:
    lows = np.array([PARAMETERS[n].low for n in names])
    highs = np.array([PARAMETERS[n].high for n in names])
    return np.all((values >= lows) & (values <= highs), axis=1)


@dataclass
class CalibrationResult:
    """What ``calibrate`` returns.

    posterior: the final population, one row per particle: the parameters (c0 as log10), weight
    (normalised), distance. generations: per generation, threshold ε, accepted particles,
    simulated particles and cases, acceptance rate, effective sample size. particles: every
    simulated particle (parameters, generation, total distance, proposal density ratio) with its
    per-condition discrepancies in ``discrepancy`` (particles × conditions), used by the cross-
    validation. cases: paper conditions simulated per particle; seconds; observed.
    """

    posterior: pd.DataFrame
    generations: pd.DataFrame
    particles: pd.DataFrame
    discrepancy: np.ndarray
    simulated: pd.DataFrame
    observed: pd.DataFrame
    seconds: float = 0.0
    cases: int = 0
    extra: dict = field(default_factory=dict)


def calibrate(population: int = 1000, generations: int = 5, observed: pd.DataFrame | None = None,
              device: str = "cpu", seed: int = 0, quantile: float = 0.5, threads: int | None = None,
              progress=None, fixed: dict | None = None, max_batches: int = 6, simulator=None,
              forcing: str = "slope", wave: dict | str | None = "shared") -> CalibrationResult:
    """Run the ABC-SMC calibration (module docstring): a first population of ``population``
    particles from the prior, then ``generations`` − 1 more, each of proposals in batches of
    ``population`` (at most ``max_batches``) until ``population`` fall below the threshold, the
    ``quantile`` of the previous generation's accepted distances.
    observed: the paper's results (``observations()``), or synthetic ones made by the model from
    known inputs, for the coverage check. fixed: parameters held at given values (name -> value,
    c0 as log10) instead of calibrated. simulator: in place of the two-disk model, a callable
    taking a parameter table (one row per particle, columns NAMES) and returning (a table with a
    ``particle`` column, the discrepancy matrix of shape (particles, conditions)); for checking
    the sampler on problems whose posterior is known. forcing: the surge model of every simulated
    case ("slope", Eq. 5; "potential", floewarp.hydrodynamics; "pair", floewarp.pair_hydrodynamics).
    wave: the wave's t_s, beta and phase held at these values, so that only the floe's parameters
    are fitted; "shared" (the default): ``shared_wave()``, the slope calibration's, under every
    forcing but slope, which fits them; None: fitted under this forcing too. Under
    "pair" the drift and scattering laws are held at zero (``UNUSED_PARAMETERS``). Returns a
    CalibrationResult."""
    started = time.perf_counter()
    if forcing not in CALIBRATION_FORCINGS:
        raise ValueError(f"calibrate: forcing = {forcing!r} cannot be calibrated; allowed: {list(CALIBRATION_FORCINGS)}")
    observed = observations() if observed is None else observed
    if isinstance(wave, str):
        if wave != "shared":
            raise ValueError(f"option 'wave' = {wave!r}: give 'shared', None or a dict of {list(WAVE_PARAMETERS)}")
        wave = None if forcing == WAVE_FORCING else shared_wave()
    fixed = _held_parameters(forcing, fixed, wave)
    free = _check_calibration_options(population, generations, fixed)
    evaluate = simulator or (lambda batch: _simulate_batch(batch, observed, device, threads, forcing))
    rng = np.random.default_rng(seed)
    history = _History()
    threshold, accepted, weights, covariance = np.inf, None, None, None
    for generation in range(generations):
        proposal, ratio, simulated, d = _propose_generation(generation, population, threshold, accepted, weights,
                                                            covariance, free, fixed, evaluate, max_batches, rng)
        distance = d.sum(axis=1)
        keep = _accepted_particles(distance, threshold, population)
        accepted = proposal[keep].reset_index(drop=True)
        weights = ratio[keep] / ratio[keep].sum()
        accepted_distance = distance[keep]
        history.record(generation, threshold, proposal, ratio, simulated, d, keep, weights, len(observed))
        covariance = _perturbation_covariance(accepted, weights, free)
        threshold = float(np.quantile(accepted_distance, quantile))
        if progress is not None:
            progress(f"calibrate: generation {generation}: {int(keep.sum())} of {len(proposal)} accepted "
                     f"(ESS {history.rows[-1]['ess']:.0f}), median distance {np.median(accepted_distance):.3g}, "
                     f"next threshold {threshold:.3g}")
    posterior = accepted.assign(weight=weights, distance=accepted_distance)
    return history.result(posterior, observed, time.perf_counter() - started)


def shared_wave(posterior: pd.DataFrame | None = None) -> dict:
    """The wave every forcing shares: t_s [s], beta and phase [rad] at the point estimate of the
    slope calibration (``posterior``, by default the shipped one), which fits them with the paper's
    model (module docstring)."""
    posterior = shipped_posterior(WAVE_FORCING) if posterior is None else posterior
    estimate = point_estimate(posterior)
    return {name: float(estimate[name]) for name in WAVE_PARAMETERS}


def _held_parameters(forcing: str, fixed: dict | None, wave: dict | None) -> dict:
    """Every parameter the calibration holds (name -> value): the user's ``fixed``, the ``wave``'s
    and those the forcing does not use; ValueError where they disagree."""
    held = dict(fixed or {})
    if wave is not None:
        if sorted(wave) != sorted(WAVE_PARAMETERS):
            raise ValueError(f"option 'wave' = {wave!r} must give exactly {list(WAVE_PARAMETERS)}")
        for name, value in wave.items():
            if name in held and held[name] != value:
                raise ValueError(f"parameter {name!r} is held at {held[name]!r} by 'fixed' and at {value!r} by 'wave'")
            held[name] = float(value)
    for name, value in UNUSED_PARAMETERS.get(forcing, {}).items():
        if held.get(name, value) != value:
            raise ValueError(f"parameter {name!r} = {held[name]!r}: under forcing = {forcing!r} it is not calibrated "
                             f"(the forcing computes that force itself) and stays {value}")
        held[name] = value
    return held


def _check_calibration_options(population, generations, fixed) -> list[str]:
    """The free parameters (NAMES less the ``fixed`` ones); ValueError for a fixed name that is not a
    parameter, or a population or generation count out of range; ImportError without scipy."""
    unknown = sorted(set(fixed) - set(NAMES))
    if unknown:
        raise ValueError(f"option 'fixed' names {unknown}, which are not calibrated parameters; they are {list(NAMES)}")
    for name, value, low, high in (("population", population, 4, 10**7), ("generations", generations, 1, 100)):
        if not isinstance(value, (int, np.integer)) or not low <= value <= high:
            raise ValueError(f"option '{name}' = {value!r} must be an integer in [{low}, {high}]")
    if importlib.util.find_spec("scipy") is None:
        raise ImportError("the calibration draws its designs and kernels with scipy, which is not installed: "
                          "pip install \"floewarp[calibrate]\" (or pip install scipy)")
    return [name for name in NAMES if name not in fixed]


def _simulate_batch(batch: pd.DataFrame, observed: pd.DataFrame, device, threads, forcing="slope"):
    """(summary rows, discrepancy matrix) of a batch of particles: every observed condition of every
    particle simulated as one ensemble."""
    simulated = simulate_particles(batch, observed, device, threads, forcing)
    return simulated, discrepancies(simulated, observed, len(batch))


def _propose_generation(generation, population, threshold, accepted, weights, covariance, free, fixed, evaluate,
                        max_batches, rng):
    """One generation's proposals, simulated: batches of ``population`` (from the prior in the first
    generation, perturbed from the accepted ones after) until ``population`` of them fall below the
    threshold, at most ``max_batches`` (the acceptance rate falls), so the population keeps its
    size. Returns (parameters, prior / proposal ratios, summary rows, discrepancies)."""
    batches = []
    while True:
        if generation == 0:
            batch, batch_ratio = _prior_sample(population, rng, free), np.ones(population)
        else:
            batch, batch_ratio = _perturb(accepted, weights, covariance, population, rng, free)
        batch = batch.assign(**fixed)[list(NAMES)]
        batch_simulated, batch_d = evaluate(batch)
        batches.append((batch, batch_ratio, batch_simulated, batch_d))
        below = sum(int((b[3].sum(axis=1) <= threshold).sum()) for b in batches)
        if below >= population or len(batches) >= max_batches or not np.isfinite(threshold):
            break
    offset = 0
    parts = []
    for batch, _, batch_simulated, _ in batches:
        parts.append(batch_simulated.assign(particle=batch_simulated["particle"] + offset))
        offset += len(batch)
    return (pd.concat([b[0] for b in batches], ignore_index=True), np.concatenate([b[1] for b in batches]),
            pd.concat(parts, ignore_index=True), np.concatenate([b[3] for b in batches]))


def _accepted_particles(distance: np.ndarray, threshold: float, population: int) -> np.ndarray:
    """Which proposals join the population: those below the threshold (every one in the first
    generation), the closest ``population`` of them if more, and the closest ten at least."""
    keep = distance <= threshold if np.isfinite(threshold) else np.ones(len(distance), bool)
    if keep.sum() > population:
        keep &= distance <= np.sort(distance[keep])[population - 1]
    if keep.sum() < min(10, population):
        keep = distance <= np.sort(distance)[min(10, population, len(distance)) - 1]
    return keep


def _perturbation_covariance(accepted: pd.DataFrame, weights: np.ndarray, free) -> np.ndarray:
    """Twice the population's weighted covariance (Beaumont et al. 2009), with a floor of a
    thousandth of each prior width so that a collapsed population can still move."""
    spread = np.array([PARAMETERS[n].high - PARAMETERS[n].low for n in free])
    sample = np.atleast_2d(np.cov(accepted[free].to_numpy().T, aweights=weights)) if len(accepted) > 1 else 0.0
    return 2.0 * np.nan_to_num(sample) + np.diag((1e-3 * spread) ** 2)


@dataclass
class _History:
    """Every particle a calibration simulated, by generation, and the generations' diagnostics."""

    rows: list = field(default_factory=list)
    parameters: list = field(default_factory=list)
    generation: list = field(default_factory=list)
    distance: list = field(default_factory=list)
    ratio: list = field(default_factory=list)
    simulated: list = field(default_factory=list)
    discrepancy: list = field(default_factory=list)

    def record(self, generation, threshold, proposal, ratio, simulated, d, keep, weights, conditions):
        distance = d.sum(axis=1)
        self.rows.append({"generation": generation, "threshold": float(threshold), "simulated": len(proposal),
                          "cases": len(proposal) * conditions, "accepted": int(keep.sum()),
                          "acceptance": float(keep.mean()), "ess": float(1.0 / np.sum(weights**2)),
                          "median_distance": float(np.median(distance[keep]))})
        offset = sum(len(p) for p in self.parameters)
        self.parameters.append(proposal)
        self.generation.append(np.full(len(proposal), generation))
        self.distance.append(distance)
        self.ratio.append(ratio)
        self.simulated.append(simulated.assign(particle=simulated["particle"] + offset))
        self.discrepancy.append(d)

    def result(self, posterior, observed, seconds) -> CalibrationResult:
        particles = pd.concat(self.parameters, ignore_index=True)
        particles["generation"] = np.concatenate(self.generation)
        particles["distance"] = np.concatenate(self.distance)
        particles["proposal_ratio"] = np.concatenate(self.ratio)
        result = CalibrationResult(posterior=posterior, generations=pd.DataFrame(self.rows), particles=particles,
                                   discrepancy=np.concatenate(self.discrepancy),
                                   simulated=pd.concat(self.simulated, ignore_index=True), observed=observed,
                                   seconds=seconds)
        result.cases = int(sum(r["cases"] for r in self.rows))
        return result


def _perturb(accepted: pd.DataFrame, weights: np.ndarray, covariance: np.ndarray, count: int, rng, names=NAMES):
    """``count`` proposals: particles drawn by weight, moved by N(0, covariance), kept inside the
    prior; and each proposal's prior / proposal density ratio (up to a constant), the importance
    weight of population Monte Carlo ABC."""
    from scipy.stats import multivariate_normal  # scipy.stats: only the calibration's draws need it

    values = accepted[list(names)].to_numpy()
    out = []
    while sum(len(o) for o in out) < count:
        picks = rng.choice(len(values), size=count, p=weights)
        moved = values[picks] + rng.multivariate_normal(np.zeros(len(names)), covariance, size=count)
        out.append(moved[_in_prior(moved, names)])
    proposal = np.concatenate(out)[:count]
    kernel = multivariate_normal(mean=np.zeros(len(names)), cov=covariance, allow_singular=True)
    density = np.array([np.sum(weights * np.atleast_1d(kernel.pdf(values - point))) for point in proposal])
    ratio = 1.0 / np.maximum(density, 1e-300)
    return pd.DataFrame(proposal, columns=list(names)), ratio


def posterior_summary(posterior: pd.DataFrame) -> pd.DataFrame:
    """Per parameter: weighted median, 5 % and 95 % quantiles (the 90 % interval), the point
    estimate ``calibrated`` uses (``point_estimate``), the prior bounds, unit; c0 as c_d at 1 Hz,
    20 mm (not log10)."""
    rows = []
    best = point_estimate(posterior)
    for name in NAMES:
        values = posterior[name].to_numpy()
        quantiles = list(_weighted_quantiles(values, posterior["weight"].to_numpy(), (0.05, 0.5, 0.95))) + [best[name]]
        spec = PARAMETERS[name]
        if spec.log:
            quantiles = 10.0 ** np.asarray(quantiles)
            bounds = (10.0 ** spec.low, 10.0 ** spec.high)
            shown = "c_d(1 Hz, 20 mm)"
        else:
            bounds = (spec.low, spec.high)
            shown = name
        rows.append({"parameter": name, "shown_as": shown, "q05": quantiles[0], "median": quantiles[1], "q95": quantiles[2],
                     "point_estimate": quantiles[3], "prior_low": bounds[0], "prior_high": bounds[1], "unit": spec.unit, "prior_reason": spec.reason})
    return pd.DataFrame(rows).set_index("parameter")


def _weighted_quantiles(values, weights, quantiles):
    order = np.argsort(values)
    cumulative = np.cumsum(weights[order])
    cumulative /= cumulative[-1]
    return [float(np.interp(q, cumulative - 0.5 * weights[order] / weights.sum(), values[order])) for q in quantiles]


def cross_validate(result: CalibrationResult, keep: int | None = None) -> pd.DataFrame:
    """Leave-one-frequency-group-out skill from the calibration's own simulations. For each group g:
    every simulated particle is scored on the discrepancy without g, the ``keep`` best (default: the
    final population's size) form the held-out posterior, weighted by their prior / proposal ratio;
    the held-out conditions' regimes are predicted by the posterior's most probable regime, f_col and
    V_col by its weighted median. Returns one row per condition with in-sample and held-out
    predictions, the observed regime and whether each prediction got it right."""
    observed = result.observed
    conditions = list(observed.index)
    keep = keep or len(result.posterior)
    d = result.discrepancy
    simulated = result.simulated
    groups = observed["group"].to_numpy()
    ratio = result.particles["proposal_ratio"].to_numpy()
    rows = []
    full = np.argsort(d.sum(axis=1))[:keep]
    for g in np.unique(groups):
        inside = groups != g
        chosen = np.argsort(d[:, inside].sum(axis=1))[:keep]
        for column in np.flatnonzero(~inside):
            label = conditions[column]
            rows.append({"condition": label, "group": g,
                         **_predict(simulated, label, chosen, ratio, "held_out"),
                         **_predict(simulated, label, full, ratio, "in_sample")})
    table = pd.DataFrame(rows).set_index("condition").loc[conditions]
    table["paper_regime"] = observed["paper_regime"]
    for kind in ("in_sample", "held_out"):
        table[f"{kind}_regime_ok"] = table[f"{kind}_regime"] == table["paper_regime"]
        for name, low, high, tolerance in (("f_col", "paper_f_col_min", "paper_f_col_max", F_COL_TOLERANCE),
                                           ("v_col", "paper_v_col_min", "paper_v_col_max", V_COL_TOLERANCE)):
            centre = 0.5 * (observed[low] + observed[high])
            stated = (observed["paper_regime"] == "II") & np.isfinite(observed[low])
            value = table[f"{kind}_{name}"]
            table[f"{kind}_{name}_error"] = np.where(stated, value / centre - 1, np.nan)
            inside = within_stated_range(value, observed[low], observed[high], tolerance)
            table[f"{kind}_{name}_in_range"] = pd.array(np.where(stated, inside, pd.NA), dtype="boolean")
    return table


def _predict(simulated, label, chosen, ratio, prefix):
    own = simulated[simulated["condition"] == label].set_index("particle").loc[chosen]
    w = ratio[chosen] / ratio[chosen].sum()
    regimes = own["regime"].fillna("failed").to_numpy()
    scores = {r: w[regimes == r].sum() for r in np.unique(regimes)}
    regime = max(scores, key=scores.get)
    out = {f"{prefix}_regime": regime, f"{prefix}_regime_probability": scores[regime]}
    for name, column in (("f_col", "f_col"), ("v_col", "v_col_tracked_mean")):
        values = own[column].to_numpy(dtype=float)
        ok = np.isfinite(values)
        out[f"{prefix}_{name}"] = _weighted_quantiles(values[ok], w[ok], (0.5,))[0] if ok.any() else np.nan
    return out


POSTERIOR_FILE = "posterior.parquet"
#: The shipped posterior of the calibration under each forcing (studies/calibration.py --ship).
POSTERIOR_FILES = {"slope": POSTERIOR_FILE, "potential": "posterior_potential.parquet", "pair": "posterior_pair.parquet"}
#: The held-out skill of each shipped calibration (``skill`` of its cross-validation), which
#: ``calibrated`` reads to choose the forcing.
SKILL_FILE = "calibration_skill.json"


def shipped_posterior(forcing: str = "slope") -> pd.DataFrame:
    """The posterior sample of the calibration under ``forcing`` that ships with floewarp (made
    by studies/calibration.py --ship [--forcing potential])."""
    if forcing not in POSTERIOR_FILES:
        raise ValueError(f"forcing = {forcing!r}: the shipped calibrations are {sorted(POSTERIOR_FILES)}")
    path = resources.files("floewarp").joinpath("data", POSTERIOR_FILES[forcing])
    if not path.is_file():
        raise ValueError(f"no shipped calibration under forcing = {forcing!r} (floewarp/data/{POSTERIOR_FILES[forcing]}): "
                         f"make it with python studies/calibration.py --ship --forcing {forcing}")
    with path.open("rb") as handle:
        return pd.read_parquet(handle)


def shipped_forcings() -> list[str]:
    """The forcings with a shipped calibration (a posterior in floewarp/data), slope first."""
    return [forcing for forcing, name in POSTERIOR_FILES.items()
            if resources.files("floewarp").joinpath("data", name).is_file()]


def shipped_skill() -> dict:
    """{forcing: held-out skill (``skill``'s dict)} of the shipped calibrations; {} when none is recorded."""
    path = resources.files("floewarp").joinpath("data", SKILL_FILE)
    if not path.is_file():
        return {}
    return json.loads(path.read_text())


def preferred_forcing(skills: dict | None = None) -> str:
    """The forcing whose shipped calibration predicts held-out conditions best (leave one
    frequency group out): the higher held-out regime accuracy, then the smaller sum of the median
    held-out f_col and V_col errors. "slope" (the paper's model) when only it is recorded."""
    skills = shipped_skill() if skills is None else skills
    candidates = [f for f in POSTERIOR_FILES if f in skills] or ["slope"]

    def score(forcing):
        held = skills[forcing]
        return (-held["held_out_regime_accuracy"],
                held["held_out_f_col_error_median"] + held["held_out_v_col_error_median"])

    return min(candidates, key=lambda f: score(f) if f in skills else (0.0, 0.0))


def point_estimate(posterior: pd.DataFrame) -> pd.Series:
    """The point estimate ``calibrated`` uses: the posterior particle closest to the paper's
    results (smallest ``distance``), one parameter set (c0 as log10).

    Not the marginal medians: the posterior is broad and its parameters trade off (a high c0 with
    a low p gives the same drag at the tested frequencies), so the medians of each marginal
    combine into a set that no particle is near; for the shipped posterior that set fits the
    paper far worse (discrepancy 299 against 14.5, 13 of the 22 observed regimes against 19)."""
    if "distance" not in posterior.columns:
        raise ValueError("the posterior has no 'distance' column (each particle's discrepancy from the paper, "
                         "as floewarp calibrate writes it): the point estimate is the particle of smallest distance")
    return posterior.loc[posterior["distance"].idxmin(), list(NAMES)].astype(float)


CALIBRATED_COLUMNS = ("t_s", "beta", "phase", "c_d", "restitution", "K", "C", "M_d", "M_s")


def calibrated(cases: pd.DataFrame, replicates: int = 0, seed: int = 0, posterior: pd.DataFrame | None = None,
               forcing: str | None = None) -> pd.DataFrame:
    """A cases table for ``simulate`` in which every calibrated input the user did not give
    (t_s, beta, phase, c_d, restitution, K, C, M_d, M_s) is filled from the calibration; the
    columns the user gave are kept. Only frequency (or wavelength) and the measured amplitude are
    needed for a lab test of the paper's set-up.

    forcing: whose calibration fills them, "slope", "potential" or "pair" (its M_d and M_s are
    zero: the pair forcing computes them); by default the one with the best held-out skill
    (``preferred_forcing``), or the one the cases' own ``forcing`` column names. The choice is
    the output's ``forcing`` column. With ``posterior`` given, its forcing is ``forcing``
    (default "slope").

    replicates = 0: one row per case at the posterior's point estimate (``point_estimate``: the
    particle closest to the paper's results). replicates = N: N posterior draws per case (by
    weight, from a generator seeded by ``seed``), case-major (a case's N rows are contiguous, in
    input order), labelled "<label>/<k>".
    """
    if not isinstance(replicates, (int, np.integer)) or replicates < 0:
        raise ValueError(f"option 'replicates' = {replicates!r} must be a non-negative integer")
    forcing = _calibration_forcing(cases, forcing, posterior)
    posterior = shipped_posterior(forcing) if posterior is None else posterior
    complete = validate_cases(cases)
    waves = wave_quantities(complete)
    ratio = waves["wavelength"] / complete["diameter"].to_numpy()
    if replicates == 0:
        parameters = pd.DataFrame([point_estimate(posterior)] * len(cases))
        index = cases.index
        source = cases
    else:
        rng = np.random.default_rng(seed)
        weights = posterior["weight"].to_numpy() / posterior["weight"].sum()
        picks = rng.choice(len(posterior), size=(len(cases), replicates), p=weights)
        parameters = posterior.iloc[picks.ravel()][list(NAMES)].reset_index(drop=True)
        source = cases.iloc[np.repeat(np.arange(len(cases)), replicates)]
        index = [f"{label}/{k}" for label in cases.index for k in range(replicates)]
        ratio = np.repeat(ratio, replicates)
        complete = complete.iloc[np.repeat(np.arange(len(cases)), replicates)]
    frequency = np.repeat(waves["frequency"], max(replicates, 1)) if replicates else waves["frequency"]
    filled = inputs_from_parameters(parameters, frequency, complete["amplitude"].to_numpy(), ratio)
    out = source.copy()
    out.index = index
    for column in CALIBRATED_COLUMNS:
        if column not in cases.columns:
            out[column] = filled[column].to_numpy()
    out["forcing"] = forcing
    assert all(c in INPUT_COLUMNS for c in CALIBRATED_COLUMNS)
    return out


def _calibration_forcing(cases: pd.DataFrame, forcing, posterior) -> str:
    """The forcing of ``calibrated``: the argument, else the cases' own (one for all), else the
    preferred one (slope with a posterior given)."""
    given = list(pd.unique(cases["forcing"])) if "forcing" in cases.columns else []
    if len(given) > 1:
        raise ValueError(f"calibrated: the cases' column 'forcing' has {given}; one calibration fills a table, "
                         "so give one forcing (or call calibrated per forcing)")
    if forcing is not None and given and given[0] != forcing:
        raise ValueError(f"calibrated: forcing = {forcing!r}, but the cases' column 'forcing' is {given[0]!r}")
    chosen = forcing or (given[0] if given else ("slope" if posterior is not None else preferred_forcing()))
    if chosen not in POSTERIOR_FILES:
        raise ValueError(f"calibrated: forcing = {chosen!r}; allowed: {sorted(POSTERIOR_FILES)}")
    return chosen


def calibrated_paper_cases(posterior: pd.DataFrame | None = None, forcing: str | None = None) -> pd.DataFrame:
    """The paper's 22 conditions (``floewarp.paper_cases()``: the same rows and ``paper_`` columns)
    with every unmeasured input (t_s, beta, phase, c_d, restitution, K, C, M_d, M_s) at the
    calibration's point estimate (``calibrated``, under ``forcing``: by default the preferred one)
    instead of the hand-tuned values."""
    cases = paper_cases()
    return calibrated(cases.drop(columns=[c for c in CALIBRATED_COLUMNS if c in cases.columns]), posterior=posterior,
                      forcing=forcing)


def write_calibration(result: CalibrationResult, validation: pd.DataFrame | None, out) -> list:
    """Posterior (Parquet with units), its summary, the generations' diagnostics, the cross-
    validation table, and figures (marginals, pair plot, predictive checks) into ``out``."""
    out = Path(out)
    schemas = ({**{n: (p.unit if not p.log else "log10", p.reason) for n, p in PARAMETERS.items()},
                "weight": ("-", "normalised importance weight"), "distance": ("-", "total discrepancy from the paper")},)
    paths = write_table(result.posterior, out, "posterior", "posterior", schemas, index=False)
    paths += write_table(posterior_summary(result.posterior), out, "posterior_summary", "posterior_summary",
                         ({"q05": ("", "5 % quantile"), "median": ("", "weighted median"),
                           "point_estimate": ("", "the particle closest to the paper (what calibrated() uses)"),
                           "q95": ("", "95 % quantile"), "prior_low": ("", "prior's lower bound"),
                           "prior_high": ("", "prior's upper bound"), "unit": ("", "unit"),
                           "prior_reason": ("", "why this prior"), "shown_as": ("", "what the row shows")},))
    paths += write_table(result.generations, out, "generations", "calibration_generations",
                         ({"threshold": ("-", "acceptance threshold"), "ess": ("-", "effective sample size")},), index=False)
    if validation is not None:
        paths += write_table(validation, out, "cross_validation", "cross_validation", (), index=True)
    paths += figures.calibration_figures(result, validation, out, PARAMETERS)
    return paths


def tracking_bias(device="cpu", threads=None) -> pd.DataFrame:
    """V_col as the experiments measure it (``v_col_tracked_mean``: 10-sample fits of 200 Hz tracks)
    against the instantaneous V_col (``v_col_mean``, Eq. 13) on the paper's cases with collisions:
    one row per case with both and their relative difference ``bias``."""
    summary = simulate(paper_cases(), device=device, threads=threads, progress=False).summary
    both = summary[(summary["n_collisions"] > 0) & np.isfinite(summary["v_col_tracked_mean"])]
    table = both[["frequency", "paper_a_over_s0", "regime", "n_collisions", "v_col_mean", "v_col_tracked_mean"]].copy()
    table["bias"] = table["v_col_tracked_mean"] / table["v_col_mean"] - 1
    return table


def coverage(truths: pd.DataFrame, population: int, generations: int, device="cpu", seed: int = 0, threads=None,
             progress=None) -> pd.DataFrame:
    """The coverage check: for each row of known parameters ``truths``, calibrate against the
    model's own results at them (``synthetic_observations``) and record, per parameter, the
    truth, the posterior's 90 % interval, whether it holds the truth, and the interval's width
    over the prior's (how much the data constrain it). One row per truth and parameter."""
    rows = []
    for k, (_, truth) in enumerate(truths.iterrows()):
        synthetic = synthetic_observations(truth, device, threads)
        result = calibrate(population, generations, observed=synthetic, device=device, seed=seed + k, threads=threads)
        summary = posterior_summary(result.posterior)
        for name in NAMES:
            spec = PARAMETERS[name]
            value = 10.0 ** truth[name] if spec.log else truth[name]
            low, high = summary.loc[name, "q05"], summary.loc[name, "q95"]
            prior = (10.0 ** spec.high - 10.0 ** spec.low) if spec.log else spec.high - spec.low
            rows.append({"truth_id": k, "parameter": name, "truth": value, "q05": low, "median": summary.loc[name, "median"],
                         "q95": high, "covered": bool(low <= value <= high), "width_over_prior": (high - low) / prior})
        if progress is not None:
            progress(f"coverage: truth {k + 1} of {len(truths)}: {sum(r['covered'] for r in rows[-len(NAMES):])} of "
                     f"{len(NAMES)} parameters inside their 90 % interval")
    return pd.DataFrame(rows)


def skill(validation: pd.DataFrame) -> dict:
    """Headline skill of a cross-validation table, in sample and held out: regime accuracy; for the
    regime II tests, median |f_col| and |V_col| errors against the centre of the stated range, and
    the fraction inside the stated range widened by the paper's model error (10 %, 25 %)."""
    out = {}
    for kind in ("in_sample", "held_out"):
        out[f"{kind}_regime_accuracy"] = float(validation[f"{kind}_regime_ok"].mean())
        for name in ("f_col", "v_col"):
            errors = validation[f"{kind}_{name}_error"].abs().dropna()
            out[f"{kind}_{name}_error_median"] = float(errors.median()) if len(errors) else float("nan")
            inside = validation[f"{kind}_{name}_in_range"].dropna() if f"{kind}_{name}_in_range" in validation else []
            out[f"{kind}_{name}_in_range"] = float(inside.mean()) if len(inside) else float("nan")
            out[f"{kind}_{name}_checks"] = len(inside)
    return out


def run_calibration(out, population: int = 1000, generations: int = 5, device="cpu", seed: int = 0, threads=None,
                    progress=None, forcing: str = "slope", wave: dict | str | None = "shared") -> tuple:
    """The whole calibration as ``floewarp calibrate`` runs it: ABC-SMC against the paper, the
    leave-one-frequency-out cross-validation, and every table and figure (``write_calibration``)
    in ``out``. wave: as ``calibrate``'s. Returns (result, validation, paths)."""
    result = calibrate(population, generations, device=device, seed=seed, threads=threads, progress=progress,
                       forcing=forcing, wave=wave)
    validation = cross_validate(result)
    paths = write_calibration(result, validation, out)
    return result, validation, paths
