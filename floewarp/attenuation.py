"""Wave attenuation computed from the floes: the sea's energy balance solved with the chain.

An open chain of floes lies on x ≥ 0 with the incident sea entering at x = 0. Each sea component m
carries the energy E_m = ½ ρ g a_m² [J/m²] at the group velocity c_g,m, and loses to the floes the
power S_m(x) [W/m²] that they take from it: the work of component m's forcing on the floes (its
slope force and its share of the drag), which the floes dissipate in collisions, in the drag's
wake and in their moorings. In steady state

    c_g,m dE_m/dx = −S_m(x)                                       (wave energy balance, per component)

and S_m depends on the local amplitudes, a_m(x). The method (as in the coupled models of Herman,
Cheng & Shen 2019, The Cryosphere 13, 2887, solved here by iteration rather than marched in time):

1. start from the unattenuated sea, a_m(x) = a_m(0);
2. run the chain with those amplitude profiles (every floe forced by its local a_m) and measure
   each floe's power per component over an averaging window after the transient;
3. march the energy balance from x = 0 across bins of floes: within a bin the loss is taken
   proportional to the component's energy, S_m = γ_m E_m, with γ_m the bin's measured power over
   the mean energy the run had there (the log-mean of the bin's ends), so E_m(x + Δx) =
   E_m(x) exp(−γ_m Δx / c_g,m); the bin's power and rates are first corrected for the energy
   that reaches it against the energy the run forced its floes with, S ∝ E^(1 + p)
   (``response_exponent`` p, ½ for quadratic drag). The iteration so converges in a few runs
   even where the chain takes most of the sea's energy. A bin's net power is shared over the
   components as their measured powers are (never charging one a negative share, see
   ``power_taken``); a bin whose floes did net work on the sea (pushed by their neighbours)
   gives it back;
4. run the next iteration with the marched profile; once the mismatch between the profile a run
   used and the one it gives stops contracting (the runs' powers scatter, collisions being
   chaotic), run each iteration with the mean energy of the profiles marched since (Polyak
   averaging), until that mean's energy flux profile, Σ_m ½ ρ g a_m(x)² c_g,m, moves by less
   than ``tolerance`` (default 2 %) of the flux the chain takes out, or of the flux left where
   that is less. A chain that has converged stops running;
5. march the mean power of the averaged runs once more, each bin removing exactly what its
   floes took: the solved profile, whose books (the incident minus the transmitted flux against
   what the floes dissipated in collisions, drag and moorings, and gained) close by
   construction wherever the sea carried what the floes took; a gap (``energy_closure``) flags
   a chain whose floes took energy the solved sea does not have there.

Each component's attenuation coefficient α_m [1/m] is fitted to ln a_m(x) over the chain, with
its standard error from the runs' scatter, and the power
law α ∝ f^n is fitted across the components.

Limits: 1D (one row of floes in a strip of one mean diameter, under a unidirectional sea), no wave
scattering or reflection by the floes, no floe breakup, no rafting; the sea's phases are those of
the incident sea (only the amplitudes change with x).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from . import figures
from .cases import INPUT_COLUMNS
from .chains import CHAIN_COLUMNS, components_beyond_table, sea_domain, simulate_chains, validate_chains
from .dispersion import group_velocity, wavenumber_from_frequency
from .schema import (ATTENUATION_ALPHA_COLUMNS, ATTENUATION_PROFILE_COLUMNS, ATTENUATION_SUMMARY_COLUMNS,
                     CHAIN_SUMMARY_COLUMNS)
from .sea import sea_components
from .tables import write_table

CLOSURE_LIMIT = 0.1
"""Relative gap between a chain's flux drop and its dissipation above which its status says
``energy_unclosed`` (a gap under a thousandth of the incident flux never does): its profile and α are not
to be trusted (typically floes so long or the attenuation so strong that one bin takes most of the
sea's energy: use smaller floes_per_bin and more iterations)."""


@dataclass
class AttenuationResult:
    """What ``attenuate`` returns.

    summary: one row per chain: the chain's inputs, iterations and converged, incident and
    transmitted energy flux [W/m], transmission (their ratio), the dissipation inside the chain
    [W/m of crest] split into collisions, drag and moorings, floe_energy_gain [W/m] (the floes'
    gain of mechanical energy over the window, e.g. a drift they pick up), energy_closure
    ((incident − transmitted) / (dissipation + gain) − 1), status (the runs' statuses, plus
    ``unconverged`` where the iteration stopped at max_iterations and ``energy_unclosed`` where
    the flux drop and the dissipation differ by more than CLOSURE_LIMIT), the power law α = alpha_prefactor
    f^alpha_exponent over the
    components (NaN with one), and the chain statistics of the last run (impacts per floe per
    peak period, ...).
    profile: one row per chain, component and node: chain, component, frequency [Hz], x [m],
    amplitude [m].
    alpha: one row per chain and component: frequency [Hz], wavenumber [1/m], amplitude_in and
    amplitude_out [m], alpha [1/m] (least-squares fit of ln a(x) = ln a0 − α x), alpha_stderr
    [1/m] (its standard error from the runs' scatter: over the averaged runs, or the replicate
    chains of the last run; NaN for one replicate without averaging), power [W/m]
    (what the component lost in the chain). An α within two standard errors of zero is not
    resolved: the floes' scatter hides it, and the power law leaves it out.
    chains: the replicate chains' summary rows (``simulate_chains``) from each chain's last run.
    history: one row per chain and iteration: mismatch (between the flux profile the run used and
    the one its powers give), change (how far the solution moved) and averaged (the runs in the
    Polyak mean so far), both relative to ``_ChainSolve.scale``.
    timings: seconds (wall time of the whole solve), chain_seconds (in the chain runs),
    floe_steps (over every run, replicates included) and floe_steps_per_second (floe_steps over
    seconds: the coupled solve's cost per floe-step, host work included).
    """

    summary: pd.DataFrame
    profile: pd.DataFrame
    alpha: pd.DataFrame
    chains: pd.DataFrame = field(default_factory=pd.DataFrame)
    history: pd.DataFrame = field(default_factory=pd.DataFrame)
    timings: dict = field(default_factory=dict)


def floe_size_distribution(kind: str, count: int, diameter: float, rng, spread: float = 0.0,
                           exponent: float = 2.0, smallest: float | None = None, largest: float | None = None) -> np.ndarray:
    """``count`` floe diameters [m]: "uniform" (diameter × (1 ± spread), as the chains' own
    diameter_spread) or "power" (a truncated power law N(>D) ∝ D^−exponent between ``smallest``
    and ``largest``, the form field floe-size distributions take, e.g. Toyota et al. 2011 for
    the marginal ice zone; defaults diameter/3 and 3 × diameter)."""
    if kind == "uniform":
        if not 0 <= spread < 1:
            raise ValueError(f"option 'spread' = {spread!r} must be in [0, 1)")
        return diameter * (1 + spread * rng.uniform(-1, 1, count))
    if kind == "power":
        low = smallest if smallest is not None else diameter / 3
        high = largest if largest is not None else 3 * diameter
        if not (0 < low < high and exponent > 0):
            raise ValueError(f"a power-law floe-size distribution needs 0 < smallest < largest and exponent > 0, "
                             f"got {low}, {high}, {exponent}")
        u = rng.uniform(0, 1, count)
        # Inverse of the truncated Pareto CDF F(D) = (1 − (low/D)^p) / (1 − (low/high)^p).
        return low / (1 - u * (1 - (low / high) ** exponent)) ** (1 / exponent)
    raise ValueError(f"option 'fsd' = {kind!r}: use 'uniform' or 'power'")


def attenuate(chains: pd.DataFrame, floes: pd.DataFrame | None = None, device: str = "cpu", *, dt: float | None = None,
              periods: float = 40.0, average_periods: float = 20.0, floes_per_bin: int = 1, replicates: int = 4,
              tolerance: float = 0.02, max_iterations: int = 12, relaxation: float = 1.0, burn_in: int = 2,
              response_exponent: float = 0.5, progress=None) -> AttenuationResult:
    """Solve the coupled wave energy balance for each chain of ``chains`` (open or moored ends;
    columns of ``floewarp.CHAIN_COLUMNS``; one row per chain), the incident sea entering at the
    chain's first floe. The module docstring gives the method.

    floes: optional per-floe table (as for ``simulate_chains``) of the replicate chains, labelled
    LABEL#0, LABEL#1, ... (``floe_layout`` makes one from a floe-size distribution). dt [s]: the
    chain step (default: 1/200 of the shortest
    period, at most 10 ms). periods: run length in peak periods (the same for every chain of a
    call, so the chains of one call share their peak period); average_periods: the last so many
    periods are the averaging window. floes_per_bin: floes per bin of the energy march.
    replicates: chains run per row, with seeds seed, seed + 1, ... (other JONSWAP phases and floe
    diameters), whose powers are averaged: collisions are chaotic, and the energy balance needs
    their mean, not one realisation's. tolerance: convergence of the flux profile, relative to
    the flux the chain takes out or, where less, the flux left (``_ChainSolve.scale``).
    max_iterations. relaxation: the weight of the marched profile in each update (in energy).
    response_exponent: how a floe's loss grows with the energy forcing it, S ∝ E^(1 + p) (½ for
    quadratic drag, 0 for a linear response); the march corrects each bin's measured power by it
    for the energy that reaches the bin (``_bin_step``), so a run forced too hard or too softly
    still gives nearly the right profile. The fixed point does not depend on it, only how fast the
    iteration reaches it. Once the mismatch stops contracting (falls by less than a factor 0.7
    in an iteration, and at least ``burn_in`` runs in) the runs' scatter dominates, and each run
    uses the mean of the profiles marched since (Polyak averaging); the iteration has converged
    when that mean moves by less than ``tolerance`` (at least three runs averaged), or, before
    any averaging, when the mismatch itself falls below it (deterministic chains, e.g. held floes).
    progress: a callable receiving one line per iteration.

    The returned profile is marched once more from the mean powers of the averaged runs, each bin
    removing exactly what its floes took (``_ChainSolve.solution``), and energy_closure compares
    its flux drop with the mean of what the same runs' floes dissipated (collisions, drag,
    moorings) and gained; ``history`` holds, per chain and iteration, the mismatch between the
    profile a run used and the one its powers give, and how far the solution moved.
    """
    complete = validate_chains(chains)
    tp = _check_attenuation(complete, floes, periods=periods, average_periods=average_periods, tolerance=tolerance,
                            relaxation=relaxation, response_exponent=response_exponent, floes_per_bin=floes_per_bin,
                            max_iterations=max_iterations, replicates=replicates, burn_in=burn_in)
    dt, duration, window = _run_length(complete, tp, dt, periods, average_periods)
    runs = _replicate(chains, complete, replicates).assign(duration=duration, average_start=duration - window)
    seas = {label: sea_components(row) for label, row in complete.iterrows()}
    started = time.perf_counter()
    edges, solves = _start_solves(complete, runs, floes, seas, device, dt, floes_per_bin)
    cost = {"chain_seconds": 0.0, "floe_steps": 0}
    history, iteration, active = [], 0, list(complete.index)
    while active and iteration < max_iterations:
        iteration += 1
        history += _iterate(iteration, active, complete, runs, floes, seas, edges, solves, device, dt, window, replicates,
                            cost, tolerance=tolerance, burn_in=burn_in, relaxation=relaxation,
                            response_exponent=response_exponent)
        if progress is not None:
            moved = max(solves[label].last["change"] for label in active)
            progress(f"attenuate: iteration {iteration}: flux profile moved by up to {moved:.1%} of the flux taken or left "
                     f"(converged below {tolerance:.0%}); {sum(not solves[label].converged for label in active)} of "
                     f"{len(complete)} chains still settling")
        active = [label for label in active if not solves[label].converged]
    out = _tables(complete, solves, seas, edges, pd.DataFrame(history))
    seconds = time.perf_counter() - started
    out.timings = {"seconds": seconds, **cost,
                   "floe_steps_per_second": cost["floe_steps"] / seconds if seconds > 0 else float("nan")}
    return out


def _check_attenuation(complete: pd.DataFrame, floes, *, periods, average_periods, tolerance, relaxation,
                       response_exponent, floes_per_bin, max_iterations, replicates, burn_in) -> float:
    """The checks of an attenuate call before anything runs: open or moored chains without an
    imposed decay or a drift force (M_d, or the pair forcing's), one peak period for all, the options in range and a floes
    table of the replicate chains. Returns the peak period [s]; ValueError names what is wrong."""
    bad = complete["boundary"] == "periodic"
    if bad.any():
        raise ValueError(f"chain(s) {list(complete.index[bad])}: attenuation needs open or moored ends, not periodic")
    if (complete["attenuation"] > 0).any():
        raise ValueError("column 'attenuation' is the imposed exponential decay; the coupled solve computes it: leave it 0")
    if (complete["M_d"] != 0).any():
        raise ValueError("column 'M_d' (a drift force) is not a loss of any sea component: leave it 0 for the coupled solve")
    pair = complete["forcing"] == "pair"
    if pair.any():
        raise ValueError(f"chain(s) {list(complete.index[pair])[:10]}: forcing 'pair' gives each floe a mean drift force "
                         "from its neighbours, which is not a loss of any sea component (as 'M_d'): use forcing "
                         "'slope' or 'potential' for the coupled solve")
    period = np.where(complete["sea"] == "jonswap", complete["tp"], 1.0 / complete["frequency"])
    if not np.allclose(period, period[0]):
        raise ValueError("the chains of one attenuate call must share their peak period (run each period separately)")
    for name, value, low, high in (("periods", periods, 2.0, 1e5), ("average_periods", average_periods, 1.0, periods),
                                   ("tolerance", tolerance, 1e-6, 0.5), ("relaxation", relaxation, 0.05, 1.0),
                                   ("response_exponent", response_exponent, 0.0, 2.0)):
        if not (np.isfinite(value) and low <= value <= high):
            raise ValueError(f"option '{name}' = {value!r} out of range; allowed [{low:g}, {high:g}]")
    for name, value in (("floes_per_bin", floes_per_bin), ("max_iterations", max_iterations), ("replicates", replicates),
                        ("burn_in", burn_in)):
        if not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"option '{name}' = {value!r} must be a positive integer")
    if floes is not None:
        expected = {f"{label}#{r}" for label in complete.index for r in range(replicates)}
        if set(floes["chain"]) != expected:
            raise ValueError(f"the floes table must place the floes of each replicate chain LABEL#r, r < replicates: "
                             f"expected chains {sorted(expected)[:6]}..., got {sorted(set(floes['chain']))[:6]}")
    return float(period[0])


