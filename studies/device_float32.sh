#!/bin/bash
# Issue 29 §3 on a GPU, one device call (about 8 minutes, each step under its own time limit, all
# under $OUT): float32 against float64 on 10^5 random lab cases and the speed of each build on 10^6
# tiled paper cases (studies/float32_agreement.py), then Nsight Compute's registers, occupancy and
# local memory of the lean kernel in each precision (one launch of 32 768 paper cases each).
#   source .gpu2/install.sh && bash studies/device_float32.sh
# Without a GPU, the registers and stack frames of both builds come from the cubins:
#   python studies/cubin_registers.py --module two_disk float32.two_disk
source "$(dirname "$0")/device_common.sh"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader | tee "$OUT/gpu.txt"
log "float32 against float64: 10^5 random lab cases, and 10^6 tiled paper cases timed (the first launches build both modules)"
timeout 330 python3 studies/float32_agreement.py --device cuda --cases 100000 --benchmark 1000000 \
  --out "$OUT/float32_agreement.json" > "$OUT/float32_agreement.txt" 2>&1
tail -24 "$OUT/float32_agreement.txt"
if [ -n "$NCU" ]; then
  log "ncu: the lean kernel in float64, then in float32 (32768 paper cases, one launch each)"
  timeout 200 "$NCU" --clock-control none --section LaunchStats --section Occupancy --section MemoryWorkloadAnalysis_Tables \
    -k regex:integrate_two_disk_lean python3 -c "
import sys; sys.path.insert(0, 'studies')
import floewarp
from benchmark_cases import tiled_paper_cases
cases = tiled_paper_cases(32768)
for options in (floewarp.SimulateOptions(), floewarp.SimulateOptions.float32()):
    floewarp.simulate(cases, 'cuda', options, progress=False)
" > "$OUT/ncu_float32.txt" 2>&1
  grep -E "integrate_two_disk|Registers Per Thread|Theoretical Occupancy|Achieved Occupancy|Local|spill|Spill|Duration" \
    "$OUT/ncu_float32.txt" | head -60
else
  echo "ncu: not found on this machine"
fi
log done
