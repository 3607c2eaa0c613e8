"""The potential forcing (``forcing = "potential"``) in the two-disk engine: the kernel integrates
the linear potential-flow surge that ``floewarp.hydrodynamics`` solves, against an independent
scipy reference and against the linear three-degree-of-freedom solution; the slope forcing is
unchanged; a drift force 'auto' comes from the table; cases outside it are refused."""

import numpy as np
import pandas as pd
import pytest

import floewarp
from floewarp.hydrodynamics import RADIATION_MEMORY_PERIODS, TableRangeError
from chain_reference import rk4_step
from scipy_reference import assert_events_match, reference_runs

FREQUENCIES = np.array([0.5, 0.75, 1.0, 1.2, 1.5])  # λ/D from 12.3 to 1.7 (Table I)


def test_lone_disk_surge_is_the_three_degree_of_freedom_solution():
    """A disk too far from the other to touch it, without drag (c_d = 0, as the paper's RAO check,
    Sec. III A), surges under the potential forcing with the RAO of the linear surge–heave–pitch
    solution the summary reports (surge_rao_linear: the pitch coupling folded into the surge
    excitation), within 0.3 %, from λ/D = 12 down to 1.7: the folding is exact for linear motion."""
    cases = pd.DataFrame({"frequency": FREQUENCIES, "forcing": "potential", "c_d": 0.0, "s0": 5.0, "amplitude": 0.01})
    summary = floewarp.simulate(cases).summary
    assert (summary["n_collisions"] == 0).all() and (summary["status"] == "ok").all()
    np.testing.assert_allclose(summary["surge_rao_1"], summary["surge_rao_linear"], rtol=3e-3)
    np.testing.assert_allclose(summary["surge_rao_2"], summary["surge_rao_linear"], rtol=3e-3)
    # c_m = A11 / m from the table: about the paper's c_m = 0.1 for the lab disk.
    assert summary["surge_added_mass"].between(0.08 * 1.2, 0.14 * 1.2).all()


def test_potential_two_disk_runs_match_an_independent_reference():
    """Colliding disks under the potential forcing (regular waves of Table I, drag, mooring,
    collisions with ε = 1 and 0.6): the same collision count as scipy's DOP853 with exact events on
    the same equations written in complex form (tests/scipy_reference.py, F(t) = Re[F̂ η̂]; the
    running mean velocity of the radiation damping as two more states), each collision time within
    2 ms and V_col within 1 %. At rtol = 1e-10: the 1.3 Hz case grazes its second contact (V_col
    27 mm/s), after which the default rtol = 1e-8 moves the third collision's V_col by 2 %."""
    cases = pd.DataFrame({"frequency": [0.75, 1.0, 1.0, 1.3], "amplitude": [0.02, 0.02, 0.01, 0.02],
                          "restitution": [1.0, 0.6, 1.0, 1.0], "forcing": "potential", "duration": 30.0},
                         index=["f0.75", "f1", "f1_a10", "f1.3"])
    result = floewarp.simulate(cases, rtol=1e-10, atol=1e-12)
    summary = result.summary
    from scipy_reference import LAB

    complete = floewarp.validate_cases(cases)
    references = reference_runs([
        {**{k: v for k, v in row.items() if k in LAB and k != "c_m"},
         "surge_added_mass": summary.loc[label, "surge_added_mass"],
         "surge_damping": summary.loc[label, "surge_damping"],
         "surge_excitation": _folded_excitation(cases.loc[[label]]),
         "radiation_memory": RADIATION_MEMORY_PERIODS / row["frequency"]}
        for label, row in complete.iterrows()])
    assert_events_match(result.events, cases.index, references, 2e-3, 1e-2, least=10)


def _folded_excitation(case: pd.DataFrame) -> complex:
    """F₁* [N/m] of one case, from the public hydrodynamics function (the reference takes it as input)."""
    from floewarp.cases import wave_quantities
    from floewarp.hydrodynamics import disk_hydrodynamics

    complete = floewarp.validate_cases(case)
    waves = wave_quantities(complete)
    row = complete.iloc[0]
    hydro = disk_hydrodynamics(waves["wavenumber"], waves["omega"], row["depth"], row["diameter"], row["mass"],
                               row["thickness"], row["water_density"], row["gravity"], row["K"], row["C"])
    return complex(hydro["folded_surge_excitation"][0])