def _run_length(complete: pd.DataFrame, tp: float, dt: float | None, periods: float, average_periods: float):
    """(dt [s], run duration [s], averaging window [s]): the step 1/200 of the shortest period (at
    most 10 ms) unless given, a whole number of steps over ``periods`` peak periods."""
    shortest = min(tp / 3.0 if row["sea"] == "jonswap" else tp for _, row in complete.iterrows())
    dt = dt if dt is not None else min(shortest / 200.0, 0.01)
    return dt, round(periods * tp / dt) * dt, average_periods * tp


def _start_solves(complete, runs, floes, seas, device, dt, floes_per_bin):
    """The bins of each chain (from its first replicate's layout, run for two steps) and its solve,
    started from the unattenuated sea."""
    first = simulate_chains(runs.assign(duration=2 * dt, average_start=0.0), floes, device, dt=dt, keep_floes=True)
    edges = {label: _bin_edges(first.floes, f"{label}#0", floes_per_bin) for label in complete.index}
    solves = {label: _ChainSolve(profile=np.repeat(seas[label].amplitude[:, None], len(edges[label]), axis=1),
                                 group=group_velocity(seas[label].omega, seas[label].wavenumber, row["depth"])[:, None])
              for label, row in complete.iterrows()}
    return edges, solves


