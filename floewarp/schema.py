"""One schema per kind of table floewarp writes: each column's unit and meaning.

Input columns are described by ``floewarp.INPUT_COLUMNS`` (two disks) and
``floewarp.CHAIN_COLUMNS`` (chains); the output columns of each kind of table are here. The one
writer of tables (``floewarp.tables.write_table``) puts these units and descriptions into the
Parquet schema metadata of every table, where ``pyarrow.parquet.read_schema`` finds them, and
the NetCDF export (``floewarp.read_cells``) into CF-style ``units`` and ``long_name`` attributes.
"""

from __future__ import annotations

import re

#: Where a case's physics holds (``floewarp.validity``), in every summary: unit, meaning.
DOMAIN_COLUMNS = {
    "steepness": ("-", "wave steepness ka (a JONSWAP sea: k_p H_s / 2); weakly nonlinear above about 0.21 (Sec. II A)"),
    "breaking": ("-", "the wave is beyond Miche's breaking limit, H / λ > 0.142 tanh(kh) (H = 2a, or H_s)"),
    "d_over_lambda": ("-", "floe diameter over wavelength D / λ (a JONSWAP sea: over the peak wavelength)"),
    "domain": ("-", "the assumptions the case violates, joined by '|', empty when none: breaking, slope_short_wave "
                    "(λ < 3 D under the slope forcing of Eq. 5), table_edge (sea components past the potential forcing's "
                    "table), pair_interaction_carried (the pair forcing on floes or water the pair table was not solved "
                    "for: floewarp.validity)"),
}

#: Derived inputs added to the two-disk summary: unit, meaning.
DERIVED_COLUMNS = {
    "wavenumber": ("1/m", "wavenumber k from the finite-depth dispersion relation ω² = g k tanh kh"),
    "frequency": ("Hz", "incident-wave frequency f"),
    "wavelength": ("m", "incident wavelength λ = 2π / k"),
    "a_over_s0": ("-", "steady (measured) amplitude a_m over the initial gap s0"),
    "wavelength_over_D": ("-", "wavelength over disk diameter λ / D"),
    "surge_added_mass": ("kg", "potential forcing: surge added mass A11 at the wave frequency (the kernel's c_m = A11 / m); "
                               "NaN under the slope forcing"),
    "surge_damping": ("N s/m", "potential forcing: surge radiation damping B11 at the wave frequency; NaN under slope"),
    "surge_rao_linear": ("-", "potential forcing: the moored disk's linear surge RAO |xi1| tanh(kh) / a from the "
                              "three-degree-of-freedom solution (surge, heave, pitch); NaN under slope"),
    "drift_force_1": ("N", "mean drift force on disk 1 (up-wave) once the Eq. 15 ramp is up, M_d - M_s: given under "
                           "the slope and potential forcings, the pair's potential flow under 'pair' (at pair_gap, "
                           "or, following the mean gap, at the steady window's mean separation)"),
    "drift_force_2": ("N", "the same on disk 2 (down-wave), M_d + M_s; drift_force_2 - drift_force_1 > 0 parts the "
                           "disks (Eq. 15's scattering force, 2 M_s)"),
    **DOMAIN_COLUMNS,
}

