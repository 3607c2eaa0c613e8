#!/bin/bash
# Issue 29's one device call, in the order of what matters most (each step under its own time
# limit, so that a slow step does not lose the others' results; all under $OUT, at most 500 s, inside one 10-minute call):
# the 10^5- and 10^6-case benchmark (kernel and end-to-end cases/s, the potential and pair forcings'
# cost against slope), Nsight Compute's registers, occupancy and local-memory traffic of the whole
# and the lean two-disk kernels, the chains, then the kernel under register caps and block sizes
# (timings and bit-for-bit agreement, studies/register_budget.py: each capped build about 70 s).
#   source .gpu2/install.sh && bash studies/device_registers.sh
# The registers and stack frame per thread of each build also come from the cubins without a GPU:
#   python studies/cubin_registers.py
source "$(dirname "$0")/device_common.sh"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/gpu.txt"
log "benchmark: 10^5 and 10^6 paper cases on the GPU (the first launch builds the module)"
timeout 180 python3 studies/benchmark.py --device cuda --sizes 100000 1000000 --scipy-cases 4 --repeats 3 \
  --forcing-size 100000 --out "$OUT/benchmark_cuda.json" > "$OUT/benchmark_cuda.txt" 2>&1
tail -22 "$OUT/benchmark_cuda.txt"
if [ -n "$NCU" ]; then
  log "ncu: registers, occupancy and local memory of the whole and the lean kernel (32768 paper cases, one launch each)"
  if ! timeout 120 "$NCU" --clock-control none --section LaunchStats --section Occupancy --section MemoryWorkloadAnalysis \
    --section MemoryWorkloadAnalysis_Tables -k regex:integrate_two_disk \
    python3 studies/register_budget.py --device cuda --cases 32768 --repeats 1 --only lean \
    --out "$OUT/ncu_variants.json" > "$OUT/ncu_variants.txt" 2>&1; then
    # An ncu without one of those sections: registers and occupancy alone.
    tail -3 "$OUT/ncu_variants.txt"
    timeout 100 "$NCU" --clock-control none --section LaunchStats --section Occupancy -k regex:integrate_two_disk \
      python3 studies/register_budget.py --device cuda --cases 32768 --repeats 1 --only lean \
      --out "$OUT/ncu_variants.json" > "$OUT/ncu_variants.txt" 2>&1
  fi
  grep -E "integrate_two_disk|Registers Per Thread|Theoretical Occupancy|Achieved Occupancy|Block Size|Local|spill|Spill" \
    "$OUT/ncu_variants.txt" | head -60
else
  echo "ncu: not found on this machine"
fi
log "chains on the GPU"
timeout 70 python3 studies/chain_benchmark.py --device cuda --quick --out "$OUT/chain_benchmark_cuda.json" \
  > "$OUT/chain_benchmark_cuda.txt" 2>&1
tail -12 "$OUT/chain_benchmark_cuda.txt"
log "register budgets and block sizes of the two-disk kernel, 2^18 paper cases of 60 s"
timeout 130 python3 studies/register_budget.py --device cuda --only "block 128" lean "max 128 registers" \
  "lean, max 128 registers" --out "$OUT/register_budget.json" > "$OUT/register_budget.txt" 2>&1
tail -6 "$OUT/register_budget.txt"
log done