def test_slope_forcing_is_the_default_and_writing_it_changes_no_bit():
    """forcing = "slope" written out gives the same bits as the column left out (the paper's
    model is the default), and its potential-only summary columns are NaN."""
    cases = floewarp.paper_cases().head(6)
    plain = floewarp.simulate(cases).summary
    written = floewarp.simulate(cases.assign(forcing="slope")).summary
    pd.testing.assert_frame_equal(plain, written)
    assert plain[["surge_added_mass", "surge_damping", "surge_rao_linear"]].isna().all().all()


def test_the_short_wave_limit_binds_only_the_slope_forcing():
    """slope_short_wave (λ < 3 D) is a violation of Eq. 5 only: the same short wave under the
    potential forcing is inside its domain."""
    cases = pd.DataFrame({"frequency": [1.5, 1.5], "forcing": ["slope", "potential"], "duration": 5.0})
    summary = floewarp.simulate(cases).summary
    assert summary["domain"].tolist() == ["slope_short_wave", ""]


def test_auto_drift_force_is_the_tables_and_mixed_with_numbers():
    """M_d = "auto" takes the free disk's mean drift force from the table, ρ g a² D × the table's
    coefficient (positive, larger for shorter waves); numbers in the same column stay as given."""
    cases = pd.DataFrame({"frequency": [1.0, 1.5, 1.5], "M_d": ["auto", "auto", 0.085], "duration": 5.0})
    complete = floewarp.validate_cases(cases)
    assert complete["M_d"].dtype == np.float64
    assert 0 < complete["M_d"].iloc[0] < complete["M_d"].iloc[1]
    assert complete["M_d"].iloc[2] == 0.085
    with pytest.raises(ValueError, match="column 'M_d' has 'tuned' in row.*allowed: a number \\[N\\] or the word 'auto'"):
        floewarp.validate_cases(cases.assign(M_d=["auto", "tuned", 0.0]))


def test_bad_forcing_and_cases_outside_the_table_are_refused_before_anything_runs():
    """An unknown forcing word is refused naming the column, the row and the words allowed; a
    potential case beyond the table (a 10 m floe in 1.5 Hz waves, kD ≈ 90) is refused by
    check_simulation and simulate alike, naming the case and the table's range."""
    with pytest.raises(ValueError, match=r"column 'forcing' has 'bem' in row\(s\) 1.*'slope', 'potential'"):
        floewarp.validate_cases(pd.DataFrame({"forcing": ["slope", "bem"]}))
    big = pd.DataFrame({"frequency": [1.5], "diameter": [10.0], "mass": [1000.0], "thickness": [0.5], "s0": [0.5],
                        "forcing": ["potential"]}, index=["big floe"])
    for call in (floewarp.check_simulation, floewarp.simulate):
        with pytest.raises(TableRangeError, match=r"'big floe'.*covers kD in"):
            call(big)


def test_calibrated_takes_the_forcing_with_the_better_held_out_skill():
    """floewarp.calibrated fills a table from the calibration whose held-out skill (leave one
    frequency group out) is better: the higher regime accuracy first, then the smaller f_col plus
    V_col error; the paper's slope model without a rival. The choice is the output's forcing
    column; a forcing the cases give is kept, and two in one table are refused."""
    from floewarp.calibration import preferred_forcing

    slope = {"held_out_regime_accuracy": 0.80, "held_out_f_col_error_median": 0.10, "held_out_v_col_error_median": 0.30}
    assert preferred_forcing({"slope": slope}) == preferred_forcing({}) == "slope"
    assert preferred_forcing({"slope": slope, "potential": {**slope, "held_out_regime_accuracy": 0.85}}) == "potential"
    assert preferred_forcing({"slope": slope, "potential": {**slope, "held_out_v_col_error_median": 0.35}}) == "slope"
    assert preferred_forcing({"slope": slope, "potential": {**slope, "held_out_f_col_error_median": 0.05}}) == "potential"
    cases = pd.DataFrame({"frequency": [0.75, 1.0], "amplitude": 0.0172})
    filled = floewarp.calibrated(cases, forcing="slope")
    assert (filled["forcing"] == "slope").all()
    assert (floewarp.calibrated(cases.assign(forcing="slope"))["forcing"] == "slope").all()
    with pytest.raises(ValueError, match="one calibration fills a table"):
        floewarp.calibrated(cases.assign(forcing=["slope", "potential"]))


LAB_DENSITY = 1.2 / (np.pi * 0.2**2 * 0.015)  # the paper's 1.2 kg disks