SUMMARY_OUTPUT_COLUMNS = {
    "n_collisions": ("-", "number of contact events over the record, collisions and rafting alike"),
    "f_col": ("Hz", "collision frequency: 1 / mean interval between successive collisions (0 with fewer than two)"),
    "v_col_mean": ("m/s", "mean collision velocity ½|V1 − V2| (Eq. 13); NaN without collisions"),
    "v_col_max": ("m/s", "largest collision velocity; NaN without collisions"),
    "t_first": ("s", "time of the first collision; NaN without collisions"),
    "regime": ("-", "I: no collision; III: 1–3 collisions; II: more than 3 (Sec. II D)"),
    "separation_mean": ("m", "mean in-plane gap X2 − X1 − D (Eq. 2) over the steady window"),
    "midpoint_drift": ("m", "mean displacement of the disks' midpoint over the steady window"),
    "surge_amplitude_1": ("m", "disk 1 surge amplitude at the wave frequency over the steady window"),
    "surge_phase_1": ("rad", "disk 1 surge phase φ1, X1 − X1(0) ≈ a cos(ωt − φ1)"),
    "surge_rao_1": ("-", "disk 1 surge RAO a_surge tanh(kh) / a_m (Eq. 1)"),
    "surge_amplitude_2": ("m", "disk 2 surge amplitude"),
    "surge_phase_2": ("rad", "disk 2 surge phase φ2"),
    "surge_rao_2": ("-", "disk 2 surge RAO (Eq. 1)"),
    "relative_surge": ("m", "ΔSurge = |ā(e^{iφ1} − e^{iφ2})| (Eq. 4) from the two surges"),
    "min_gap": ("m", "smallest pitch-corrected gap (Eq. 9) over the record; ≤ 0 at a contact"),
    "v_col_tracked_mean": ("m/s", "mean V_col as the experiments measure it: slopes of linear fits of the 10 samples of "
                                  "200 Hz tracks before the contact sample (Sec. II C); NaN without collisions"),
    "v_col_tracked_max": ("m/s", "largest tracked V_col"),
    "n_rafting": ("-", "contact events that began rafting (one edge passed above the other; counted in n_collisions)"),
    "rafted": ("-", "the pair rafted during the record (n_rafting > 0, or it started rafted, s0 < 0)"),
    "raft_time_fraction": ("-", "fraction of the steady window the pair spent rafted"),
    "max_overlap": ("m", "largest overlap of the rafted pair (0 when it never rafted)"),
    "overwash_fraction": ("-", "fraction of the steady window (32 samples a wave period) with water over an edge of "
                               "either disk: above its freeboard, plus the barrier's height with barriers"),
    "overwash": ("-", "water washed over either disk during the steady window (overwash_fraction > 0)"),
    "overwash_fraction_1": ("-", "overwash_fraction of disk 1 alone (the up-wave disk)"),
    "overwash_fraction_2": ("-", "overwash_fraction of disk 2 alone"),
    "collision_dissipation": ("J", "kinetic energy the collision impulses dissipated, ¼ m (1 − ε²) ΔV² each"),
    "friction_dissipation": ("J", "energy the rafted pair's Coulomb friction dissipated, ∫ μ N |V1 − V2| dt"),
    "steady_start": ("s", "start of the steady window (an integer number of wave periods before the end)"),
    "events_logged": ("-", "collisions written to the event table"),
    "events_dropped": ("-", "collisions past event_capacity (counted in the statistics, not in the event table)"),
    "resting_contacts": ("-", "steps of sustained contact slower than resting_speed: impulse applied, overlap removed, "
                              "not counted as collisions"),
    "steps_accepted": ("-", "accepted integrator steps"),
    "steps_rejected": ("-", "rejected integrator steps"),
    "status": ("-", "'ok', or words joined by '|': nonfinite, max_steps, step_underflow, raft_overrun (the rider "
                    "passed wholly over the other disk; numbers are NaN), event_overflow, resting_contact"),
}

EVENT_COLUMNS = {
    "case": ("-", "index label of the case's row in the cases table"),
    "k": ("-", "collision index within the case, from 0"),
    "t": ("s", "collision time"),
    "v1": ("m/s", "disk 1 velocity going into the collision"),
    "v2": ("m/s", "disk 2 velocity going into the collision"),
    "v_col": ("m/s", "collision velocity ½|v1 − v2| (Eq. 13)"),
    "kind": ("-", "'collision' (the edge faces met: Eq. 12's impulse) or 'rafting' (one edge passed above the other)"),
}

TRAJECTORY_COLUMNS = {
    "case": ("-", "index label of the case"),
    "t": ("s", "sample time"),
    "X1": ("m", "disk 1 centre position (0 at rest)"),
    "X2": ("m", "disk 2 centre position (D + s0 at rest)"),
    "V1": ("m/s", "disk 1 velocity"),
    "V2": ("m/s", "disk 2 velocity"),
}

