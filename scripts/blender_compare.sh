#!/usr/bin/env bash
# A Blender export rendered by drt against Blender Cycles' render of the same scene (issue 27's target: within 5%
# of Cycles' brightness): Blender builds a small scene (grey floor, cube, sphere, a 1000 W point light, camera,
# its default world), exports it with its glTF exporter and renders it with Cycles (scripts/blender_gltf.py); drt
# renders the exported file as it comes (a glTF file's defaults: 4 diffuse bounces, Blender's world grey); then
# the mean luminances, their ratio drt / Cycles and the pixels' correlation. Needs Blender:
# scripts/install-deps.sh --cycles. Usage (from the source folder): scripts/blender_compare.sh [RES] [SPP]
set -euo pipefail
cd "$(dirname "$0")/.."
res=${1:-256}
spp=${2:-1024}
command -v blender >/dev/null || { echo "blender_compare: no blender (scripts/install-deps.sh --cycles)" >&2; exit 2; }
[ -x build/bin/drt-render ] || { echo "blender_compare: build drt first (build/bin/drt-render)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
blender -b --factory-startup -P scripts/blender_gltf.py -- --make "$tmp" --res "$res" --spp "$spp" \
  > "$tmp/blender.log" 2>&1 || { tail -20 "$tmp/blender.log" >&2; exit 2; }
for b in 4 0; do
  build/bin/drt-render "$tmp/scene.gltf" -o "$tmp/drt$b.exr" --res "${res}x${res}" --spp "$spp" \
    --diffuse-bounces "$b" > /dev/null
  echo "drt with $b diffuse bounces:"
  blender -b --factory-startup -P scripts/blender_gltf.py -- --compare "$tmp/cycles.exr" "$tmp/drt$b.exr" 2>/dev/null |
    grep '^blender_gltf:'
done
