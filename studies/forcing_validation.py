"""The two forcings side by side against what the seed paper measured and reports.

1. The free disk's surge RAO (Sec. II B, III A, Fig. 3a): the paper measures ≈ 0.62 at λ/D = 1.72,
   ≈ 0.87 at 2.7 and ≈ 1 from 6.7 on; slope sliding (Eq. 5) gives 1/(1 + c_m) at every λ/D.
   A disk 5 m from the other (no contact), without drag (c_d = 0, as the paper's check), over
   λ/D = 1.5-15, under "slope" and "potential".
2. Drift (Fig. 3b): a solitary disk with K = C = M_s = 0 and M_d = "auto" (the table's mean drift
   force), under both forcings, at the paper's amplitudes and frequencies: v_drift / c_p against
   ka, and the trends the paper states (it grows with ka, about as (ka)², and at a given ka it is
   smaller for larger amplitudes).
3. The 22 conditions of Table I with the paper's hand-tuned inputs under both forcings: regimes
   against the observed ones and against the paper's model, f_col and V_col in the stated ranges.
4. The calibration under each forcing (studies/calibration.py [--forcing potential]): held-out
   skill, leave one frequency group out, as shipped (floewarp/data/calibration_skill.json).

    python studies/forcing_validation.py                       # about 5 s on 2 cores
    python studies/forcing_validation.py --quick               # fewer wavelengths, 20 s records
    python studies/forcing_validation.py --figures docs/figures   # also write the figures there

Tables (CSV) and figures go to --out (default floewarp-output/forcing_validation).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import floewarp
from floewarp import calibration
from floewarp.figures import plain_log_labels, save_figure
from floewarp.validation import compare_with_paper

FORCINGS = ("slope", "potential")
#: Fig. 3(a)'s measured surge RAO of a solitary disk (Sec. II B): λ/D → RAO.
MEASURED_RAO = {1.72: 0.62, 2.7: 0.87, 6.7: 1.0}
COLOURS = {"slope": "tab:orange", "potential": "tab:blue"}


def surge_raos(quick: bool) -> pd.DataFrame:
    """Both forcings' free-disk surge RAO over λ/D (c_d = 0, no contact), with the linear one."""
    ratios = np.geomspace(1.5, 15, 8 if quick else 28)
    ratios = np.unique(np.r_[ratios, list(MEASURED_RAO)])
    cases = pd.DataFrame({"wavelength_over_D": np.tile(ratios, 2), "forcing": np.repeat(FORCINGS, len(ratios)),
                          "c_d": 0.0, "s0": 5.0, "amplitude": 0.01, "duration": 30.0 if quick else 60.0})
    cases = floewarp.cases.dimensional_wave(cases)
    summary = floewarp.simulate(cases).summary
    return summary[["forcing", "wavelength_over_D", "frequency", "surge_rao_1", "surge_rao_linear", "surge_added_mass"]]


def drift_velocities(quick: bool) -> pd.DataFrame:
    """Free drift of a solitary disk (K = C = M_s = 0, M_d = "auto"), both forcings: the slope of
    disk 1's track over the record's second half, over the phase speed c_p = ω/k."""
    frequencies = np.array([0.75, 1.0, 1.2, 1.4] if quick else [0.5, 0.75, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5])
    amplitudes = np.array([0.01, 0.02, 0.04]) * floewarp.paper.MEASURED_TO_TARGET
    grid = pd.MultiIndex.from_product([FORCINGS, amplitudes, frequencies], names=["forcing", "amplitude", "frequency"])
    cases = grid.to_frame(index=False).assign(K=0.0, C=0.0, M_s=0.0, M_d="auto", s0=5.0,
                                              duration=30.0 if quick else 60.0)
    result = floewarp.simulate(cases, trajectories=True, sample_rate=20.0)
    summary = result.summary
    rows = []
    for label, track in result.trajectories.groupby("case"):
        late = track[track["t"] >= 0.5 * track["t"].max()]
        velocity = np.polyfit(late["t"], late["X1"], 1)[0]
        row = summary.loc[label]
        phase_speed = 2 * np.pi * row["frequency"] / row["wavenumber"]
        rows.append({"forcing": row["forcing"], "amplitude": row["amplitude"], "frequency": row["frequency"],
                     "wavelength_over_D": row["wavelength_over_D"], "steepness": row["steepness"],
                     "M_d": row["M_d"], "drift_velocity": velocity, "v_drift_over_c_p": velocity / phase_speed})
    return pd.DataFrame(rows)