def _iterate(iteration, active, complete, runs, floes, seas, edges, solves, device, dt, window, replicates, cost, *,
             tolerance, burn_in, relaxation, response_exponent) -> list[dict]:
    """One iteration of the fixed point, for the chains still settling (a converged chain keeps its
    last run): run them with their profiles, measure each bin's power, march the energy balance and
    move each solve on. Adds the run's cost to ``cost``; returns the history rows."""
    result = _run(_rows_of(runs, active), None if floes is None else _rows_of(floes, active, "chain"), device, dt,
                  edges, {label: solves[label].profile for label in active}, replicates)
    cost["chain_seconds"] += result.timings["prepare"] + result.timings["kernel"] + result.timings["tables"]
    cost["floe_steps"] += result.timings["floe_steps"]
    powers, losses, each = _bin_powers(complete.loc[active], result, seas, edges, window, replicates)
    marched = _march(complete.loc[active], seas, edges, powers, {label: solves[label].profile for label in active},
                     response=response_exponent)
    rows = []
    for label in active:
        solves[label].replicate_powers = each[label]
        solves[label].advance(iteration, marched[label], powers[label], losses[label], _rows_of(result.summary, [label]),
                              tolerance=tolerance, burn_in=burn_in, relaxation=relaxation)
        rows.append({"chain": label, "iteration": iteration, **solves[label].last})
    return rows