CHAIN_SUMMARY_COLUMNS = {
    "length": ("m", "line the floes occupy (open or moored) or the periodic domain"),
    "collisions": ("-", "collisions over the run"),
    "collision_rate_per_floe": ("1/s", "collisions per floe per second"),
    "contact_events": ("-", "contacts that began (an impulse after a step without one), plastic ones included"),
    "impacts": ("-", "collisions of V_col ≥ impact_speed, those of one pair within merge_radius of its group's first merged"),
    "impact_rate_per_floe": ("1/s", "impacts per floe per second"),
    "peak_period": ("s", "peak wave period (Tp, or 1/f of a regular wave)"),
    "impacts_per_floe_per_period": ("-", "impacts per floe per peak wave period"),
    "contact_time_fraction": ("-", "fraction of the time a floe spends pushed into a neighbour (mean over the floes)"),
    "drag_loss_rate": ("W/m^2", "power dissipated by the drag in the water, F_drag (V_w − V), per unit area"),
    "mooring_loss_rate": ("W/m^2", "power dissipated by the mooring dashpots C V², per unit area"),
    "wave_power_rate": ("W/m^2", "power the sea loses to the floes, F_slope V + F_drag V_w, per unit area"),
    "energy_residual": ("-", "(wave power − collision, drag and mooring losses − the floes' gain of mechanical energy) "
                             "/ the largest of those three, over the averaging window: 0 when the energy closes"),
    "attenuation_rate_all_losses": ("1/m", "implied attenuation wave_power_rate / (2F), all losses, uncoupled"),
    "v_col_mean": ("m/s", "mean collision velocity ½|v_back − v_front| (Eq. 13)"),
    "v_col_q05": ("m/s", "5 % quantile of V_col (64-bin log histogram, ±12 %)"),
    "v_col_q25": ("m/s", "25 % quantile of V_col"),
    "v_col_q50": ("m/s", "median V_col"),
    "v_col_q75": ("m/s", "75 % quantile of V_col"),
    "v_col_q95": ("m/s", "95 % quantile of V_col"),
    "dissipated_energy": ("J", "kinetic energy the contacts dissipated"),
    "dissipation_rate": ("W/m^2", "dissipated energy per unit time per unit area (span × mean diameter)"),
    "wave_energy": ("J/m^2", "wave energy density ½ ρ g Σ a_m²"),
    "wave_energy_flux": ("W/m", "wave energy flux ½ ρ g Σ a_m² c_g,m"),
    "attenuation_rate": ("1/m", "implied attenuation α = ε_d / (2F) of an exponential decay"),
    "contact_fraction": ("-", "fraction of pairs in contact at the end"),
    "gap_cv": ("-", "standard deviation over mean of the final gaps (a clustering measure)"),
    "peak_wavelength": ("m", "wavelength of the largest sea component"),
    "max_overlap": ("m", "largest overlap of any pair at a step's end (rafted pairs not counted)"),
    "rafting_events": ("-", "contacts that began rafting (one edge passed above the other; floes without barriers), "
                            "counted as contact events and collisions too"),
    "raft_time_fraction": ("-", "fraction of the pair-steps of the averaging window spent rafted"),
    "raft_stops": ("-", "pair-steps a rafted pair lay stacked (one floe wholly on the other) and was stopped from "
                        "closing further: a chain in a line cannot let a floe pass over another"),
    "overwashed_floes": ("-", "floes with water over an edge in at least one sample of the averaging window"),
    "overwash_fraction": ("-", "mean over the floes of the share of their overwash samples (16 a peak period) with "
                               "water over an edge above the freeboard (plus the barrier)"),
    "surge_added_mass": ("kg", "potential forcing: a floe's surge added mass A11 at the peak frequency (c_m = A11 / m); "
                               "NaN under the slope forcing"),
    "surge_damping": ("N s/m", "potential forcing: a floe's surge radiation damping B11 at the peak frequency; NaN under slope"),
    "components_beyond_table": ("-", "potential forcing: sea components past the hydrodynamic table's kD, given no excitation; "
                                     "pair forcing: sea components outside the pair table's kD range, given its nearest "
                                     "node's interaction (domain 'table_edge')"),
    "unresolved_contacts": ("-", "pair-steps left overlapping and approaching after the contact passes"),
    "events_dropped": ("-", "collisions past event_capacity (counted, not logged)"),
    **DOMAIN_COLUMNS,
    "status": ("-", "'ok', or words joined by '|': nonfinite, unresolved_contacts, event_overflow"),
}