def drift_trends(drift: pd.DataFrame) -> pd.DataFrame:
    """Per forcing: the log-log slope of v_drift/c_p against ka (Fig. 3b's trend lines are (ka)²),
    and the fraction of frequency pairs where the larger amplitude drifts slower at similar ka."""
    rows = []
    for forcing, group in drift.groupby("forcing"):
        positive = group[group["v_drift_over_c_p"] > 0]
        exponent = np.polyfit(np.log(positive["steepness"]), np.log(positive["v_drift_over_c_p"]), 1)[0] \
            if len(positive) > 2 else np.nan
        rows.append({"forcing": forcing, "cases": len(group), "drifting_down_wave": int((group["drift_velocity"] > 0).sum()),
                     "ka_exponent": exponent, "v_over_c_p_max": group["v_drift_over_c_p"].max(),
                     "M_d_max": group["M_d"].max()})
    return pd.DataFrame(rows).set_index("forcing")


def table_one() -> pd.DataFrame:
    """The 22 conditions with the paper's hand-tuned inputs under both forcings, beside the paper."""
    cases = floewarp.paper_cases()
    tables = []
    for forcing in FORCINGS:
        summary = floewarp.simulate(cases.assign(forcing=forcing)).summary
        table = compare_with_paper(summary)
        table["forcing"] = forcing
        tables.append(table)
    return pd.concat(tables)


def table_one_scores(table: pd.DataFrame) -> pd.DataFrame:
    rows = []
    for forcing, group in table.groupby("forcing", sort=False):
        rows.append({"forcing": forcing,
                     "observed_regime_ok": int((group["model_regime"] == group["paper_regime"]).sum()),
                     "paper_model_regime_ok": int(group["regime_ok"].sum()),
                     "f_col_ok": f"{int(group['f_col_ok'].sum())}/{int(group['f_col_ok'].notna().sum())}",
                     "v_col_ok": f"{int(group['v_col_ok'].sum())}/{int(group['v_col_ok'].notna().sum())}"})
    first = table[table["forcing"] == FORCINGS[0]]
    rows.append({"forcing": "paper's model", "observed_regime_ok": int((first["paper_model_regime"] == first["paper_regime"]).sum()),
                 "paper_model_regime_ok": len(first), "f_col_ok": "", "v_col_ok": ""})
    return pd.DataFrame(rows).set_index("forcing")


