#!/usr/bin/env bash
# Two drt-render binaries (an old build and a new one) on the renders a restructuring must not change: billiards
# frame 20, the engine, cornell at 1, 2, 4, 9 (regular4) and 300 spp, outdoor, the many-light scene, and a naive
# billiards render with --time-rays; prints each render's verdict and exits non-zero unless every pair of EXRs is
# byte-identical.
# Usage (from the source folder): scripts/same_images.sh OLD NEW [RES] (RES default 128x128)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: scripts/same_images.sh OLD NEW [WxH]" >&2; exit 2; }
old=$1 new=$2 res=${3:-128x128}
for b in "$old" "$new"; do
  [ -x "$b" ] || { echo "same_images: $b: not an executable drt-render" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
renders=(
  "billiards-f20|scenes/billiards.json --frame 20"
  "engine|scenes/engine.json"
  "cornell-1|scenes/cornell.json --spp 1"
  "cornell-2|scenes/cornell.json --spp 2"
  "cornell-4|scenes/cornell.json --spp 4"
  "cornell-9|scenes/cornell.json --spp 9 --tiling regular4"
  "cornell-300|scenes/cornell.json --spp 300"
  "outdoor|scenes/outdoor.json"
  "billiards-naive|scenes/billiards.json --frame 20 --mode naive --time-rays"
)
[ -f scenes/many-lights.json ] && renders+=("many-lights|scenes/many-lights.json")
[ -f scenes/forest.json ] && renders+=("forest|scenes/forest.json")
differ=0
for r in "${renders[@]}"; do
  name=${r%%|*}
  read -r -a args <<<"${r#*|}"
  for which in old new; do
    bin=$old
    [ "$which" = new ] && bin=$new
    "$bin" "${args[@]}" --res "$res" -o "$tmp/${which}_$name.exr" > /dev/null 2> "$tmp/log" ||
      { echo "same_images: $bin ${args[*]} failed:" >&2; cat "$tmp/log" >&2; exit 2; }
  done
  if cmp -s "$tmp/old_$name.exr" "$tmp/new_$name.exr"; then echo "same_images: $name identical"
  else echo "same_images: $name DIFFERS"; differ=1; fi
done
exit $differ
