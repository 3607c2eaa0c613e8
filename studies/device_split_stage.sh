#!/bin/bash
# After ../shared/tools/warp-device/prepare.sh: move Warp's CPU compiler out of .gpu1 into .gpu3, so
# that each staging call stays under the device tool's 64 MiB (.gpu1, about 59 MB, plus this
# working tree went over it on 2026-12-22). Then, back to back on the GPU machine:
#   carry [".gpu1"]: bash .gpu1/stage.sh
#   carry [".gpu3"]: bash .gpu3/stage.sh
#   carry [".gpu2"]: source .gpu2/install.sh && ...
# .gpu2/install.sh finds the compiler in /root/warp-stage either way.
set -eu
[ -f .gpu1/warp-clang.so.xz ] || { echo "no .gpu1/warp-clang.so.xz: run prepare.sh first, or already split"; exit 0; }
mkdir -p .gpu3
mv .gpu1/warp-clang.so.xz .gpu3/
cat > .gpu3/stage.sh <<'STAGE'
#!/bin/bash
set -e
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p /root/warp-stage
cp "$here"/warp-clang.so.xz /root/warp-stage/
echo "staged: $(ls /root/warp-stage | tr '\n' ' ')"
STAGE
chmod +x .gpu3/stage.sh
grep -qx "/.gpu3/" .git/info/exclude 2>/dev/null || echo "/.gpu3/" >> .git/info/exclude
du -sh .gpu1 .gpu3