CHAIN_FLOE_COLUMNS = {
    "chain": ("-", "chain label"),
    "index": ("-", "floe index along the chain, from the up-wave end"),
    "position": ("m", "final centre position"),
    "velocity": ("m/s", "final velocity"),
    "diameter": ("m", "floe diameter"),
    "mass": ("kg", "floe mass"),
    "collisions": ("-", "collisions of the pair (this floe, its down-wave neighbour)"),
    "impacts": ("-", "impacts of the pair (merged within merge_radius)"),
    "contact_events": ("-", "contacts the pair began"),
    "contact_time_fraction": ("-", "fraction of the time the floe spent pushed into a neighbour"),
    "contact_force_mean": ("N", "mean contact force of the pair over the averaging window"),
    "wave_power": ("W", "mean power the sea lost to this floe (F_slope V + F_drag V_w)"),
    "drag_loss": ("W", "mean power dissipated by this floe's drag in the water"),
    "mooring_loss": ("W", "mean power dissipated by this floe's mooring dashpot"),
    "dissipation": ("W", "mean power dissipated by the pair's contacts"),
    "energy_gain": ("W", "the floe's gain of mechanical energy, ½ m (1 + c_m) V² + ½ K δ², over the window, per second"),
    "drift_force": ("N", "pair forcing: the floe's own mean drift force in the last step, among its neighbours "
                         "(Eq. 15's M_d as an output); NaN under the other forcings"),
    "mean_gap": ("m", "pair forcing: the running-mean centre gap (distance less the radii) of the pair (this floe, "
                      "its down-wave neighbour) at the end, the gap its interaction was taken at; NaN otherwise"),
}

CHAIN_EVENT_COLUMNS = {
    "chain": ("-", "chain label"),
    "pair": ("-", "pair index: its up-wave (back) floe's index along the chain"),
    "t": ("s", "collision time (time of impact inside the step)"),
    "v_back": ("m/s", "velocity of the up-wave floe going into the collision"),
    "v_front": ("m/s", "velocity of the down-wave floe going into the collision"),
    "v_col": ("m/s", "collision velocity ½|v_back − v_front| (Eq. 13)"),
}

CELL_COLUMNS = {
    "cell": ("-", "cell index (row-major over the sweep's axes)"),
    "replicates": ("-", "replicate cases run in the cell"),
    "p_I": ("-", "fraction of the cell's replicates in regime I (no collision)"),
    "p_II": ("-", "fraction in regime II (more than 3 collisions)"),
    "p_III": ("-", "fraction in regime III (1–3 collisions)"),
    "p_failed": ("-", "fraction of replicates whose integration failed (nonfinite, max_steps, step_underflow)"),
    "n_collisions_mean": ("-", "mean collision count over the replicates"),
    "relative_surge_mean": ("m", "mean ΔSurge (Eq. 4) over the replicates"),
    "p_rafted": ("-", "fraction of the replicates that rafted (disks without edge barriers)"),
    "p_overwash": ("-", "fraction of the replicates overwashed during the steady window"),
    "steepness_max": ("-", "largest wave steepness ka of the cell's replicates"),
    "cases_breaking": ("-", "replicates beyond Miche's breaking limit (domain 'breaking')"),
    "cases_slope_short_wave": ("-", "replicates with λ < 3 D under the slope forcing (domain 'slope_short_wave')"),
    "cases_table_edge": ("-", "replicates outside the potential forcing's table (domain 'table_edge')"),
    "cases_pair_interaction_carried": ("-", "replicates under the pair forcing whose floes or water the pair table was "
                                            "not solved for (domain 'pair_interaction_carried')"),
    "cases_outside_domain": ("-", "replicates that violate any assumption of their model (a non-empty domain)"),
    "surge_predictor": ("-", "ΔSurge/s0 (Eq. 4) from the model's solitary-disk RAO; ≥ 1 predicts surge-driven collisions"),
}