def _rows_of(table, labels, column=None):
    """The rows of the replicate chains LABEL#r of ``labels`` (by index, or by ``column``)."""
    names = table.index if column is None else table[column]
    owner = pd.Index(names).astype(str).str.rsplit("#", n=1).str[0]
    return table[np.asarray(owner.isin([str(label) for label in labels]))]


@dataclass
class _ChainSolve:
    """The fixed-point solve of one chain: the profile its next run uses, the marched profiles
    and losses averaged so far (Polyak), and its last run's replicate summaries."""

    profile: np.ndarray
    group: np.ndarray
    averaged: list = field(default_factory=list)
    powers: list = field(default_factory=list)
    losses: list = field(default_factory=list)
    used: np.ndarray | None = None
    last_powers: np.ndarray | None = None
    last_losses: np.ndarray | None = None
    replicate_powers: np.ndarray | None = None
    summary: pd.DataFrame | None = None
    converged: bool = False
    iterations: int = 0
    mismatches: list = field(default_factory=list)
    last: dict = field(default_factory=dict)

    def flux(self, amplitude):
        return np.sum(amplitude**2 * self.group, axis=0)

    @staticmethod
    def scale(flux):
        """What a flux profile's error is measured against, at each node: the smaller of the flux
        the chain takes out and the flux left there, so that the attenuation and, where the chain
        takes most of the sea, the flux it lets through are both settled; at least a thousandth
        of the incident flux (where the floes take less, the attenuation is negligible, not
        worth settling further)."""
        return np.maximum(np.minimum(flux[0] - flux[-1], flux), 1e-3 * flux[0])

    def advance(self, iteration, marched, powers, losses, summary, *, tolerance, burn_in, relaxation):
        """Take one run's marched profile, bin powers and losses; decide convergence; set the next
        profile."""
        self.iterations, self.used, self.summary = iteration, self.profile, summary
        self.last_powers, self.last_losses = powers, losses
        used, given = self.flux(self.profile), self.flux(marched)
        scale = self.scale(given)
        mismatch = float(np.max(np.abs(given - used) / scale))
        previous = _mean_profile(self.averaged) if self.averaged else None
        stalled = iteration > burn_in and bool(self.mismatches) and mismatch > STALL * self.mismatches[-1]
        self.mismatches.append(mismatch)
        if self.averaged or (stalled and mismatch >= tolerance):
            self.averaged.append(marched)
            self.powers.append(powers)
            self.losses.append(losses)
        if not self.averaged:
            # Deterministic enough (e.g. held floes): the profile a run used and the one its powers
            # give agree, and the marched one is the solution.
            change = mismatch
            self.converged = mismatch < tolerance
        elif len(self.averaged) >= 3:
            # Collisions are chaotic: each run's powers scatter about their mean, so once the
            # iteration stalls the solution is the mean of the marched profiles (Polyak
            # averaging), and it has converged when that mean stops moving.
            change = float(np.max(np.abs(self.flux(_mean_profile(self.averaged)) - self.flux(previous)) / scale))
            self.converged = change < tolerance
        else:
            change, self.converged = mismatch, False
        self.last = {"mismatch": mismatch, "change": change, "averaged": len(self.averaged)}
        if self.averaged:
            self.profile = _mean_profile(self.averaged)
        else:
            self.profile = _relax(self.profile, marched, relaxation)

    def solution(self, chain, seas, edges):
        """The solved profile and the matching losses (collisions, drag, moorings, floe energy
        gain). The profile is marched once more, each bin removing exactly the net power its
        floes took (the mean over the averaged runs, at rates from the mean of their marched
        profiles; or the last run's, at its own profile's): the solution of c_g dE/dx = −S with
        the measured S, whose books close by construction where the sea carries what the floes
        took. How far it lies from the profiles the runs used is what ``converged`` checks."""
        label = chain.index[0]
        if self.averaged:
            powers, losses, used = np.mean(self.powers, axis=0), np.mean(self.losses, axis=0), _mean_profile(self.averaged)
        else:
            powers, losses, used = self.last_powers, self.last_losses, self.used
        return _march(chain, seas, edges, {label: powers}, {label: used}, exact=True)[label], losses


