#!/bin/bash
# The follow-up GPU measurements after the tracker became one shift register (one device call):
# the two-disk benchmark with the tracker on and off, Nsight Compute's registers, occupancy and
# spills for the new kernel, the 16-core CPU beside the numba alternative, and the chain agreement
# tables (CPU against CUDA), all under $OUT.
#   source .gpu2/install.sh && bash studies/device_followup.sh
source "$(dirname "$0")/device_common.sh"
log "two-disk benchmark, cuda, tracker on"
timeout 150 python3 studies/benchmark.py --device cuda --sizes 100000 1000000 --scipy-cases 8 --repeats 2 --out "$OUT/benchmark_cuda.json" 2>&1 | grep -v "%|"
log "two-disk benchmark, cuda, tracker off"
timeout 120 python3 studies/benchmark.py --device cuda --sizes 1000000 --scipy-cases 4 --repeats 2 --tracking-rate 0 --out "$OUT/benchmark_cuda_untracked.json" 2>&1 | grep -v "%|"
if [ -n "$NCU" ]; then
  log "ncu two-disk kernel, 131072 paper cases (launch statistics, occupancy, memory)"
  timeout 150 "$NCU" --clock-control none --section LaunchStats --section Occupancy --section MemoryWorkloadAnalysis --section SpeedOfLight \
    -k regex:integrate_two_disk --launch-skip 1 --launch-count 1 -o "$OUT/two_disk_v2" \
    python3 studies/benchmark.py --device cuda --sizes 131072 --scipy-cases 1 --repeats 1 --out "$OUT/ncu_run.json" > "$OUT/ncu.log" 2>&1
  "$NCU" --import "$OUT/two_disk_v2.ncu-rep" --page details > "$OUT/ncu_two_disk_v2.txt" 2>&1
  rm -f "$OUT/two_disk_v2.ncu-rep" "$OUT/ncu_run.json"
  grep -E "Registers Per|Achieved Occupancy|Theoretical Occupancy|Duration|Local Memory|Compute \(SM\)|DRAM Throughput" "$OUT/ncu_two_disk_v2.txt" | head -20
fi
log "two-disk benchmark, host cpu (16 cores) with the numba alternative"
timeout 90 python3 studies/benchmark.py --device cpu --sizes 10000 --scipy-cases 8 --repeats 1 --out "$OUT/benchmark_cpu16.json" 2>&1 | grep -v "%|"
log "chain agreement: cuda tables, compared here with cpu tables"
timeout 60 python3 studies/chain_agreement.py --device cuda --out /tmp/agree_cuda > /dev/null 2>&1
timeout 120 python3 studies/chain_agreement.py --device cpu --compare /tmp/agree_cuda 2>&1 | tail -60 > "$OUT/chain_agreement.txt"
python3 -c "
import json, sys
text = open('$OUT/chain_agreement.txt').read()
report = json.loads(text[text.index('{'):])
for label, r in report.items():
    print(label, r)
"
log done