CASE_COLUMNS = {
    "cell": ("-", "cell index of the case"),
    "replicate": ("-", "replicate index within the cell"),
    "posterior_row": ("-", "row of the calibration posterior the replicate's unmeasured inputs were drawn from (uncertain = \"posterior\")"),
}

RUN_COLUMNS = {
    "run": ("-", "run label from the run sheet"),
    "record_fraction": ("-", "frames in the tracker file over the frames its header announces"),
    "frames_bridged": ("-", "lost tracker samples filled in by linear interpolation in time (lost_frames = 'bridge')"),
    "initial_gap": ("m", "gap between the closest edges at the first frame, as the detection formed it"),
    "gap_convention": ("-", "how the tracker's positions gave the gap: centres (|x2 - x1| - D), body_local "
                            "(s0 + d (x2 - x1)) or first_frame; decided per run from the rest distance by default"),
    "rest_distance": ("m", "median distance between the two bodies' tracker positions over the record's first seconds"),
    "restitution_mean": ("-", "mean over the collisions of V_col after the contact over V_col before it"),
}

VALIDATION_COLUMNS = {
    "model_regime": ("-", "floewarp's regime"),
    "regime_ok": ("-", "model regime equals the paper's basic model"),
    "f_col_ok": ("-", "f_col inside the paper's range ±10 % (regime II tests)"),
    "v_col_ok": ("-", "V_col inside the paper's range ±25 % (regime II tests)"),
    "agreement": ("-", "model regime against the observed regime (Fig. 12)"),
    "observed_regime_ok": ("-", "model regime equals the observed regime (Table I)"),
    "calibrated_model_regime": ("-", "floewarp's regime with the calibrated inputs (calibrated_paper_cases(): the "
                                     "forcing whose calibration has the better held-out skill, calibrated_forcing)"),
    "calibrated_forcing": ("-", "the forcing of the calibrated_* columns: the one floewarp.calibrated chooses"),
    "calibrated_regime_ok": ("-", "calibrated model regime equals the paper's basic model"),
    "calibrated_observed_regime_ok": ("-", "calibrated model regime equals the observed regime"),
    "calibrated_f_col": ("Hz", "f_col with the calibrated inputs"),
    "calibrated_f_col_ok": ("-", "calibrated f_col inside the paper's range ±10 % (regime II tests)"),
    "calibrated_v_col_mean": ("m/s", "V_col with the calibrated inputs"),
    "calibrated_v_col_ok": ("-", "calibrated V_col inside the paper's range ±25 % (regime II tests)"),
}

