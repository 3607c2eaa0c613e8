#!/bin/bash
# Issue 29's one device call: the two-disk kernel's registers and local memory per thread from its
# cubin (both builds: whole and lean), the kernel under register caps and block sizes (timings and
# bit-for-bit agreement, studies/register_budget.py), the 10^5- and 10^6-case benchmark, the chains,
# then Nsight Compute's registers and occupancy of each variant, all under $OUT.
#   source .gpu2/install.sh && bash studies/device_registers.sh
set -u
OUT=${OUT:-floewarp-output/device}
mkdir -p "$OUT"
log() { echo "== $(date +%T) $*"; }
NCU=$(command -v ncu || ls /usr/local/cuda*/bin/ncu 2>/dev/null | head -1)
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader
log "registers and stack frame per thread, from the cubins (sm_90)"
timeout 150 python3 studies/cubin_registers.py --out "$OUT/cubin_registers.json"
log "register budgets of the two-disk kernel, 2^18 paper cases of 60 s"
timeout 150 python3 studies/register_budget.py --device cuda --out "$OUT/register_budget.json"
log "benchmark: 10^5 and 10^6 paper cases on the GPU"
timeout 120 python3 studies/benchmark.py --device cuda --sizes 100000 1000000 --scipy-cases 4 --repeats 3 \
  --out "$OUT/benchmark_cuda.json" 2>&1 | tail -20
log "chains on the GPU"
timeout 90 python3 studies/chain_benchmark.py --device cuda --quick --out "$OUT/chain_benchmark_cuda.json" 2>&1 | tail -12
if [ -n "$NCU" ]; then
  log "ncu: registers and occupancy of each variant (32768 cases, one timed launch each)"
  timeout 90 "$NCU" --clock-control none --section LaunchStats --section Occupancy -k regex:integrate_two_disk \
    python3 studies/register_budget.py --device cuda --cases 32768 --repeats 1 --out "$OUT/ncu_variants.json" > "$OUT/ncu_variants.txt" 2>&1
  grep -E "Registers Per Thread|Theoretical Occupancy|Achieved Occupancy|Block Size" "$OUT/ncu_variants.txt" | head -80
fi
log done
