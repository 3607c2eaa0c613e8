#!/bin/bash
# Source trees side by side on one GPU: the lean kernel alone (studies/build_timing.py --only picked) under
# the working tree's floewarp and under each earlier tree, alternating, two rounds.
# Here, first (each REV's floewarp/ and kernels/ Python files, into an ignored folder):
#   bash studies/device_tree_ab.sh --pack b4fbf08 d7156c5
# then on the GPU machine, carrying [".gpu2", "floewarp-output/tree_ab"]:
#   bash studies/device_tree_ab.sh
# Each earlier tree is the installed working tree with its Python files replaced (the data files
# stay the working tree's), so it runs that tree's kernels and host code.
# With --end-to-end (on the GPU machine) each tree times whole simulate calls instead, 10^6 cases
# (studies/end_to_end.py: wall time and every stage), then the working tree in float32.
set -u
TREES=floewarp-output/tree_ab
TIMING="--forcing slope --device cuda --cases 262144 --rounds 3 --only picked"
END_TO_END=0
[ "${1:-}" = "--end-to-end" ] && END_TO_END=1
time_tree() {  # label, PYTHONPATH
  if [ "$END_TO_END" = 1 ]; then
    PYTHONPATH=$2 timeout 200 python3 studies/end_to_end.py --device cuda --cases 1000000 --repeats 2 --label "$1" \
      2>&1 | grep -E "^(end-to-end|best)" | tee -a "$OUT/end_to_end_$1.txt"
  else
    PYTHONPATH=$2 timeout 240 python3 studies/build_timing.py $TIMING 2>&1 | grep -E "^picked" | tee -a "$OUT/tree_ab_$1.txt"
  fi
}
if [ "${1:-}" = "--pack" ]; then
  shift; rm -rf "$TREES" && mkdir -p "$TREES"
  for rev in "$@"; do
    tmp=$(mktemp -d); git archive "$rev" floewarp kernels | tar x -C "$tmp"
    (cd "$tmp" && find . -name "*.py" | tar czf - -T -) > "$TREES/$rev.tgz"; rm -rf "$tmp"
  done
  ls -la "$TREES"; exit 0
fi
source "$(dirname "$0")/device_common.sh"
source .gpu2/install.sh > "$OUT/install.txt" 2>&1
HEAD_PATH=$PYTHONPATH
for archive in "$TREES"/*.tgz; do
  rev=$(basename "$archive" .tgz); site=/tmp/site-$rev; rm -rf "$site" /tmp/tree-$rev
  cp -r /tmp/project-site "$site" && mkdir -p /tmp/tree-$rev && tar xzf "$archive" -C /tmp/tree-$rev
  cp -r /tmp/tree-$rev/floewarp/. "$site/floewarp/" && cp -r /tmp/tree-$rev/kernels/. "$site/floewarp/kernels/"
done
for round in 1 2; do
  for archive in "$TREES"/*.tgz; do
    rev=$(basename "$archive" .tgz); log "round $round: $rev"
    time_tree "$rev" "${HEAD_PATH/\/tmp\/project-site//tmp/site-$rev}"
  done
  log "round $round: working tree"
  time_tree head "$HEAD_PATH"
done
if [ "$END_TO_END" = 1 ]; then
  log "working tree, float32"
  timeout 200 python3 studies/end_to_end.py --device cuda --cases 1000000 --repeats 2 --precision float32 --label head \
    2>&1 | grep -E "^(end-to-end|best)" | tee -a "$OUT/end_to_end_head_float32.txt"
fi