def test_two_floe_moored_chain_under_potential_forcing_is_the_two_disk_engine():
    """A 2-floe chain under the potential forcing of a regular wave is the two-disk model under it
    (the same coefficients from the same table): on the paper's regime II conditions the same
    collision count and V_col within 1 %, and its summary reports the same A₁₁ and B₁₁. Without the
    mooring dashpot (C = 0; K as in the lab): a chain folds the pitch coupling into the excitation
    for a free floe (most of its floes are), the two-disk engine for its moored disks, and with the
    lab's C (comparable to B₁₁) that moves V_col by up to 3 % on the weak a/s0 = 0.5 collisions."""
    cases = floewarp.paper_cases()
    cases = cases[cases["paper_regime"] == "II"].assign(forcing="potential", duration=30.0, C=0.0)
    chains = pd.DataFrame({"floe_count": 2, "boundary": "moored", "frequency": cases["frequency"],
                           "amplitude": cases["amplitude"], "c_d": cases["c_d"], "concentration": 0.4 / 0.42,
                           "ice_density": LAB_DENSITY, "forcing": "potential", "duration": 30.0, "C": 0.0},
                          index=cases.index)
    chain = floewarp.simulate_chains(chains).summary
    disks = floewarp.simulate(cases).summary
    assert (chain["status"] == "ok").all() and (disks["status"] == "ok").all()
    np.testing.assert_allclose(chain["surge_added_mass"], disks["surge_added_mass"], rtol=1e-12)
    np.testing.assert_allclose(chain["surge_damping"], disks["surge_damping"], rtol=1e-12)
    assert disks["n_collisions"].sum() > 20
    np.testing.assert_array_equal(chain["collisions"], disks["n_collisions"])
    collided = disks["n_collisions"] > 0
    np.testing.assert_allclose(chain.loc[collided, "v_col_mean"], disks.loc[collided, "v_col_mean"], rtol=0.01)


@pytest.mark.parametrize("sea", ["regular", "jonswap"])
def test_lone_floe_under_potential_forcing_matches_a_numpy_rk4(sea):
    """A lone floe under the potential forcing of a regular wave or a 12-component JONSWAP sea
    (each component's own excitation, A₁₁ and B₁₁ of the peak) follows (m + A₁₁) Ẍ =
    Σ a_m Re[F̂_m (−i) e^{iθ_m}] − B₁₁ (V − V̄) + drag (V̄: the running mean velocity over four peak
    periods, dV̄/dt = (V − V̄)/τ inside a step, fed each step's mean velocity at its end),
    integrated by the same fixed-step RK4 in plain numpy
    float64 with direct sin/cos at every stage and the coefficients from floewarp.hydrodynamics:
    within 1e-11 m and 1e-10 m/s after 10 s (the regular sea's kernel reaches its later stages by
    in-step rotations, the spectral one by direct sums). The energy books close within 0.2 % (their
    trapezoidal booking is second order in dt: 0.16 % at dt = 1 ms, 0.04 % at 0.5 ms, regular)."""
    from floewarp.hydrodynamics import disk_hydrodynamics
    from floewarp.sea import sea_components

    chain = pd.DataFrame({"floe_count": [1], "boundary": "open", "sea": sea, "frequency": 0.9, "amplitude": 0.02,
                          "hs": 0.03, "tp": 1.2, "components": 12, "t_s": 2.0, "c_d": 0.05, "forcing": "potential",
                          "duration": 10.0}, index=["lone"])
    dt = 1e-3
    result = floewarp.simulate_chains(chain, dt=dt, keep_floes=True)
    summary = result.summary.iloc[0]
    assert summary["status"] == "ok" and abs(summary["energy_residual"]) < 2e-3
    row = floewarp.validate_chains(chain).iloc[0]
    amplitude, wavenumber, omega, phase = sea_components(row)
    area = np.pi * row["diameter"] ** 2 / 4
    mass = row["ice_density"] * area * row["thickness"]
    hydro = disk_hydrodynamics(wavenumber, omega, row["depth"], row["diameter"], mass, row["thickness"],
                               row["water_density"], row["gravity"])
    peak = np.argmax(amplitude)
    inertia = mass + hydro["surge_added_mass"][peak]
    damping = hydro["surge_damping"][peak]
    coth = 1 / np.tanh(wavenumber * row["depth"])
    memory = RADIATION_MEMORY_PERIODS * 2 * np.pi / omega[peak]
    mean, start = 0.0, 0.0

    def acceleration(t, x, v):
        envelope = 1.0 if t >= row["t_s"] else (t / row["t_s"]) ** row["beta"]
        theta = wavenumber * x - omega * t + phase
        excitation = envelope * np.sum(np.real(hydro["folded_surge_excitation"] * (-1j * amplitude) * np.exp(1j * theta)))
        relative = envelope * np.sum(omega * amplitude * coth * np.sin(theta)) - v
        running = mean + (t - start) / memory * (v - mean)
        force = excitation - damping * (v - running) + row["water_density"] * row["c_d"] * area * abs(relative) * relative
        return force / inertia

    x, v = 0.0, 0.0
    for n in range(int(round(row["duration"] / dt))):
        start = n * dt
        x_new, v = rk4_step(acceleration, start, x, v, dt)
        mean += (1 - np.exp(-dt / memory)) * ((x_new - x) / dt - mean)
        x = x_new
    assert abs(x) > 1e-3
    np.testing.assert_allclose(result.floes["position"].iloc[0], x, rtol=0, atol=1e-11)
    np.testing.assert_allclose(result.floes["velocity"].iloc[0], v, rtol=0, atol=1e-10)