def figures(raos: pd.DataFrame, drift: pd.DataFrame, folders) -> list[Path]:
    fig = Figure(figsize=(10, 4))
    FigureCanvasAgg(fig)
    left, right = fig.subplots(1, 2)
    for forcing in FORCINGS:
        own = raos[raos["forcing"] == forcing]
        left.plot(own["wavelength_over_D"], own["surge_rao_1"], "o-", ms=3, color=COLOURS[forcing],
                  label=f"floewarp, {forcing}")
    potential = raos[raos["forcing"] == "potential"]
    left.plot(potential["wavelength_over_D"], potential["surge_rao_linear"], ":", color="k", lw=1,
              label="potential flow, linear 3-DOF")
    left.plot(list(MEASURED_RAO), list(MEASURED_RAO.values()), "D", color="0.3", ms=7, label="measured (Fig. 3a)")
    left.axvline(3.0, color="0.6", lw=0.8, ls="--")
    left.text(3.05, 0.45, "λ = 3D", color="0.4", fontsize=8)
    left.set_xscale("log")
    plain_log_labels(left.xaxis)
    left.set_xlabel("λ / D")
    left.set_ylabel("surge RAO  a_surge tanh(kh) / a")
    left.set_ylim(0.4, 1.15)
    left.legend(fontsize=8, loc="lower right")
    left.set_title("free disk, c_d = 0")
    markers = {0: "v", 1: "^", 2: "s"}
    for forcing in FORCINGS:
        own = drift[drift["forcing"] == forcing]
        for k, (amplitude, group) in enumerate(own.groupby("amplitude")):
            right.plot(group["steepness"], group["v_drift_over_c_p"], markers[k], color=COLOURS[forcing],
                       mfc="none" if forcing == "slope" else COLOURS[forcing], ms=5,
                       label=f"{forcing}, a = {amplitude * 1000:.0f} mm")
    ka = np.linspace(0.02, 0.4, 50)
    right.plot(ka, ka**2, "--", color="0.4", lw=1, label="Stokes drift (ka)²")
    right.set_xlabel("ka")
    right.set_ylabel("v_drift / c_p")
    right.set_yscale("log")
    right.legend(fontsize=7, ncol=2)
    right.set_title("solitary disk, K = C = 0, M_d = auto (down-wave drift only)")
    fig.tight_layout()
    paths = []
    for folder in folders:
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / "surge_rao_forcing.png"
        save_figure(fig, path, dpi=130, study=__file__)
        paths.append(path)
    return paths


def calibration_skill() -> pd.DataFrame:
    skills = calibration.shipped_skill()
    rows = {forcing: {key: value for key, value in skill.items() if key.startswith("held_out")}
            for forcing, skill in skills.items()}
    table = pd.DataFrame(rows).T
    table.attrs["preferred"] = calibration.preferred_forcing(skills)
    return table


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", default="floewarp-output/forcing_validation")
    parser.add_argument("--figures", type=Path, help="also write the figure into this folder (e.g. docs/figures)")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/forcing_validation.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    pd.set_option("display.width", 160)

    raos = surge_raos(args.quick)
    raos.to_csv(out / "surge_rao.csv")
    print("\n1. free-disk surge RAO (c_d = 0), measured (Fig. 3a) against both forcings:")
    at = raos[raos["wavelength_over_D"].round(2).isin(list(MEASURED_RAO))]
    shown = at.pivot_table(index="wavelength_over_D", columns="forcing", values="surge_rao_1")
    shown["measured"] = [MEASURED_RAO[round(r, 2)] for r in shown.index]
    print(shown.to_string(float_format="{:.3f}".format))

    drift = drift_velocities(args.quick)
    drift.to_csv(out / "drift.csv", index=False)
    print("\n2. free drift with M_d from the table (Fig. 3b's trends: grows with ka, about as (ka)²):")
    print(drift_trends(drift).to_string(float_format="{:.3g}".format))

    table = table_one()
    table.to_csv(out / "table_one.csv")
    print("\n3. Table I's 22 conditions with the paper's tuned inputs:")
    print(table_one_scores(table).to_string())
    columns = ["forcing", "paper_regime", "paper_model_regime", "model_regime", "f_col", "v_col_mean"]
    print(table[columns].rename_axis("condition").reset_index().pivot(index="condition", columns="forcing",
                                              values=["model_regime", "f_col", "v_col_mean"]).to_string(float_format="{:.3f}".format))

    skill = calibration_skill()
    if len(skill):
        print(f"\n4. calibration, held-out skill (leave one frequency group out); floewarp.calibrated uses "
              f"{skill.attrs['preferred']!r}:")
        print(skill.to_string(float_format="{:.3f}".format))
    folders = [out] + ([args.figures] if args.figures else [])
    for path in figures(raos, drift, folders):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
