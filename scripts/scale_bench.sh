#!/usr/bin/env bash
# Issue 28's scale benchmark: glTF files whose N nodes all use one 10,000-triangle mesh (made by
# scripts/make_instanced_gltf.py), loaded, built and rendered at 256x256, 4 spp by drt-render; prints the wall
# seconds (median of RUNS), the peak resident memory and the report's build and render seconds for each N.
# Usage (from the source folder): scripts/scale_bench.sh [DRT_RENDER] [RUNS] [N ...] (default build/bin/drt-render,
# 3 runs, N = 2500 40000)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/bin/drt-render}
runs=${2:-3}
shift $(( $# > 2 ? 2 : $# ))
counts=("$@")
[ ${#counts[@]} -gt 0 ] || counts=(2500 40000)
[ -x "$bin" ] || { echo "scale_bench: $bin: not an executable drt-render" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for n in "${counts[@]}"; do
  python3 scripts/make_instanced_gltf.py "$n" 10000 "$tmp/forest$n.glb" >/dev/null
  walls=() rss=0
  for ((r = 0; r < runs; r++)); do
    /usr/bin/time -f "%e %M" -o "$tmp/time" "$bin" "$tmp/forest$n.glb" --res 256x256 --spp 4 \
      -o "$tmp/out.png" --report "$tmp/report.json" >/dev/null 2>&1
    read -r wall kb <"$tmp/time"
    walls+=("$wall")
    [ "$kb" -gt "$rss" ] && rss=$kb
  done
  median=$(printf '%s\n' "${walls[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR + 1) / 2)]}')
  python3 - "$tmp/report.json" "$n" "$median" "$rss" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
n, wall, rss = sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
t, m = r["triangles"], r["memory_bytes"]
print("scale_bench: %s instances (%d instanced triangles): wall %.2f s (median), peak RSS %.0f MB, build %.3f s, "
      "render %.3f s, Embree %.1f MB" % (n, t["instanced"], wall, rss / 1024.0, r["seconds"]["build"],
                                       r["seconds"]["render"], m["embree"] / 1e6))
PY
done