def test_potential_chains_refuse_unlike_floes_and_flag_a_tail_past_the_table():
    """The potential forcing packs one floe's coefficients per component: a chain with a diameter
    spread is refused, naming the column. A JONSWAP tail past the table (30 m floes under 6 s
    seas: 3 f_p is kD ≈ 31, the peak kD ≈ 3.4) runs with no excitation from those components, and
    the chain's domain says table_edge with the count; a peak past the table (300 m floes) is
    refused, naming the chain and the component."""
    with pytest.raises(ValueError, match="diameter_spread"):
        floewarp.validate_chains(pd.DataFrame({"forcing": ["potential"], "diameter_spread": [0.2]}))
    field = pd.DataFrame({"floe_count": [4], "sea": "jonswap", "hs": 1.0, "tp": 6.0, "diameter": 30.0, "thickness": 1.0,
                          "ice_density": 900.0, "water_density": 1025.0, "depth": 1000.0, "forcing": "potential",
                          "duration": 30.0, "boundary": "open", "components": 16}, index=["field"])
    summary = floewarp.simulate_chains(field, dt=0.01).summary.iloc[0]
    assert summary["status"] == "ok" and "table_edge" in summary["domain"].split("|")
    assert 0 < summary["components_beyond_table"] < 16
    with pytest.raises(TableRangeError, match=r"chain 'field'.*component"):
        floewarp.simulate_chains(field.assign(diameter=300.0, thickness=3.0), dt=0.01)


def test_simulate_and_sweep_take_forcing_from_the_command_line(tmp_path, capsys):
    """`floewarp simulate --forcing potential` runs every case of the file under the potential
    forcing (its summary says so and reports A₁₁); `floewarp sweep --forcing potential` holds the
    forcing fixed in its cases; an unknown word is refused by argparse (exit 2)."""
    from floewarp.cli import build_parser, main
    from floewarp.commands.sweep import sweep_config

    path = tmp_path / "cases.csv"
    path.write_text("frequency,amplitude,duration\n1.2,0.02,5\n0.8,0.01,5\n")
    assert main(["simulate", str(path), "--out", str(tmp_path / "out"), "--forcing", "potential", "--quiet"]) == 0
    summary = pd.read_parquet(tmp_path / "out" / "summary.parquet")
    assert (summary["forcing"] == "potential").all() and summary["surge_added_mass"].notna().all()
    config = sweep_config(build_parser().parse_args(["sweep", "--forcing", "potential", "--replicates", "1",
                                                     "--axis", "a_over_s0=0.5,1", "--axis", "wavelength_over_D=3,6"]))
    config.check()
    assert config.fixed["forcing"] == "potential" and config.forcing() == "potential"
    from floewarp.sweep.config import cell_cases

    assert (cell_cases(config, 0, 2)["forcing"] == "potential").all()
    from floewarp.sweep import SweepError
    from floewarp.sweep.config import validate_sweep

    short = sweep_config(build_parser().parse_args(["sweep", "--forcing", "potential", "--replicates", "1",
                                                    "--axis", "a_over_s0=0.5,1", "--axis", "wavelength_over_D=0.2,3"]))
    with pytest.raises(SweepError, match="hydrodynamic table"):
        validate_sweep(short)  # λ/D = 0.2 is kD = 31: refused before anything is written
    with pytest.raises(SystemExit) as stopped:
        build_parser().parse_args(["simulate", "cases.csv", "--forcing", "bem"])
    assert stopped.value.code == 2
    capsys.readouterr()


