# What every GPU-machine script of studies/ starts with (sourced, not run): strict variables, the
# results folder $OUT (the device tool's, else floewarp-output/device), a timestamped log line, and
# Nsight Compute's path in $NCU (empty where the machine has none).
set -u
OUT=${OUT:-floewarp-output/device}
mkdir -p "$OUT"
log() { echo "== $(date +%T) $*"; }
NCU=$(command -v ncu || ls /usr/local/cuda*/bin/ncu /opt/nvidia/nsight-compute/*/ncu 2>/dev/null | head -1)