ATTENUATION_SUMMARY_COLUMNS = {
    "iterations": ("-", "chain runs of the fixed-point solve"),
    "converged": ("-", "the flux profile settled within the tolerance"),
    "incident_flux": ("W/m", "wave energy flux entering the chain, Σ ½ ρ g a_m² c_g,m"),
    "transmitted_flux": ("W/m", "wave energy flux leaving the chain"),
    "transmission": ("-", "transmitted over incident flux"),
    "dissipation": ("W/m", "power the floes dissipate per metre of crest: collisions, drag and moorings"),
    "dissipation_collisions": ("W/m", "power dissipated by the contacts"),
    "dissipation_drag": ("W/m", "power dissipated by the drag in the water"),
    "dissipation_moorings": ("W/m", "power dissipated by the mooring dashpots"),
    "floe_energy_gain": ("W/m", "the floes' gain of mechanical energy over the window (a drift they pick up)"),
    "energy_closure": ("-", "(incident − transmitted flux) / (dissipation + floe energy gain) − 1: 0 when the energy closes"),
    "alpha_exponent": ("-", "exponent n of the fitted power law α = alpha_prefactor f^n over the components"),
    "alpha_prefactor": ("1/m", "prefactor of the power law, α at f = 1 Hz"),
    "alpha_peak": ("1/m", "attenuation coefficient of the most energetic component"),
    "alpha_peak_stderr": ("1/m", "standard error of alpha_peak from the runs' scatter (NaN for one replicate without averaging)"),
    "iteration": ("-", "iteration of the fixed-point solve"),
    "mismatch": ("-", "flux profile the run used against the one its powers give, over the flux taken out or left"),
    "change": ("-", "how far the solution moved in the iteration, over the flux taken out or left"),
    "averaged": ("-", "marched profiles averaged into the solution so far"),
}

ATTENUATION_ALPHA_COLUMNS = {
    "chain": ("-", "chain label"),
    "component": ("-", "sea component index"),
    "frequency": ("Hz", "component frequency"),
    "wavenumber": ("1/m", "component wavenumber"),
    "amplitude_in": ("m", "incident amplitude"),
    "amplitude_out": ("m", "amplitude leaving the chain"),
    "alpha": ("1/m", "attenuation coefficient: least-squares fit of ln a(x) = ln a0 − α x over the chain"),
    "alpha_stderr": ("1/m", "standard error of alpha from the runs' scatter (averaged runs or replicate chains; NaN for one replicate without averaging)"),
    "power": ("W/m", "energy flux the component lost in the chain"),
}

ATTENUATION_PROFILE_COLUMNS = {
    "chain": ("-", "chain label"),
    "component": ("-", "sea component index"),
    "frequency": ("Hz", "component frequency"),
    "x": ("m", "distance into the chain from its up-wave edge"),
    "amplitude": ("m", "component amplitude at x"),
}

#: Index columns of the tables: how their rows are labelled.
INDEX_COLUMNS = {
    "label": ("-", "case label (the cases table's index)"),
    "case": ("-", "case label, or in a sweep the case number cell × replicates + replicate"),
    "chain": ("-", "chain label"),
}

_STATISTIC_SUFFIX = re.compile(r"^(?P<base>.+)_(?P<stat>mean|std|max|q\d\d)$")
_STATISTIC_NAMES = {"mean": "mean", "std": "standard deviation", "max": "largest value"}


def describe(column: str, *schemas: dict) -> tuple[str, str]:
    """(unit, description) of ``column``: from the first of ``schemas`` (dicts of column ->
    (unit, description) or objects with ``unit``/``meaning``) that has it, then from the naming
    conventions (``paper_...``, ``sim_...``, ``fit_...``, ``..._mean``/``_std``/``_qNN``)."""
    for schema in schemas:
        if column in schema:
            entry = schema[column]
            if isinstance(entry, tuple):
                return entry[0], entry[1]
            return entry.unit, entry.meaning
    if column in INDEX_COLUMNS:
        return INDEX_COLUMNS[column]
    for prefix, what in (("paper_", "reported by the paper (Yiew et al. 2017)"), ("sim_", "of the simulated run"),
                         ("fit_", "of the envelope fit to the probe record"),
                         ("slope_", "under the slope forcing (Eq. 5) and its calibration"),
                         ("potential_", "under the potential forcing and its calibration")):
        if column.startswith(prefix):
            unit, meaning = describe(column[len(prefix):], *schemas)
            return unit, f"{meaning}, {what}" if meaning else what
    match = _STATISTIC_SUFFIX.match(column)
    if match:
        unit, meaning = describe(match["base"], *schemas)
        if meaning:
            stat = match["stat"]
            name = _STATISTIC_NAMES[stat] if stat in _STATISTIC_NAMES else f"{int(stat[1:])} % quantile"
            return unit, f"{name} over the replicates of: {meaning}"
    return "", ""
