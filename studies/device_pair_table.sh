#!/bin/bash
# The pair table's BEM nodes (studies/pair_table.py) on the device tool's GPU host: its 16 CPU
# cores solve 16 nodes side by side (one thread each, about 300-350 s a node on 2026-12-22's host).
# The host has Python 3.12 with numpy, scipy, xarray and h5py, but no package index: capytaine
# 3.0.0 (the version the shipped nodes were solved with: a node resumes only on its own mesh, and
# the table keeps one capytaine version) and the rest ride along as wheels.
#
#   here:   bash studies/device_pair_table.sh prepare
#           -> .bem/ (ignored, about 22 MB): capytaine, pandas, h5netcdf, rich and its
#              dependencies, as cp312 manylinux wheels
#   device: carry [".bem"]:
#           bash studies/device_pair_table.sh solve d0.06_h2.08 16 480 --draft 0.06 --gap 0.2 0.4 0.8
#           (NAME WORKERS BUDGET_S, then pair_table.py's arguments, without --nodes): the nodes go
#           to /root/bem-nodes/NAME, seeded with studies/pair_table_nodes/NAME's (so that a call
#           on a cold machine solves only what this checkout lacks), and the whole
#           folder comes back as $OUT/NAME.tgz (one file: the tool returns a few files per call).
#           A worker starts no node it expects to end past BUDGET_S; the tarball is refreshed every
#           15 s, so a call killed at its limit returns the nodes finished by then (not the ones in
#           progress). Nodes took 340-500 s each on 2026-12-24's H200 host, 16 side by side.
#   device: bash studies/device_pair_table.sh refresh d0.0225_h0.6 16 0 --kd 2.3 --gap 0.02 0.05 ...
#           (pair_table.py --refresh-far-field --pair on the checkout's nodes of NAME: each pair
#           solved again for its far-field drift only, 12-50 s a node on the development machine;
#           BUDGET_S unused: a call killed at its limit returns what it refreshed, and the next
#           skips those). Not yet run on a device (none came on 2026-12-24).
#           -> $OUT/NAME.tgz, every node of NAME, the refreshed ones with far_field_formula
#           "disk_bodies.maruo_coefficients" and a far_field_solved_on attribute.
#   here:   tar xzf <files_at>/NAME.tgz -C /tmp and copy the nodes that are not yet in
#           studies/pair_table_nodes/NAME/ (add the host to their `solved_on` attribute), then
#           run tests/test_pair_table.py.
set -eu
mode=${1:-}
here=$(cd "$(dirname "$0")/.." && pwd)
case "$mode" in
  prepare)
    mkdir -p "$here/.bem"
    python -m pip download -q --no-deps --python-version 3.12 --only-binary=:all: \
      --platform manylinux_2_28_x86_64 -d "$here/.bem" capytaine==3.0.0 pandas==3.1.1 h5netcdf==1.9.0 \
      rich markdown-it-py mdurl pygments
    grep -qx "/.bem/" "$here/.git/info/exclude" 2>/dev/null || echo "/.bem/" >> "$here/.git/info/exclude"
    du -sh "$here/.bem"
    ;;
  solve|refresh)
    shift
    name=$1; workers=$2; budget=$3; shift 3
    wheels="$here/.bem"
    [ -d "$wheels" ] || { echo "no .bem/ here: run 'prepare' on the development machine and carry .bem" >&2; exit 1; }
    mkdir -p /tmp/bem-site
    for pair in capytaine:capytaine pandas:pandas h5netcdf:h5netcdf rich:rich markdown_it:markdown_it_py \
                mdurl:mdurl pygments:pygments; do
      module=${pair%%:*}; wheel=${pair##*:}
      PYTHONPATH=/tmp/bem-site python3 -c "import $module" 2>/dev/null || \
        python3 -m pip install -q --no-index --no-deps --no-compile --target /tmp/bem-site "$wheels"/${wheel}-*.whl
    done
    # pair_table.py imports its sibling disk_bodies: the studies folder on the path, and no
    # PYTHONSAFEPATH (.gpu2/install.sh sets it, which drops the script's own folder from sys.path).
    unset PYTHONSAFEPATH
    export PYTHONPATH=/tmp/bem-site:$here/studies
    python3 -c "import sys, capytaine, numpy, scipy, xarray, pandas; print('python', sys.version.split()[0], 'capytaine', capytaine.__version__, 'numpy', numpy.__version__, 'scipy', scipy.__version__, 'xarray', xarray.__version__, 'pandas', pandas.__version__)"
    echo "$(nproc) cores: $(lscpu | grep -m1 'Model name' | sed 's/.*: *//')"
    mkdir -p "/root/bem-nodes/$name"
    # The nodes this checkout already holds are not solved again: a cold machine resumes from them
    # (and refresh rewrites them in place).
    if [ -d "$here/studies/pair_table_nodes/$name" ]; then
      cp -n "$here/studies/pair_table_nodes/$name"/*.nc "/root/bem-nodes/$name/" 2>/dev/null || true
    fi
    # The tarball is refreshed every 15 s while the nodes are solved: a call killed at its limit
    # still returns what it leaves under $OUT, and on 2026-12-24 one was, 17 s after its 16th node
    # (503 s in) and before a tarball written only at the end: the 16 nodes were lost.
    # (only the finished nodes: a node is written to NAME/*.tmp and renamed when whole)
    pack() {
      tar czf "${OUT:-/tmp}/.$name.tgz" --exclude='*.tmp' -C /root/bem-nodes "$name" &&
        mv -f "${OUT:-/tmp}/.$name.tgz" "${OUT:-/tmp}/$name.tgz"
    }
    ( while sleep 15; do pack || true; done ) &
    packer=$!
    if [ "$mode" = solve ]; then
      python3 "$here/studies/pair_table.py" --workers "$workers" --time-budget "$budget" --nodes "/root/bem-nodes/$name" "$@"
    else
      # BUDGET_S is not used: a refreshed node is skipped on the next call (--kd, --gap narrow it).
      python3 "$here/studies/pair_table.py" --refresh-far-field --pair --workers "$workers" --nodes "/root/bem-nodes/$name" "$@"
    fi
    kill "$packer" 2>/dev/null || true
    pack
    echo "$(ls /root/bem-nodes/$name | wc -l) nodes in /root/bem-nodes/$name -> ${OUT:-/tmp}/$name.tgz"
    ;;
  *)
    sed -n '2,22p' "$0"; exit 2
    ;;
esac
