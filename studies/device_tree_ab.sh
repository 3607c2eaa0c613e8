#!/bin/bash
# Source trees side by side on one GPU: the lean kernel alone (studies/build_timing.py --only picked) under
# the working tree's floewarp and under each earlier tree, alternating, two rounds.
# Here, first (each REV's floewarp/ and kernels/ Python files, into an ignored folder):
#   bash studies/device_tree_ab.sh --pack b4fbf08 d7156c5
# then on the GPU machine, carrying [".gpu2", "floewarp-output/tree_ab"]:
#   bash studies/device_tree_ab.sh
# Each earlier tree is the installed working tree with its Python files replaced (the data files
# stay the working tree's), so it runs that tree's kernels and host code.
set -u
TREES=floewarp-output/tree_ab
TIMING="--forcing slope --device cuda --cases 262144 --rounds 3 --only picked"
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
    PYTHONPATH=${HEAD_PATH/\/tmp\/project-site//tmp/site-$rev} timeout 240 python3 studies/build_timing.py $TIMING \
      2>&1 | grep -E "^picked" | tee -a "$OUT/tree_ab_$rev.txt"
  done
  log "round $round: working tree"
  PYTHONPATH=$HEAD_PATH timeout 240 python3 studies/build_timing.py $TIMING 2>&1 | grep -E "^picked" \
    | tee -a "$OUT/tree_ab_head.txt"
done
