"""``floewarp validate``: the paper's 22 conditions, Figs. 10-13 and the envelope sensitivity."""

from __future__ import annotations

from ..options import FORCINGS
from ..validation import run_validation
from .reporting import prepare_out, running_on


def run(args) -> int:
    out = prepare_out(args.out)
    running_on(args.device)
    result = run_validation(out, device=args.device, quick=args.quick)
    table = result["conditions"]
    print(table[["frequency", "a_over_s0", "paper_a_over_s0", "paper_regime", "paper_model_regime", "model_regime",
                 "f_col", "v_col_mean", "regime_ok", "f_col_ok", "v_col_ok"]].to_string(float_format="%.4g"))
    print("a_over_s0: the measured amplitude a_m over s0; paper_a_over_s0: the paper's nominal (target) value")
    print(f"regimes as the paper's basic model: {int(table['regime_ok'].sum())}/{len(table)} with the tuned inputs "
          f"(paper_cases()), {int(table['calibrated_regime_ok'].sum())}/{len(table)} with the calibrated ones "
          f"(calibrated_paper_cases(): calibrated_* columns)")
    print(f"observed regimes (Table I): {int(table['observed_regime_ok'].sum())}/{len(table)} tuned, "
          f"{int(table['calibrated_observed_regime_ok'].sum())}/{len(table)} calibrated "
          f"(forcing {table['calibrated_forcing'].iloc[0]!r}, the best held-out skill)")
    for forcing in FORCINGS:
        if f"{forcing}_calibrated_observed_regime_ok" in table:
            f_checks = table[f"{forcing}_calibrated_f_col_ok"].dropna()
            v_checks = table[f"{forcing}_calibrated_v_col_ok"].dropna()
            print(f"  calibrated under {forcing:9s}: observed regimes {int(table[f'{forcing}_calibrated_observed_regime_ok'].sum())}"
                  f"/{len(table)}, f_col in range {int(f_checks.sum())}/{len(f_checks)}, "
                  f"V_col in range {int(v_checks.sum())}/{len(v_checks)}")
    print(result["fig10"].to_string(float_format="%.4g"))
    print(result["extended"][["regime", "paper_extended_regime", "separation_mean", "paper_separation",
                              "midpoint_drift", "paper_midpoint"]].to_string(float_format="%.4g"))
    print("wrote:")
    for path in result["files"]:
        print(f"  {path}")
    return 0