STALL = 0.7
"""The iteration has stalled (the runs' scatter, not the profile's error, sets the mismatch) when
an iteration cuts the mismatch by less than this factor."""


def _relax(profile, marched, relaxation):
    """The next profile [m], shape (components, nodes): a step of weight ``relaxation`` from
    ``profile`` towards ``marched``, in energy."""
    energy = profile**2
    return np.sqrt(np.maximum(energy + relaxation * (marched**2 - energy), 0.0))


def _mean_profile(amplitudes) -> np.ndarray:
    """The amplitude profile of the mean energy of several profiles (energy, and so the flux and
    the books, average linearly; amplitudes do not)."""
    return np.sqrt(np.mean(np.square(amplitudes), axis=0))


def _replicate(chains, complete, replicates):
    """Each row ``replicates`` times, labelled LABEL#r, with seed + r."""
    rows = []
    for label, row in chains.iterrows():
        for r in range(replicates):
            copy = row.copy()
            copy["seed"] = int(complete.loc[label, "seed"]) + r
            copy.name = f"{label}#{r}"
            rows.append(copy)
    return pd.DataFrame(rows)


def _bin_edges(floe_table, label, floes_per_bin):
    """Bin edges [m] of a chain from its floes: each floe stands for the stretch between the
    midpoints to its neighbours, the end floes for as much beyond them as to their one neighbour
    (so a bin's area matches the concentration), grouped ``floes_per_bin`` to a bin."""
    own = floe_table[floe_table["chain"] == label]
    x = own["position"].to_numpy()
    d = own["diameter"].to_numpy()
    first_gap = x[1] - x[0] if len(x) > 1 else d[0]
    last_gap = x[-1] - x[-2] if len(x) > 1 else d[-1]
    boundaries = np.concatenate([[x[0] - 0.5 * first_gap], 0.5 * (x[1:] + x[:-1]), [x[-1] + 0.5 * last_gap]])
    chosen = boundaries[::floes_per_bin]
    return chosen if chosen[-1] == boundaries[-1] else np.append(chosen, boundaries[-1])


def _run(runs, floes, device, dt, edges, profiles, replicates):
    packed = {}
    for label, amplitudes in profiles.items():
        x = edges[label]
        nodes = np.linspace(x[0], x[-1], len(x))  # the kernels sample profiles at evenly spaced nodes
        resampled = np.stack([np.interp(nodes, x, row) for row in amplitudes])
        for r in range(replicates):
            packed[f"{label}#{r}"] = (float(nodes[0]), float(nodes[1] - nodes[0]), resampled)
    return simulate_chains(runs, floes, device, dt=dt, keep_floes=True, profiles=packed, resolve_components=True)


def _bin_powers(complete, result, seas, edges, window, replicates):
    """Per chain: the power each bin's floes take from each component [W/m² of the strip], averaged
    over the replicates, shape (components, bins), the components' shares (sampled at each step's
    start) scaled to sum to the bin's measured total (the work booked over the floes' actual
    displacement, collisions and all); the losses inside the chain [W per m of crest]:
    collisions, drag, moorings, replicate means; and each replicate's powers, shape (replicates,
    components, bins), for the scatter."""
    chain_of = result.floes["chain"].to_numpy()
    position = result.floes["position"].to_numpy()
    powers, losses, each = {}, {}, {}
    for label in complete.index:
        components = len(seas[label][0])
        x = edges[label]
        each[label] = np.zeros((replicates, components, len(x) - 1))
        split = np.zeros(4)
        for r in range(replicates):
            rows = np.flatnonzero(chain_of == f"{label}#{r}")
            parts = result.component_power[rows, :components] / window
            total = result.floes["wave_power"].to_numpy()[rows]
            width = result.floes["diameter"].to_numpy()[rows].mean()  # the strip of one mean diameter
            bins = np.clip(np.searchsorted(x, position[rows]) - 1, 0, len(x) - 2)
            per_bin = np.zeros((components, len(x) - 1))
            np.add.at(per_bin.T, bins, parts)
            bin_total = np.bincount(bins, weights=total, minlength=len(x) - 1)
            sums = per_bin.sum(axis=0)
            safe = np.abs(sums) > 1e-12 * np.maximum(np.abs(bin_total), 1e-300)
            per_bin = per_bin * np.where(safe, bin_total / np.where(safe, sums, 1.0), 1.0)[None, :]
            each[label][r] = per_bin / (np.diff(x) * width)
            split += np.array([result.floes[name].to_numpy()[rows].sum()
                               for name in ("dissipation", "drag_loss", "mooring_loss", "energy_gain")]) / width
        powers[label] = each[label].mean(axis=0)
        losses[label] = split / replicates
    return powers, losses, each