def test_attenuation_under_the_potential_forcing_closes_its_energy_books():
    """The coupled attenuation solve runs its chains under the chains' own forcing: under the
    potential forcing (regular and 8-component JONSWAP seas over lab floes) each component's
    power is its excitation's work less its share of the radiated power, and the flux the chain
    removes equals what its floes dissipate and gain within 2 % (energy_closure)."""
    chains = pd.DataFrame({"floe_count": 12, "sea": ["regular", "jonswap"], "frequency": 0.8, "amplitude": 0.02,
                           "hs": 0.04, "tp": 1.25, "components": 8, "boundary": "open", "c_d": 0.05,
                           "forcing": "potential"}, index=["regular", "jonswap"])
    result = floewarp.attenuate(chains, replicates=1, max_iterations=3, periods=12, average_periods=6)
    summary = result.summary
    assert (summary["forcing"] == "potential").all()
    assert (summary["transmission"] < 1).all() and (summary["transmission"] > 0).all()
    assert (summary["energy_closure"].abs() < 0.02).all(), summary["energy_closure"]


def test_potential_surge_rao_follows_the_papers_measurements_where_slope_sliding_cannot():
    """Fig. 3(a), Sec. II B: a solitary disk's measured surge RAO is ≈ 0.62 at λ/D = 1.72, ≈ 0.87 at
    2.7 and ≈ 1 at 6.7. Under the potential forcing (c_d = 0, no contact) floewarp is within 0.07 of
    each; slope sliding gives 1/(1 + c_m) ≈ 0.91 everywhere, 0.29 too high at λ/D = 1.72."""
    measured = {1.72: 0.62, 2.7: 0.87, 6.7: 1.0}
    cases = floewarp.cases.dimensional_wave(pd.DataFrame({
        "wavelength_over_D": np.tile(list(measured), 2), "forcing": np.repeat(["slope", "potential"], 3),
        "c_d": 0.0, "s0": 5.0, "amplitude": 0.01}))
    summary = floewarp.simulate(cases).summary
    for forcing, tolerance in (("potential", 0.07),):
        rao = summary[summary["forcing"] == forcing]["surge_rao_1"].to_numpy()
        np.testing.assert_allclose(rao, list(measured.values()), atol=tolerance, err_msg=forcing)
    slope = summary[summary["forcing"] == "slope"]["surge_rao_1"].to_numpy()
    assert slope[0] - 0.62 > 0.25 and np.all(np.abs(slope - 1 / 1.1) < 0.01)


@pytest.mark.parametrize("engine", ["two_disk", "chain"])
def test_a_drifting_disk_is_not_radiation_damped(engine):
    """A body radiates waves at the wave frequency, not while it drifts (B(ω→0) = 0): the
    potential forcing's damping acts on V − V̄, V̄ the running mean over four periods. A free disk
    (K = C = 0) pushed by a steady drift force M_d = 0.01 N against its quadratic drag reaches
    the drag-only terminal speed √(M_d / (ρ c_d W)) = 39.9 mm/s within 2 % in both engines (with
    B₁₁ on the whole velocity it would be 21 % slower), in a wave of 1 mm."""
    terminal = np.sqrt(0.01 / (1000.0 * 0.05 * np.pi * 0.2**2))
    common = dict(frequency=1.0, amplitude=0.001, c_d=0.05, K=0.0, C=0.0, M_d=0.01, t_s=0.0, duration=60.0,
                  forcing="potential")
    if engine == "two_disk":
        result = floewarp.simulate(pd.DataFrame([{**common, "s0": 5.0}]), trajectories=True, sample_rate=10.0)
        track = result.trajectories[result.trajectories["t"] >= 40.0]
        speed = np.polyfit(track["t"], track["X1"], 1)[0]
    else:
        chain = pd.DataFrame([{**common, "floe_count": 1, "boundary": "open", "ice_density": LAB_DENSITY}])
        early = floewarp.simulate_chains(chain.assign(duration=40.0), dt=2e-3, keep_floes=True).floes["position"].iloc[0]
        late = floewarp.simulate_chains(chain, dt=2e-3, keep_floes=True).floes["position"].iloc[0]
        speed = (late - early) / 20.0
    assert abs(speed / terminal - 1) < 0.02, (engine, speed, terminal)
