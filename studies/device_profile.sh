#!/bin/bash
# GPU measurements that belong together, for one device call (results under $OUT):
# the two-disk and chain benchmarks on the GPU and on the host's CPU cores, per-kernel chain
# times, and Nsight Compute reports of the hot kernels.
#   source .gpu2/install.sh && bash studies/device_profile.sh [two_disk|chains|all]
# Each step has its own time limit so that one slow step does not lose the others' results.
source "$(dirname "$0")/device_common.sh"
what=${1:-all}
nvidia-smi --query-gpu=name,clocks.max.sm,clocks.max.mem,memory.total,driver_version --format=csv > "$OUT/gpu.csv" 2>&1
cat "$OUT/gpu.csv"
echo "ncu: ${NCU:-not found}"
if [ "$what" = two_disk ] || [ "$what" = all ]; then
  log "two-disk benchmark, cuda"
  timeout 200 python3 studies/benchmark.py --device cuda --scipy-cases 22 --out "$OUT/benchmark_cuda.json" 2>&1 | tee "$OUT/benchmark_cuda.txt"
  if [ -n "$NCU" ]; then
    log "ncu two-disk kernel, 131072 paper cases"
    timeout 120 "$NCU" --clock-control none --set full -k regex:integrate_two_disk --launch-skip 1 --launch-count 1 \
      -o "$OUT/two_disk" python3 studies/benchmark.py --device cuda --sizes 131072 --scipy-cases 1 --repeats 1 \
      --out "$OUT/ncu_run.json" > "$OUT/ncu_two_disk.log" 2>&1
    tail -5 "$OUT/ncu_two_disk.log"
    "$NCU" --import "$OUT/two_disk.ncu-rep" --page details > "$OUT/ncu_two_disk_details.txt" 2>&1
    grep -E "Registers Per|Achieved Occupancy|Theoretical Occupancy|Duration|Block Limit|DRAM Throughput|Compute \(SM\)|FP64|Executed Ipc|Warp Cycles Per Issued|Branch Efficiency|Avg. Divergent|Issue Slots Busy" "$OUT/ncu_two_disk_details.txt" | head -40
  fi
  log "two-disk benchmark, host cpu"
  timeout 80 python3 studies/benchmark.py --device cpu --sizes 10000 --scipy-cases 22 --repeats 1 --out "$OUT/benchmark_cpu16.json" 2>&1 | tee "$OUT/benchmark_cpu16.txt"
fi
if [ "$what" = chains ] || [ "$what" = all ]; then
  log "chain benchmark, cuda"
  timeout 240 python3 studies/chain_benchmark.py --device cuda --out "$OUT/chain_cuda.json" 2>&1 | tee "$OUT/chain_cuda.txt"
  log "chain per-kernel profile"
  timeout 80 python3 studies/chain_benchmark.py --device cuda --profile --out "$OUT/chain_profile.json" 2>&1 | tee "$OUT/chain_profile.txt"
  if [ -n "$NCU" ]; then
    log "ncu chain kernels"
    timeout 120 "$NCU" --clock-control none --set full -k regex:"advance_regular|detect_contacts|resolve_pairs|find_clusters|solve_clusters" --launch-skip 20 --launch-count 5 \
      -o "$OUT/chain" python3 studies/chain_benchmark.py --device cuda --profile --quick --out "$OUT/ncu_chain.json" > "$OUT/ncu_chain.log" 2>&1
    tail -3 "$OUT/ncu_chain.log"
    "$NCU" --import "$OUT/chain.ncu-rep" --page details > "$OUT/ncu_chain_details.txt" 2>&1
    grep -E "advance|detect|resolve|Registers Per|Achieved Occupancy|Duration|DRAM Throughput|Memory Throughput|Compute \(SM\)" "$OUT/ncu_chain_details.txt" | head -40
  fi
  log "chain agreement tables, cuda"
  timeout 60 python3 studies/chain_agreement.py --device cuda --out "$OUT/chain_agreement" 2>&1 | tail -3
  log "chain benchmark, host cpu (quick)"
  timeout 60 python3 studies/chain_benchmark.py --device cpu --quick --out "$OUT/chain_cpu16.json" 2>&1 | tee "$OUT/chain_cpu16.txt"
fi
log done
