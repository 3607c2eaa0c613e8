"""Mutation check: does the test suite fail when the physics or the statistics are wrong?

Each mutation below is a plausible one-line bug (a sign, a factor, a dropped term, an off-by-one)
in a kernel or in the host code. The harness applies one at a time to the source tree, runs the
tests that should catch it, restores the file, and reports the mutations that survived (every
test passed with the bug in place). Mutation tools such as mutmut do not know Warp kernels, so
this is plain text substitution; Warp recompiles a mutated kernel module on its own (the module
hash changes) and finds the original again in its cache afterwards.

It needs an editable install (``pip install -e ".[test]"``), so that the tests import the
mutated source, and is slow (about a minute per mutation), so it stays out of CI.

    python studies/mutation_check.py                # every mutation
    python studies/mutation_check.py --list         # what they are
    python studies/mutation_check.py --only chain-dissipation-epsilon regime-boundary
    python studies/mutation_check.py --quick        # the first five, to check the harness

docs/testing.md says how to add a mutation when fixing a bug.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import floewarp

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutation:
    """A one-line bug: in ``path`` (from the repository root), replace ``old`` (which must occur
    exactly once) by ``new``; ``tests`` are the pytest arguments that should fail with it."""

    name: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]
    why: str


K = "tests/test_reference.py"
CH = "tests/test_chains.py"
TB = "tests/test_tables.py"
R = "tests/test_rafting.py"

MUTATIONS = [
    # --- physics: forcing, waves, contact -----------------------------------------------------
    Mutation("drag-sign", "kernels/sliding.py", "force += water_density * drag", "force -= water_density * drag",
             (K,), "drag accelerates instead of damping (Eq. 5)"),
    Mutation("mooring-damping-dropped", "kernels/sliding.py",
             "force -= mooring_stiffness * displacement + mooring_damping * velocity",
             "force -= mooring_stiffness * displacement", (K,), "mooring damping C left out (Eq. 5)"),
    Mutation("coth-dropped", "kernels/waves.py", "* sin_phase * coth_kh", "* sin_phase",
             (K,), "deep-water particle velocity at finite depth (Eq. 7b)"),
    Mutation("envelope-exponent", "kernels/waves.py", "return amplitude * real(wp.pow(t / t_s, beta))",
             "return amplitude * real(wp.pow(t / t_s, f64(2.0) * beta))", (K,), "transient envelope â = α t^(2β)"),
    Mutation("pitch-dropped", "kernels/contact.py", "return real(0.5) * diameter / wp.sqrt(real(1.0) + slope * slope)",
             "return real(0.5) * diameter", (CH, K), "edges not pitched to the slope (Eqs. 9-10)"),
    Mutation("restitution-sign", "kernels/contact.py", "(momentum - mass_front * restitution * approach)",
             "(momentum + mass_front * restitution * approach)", (K, CH), "wrong sign in Eq. 11b"),
    Mutation("sigmoid-sign", "kernels/sliding.py", "exponent = rate * (t - midpoint)", "exponent = -rate * (t - midpoint)",
             ("tests/test_paper.py",), "Eq. 15 ramp runs backwards"),
    Mutation("scattering-sign-dropped", "kernels/sliding.py",
             "(scattering_sign * forcing.M_s + forcing.M_d)",
             "(forcing.M_s + forcing.M_d)", (K, "tests/test_paper.py"),
             "scattering force pushes both disks the same way (Eq. 15)"),
    # --- integrators ----------------------------------------------------------------------------
    Mutation("dopri-error-weight", "kernels/integrators.py", "E5 = wp.constant(real(-17253.0 / 339200.0))",
             "E5 = wp.constant(real(-17253.0 / 339100.0))", (K,), "a typo in one error weight: converges, 458x the steps"),
    Mutation("step-control-exponent", "kernels/integrators.py", "wp.pow(wp.float32(error_norm), wp.float32(-0.2))",
             "wp.pow(wp.float32(error_norm), wp.float32(-0.5))", (K,), "step-size controller of the wrong order"),
    Mutation("dense-output-coefficient", "kernels/integrators.py",
             "P42 = wp.constant(real(-1754552775.0 / 470086768.0))",
             "P42 = wp.constant(real(-1754552775.0 / 47008676.0))", (K,), "a dropped digit in the continuous extension"),
    Mutation("rk4-weights", "kernels/integrators.py", "(k1 + real(2.0) * (k2 + k3) + k4)", "(k1 + real(2.0) * k2 + k3 + k4)",
             ("tests/test_integrators.py",), "RK4 with wrong weights (first order)"),
    # --- the two-disk kernel --------------------------------------------------------------------
    Mutation("resting-impulse-deleted", "kernels/two_disk.py",
             "return vec4r(y[0] + real(0.5) * overlap_gap, y[1] - real(0.5) * overlap_gap, v1_after, v2_after)",
             "return vec4r(y[0] + real(0.5) * overlap_gap, y[1] - real(0.5) * overlap_gap, y[2], y[3])",
             (K,), "resting contact without its impulse"),
    Mutation("resting-overlap-kept", "kernels/two_disk.py",
             "return vec4r(y[0] + real(0.5) * overlap_gap, y[1] - real(0.5) * overlap_gap, v1_after, v2_after)",
             "return vec4r(y[0], y[1], v1_after, v2_after)", (K,), "pressed disks sink into each other"),
    Mutation("few-bisections", "kernels/two_disk.py", "CONTACT_BISECTIONS = wp.constant(44)",
             "CONTACT_BISECTIONS = wp.constant(3)", (K,), "contact located to an eighth of a sample interval only"),
    Mutation("contact-predicate", "kernels/two_disk.py", "return contact_gap(case, t, y) <= real(0.0)",
             "return contact_gap(case, t, y) <= real(0.002)", (K,), "contact 2 mm early"),
    Mutation("contact-skip-min-gap", "kernels/two_disk.py", "if in_plane_gap > real(0.0) and in_plane_gap >= min_gap:",
             "if in_plane_gap > real(0.0):", (TB, "tests/test_paper.py"),
             "the contact search skips samples that would lower min_gap (closest approach wrong)"),
    Mutation("simpson-weight", "kernels/two_disk.py", "(a0 + real(4.0) * a1 + a2)", "(a0 + real(2.0) * a1 + a2)",
             (TB,), "steady-window integrals with a wrong quadrature weight"),
    Mutation("steady-rotation-sign", "kernels/two_disk.py", "sin_1 = sin_0 * cos_half + cos_0 * sin_half",
             "sin_1 = sin_0 * cos_half - cos_0 * sin_half", (TB,),
             "sin ωt at the window's Simpson midpoint rotated the wrong way (the surge fit's phase)"),
    # --- the chain kernels and their host code ---------------------------------------------------
    Mutation("chain-dissipation-epsilon", "kernels/chain_statistics.py",
             "(f64(1.0) - restitution * restitution) * approach * approach",
             "(f64(1.0) - restitution) * approach * approach", (CH,), "(1 - ε) for (1 - ε²) in the dissipation"),
    Mutation("chain-vcol-factor", "kernels/chain_statistics.py", "v_col = f64(0.5) * wp.abs(approach)",
             "v_col = wp.abs(approach)", (CH,), "V_col without the ½ of Eq. 13"),
    Mutation("chain-rk4-weights", "kernels/chain_flight.py", "v_new = v + sixth * (a1 + f64(2.0) * (a2 + a3) + a4)\n    s5",
             "v_new = v + sixth * (a1 + f64(2.0) * a2 + a3 + a4)\n    s5", (CH,), "chain RK4 with wrong weights"),
    Mutation("chain-time-of-impact", "kernels/chain_contacts.py", "theta = gap_start / (gap_start - gap)",
             "theta = f64(0.5) * gap_start / (gap_start - gap)", (CH,), "time of impact halfway off"),
    Mutation("chain-wrap-pass-skipped", "floewarp/chains.py", "parities = [p for p in (0, 1, 2) if np.any(pass_of == p)]",
             "parities = [p for p in (0, 1) if np.any(pass_of == p)]", (CH,), "the wrap-around pass of odd rings skipped"),
    Mutation("chain-flux-group-velocity", "floewarp/dispersion.py", "return 0.5 * omega / wavenumber", "return omega / wavenumber",
             (CH,), "phase speed for group speed in the energy flux"),
    Mutation("chain-step-tick-dropped", "floewarp/chains.py", "launches.append((kernels.tick, 1, [clock]))",
             "pass", (CH,), "a chain step that never advances its clock (the recorded step's last launch lost)"),
    # --- host statistics -------------------------------------------------------------------------
    Mutation("failed-status-max-steps", "floewarp/status.py",
             'frozenset({"nonfinite", "max_steps", "step_underflow", "raft_overrun"})',
             'frozenset({"nonfinite", "step_underflow", "raft_overrun"})', ("tests/test_inputs.py",),
             "a case out of steps returns numbers instead of NaN"),
    Mutation("miche-depth-dropped", "floewarp/validity.py",
             "> MICHE_STEEPNESS * np.tanh(wavenumber * np.asarray(depth, dtype=float))", "> MICHE_STEEPNESS",
             ("tests/test_validity.py",), "Miche's breaking limit without its finite-depth factor tanh(kh)"),
    Mutation("slope-range-inclusive", "floewarp/validity.py", "short = (d_over_lambda > 1 / SLOPE_SHORTEST_WAVELENGTH)",
             "short = (d_over_lambda > 1 / 2.3)", ("tests/test_validity.py",),
             "slope sliding's range taken to λ/D = 2.3 instead of the 3 of Sec. II B"),
    Mutation("domain-count-any-violation", "floewarp/sweep/statistics.py", '"cases_outside_domain": outside_domain(cases["domain"])',
             '"cases_outside_domain": outside_domain(cases["domain"], "breaking")', ("tests/test_validity.py",),
             "a cell counts only its breaking cases as outside their physics"),
    Mutation("regime-boundary", "floewarp/measures.py", "np.where(n <= 3, 1, 2)", "np.where(n < 3, 1, 2)",
             ("tests/test_api.py",), "three collisions counted as regime II (Sec. II D)"),
    Mutation("f-col-intervals", "floewarp/measures.py", "/ np.maximum(n - 1, 1)", "/ np.maximum(n, 1)",
             (TB,), "f_col from n instead of n − 1 intervals"),
    Mutation("surge-phase-swapped", "floewarp/engine.py", "np.mod(np.arctan2(b, a), 2 * np.pi)",
             "np.mod(np.arctan2(a, b), 2 * np.pi)", (TB,), "surge phase with sine and cosine swapped"),
    Mutation("sweep-seed-per-cell", "floewarp/sweep/config.py",
             "draws[i] = np.random.default_rng([config.seed, int(cell)])",
             "draws[i] = np.random.default_rng(config.seed)", ("tests/test_sweep.py",), "every cell draws the same replicates"),
    Mutation("sweep-std-ddof", "floewarp/sweep/statistics.py", 'table[f"{column}_std"] = values.std()',
             'table[f"{column}_std"] = values.std(ddof=0)', (TB,), "population std instead of the sample std"),
    Mutation("sweep-failed-fraction", "floewarp/sweep/statistics.py", "ok = cases[cases[\"regime\"].notna()]", "ok = cases",
             ("tests/test_sweep.py", TB), "failed cases counted in the regime probabilities"),
    Mutation("validation-tolerance-sign", "floewarp/paper.py", "(value >= low * (1 - tolerance))",
             "(value >= low * (1 + tolerance))", (TB, "tests/test_calibration.py"),
             "the lower tolerance bound raised instead of lowered (validate and the calibration's skill)"),
    Mutation("sweep-posterior-seed-per-cell", "floewarp/sweep/config.py",
             "np.random.default_rng([config.seed, int(cell)]).choice(len(posterior)",
             "np.random.default_rng(config.seed).choice(len(posterior)", ("tests/test_calibration.py",),
             "every cell draws the same posterior particles"),
    # --- kernel boundary, tracked V_col, attenuation and calibration ------------------------------
    Mutation("event-offsets-shifted", "kernels/two_disk.py", "np.cumsum(logged, out=offsets[1:])",
             "np.cumsum(logged, out=offsets[:-1])", ("tests/test_kernel_boundary.py",),
             "each case's events read from the next case's rows"),
    Mutation("tracked-vcol-half", "kernels/two_disk.py", "v_col = real(0.5) * wp.abs(tracked_slope(",
             "v_col = wp.abs(tracked_slope(", ("tests/test_calibration.py",), "tracked V_col without the ½ of Eq. 13"),
    Mutation("tracked-contact-sample", "kernels/two_disk.py", "            end = int(8)\n",
             "            end = int(9)\n", ("tests/test_calibration.py",),
             "the tracker's fit window ends after the contact sample, not at it"),
    Mutation("attenuation-floes-feed-sea", "floewarp/attenuation.py",
             "net = np.maximum(powers.sum(axis=0), 0.0)", "net = powers.sum(axis=0)",
             ("tests/test_attenuation.py",), "negative bin powers give energy back to the waves"),
    Mutation("attenuation-shortfall-dropped", "floewarp/attenuation.py",
             "removed = removed + room * (min(goal - total, room.sum()) / room.sum())", "removed = removed",
             ("tests/test_attenuation.py",), "a bin removes less than its floes took when the split over-charges a spent component"),
    Mutation("attenuation-net-work-clipped", "floewarp/attenuation.py",
             "return energy_in + (-goal * flux_in / carried if carried > 0 else 0.0) / group", "return energy_in",
             ("tests/test_attenuation.py",), "a bin's net work on the sea dropped (the runs' scatter rectified into a loss)"),
    Mutation("attenuation-exact-not-exact", "floewarp/attenuation.py", "removed = removed * (goal / total)",
             "removed = removed", ("tests/test_attenuation.py",), "the solved profile removes more than the floes took"),
    Mutation("attenuation-response-ignored", "floewarp/attenuation.py", "goal = target * ratio ** (1 + response)",
             "goal = target", ("tests/test_attenuation.py",), "an iterate's bin takes the run's power whatever energy reaches it"),
    Mutation("attenuation-mean-of-amplitudes", "floewarp/attenuation.py",
             "return np.sqrt(np.mean(np.square(amplitudes), axis=0))", "return np.mean(amplitudes, axis=0)",
             ("tests/test_attenuation.py",), "the Polyak mean taken over amplitudes, not energies"),
    Mutation("attenuation-scale-ignores-flux-left", "floewarp/attenuation.py",
             "np.maximum(np.minimum(flux[0] - flux[-1], flux), 1e-3 * flux[0])",
             "np.maximum(flux[0] - flux[-1], 1e-3 * flux[0])", ("tests/test_attenuation.py",),
             "convergence judged against the flux taken only: the transmitted flux of a strong chain unsettled"),
    Mutation("point-estimate-worst-particle", "floewarp/calibration.py",
             'posterior.loc[posterior["distance"].idxmin(), list(NAMES)]',
             'posterior.loc[posterior["distance"].idxmax(), list(NAMES)]', ("tests/test_calibration.py",),
             "calibrated() fills the inputs from the particle farthest from the paper"),
    Mutation("pipe-separated-header-read", "floewarp/input_files.py", 'OTHER_SEPARATORS = ("|", " ", ":")',
             "OTHER_SEPARATORS = ()", ("tests/test_cli.py",),
             "a pipe- or space-separated cases file read as one unknown column"),
    Mutation("abc-importance-weights", "floewarp/calibration.py", "weights = ratio[keep] / ratio[keep].sum()",
             "weights = np.full(int(keep.sum()), 1.0 / keep.sum())", ("tests/test_calibration.py",),
             "ABC-SMC without the prior / proposal importance weights"),
    # --- the potential forcing (issue 20) ---------------------------------------------------------
    Mutation("potential-sin-cos-swapped", "kernels/sliding.py",
             "return envelope * (excitation_sin * sin_phase + excitation_cos * cos_phase)",
             "return envelope * (excitation_sin * cos_phase + excitation_cos * sin_phase)",
             ("tests/test_forcing.py",), "the excitation's phase off by a quarter period"),
    Mutation("potential-radiation-damping-dropped", "kernels/sliding.py",
             "excitation_cos * cos_phase) - radiation_force", "excitation_cos * cos_phase)", ("tests/test_forcing.py",),
             "the two-disk kernel leaves out the radiation damping B11"),
    Mutation("potential-fold-dropped", "floewarp/engine.py",
             'excitation_sin_cos(hydro["folded_surge_excitation"])', 'excitation_sin_cos(hydro["surge_excitation"])',
             ("tests/test_forcing.py",), "the pitch coupling not folded into the surge excitation"),
    Mutation("potential-added-mass-dropped", "floewarp/engine.py",
             'packed["c_m"][rows] = hydro["surge_added_mass"] / chosen["mass"].to_numpy()', 'packed["c_m"][rows] = 0.0',
             ("tests/test_forcing.py",), "the surge added mass A11 left out of the inertia"),
    Mutation("chain-potential-damping-dropped", "kernels/chain_sea.py",
             "force += excitation - forcing.radiation_damping * (v - running_mean_velocity(forcing, t, v))",
             "force += excitation",
             ("tests/test_forcing.py",), "the chains leave out the radiation damping"),
    Mutation("table-interpolation-linear-axis", "floewarp/hydrodynamics.py",
             "log_point = np.log(np.clip(point, nodes[0], nodes[-1]))", "log_point = np.log(np.clip(point, nodes[0], nodes[-1])) * 1.01",
             ("tests/test_hydrodynamics.py",), "the interpolation weights off (the node is not returned at a node)"),
    Mutation("corner-weights-swapped", "floewarp/hydrodynamics.py",
             "factor = fraction if offset else 1 - fraction", "factor = 1 - fraction if offset else fraction",
             ("tests/test_hydrodynamics.py", "tests/test_pair_forcing.py"),
             "both tables' cells weight each corner by the other side's distance"),
    Mutation("corner-nan-guard-dropped", "floewarp/hydrodynamics.py",
             "total = total + np.where(weight > 0, weight * table[tuple(index)], 0)",
             "total = total + weight * table[tuple(index)]",
             ("tests/test_hydrodynamics.py", "tests/test_pair_forcing.py"),
             "a corner of zero weight lets its unsolved (NaN) node into the sum"),
    Mutation("table-pitch-coupling-sign", "floewarp/hydrodynamics.py",
             "inertia[..., 0, 2] = inertia[..., 2, 0] = mass * z_g",
             "inertia[..., 0, 2] = inertia[..., 2, 0] = -mass * z_g",
             ("tests/test_hydrodynamics.py",), "the surge-pitch added mass with the wrong sign in the 3-DOF response"),
    Mutation("radiation-damping-on-drift", "kernels/sliding.py", "return damping * (velocity - mean_velocity)",
             "return damping * velocity", ("tests/test_forcing.py",),
             "the two-disk radiation damping resists the mean drift too (B(0) = 0 forgotten)"),
    Mutation("chain-radiation-damping-on-drift", "kernels/chain_sea.py",
             "forcing.radiation_damping * (v - running_mean_velocity(forcing, t, v))", "forcing.radiation_damping * v",
             ("tests/test_forcing.py",), "the chains' radiation damping resists the mean drift too"),
    # --- the pair forcing (issue 28) ----------------------------------------------------------
    Mutation("pair-cross-added-mass-sign", "floewarp/engine.py",
             'out["surge_coupling_12"] = -normaliser * cross / determinant',
             'out["surge_coupling_12"] = normaliser * cross / determinant', ("tests/test_pair_forcing.py",),
             "the cross added mass A12 couples the disks' accelerations with the wrong sign"),
    Mutation("pair-cross-damping-dropped", "kernels/two_disk.py",
             "radiation_1 += radiation_damping_force(f.surge_damping_cross, y[3], mean_2)",
             "radiation_1 += real(0.0)", ("tests/test_pair_forcing.py",),
             "disk 1 feels no radiation damping from disk 2's motion (B12 dropped)"),
    Mutation("pair-front-excitation-is-back", "kernels/two_disk.py",
             "        excitation_sin_2 = f.excitation_sin_2\n", "        excitation_sin_2 = f.excitation_sin\n",
             ("tests/test_pair_forcing.py",), "the sheltered front disk gets the back disk's excitation"),
    Mutation("pair-drift-split-sign", "floewarp/pair_hydrodynamics.py",
             "return 0.5 * (drift[..., 1] - drift[..., 0]), 0.5 * (drift[..., 0] + drift[..., 1])",
             "return 0.5 * (drift[..., 0] - drift[..., 1]), 0.5 * (drift[..., 0] + drift[..., 1])",
             ("tests/test_pair_forcing.py",),
             "each disk gets the other's drift (M_s's sign)"),
    Mutation("pair-mean-gap-frozen", "kernels/two_disk.py", "case.mean_gap += weight * (step_gap - case.mean_gap)",
             "case.mean_gap += real(0.0) * (step_gap - case.mean_gap)", ("tests/test_pair_forcing.py",),
             "the pair forcing never leaves the rest gap"),
    Mutation("pair-gap-interpolation-upper", "kernels/sliding.py",
             "out.M_d = table[row, first + 11] + weight * (table[row, second + 11] - table[row, first + 11])",
             "out.M_d = table[row, first + 11]", ("tests/test_pair_forcing.py",),
             "the drift does not follow the gap between two nodes (held at the lower one)"),
    Mutation("pair-gap-bracket-short", "kernels/sliding.py", "    upper = node_count - 2\n",
             "    upper = node_count - 3\n", ("tests/test_pair_forcing.py", "tests/test_chain_pair.py"),
             "a gap beyond the second-to-last node is bracketed by the two nodes below it"),
    Mutation("chains-module-loaded-by-threads", "floewarp/chains.py", "    load_kernels(kernels, device)  # before",
             "    pass  # before", ("tests/test_kernel_boundary.py",),
             "the chain groups' threads each load the chain module at their first launch (a crash)"),
    Mutation("shards-module-loaded-by-threads", "floewarp/engine.py", "    load_kernels(kernels, device)  # before",
             "    pass  # before", ("tests/test_kernel_boundary.py",),
             "the shards' threads each load the two-disk module at their first launch (a crash)"),
    Mutation("pair-table-lone-block", "floewarp/pair_hydrodynamics.py",
             "return pair - np.einsum(\"ab,...ij->...aibj\", np.eye(2), lone).reshape(shape)",
             "return pair - np.einsum(\"ab,...ij->...aibj\", np.ones((2, 2)), lone).reshape(shape)",
             ("tests/test_pair_forcing.py",), "the lone disk's coefficients taken off the cross-disk blocks too"),
    Mutation("cli-swallowed-interrupt-reported", "floewarp/cli.py",
             "issubclass(info.exc_type, KeyboardInterrupt)", "issubclass(info.exc_type, type(None))",
             ("tests/test_cli.py",), "a Ctrl-C caught in a finalizer is printed as a traceback again"),
    Mutation("sweep-ignores-remembered-interrupt", "floewarp/sweep/runner.py",
             "if interrupted is not None and interrupted.is_set():", "if False:",
             ("tests/test_sweep.py",), "a remembered Ctrl-C no longer stops the sweep after its chunk"),
    Mutation("pair-draft-ignored", "floewarp/pair_hydrodynamics.py",
             "    draft_over_diameter = disk_draft(mass, D, rho) / D",
             "    draft_over_diameter = pair_table.draft[0] + 0 * D", ("tests/test_pair_forcing.py",),
             "every floe takes the pair table's thin slice, whatever its draft"),
    Mutation("pair-draft-weight-flipped", "floewarp/pair_hydrodynamics.py",
             "corners = [_bracket(self.draft, draft), ",
             "corners = [(lambda lower, weight: (lower, 1 - weight))(*_bracket(self.draft, draft)), ",
             ("tests/test_pair_forcing.py",), "the d/D interpolation weights the wrong slice"),
    Mutation("pair-depth-ignored", "floewarp/pair_hydrodynamics.py",
             "draft_over_diameter, lone[\"depth\"] / D)", "draft_over_diameter, pair_table.depth[-1] + 0 * D)",
             ("tests/test_pair_forcing.py",), "every pair takes the pair table's deep slice, whatever its water"),
    Mutation("pair-depth-weight-in-depth", "floewarp/pair_hydrodynamics.py",
             "return lambda depth: np.tanh(0.5 * kd * depth)", "return lambda depth: kd * depth",
             ("tests/test_pair_forcing.py",), "the depth interpolation linear in kh instead of tanh(kh/2)"),
    Mutation("pair-slice-fill-sign", "floewarp/pair_hydrodynamics.py",
             "values[i, j] = values[i, q] + values[0, j] - values[0, q]",
             "values[i, j] = values[i, q] - values[0, j] + values[0, q]",
             ("tests/test_pair_forcing.py",), "the unsolved slice takes the depth's change with the wrong sign"),
    Mutation("pair-refill-keeps-slice", "floewarp/pair_hydrodynamics.py",
             "            values[i, j] = np.nan\n", "            values[i, j] = values[i, j]\n",
             ("tests/test_pair_forcing.py",), "PairTable.refilled leaves the solved slice in place of the fill"),
    Mutation("maruo-interference-deep-constant", "studies/disk_bodies.py",
             "return 2 * np.pi * rho * omega / np.tanh(kh), ", "return 2 * np.pi * rho * omega, ",
             ("tests/test_pair_table.py",), "the far field's interference term keeps its deep-water constant "
                                            "in finite depth (capytaine 3.0.0's)"),
    Mutation("maruo-scattered-capytaine-constant", "studies/disk_bodies.py",
             "2 * np.pi * rho * wavenumber**2 / (twice_n * np.tanh(kh))",
             "2 * np.pi * rho * wavenumber**2 * np.tanh(kh) / twice_n",
             ("tests/test_pair_table.py",), "the scattered waves' constant is capytaine 3.0.0's"),
    Mutation("pair-fold-dropped", "floewarp/pair_hydrodynamics.py",
             "folded = excitation[..., surge] - np.einsum(", "folded = excitation[..., surge] + 0 * np.einsum(",
             ("tests/test_pair_forcing.py",), "the pair's heave and pitch are not folded out of its surge"),
    # --- the pair forcing along a chain (issue 28 §4) ----------------------------------------------
    Mutation("chain-pair-back-ratio-is-front", "kernels/chain_sea.py",
             "brackets.down_lower, brackets.down_weight, 0,", "brackets.down_lower, brackets.down_weight, 2,",
             ("tests/test_chain_pair.py",), "a floe takes its down-wave pair's front-disk ratio as the back disk"),
    Mutation("chain-pair-front-drift-is-back", "kernels/chain_sea.py",
             "brackets.up_lower, brackets.up_weight, 2, 5,", "brackets.up_lower, brackets.up_weight, 2, 4,",
             ("tests/test_chain_pair.py",), "a floe takes its up-wave pair's back-disk drift change"),
    Mutation("chain-pair-spectral-peak-interaction", "kernels/chain_sea.py",
             "ratio_re, ratio_im, _drift = component_interaction(sea, chain, m, brackets, f64(0.0))",
             "ratio_re, ratio_im, _drift = component_interaction(sea, chain, start, brackets, f64(0.0))",
             ("tests/test_chain_pair.py",), "every JONSWAP component takes the first component's interaction"),
    Mutation("chain-pair-spectral-drift-halved", "kernels/chain_pair.py",
             "        drift += coefficient * amplitude * amplitude",
             "        drift += f64(0.5) * coefficient * amplitude * amplitude",
             ("tests/test_chain_pair.py",), "a JONSWAP sea's components' drifts summed at half weight"),
    Mutation("chain-pair-mean-gap-half-weight", "kernels/chain_pair.py",
             "floes.mean_gap[end, f] = mean + weight * (gap - mean)",
             "floes.mean_gap[end, f] = mean + f64(0.5) * weight * (gap - mean)", ("tests/test_chain_pair.py",),
             "the pair's running-mean gap follows at half its memory's weight"),
    Mutation("chain-pair-drift-dropped", "kernels/chain_sea.py", "        force += forcing.pair_drift",
             "        force += f64(0.0)", ("tests/test_chain_pair.py",), "the floe's own drift left out of its force"),
    Mutation("slope-domain-under-potential", "floewarp/validity.py",
             "& np.asarray(slope_forcing, dtype=bool)", "| np.zeros(1, dtype=bool)", ("tests/test_forcing.py",),
             "the λ > 3 D limit of Eq. 5 charged to the potential forcing too"),
    Mutation("colliding-while-parting", "kernels/two_disk.py",
             "    if y[2] <= y[3] or y[1] - y[0] - case.diameter > real(0.0):",
             "    if y[1] - y[0] - case.diameter > real(0.0):", ("tests/test_reference.py", "tests/test_physics.py"),
             "the step-end collision check takes a parting pair in contact for a colliding one"),
    Mutation("lean-front-wave-halved", "kernels/two_disk.py",
             "disk_acceleration(f, t, y[1], y[3], case.rest_position_2, real(1.0), zero, zero, zero, real(1.0)))",
             "disk_acceleration(f, t, y[1], y[3], case.rest_position_2, real(1.0), zero, zero, zero, real(0.5)))",
             ("tests/test_reference.py", "tests/test_physics.py", "tests/test_paper.py"),
             "the lean build's right-hand side gives disk 2 half the wave's slope force"),
    Mutation("pair-carried-draft-ignored", "floewarp/validity.py", "    return draft_off | too_shallow | too_deep",
             "    return too_shallow | too_deep", ("tests/test_validity.py", "tests/test_chain_pair.py"),
             "a pair of floes thicker than the pair table's is not told its interaction is carried over"),
    Mutation("pair-carried-depth-everywhere", "floewarp/validity.py",
             "& (deepest * kd < np.pi)", "& (deepest * kd < np.inf)", ("tests/test_validity.py",),
             "water deeper than the table's is charged even where the water is deep for the wave"),
    Mutation("pair-carried-shallow-ignored", "floewarp/validity.py", "    return draft_off | too_shallow | too_deep",
             "    return draft_off | too_deep", ("tests/test_validity.py",),
             "water shallower than the pair table's shallow slice is not told its interaction is carried over"),
    # --- readers and detection -------------------------------------------------------------------
    Mutation("tracker-direction-ignored", "floewarp/experiments.py",
             "x1 = direction * (position_1 - position_1[0])", "x1 = (position_1 - position_1[0])",
             ("tests/test_experiments.py",), "gap_signal ignores the tracker's direction for disk 1"),
    Mutation("body-local-gap-direction-ignored", "floewarp/experiments.py",
             "gap = s0 + direction * (position_2 - position_1)", "gap = s0 + (position_2 - position_1)",
             ("tests/test_experiments.py",), "the body-local gap ignores the tracker's direction"),
    Mutation("centres-gap-without-diameter", "floewarp/experiments.py",
             "gap = np.abs(position_2 - position_1) - diameter", "gap = np.abs(position_2 - position_1) - diameter / 2",
             ("tests/test_tracker_conventions.py",), "the gap of absolute centres takes off a radius, not the diameter (Eq. 2)"),
    Mutation("body-local-gap-relative-to-first-frame", "floewarp/experiments.py",
             "gap = s0 + direction * (position_2 - position_1)", "gap = s0 + (x2 - x1)",
             ("tests/test_tracker_conventions.py",), "body-local positions taken relative to the first frame (the first_frame variant)"),
    Mutation("convention-tolerance-ignored", "floewarp/experiments.py",
             "if distance <= options.local_tolerance:", "if True:", ("tests/test_tracker_conventions.py",),
             "any rest distance that is not centres is taken as body-local, never refused"),
    Mutation("convention-from-first-frame-only", "floewarp/experiments.py",
             "return float(np.median(np.abs(x2 - x1)[time <= time[0] + window]))",
             "return float(np.abs(x2 - x1)[0])", ("tests/test_tracker_conventions.py",), "the rest distance of one noisy frame"),
    Mutation("authors-one-track-jolt", "floewarp/experiments.py",
             "(np.abs(jolts(t, x1, frequency, options)) >= options.jolt) & \\",
             "(np.abs(jolts(t, x1, frequency, options)) >= options.jolt) | \\", ("tests/test_tracker_conventions.py",),
             "a near contact confirmed by a jolt in either track, not both"),
    Mutation("authors-no-near-contacts", "floewarp/experiments.py",
             "samples = np.flatnonzero((gap <= options.contact_gap) | (near & both_jolt))",
             "samples = np.flatnonzero(gap <= options.contact_gap)", ("tests/test_tracker_conventions.py",), "near contacts never counted"),
    Mutation("authors-group-split-from-first", "floewarp/experiments.py",
             "np.flatnonzero(np.diff(t[samples]) > options.merge_radius)",
             "np.flatnonzero(np.diff(t[samples]) >= 0.5 * options.merge_radius)", ("tests/test_tracker_conventions.py",),
             "groups split 1 s apart instead of the authors' 2 s"),
    Mutation("authors-fit-excludes-contact", "floewarp/experiments.py",
             '"before": slice(max(contact - options.fit_samples + 1, 0), contact + 1),',
             '"before": slice(max(contact - options.fit_samples, 0), contact),', ("tests/test_tracker_conventions.py",),
             "the authors' fit before the contact stops one sample short of it"),
    Mutation("authors-highpass-cutoff", "floewarp/experiments.py", "cutoff = options.highpass_cutoff * frequency",
             "cutoff = options.highpass_cutoff", ("tests/test_tracker_conventions.py",), "the high-pass cutoff not scaled by the wave frequency"),
    Mutation("detection-lost-frames-not-bridged", "floewarp/experiments.py", 'if lost_frames == "bridge":',
             'if lost_frames == "never":', ("tests/test_experiments.py",),
             "lost frames dropped although bridging was asked for"),
    Mutation("probe-zero-ignored", "floewarp/measurement_files.py", "elevation = (samples[:, 1:] - zero) * gain * gain_unit",
             "elevation = samples[:, 1:] * gain * gain_unit", ("tests/test_experiments.py",), "probe zero not subtracted"),
    Mutation("qtm-millimetres", "floewarp/measurement_files.py", "rows.append((frame, time, body, x / 1000,",
             "rows.append((frame, time, body, x / 100,", ("tests/test_experiments.py",), "QTM mm read as cm"),
    Mutation("detection-fit-window", "floewarp/experiments.py", "before = slice(max(contact - fit_samples, 0), contact)\n",
             "before = slice(max(contact - 2 * fit_samples, 0), contact)\n", ("tests/test_experiments.py",),
             "velocity fit over 20 samples, not the paper's 10"),
    # --- rafting and overwash (issue 21) -----------------------------------------------------------
    Mutation("raft-kind-swapped", "kernels/rafting.py", "    if back_low > front_high:\n        return RAFT_BACK_ON_TOP",
             "    if back_low > front_high:\n        return RAFT_FRONT_ON_TOP", (R,),
             "the floe beneath called the rider (contact_kind)"),
    Mutation("raft-touching-is-rafting", "kernels/rafting.py", "    if back_low > front_high:",
             "    if back_low >= front_high - real(0.01):", (R,), "faces overlapping by under 1 cm called rafting"),
    Mutation("corner-draft-ignored", "kernels/rafting.py", "bottom_centre = vec2r(x_centre, heave) - draft * normal",
             "bottom_centre = vec2r(x_centre, heave)", (R,), "the floe's bottom on the waterline (no draft)"),
    Mutation("raft-normal-full-weight", "kernels/rafting.py", "return rider_mass * gravity * share",
             "return rider_mass * gravity", (R,), "the rider's whole weight on any overlap"),
    Mutation("raft-friction-sign", "kernels/rafting.py", "        if slip > real(0.0):\n            return -limit",
             "        if slip > real(0.0):\n            return limit", (R,), "friction pushes the sliding pair on"),
    Mutation("raft-stick-unclamped", "kernels/rafting.py", "    return wp.min(wp.max(needed, -limit), limit)",
             "    return needed", (R,), "a stuck pair never slips, whatever the force"),
    # (Misplacing the end inside its bracket is near-equivalent: the friction vanishes with the
    # overlap, N = m g L / D, so a quarter-step late end changes nothing measurable.)
    Mutation("raft-end-early", "kernels/two_disk.py", "        if gap > real(0.0):\n            low = theta_before",
             "        if gap > real(-0.01):\n            low = theta_before", (R,),
             "rafting ends while the disks still overlap by up to 1 cm"),
    Mutation("raft-no-friction-in-rhs", "kernels/two_disk.py", "    if case.raft_state != CONTACT_COLLISION:\n        force = raft_friction",
             "    if case.raft_state == -1:\n        force = raft_friction", (R,), "a rafted two-disk pair without friction"),
    Mutation("barrier-ignored-in-kind", "kernels/two_disk.py", "    if case.edge_barrier != real(0.0):\n        return CONTACT_COLLISION",
             "    if case.edge_barrier == real(-1.0):\n        return CONTACT_COLLISION", (R,),
             "disks with barriers raft (and paper_cases() change)"),
    Mutation("overwash-freeboard-dropped", "kernels/two_disk.py",
             "    return edge_water(envelope * back, envelope * front, heave, slope, half) - freeboard - case.edge_barrier * case.barrier_height",
             "    return edge_water(envelope * back, envelope * front, heave, slope, half) - case.edge_barrier * case.barrier_height", (R,), "overwash without the freeboard"),
    Mutation("overwash-barrier-ignored", "kernels/two_disk.py",
             "    return edge_water(envelope * back, envelope * front, heave, slope, half) - freeboard - case.edge_barrier * case.barrier_height", "    return edge_water(envelope * back, envelope * front, heave, slope, half) - freeboard", (R,),
             "the barrier's height does not keep water off"),
    Mutation("rafted-load-shift-sign", "kernels/two_disk.py", "        if case.raft_state == RAFT_BACK_ON_TOP:\n            freeboard_1 += shift",
             "        if case.raft_state != RAFT_BACK_ON_TOP:\n            freeboard_1 += shift", (R,),
             "the rider sinks and the floe beneath rises"),
    Mutation("friction-work-unbooked", "kernels/two_disk.py",
             "add_to_output(out.friction_work, i, raft_increment(",
             "add_to_output(out.friction_work, i, -raft_increment(", (R,), "friction work booked with the wrong sign"),
    Mutation("collision-work-factor", "kernels/two_disk.py",
             "    return real(0.25) * mass * (real(1.0) - restitution * restitution) * approach * approach",
             "    return real(0.5) * mass * (real(1.0) - restitution * restitution) * approach * approach", (R,),
             "collision dissipation with the full mass, not half the reduced mass"),
    Mutation("cost-order-not-restored", "floewarp/engine.py", "            self.columns[name][rows] = values",
             "            self.columns[name][start:stop] = values", ("tests/test_kernel_boundary.py",),
             "outputs of the cost order left in launch order (the inverse permutation confused with the order)"),
    Mutation("events-scattered-without-their-place", "floewarp/engine.py",
             '            destinations = [offsets[part["row"]] + part["k"] for part in self.events]',
             '            destinations = [offsets[part["row"]] + part["k"][::-1] for part in self.events]', ("tests/test_kernel_boundary.py",),
             "a shard's events put at their cases' rows in the wrong places (the table's events out of order)"),
    Mutation("host-block-offsets-not-rebased", "floewarp/engine.py",
             '            block[name] = offsets[start:stop + 1] - first',
             '            block[name] = offsets[start:stop + 1]', ("tests/test_kernel_boundary.py",),
             "a block of a shard reads its cases' events from the shard's offsets, not its own"),
    Mutation("output-largest-is-smallest", "kernels/two_disk.py", "    values[i] = f64(wp.max(real(values[i]), value))",
             "    values[i] = f64(wp.min(real(values[i]), value))", ("tests/test_tables.py",),
             "the largest V_col kept in the outputs as the smallest"),
    Mutation("overwash-curvature-bound-loose", "floewarp/validity.py",
             "np.asarray(diameter) ** 2 / 8.0", "np.asarray(diameter) ** 2 / 32.0", (R,),
             "the slope forcing's bound on the water over an edge four times too low: clocks skipped where water rises"),
    Mutation("overwash-damping-ignored", "kernels/two_disk.py", "            factor_1 = real(1.0) - case.overwash_damping",
             "            factor_1 = real(1.0)", (R,), "overwash_damping does not damp disk 1"),
    Mutation("chain-raft-dissipation-half", "kernels/chain_rafting.py",
             "        stats.dissipated[f] = stats.dissipated[f] + impulse * slip - f64(0.5) * impulse * impulse * (",
             "        stats.dissipated[f] = stats.dissipated[f] + impulse * slip - f64(1.0) * impulse * impulse * (", (R,),
             "a rafted chain pair's friction dissipation booked wrong"),
    Mutation("chain-raft-friction-limit", "kernels/chain_rafting.py",
             "    limit = layout.raft_friction[chain] * normal * dt", "    limit = layout.raft_friction[chain] * normal", (R,),
             "the chain's friction impulse not scaled by the step"),
    Mutation("chain-overwash-freeboard", "kernels/chain.py",
             "    freeboard = layout.thickness[chain] - floe_draft(sea, floes, chain, f)",
             "    freeboard = layout.thickness[chain]", (R,), "a chain floe's freeboard is its thickness"),
    Mutation("chain-barrier-ignored", "kernels/chain_contacts.py",
             "    if gap < f64(0.0) and v_back > v_front and layout.edge_barrier[chain] == 0:",
             "    if gap < f64(0.0) and v_back > v_front:", (R,),
             "chain floes with barriers raft"),
    Mutation("sweep-p-rafted", "floewarp/sweep/statistics.py", 'table["p_rafted"] = grouped["rafted"].mean()',
             'table["p_rafted"] = grouped["overwash"].mean()', ("tests/test_sweep.py",), "p_rafted from the overwash"),
    # --- the command line and the documentation (issue 30) ---------------------------------------
    Mutation("cli-bad-input-unanswered", "floewarp/cli.py", "    except bad_input as error:",
             "    except KeyError as error:", ("tests/test_cli.py",),
             "a bad input escapes the dispatch as a traceback instead of one line and exit 2"),
    Mutation("cli-imports-the-engine", "floewarp/cli.py",
             "from .options import CALIBRATION_FORCINGS, FLOAT32_TOLERANCES, FORCINGS, METHODS, PRECISIONS, SimulateOptions",
             "from .options import CALIBRATION_FORCINGS, FLOAT32_TOLERANCES, FORCINGS, METHODS, PRECISIONS, SimulateOptions\nfrom . import engine  # noqa: F401",
             ("tests/test_cli.py", "tests/test_architecture.py"), "--help loads the engine (Warp, pandas) again"),
    Mutation("figure-provenance-command-lost", "floewarp/figures.py", '"Source": drawing_command(),', '"Source": "",',
             ("tests/test_docs.py",), "a figure no longer records the command that drew it"),
    # --- floes that cannot float (issue 31) ------------------------------------------------------
    Mutation("floating-sinks-unchecked", "floewarp/cases.py", "    sinks = draft >= thickness",
             "    sinks = draft >= 2 * thickness", ("tests/test_floating.py",), "a floe denser than water is let run"),
    Mutation("floating-bed-without-trough", "floewarp/cases.py", "    aground = depth - trough <= draft",
             "    aground = depth <= draft", ("tests/test_floating.py",),
             "the bed checked in still water, without the wave's trough"),
    Mutation("floating-chain-jonswap-trough", "floewarp/chains.py",
             'row["depth"], row["hs"] if jonswap else row["amplitude"],', 'row["depth"], row["amplitude"],',
             ("tests/test_floating.py",), "a JONSWAP chain's trough taken from the unused regular amplitude"),
    Mutation("floating-chain-unchecked", "floewarp/chains.py", "        check_floating(lambda mask:",
             "        (lambda *a, **k: None)(lambda mask:", ("tests/test_floating.py",), "chains never check their floes"),
    Mutation("drift-word-unnamed", "floewarp/cases.py", "            if words.any():", "            if False:",
             ("tests/test_inputs.py", "tests/test_forcing.py"), "a word in a numeric column or M_d not named"),
    Mutation("mass-density-unchecked", "floewarp/cases.py", "            bad = np.abs(given - derived) > 0.01 * derived",
             "            bad = np.abs(given - derived) > 1.0 * derived", (R,), "mass and ice_density may disagree"),
    # --- float32 (issue 29 §3) -------------------------------------------------------------------
    Mutation("float32-phase-in-float32", "kernels/waves.py", "    return wavenumber * f64(x) - omega * t + phase",
             "    return f64(real(wavenumber * f64(x) - omega * t + phase))", ("tests/test_float32.py",),
             "the float32 build forms the wave's phase in float32 (a no-op in float64)"),
    Mutation("float32-tolerance-unchecked", "floewarp/options.py", "                if getattr(self, name) < smallest:",
             "                if getattr(self, name) < 0.0:", ("tests/test_float32.py",),
             "float32 accepts tolerances below its round-off"),
    # --- the barrier build and the events table (this session's host changes) ---------------------
    Mutation("barrier-build-stale-pair-stage", "kernels/two_disk.py", "                    restart = restart or case.pair_nodes > 0",
             "                    restart = restart", ("tests/test_kernel_boundary.py",),
             "the barrier build keeps the last stage after the pair's interaction moved"),
    Mutation("event-kinds-swapped", "floewarp/engine.py", 'EVENT_KINDS = pd.Index(["collision", "rafting"])',
             'EVENT_KINDS = pd.Index(["rafting", "collision"])', ("tests/test_rafting.py",),
             "every collision in the events table called rafting"),
]


def run_one(mutation: Mutation, timeout: float) -> dict:
    """Apply one mutation, run its tests, restore the file; returns the outcome."""
    path = ROOT / mutation.path
    original = path.read_text()
    count = original.count(mutation.old)
    if count != 1:
        return dict(name=mutation.name, outcome="stale", detail=f"the original text occurs {count} times in {mutation.path}")
    started = time.perf_counter()
    try:
        path.write_text(original.replace(mutation.old, mutation.new))
        command = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", "-n", "0", "-m", "not slow", *mutation.tests]
        try:
            completed = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=timeout)
            outcome = "survived" if completed.returncode == 0 else "killed"
            lines = [line for line in completed.stdout.splitlines() if line.startswith(("FAILED", "ERROR"))]
            detail = lines[0] if lines else completed.stdout.strip().splitlines()[-1] if completed.stdout.strip() else ""
        except subprocess.TimeoutExpired:
            outcome, detail = "killed", f"tests ran past {timeout:.0f} s (a hang counts as caught)"
    finally:
        path.write_text(original)
    return dict(name=mutation.name, outcome=outcome, detail=detail, seconds=round(time.perf_counter() - started, 1),
                path=mutation.path, why=mutation.why)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", nargs="*", help="names of the mutations to run (default: all)")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    parser.add_argument("--quick", action="store_true", help="the first five mutations only")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds per mutation's tests (default: %(default)s)")
    parser.add_argument("--out", default="floewarp-output/mutation_check.json", help="JSON record (default: %(default)s)")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/mutation_check.py {' '.join(sys.argv[1:])}".strip(), flush=True)
    if args.list:
        for m in MUTATIONS:
            print(f"{m.name:28} {m.path:26} {m.why}")
        return 0
    if ROOT not in Path(floewarp.__file__).resolve().parents:
        sys.exit(f"floewarp is imported from {floewarp.__file__}, not from this tree: pip install -e \".[test]\" first")
    chosen = MUTATIONS
    if args.only:
        unknown = set(args.only) - {m.name for m in MUTATIONS}
        if unknown:
            parser.error(f"unknown mutation(s) {sorted(unknown)}; see --list")
        chosen = [m for m in MUTATIONS if m.name in args.only]
    if args.quick:
        chosen = chosen[:5]
    results = []
    for index, mutation in enumerate(chosen, 1):
        result = run_one(mutation, args.timeout)
        results.append(result)
        print(f"[{index:2}/{len(chosen)}] {result['outcome']:8} {mutation.name:28} {result.get('seconds', 0):6.1f} s  "
              f"{result['detail'][:90]}", flush=True)
    survivors = [r for r in results if r["outcome"] == "survived"]
    stale = [r for r in results if r["outcome"] == "stale"]
    rate = len(survivors) / max(len(results) - len(stale), 1)
    print(f"\n{len(results) - len(stale)} mutations run: {len(survivors)} survived ({rate:.0%}), "
          f"{len(stale)} stale (their original text is gone: update them)")
    for r in survivors + stale:
        print(f"  {r['outcome']}: {r['name']} ({r.get('path', '')}): {r.get('why', r['detail'])}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(dict(results=results, survival_rate=rate), indent=2))
    print(f"wrote {out}")
    return 1 if survivors or stale else 0


if __name__ == "__main__":
    sys.exit(main())
