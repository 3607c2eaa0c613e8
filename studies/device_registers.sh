#!/bin/bash
# One device call: the two-disk kernel under register caps and block sizes (timings and bit-for-bit
# agreement, studies/register_budget.py), the quick field study on the GPU (coupled attenuation),
# then Nsight Compute's registers and occupancy for each variant, all under $OUT.
#   source .gpu2/install.sh && bash studies/device_registers.sh
set -u
OUT=${OUT:-floewarp-output/device}
mkdir -p "$OUT"
log() { echo "== $(date +%T) $*"; }
NCU=$(command -v ncu || ls /usr/local/cuda*/bin/ncu 2>/dev/null | head -1)
log "register budgets of the two-disk kernel, 2^18 paper cases of 60 s"
timeout 270 python3 studies/register_budget.py --device cuda --out "$OUT/register_budget.json"
log "quick field study on cuda"
timeout 120 python3 studies/field_scale.py --quick --device cuda --out "$OUT/field_scale_cuda" 2>&1 | grep -v "^  Tp" | tail -14
if [ -n "$NCU" ]; then
  log "ncu: registers and occupancy of each variant (32768 cases, one timed launch each)"
  timeout 120 "$NCU" --clock-control none --section LaunchStats --section Occupancy -k regex:integrate_two_disk \
    python3 studies/register_budget.py --device cuda --cases 32768 --repeats 1 --out "$OUT/ncu_variants.json" > "$OUT/ncu_variants.txt" 2>&1
  grep -E "Registers Per Thread|Theoretical Occupancy|Achieved Occupancy|Block Size" "$OUT/ncu_variants.txt" | head -80
fi
log done