def power_taken(powers: np.ndarray) -> np.ndarray:
    """The power [W per unit crest length] the floes take from each component in each bin, shape
    (components, bins), from the measured per-component powers of the same shape.

    Only a bin's net power is exact (the work over the floes' displacement); its split over the
    components (each force times the floes' velocity, over a window a few beat periods long)
    leaks between neighbouring components and can go negative. Feeding those negative shares back
    into the sea made energy out of nothing (transmission > 1 for 30 m floes in a 6 s sea), so a
    positive net power is shared over the components in proportion to their positive shares. A
    bin whose net is negative (its floes, pushed by their neighbours, do work on the sea) takes
    nothing here: ``_bin_step`` gives that energy back to the sea, so that the books hold."""
    net = np.maximum(powers.sum(axis=0), 0.0)
    positive = np.maximum(powers, 0.0)
    share = positive.sum(axis=0)
    return positive * np.where(share > 0, net / np.where(share > 0, share, 1.0), 0.0)[None, :]


def log_mean(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """The mean over a bin of a quantity that varies exponentially from ``start`` to ``end``:
    (start − end) / ln(start / end); start where the two are equal, 0 where either is 0."""
    start, end = np.broadcast_arrays(np.asarray(start, float), np.asarray(end, float))
    both = (start > 0) & (end > 0)
    ratio = np.where(both, start / np.where(both, end, 1.0), 1.0)
    close = np.abs(ratio - 1) < 1e-9
    logarithm = np.where(close, 1.0, np.log(np.where(close, 2.0, ratio)))
    exact = np.where(close, 0.5 * (start + end), (start - end) / logarithm)
    return np.where(both, exact, 0.0)


def _march(complete, seas, edges, powers, profiles, exact=False, response=0.0):
    """March c_g,m dE_m/dx = −S_m across each chain's bins from its incident amplitudes. Within a bin
    the loss is taken proportional to the component's energy, S_m = γ_m E_m, with γ_m the power
    the bin's floes took from the component over the mean energy the run had in the bin (the
    log-mean of its ends: the mean of an exponential), so E_m(x + Δx) = E_m(x) exp(−γ_m Δx / c_g,m).
    The rate, not the power, is what carries over to the next profile: a floe's loss grows with the
    energy it is forced by, so a run forced too hard (or too softly) gives nearly the right rate,
    and the iteration converges in a few runs even where the chain takes most of the sea's energy;
    at the fixed point (the marched profile is the one the run used) each bin removes what its
    floes took. ``exact``: each bin removes exactly its floes' net power where the sea has it (the
    rates only share it over the components): the solved profile, whose books close by
    construction (``_bin_step``). Returns amplitudes [m] per chain, shape (components, nodes)."""
    marched = {}
    for label, row in complete.iterrows():
        amplitude, wavenumber, omega, _ = seas[label]
        x = edges[label]
        half = 0.5 * row["water_density"] * row["gravity"]
        group = group_velocity(omega, wavenumber, row["depth"])
        used = half * profiles[label] ** 2
        mean_energy = log_mean(used[:, :-1], used[:, 1:])
        taken = power_taken(powers[label])
        with np.errstate(divide="ignore", invalid="ignore"):
            rate = np.where(taken > 0, taken / mean_energy, 0.0)  # inf where the run had spent it: all goes
        net = powers[label].sum(axis=0)
        energy = np.zeros((len(amplitude), len(x)))
        energy[:, 0] = half * amplitude**2
        for i in range(len(x) - 1):
            width = x[i + 1] - x[i]
            energy[:, i + 1] = _bin_step(energy[:, i], rate[:, i], net[i] * width, width, group, used[:, i], exact=exact,
                                         response=response)
        marched[label] = np.sqrt(energy / half)
    return marched


def _bin_step(energy_in, rate, target, width, group, used_in=None, exact=False, response=0.0):
    """The components' energies [J/m²] at the end of a bin from those at its start, shape
    (components,). target [W/m]: the bin's measured net power times its width (the net is exact,
    its split over the components is not); used_in: the energies the run had at the bin's start
    (default: energy_in). A floe's loss grows with the energy forcing it, as E^(1 + response)
    (response = ½ for quadratic drag): the bin's goal is the target, and its rates γ_m, scaled
    to the flux entering the bin from the flux the run had there, by that law (the march then
    corrects, bin by bin, a run forced too hard or too softly); with ``exact`` the goal is the
    target itself and the rates are the measured ones.

    goal ≥ 0: each component decays as exp(−γ_m Δx / c_g,m). Where that removes less flux
    (c_g,m ΔE_m [W/m]) than the goal, the shortfall is taken from the components that still
    carry energy, in proportion to it: a component the split over-charges (a high frequency
    already spent upstream) cannot give what it was charged, and without this the bin removed
    less than the floes took (12 % less for 3 m floes in a 6 s sea). No component gives more than
    it carries. A removal above the goal is kept (the rate, not the power, carries over), except
    with ``exact``, where it is scaled down to the goal, so that the bin removes exactly what its
    floes took.

    goal < 0: the floes gave the sea net work (pushed by their neighbours); it goes back to the
    components in proportion to the flux they bring into the bin. Clipping it to zero instead
    rectified the runs' scatter into a loss the floes never dissipated (a flux drop 20 times the
    dissipation for pancakes in a 10 s sea)."""
    flux_in = group * energy_in
    goal = target
    if not exact and used_in is not None:
        had = float(np.sum(group * used_in))
        ratio = flux_in.sum() / had if had > 0 else 1.0
        goal = target * ratio ** (1 + response)
        # inf × 0: a spent component (rate inf, kept by the where) or one without loss (rate 0 → NaN,
        # which removes nothing below, as 0 does).
        with np.errstate(invalid="ignore"):
            rate = np.where(np.isinf(rate), rate, rate * ratio**response)  # inf (the run had it spent): all goes
    if goal < 0:
        carried = flux_in.sum()
        return energy_in + (-goal * flux_in / carried if carried > 0 else 0.0) / group
    with np.errstate(invalid="ignore"):
        removed = np.where(rate > 0, flux_in * -np.expm1(-rate * width / group), 0.0)
    total = removed.sum()
    if exact and total > goal:
        removed = removed * (goal / total)
    elif total < goal:
        room = flux_in - removed
        if room.sum() > 0:
            removed = removed + room * (min(goal - total, room.sum()) / room.sum())
    return np.maximum(flux_in - removed, 0.0) / group


def alpha_resolved(alpha, stderr):
    """Where an attenuation coefficient is resolved: positive and more than two standard errors
    above zero (a NaN standard error, a solve that does not scatter, counts as resolved)."""
    alpha, stderr = np.asarray(alpha, float), np.asarray(stderr, float)
    return np.isfinite(alpha) & (alpha > 0) & ~(alpha <= 2 * stderr)


def _fit_alpha(x, amplitude, incident):
    """α [1/m]: the least-squares slope of −ln a(x) over the chain (NaN with fewer than two nodes
    that still carry the component)."""
    positive = amplitude > 1e-12 * incident
    if positive.sum() < 2:
        return np.nan
    return -np.polyfit(x[positive] - x[0], np.log(amplitude[positive]), 1)[0]


def _alpha_stderr(solve, chain, seas, edges):
    """The standard error [1/m] of each component's α from the runs' scatter: over the marched
    profiles averaged into the solution (three or more; successive runs, so a lower bound), else
    over the replicate chains of the last run, each marched alone at the profile that run used;
    NaN with one replicate and no averaging (e.g. held floes, which do not scatter)."""
    label = chain.index[0]
    amplitude = seas[label][0]
    x = edges[label]
    if len(solve.averaged) >= 3:
        profiles = solve.averaged
    elif solve.replicate_powers is not None and len(solve.replicate_powers) >= 2:
        profiles = [_march(chain, seas, edges, {label: p}, {label: solve.used}, exact=True)[label]
                    for p in solve.replicate_powers]
    else:
        return np.full(len(amplitude), np.nan)
    each = np.array([[_fit_alpha(x, p[m], amplitude[m]) for m in range(len(amplitude))] for p in profiles])
    return np.std(each, axis=0, ddof=1) / math.sqrt(len(each))


def _tables(complete, solves, seas, edges, history):
    summary_rows, profile_rows, alpha_rows = [], [], []
    for label, row in complete.iterrows():
        solve = solves[label]
        amplitude, wavenumber, omega, _ = seas[label]
        x = edges[label]
        a, (collisions, drag, moorings, gain) = solve.solution(complete.loc[[label]], seas, edges)
        flux = 0.5 * row["water_density"] * row["gravity"] * a**2 * solve.group
        incident, transmitted = float(flux[:, 0].sum()), float(flux[:, -1].sum())
        dissipation = collisions + drag + moorings
        frequency = omega / (2 * np.pi)
        alphas = np.array([_fit_alpha(x, a[m], amplitude[m]) for m in range(len(amplitude))])
        stderr = _alpha_stderr(solve, complete.loc[[label]], seas, edges)
        for m in range(len(amplitude)):
            alpha_rows.append({"chain": label, "component": m, "frequency": frequency[m], "wavenumber": wavenumber[m],
                               "amplitude_in": amplitude[m], "amplitude_out": a[m, -1], "alpha": alphas[m],
                               "alpha_stderr": stderr[m], "power": float(flux[m, 0] - flux[m, -1])})
            for xi, ai in zip(x, a[m]):
                profile_rows.append({"chain": label, "component": m, "frequency": frequency[m], "x": xi - x[0], "amplitude": ai})
        # Power law over the components that carry energy and attenuate measurably: α > 0 and, where
        # the runs scatter, more than two standard errors above zero.
        energetic = (amplitude**2 > 0.01 * np.max(amplitude**2)) & alpha_resolved(alphas, stderr)
        exponent = prefactor = np.nan
        if energetic.sum() >= 3:
            exponent, log_prefactor = np.polyfit(np.log(frequency[energetic]), np.log(alphas[energetic]), 1)
            prefactor = float(np.exp(log_prefactor))
        closure = (incident - transmitted) / (dissipation + gain) - 1 if dissipation + gain > 0 else np.nan
        # Unclosed where the flux drop and the dissipation differ by more than CLOSURE_LIMIT of the
        # larger, unless by less than a thousandth of the incident flux (a chain that takes almost
        # nothing: its ratio is noise over noise).
        gap = abs((incident - transmitted) - (dissipation + gain))
        unclosed = not (gap <= CLOSURE_LIMIT * max(incident - transmitted, dissipation + gain) or gap <= 1e-3 * incident)
        statuses = sorted(set(solve.summary["status"]))
        peak = int(np.argmax(amplitude))
        summary_rows.append({
            "iterations": solve.iterations, "converged": bool(solve.converged), "length": float(x[-1] - x[0]),
            "incident_flux": incident, "transmitted_flux": transmitted,
            "transmission": transmitted / incident if incident > 0 else np.nan,
            "dissipation": dissipation, "dissipation_collisions": collisions, "dissipation_drag": drag,
            "dissipation_moorings": moorings, "floe_energy_gain": gain,
            "energy_closure": closure,
            "alpha_exponent": float(exponent), "alpha_prefactor": prefactor,
            "alpha_peak": float(alphas[peak]), "alpha_peak_stderr": float(stderr[peak]),
            **{name: float(solve.summary[name].mean()) for name in (
                "impacts_per_floe_per_period", "impact_rate_per_floe", "collision_rate_per_floe", "v_col_mean",
                "contact_time_fraction", "energy_residual", "rafting_events", "raft_time_fraction", "overwashed_floes",
                "overwash_fraction")},
            **sea_domain(row, seas[label], components_beyond_table(row, seas[label])),
            "status": "|".join([s for s in statuses if s != "ok"] + ([] if solve.converged else ["unconverged"])
                               + (["energy_unclosed"] if unclosed else [])) or "ok",
        })
    summary = pd.concat([complete, pd.DataFrame(summary_rows, index=complete.index)], axis=1)
    chains = pd.concat([solves[label].summary for label in complete.index])
    return AttenuationResult(summary=summary, profile=pd.DataFrame(profile_rows), alpha=pd.DataFrame(alpha_rows),
                             chains=chains, history=history)


def drag_only_profile(x, amplitude, frequency, depth, diameter, concentration, c_d, water_density=1000.0, gravity=9.81):
    """The analytic amplitude a(x) [m] under floes held in place with quadratic drag and no
    collisions (Herman et al. 2019's a(x) = 1 / (α x + 1/a0), not an exponential): each floe takes
    ρ c_d W ⟨|V_w|³⟩ = ρ c_d W (ω a coth kh)³ 4/(3π) from the wave (V_w = ω a coth(kh) sin θ,
    ⟨|sin|³⟩ = 4/(3π)), per unit area of a strip of width D and spacing D/concentration, and
    c_g d(½ ρ g a²)/dx = −S gives da/dx = −α a², α = c_d W ω³ coth³(kh) 4/(3π) /
    (g c_g D²/concentration). Returns (a(x), α)."""
    k = float(wavenumber_from_frequency(frequency, depth, gravity))
    omega = 2 * math.pi * frequency
    coth = 1 / math.tanh(k * depth)
    area = math.pi * diameter**2 / 4
    group = float(group_velocity(np.array([omega]), np.array([k]), depth)[0])
    alpha = c_d * area * omega**3 * coth**3 * 4 / (3 * math.pi) / (gravity * group * diameter**2 / concentration)
    return 1.0 / (alpha * np.asarray(x) + 1.0 / amplitude), alpha


def floe_layout(chains: pd.DataFrame, replicates: int, fsd: str = "uniform", spread: float = 0.0, exponent: float = 2.0,
                smallest: float | None = None, largest: float | None = None) -> pd.DataFrame:
    """A floes table for ``attenuate``: for each chain (its diameter, thickness, ice density,
    concentration and floe count) and replicate r, diameters drawn from the floe-size
    distribution (``floe_size_distribution``, seeded by the chain's seed + r), laid edge to edge
    with the gaps the concentration leaves, the first floe at x = 0."""
    complete = validate_chains(chains)
    rows = []
    for label, row in complete.iterrows():
        for r in range(replicates):
            rng = np.random.default_rng([int(row["seed"]) + r, 13])
            diameter = floe_size_distribution(fsd, int(row["floe_count"]), row["diameter"], rng, spread, exponent,
                                              smallest, largest)
            gap = diameter.mean() * (1 / row["concentration"] - 1)
            position = np.concatenate([[0.0], np.cumsum(0.5 * (diameter[1:] + diameter[:-1]) + gap)])
            mass = row["ice_density"] * np.pi * diameter**2 / 4 * row["thickness"]
            rows.append(pd.DataFrame({"chain": f"{label}#{r}", "position": position, "diameter": diameter, "mass": mass,
                                      "velocity": 0.0}))
    return pd.concat(rows, ignore_index=True)


def write_attenuation(result: AttenuationResult, out) -> list:
    """The attenuation tables (summary, alpha, profile, history; Parquet with units, and CSV) and
    figures (a(x) per component, α(f) with its power law) into ``out``; returns the paths."""
    out = Path(out)
    paths = write_table(result.summary, out, "attenuation", "attenuation",
                        (ATTENUATION_SUMMARY_COLUMNS, CHAIN_SUMMARY_COLUMNS, CHAIN_COLUMNS, INPUT_COLUMNS))
    paths += write_table(result.alpha, out, "alpha", "attenuation_alpha", (ATTENUATION_ALPHA_COLUMNS,), index=False)
    paths += write_table(result.profile, out, "profile", "attenuation_profile", (ATTENUATION_PROFILE_COLUMNS,), index=False)
    paths += write_table(result.history, out, "history", "attenuation_history", (ATTENUATION_SUMMARY_COLUMNS,), index=False)
    paths += figures.attenuation_figures(result, out)
    return paths
