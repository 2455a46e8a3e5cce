#!/usr/bin/env bash
# drt against Blender Cycles (CPU, Embree) on the engine view, interleaved: ROUNDS rounds of one drt-render and one
# Cycles session (scripts/cycles_engine.py, two renders: the first with scene sync and BVH build, the second with
# persistent data), then the medians and their ratios. Needs Blender: scripts/install-deps.sh --cycles.
# Usage (from the source folder): scripts/cycles_compare.sh [ROUNDS] [THREADS]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
threads=${2:-2}
command -v blender >/dev/null || { echo "cycles_compare: no blender (scripts/install-deps.sh --cycles)" >&2; exit 2; }
[ -x build/bin/drt-render ] || { echo "cycles_compare: build drt first (build/bin/drt-render)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$rounds"); do
  build/bin/drt-render scenes/engine.json --res 512x512 --spp 16 --threads "$threads" -o "$tmp/drt.png" \
    --report "$tmp/drt_$r.json" > /dev/null 2> "$tmp/drt.log" || { cat "$tmp/drt.log" >&2; exit 2; }
  blender -b --factory-startup -P scripts/cycles_engine.py -- --res 512 --spp 16 --threads "$threads" --runs 2 \
    2> /dev/null | grep '^cycles_engine: run' | awk '{print $4}' | paste -sd' ' > "$tmp/cycles_$r.txt"
  echo "round $r: drt $(/usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d['seconds']['build'], d['seconds']['render'])" "$tmp/drt_$r.json") s (build, render); cycles $(cat "$tmp/cycles_$r.txt") s (first, persistent)"
done
/usr/bin/python3 - "$tmp" "$rounds" <<'EOF'
import json, statistics, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])
drt = [json.load(open(f"{tmp}/drt_{r}.json"))["seconds"] for r in range(1, rounds + 1)]
cyc = [list(map(float, open(f"{tmp}/cycles_{r}.txt").read().split())) for r in range(1, rounds + 1)]
render = statistics.median(d["render"] for d in drt)
total = statistics.median(d["build"] + d["render"] for d in drt)
first = statistics.median(c[0] for c in cyc)
persistent = statistics.median(c[1] for c in cyc)
print(f"medians of {rounds}: drt render {render:.3f} s vs Cycles persistent {persistent:.3f} s: {render / persistent:.2f}x; "
      f"drt build + render {total:.3f} s vs Cycles first render {first:.3f} s: {total / first:.2f}x")
EOF
