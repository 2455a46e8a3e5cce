#!/usr/bin/env bash
# glTF materials against Blender Cycles (issue 29's target: every object within 0.8-1.25x of Cycles' brightness,
# correlation >= 0.9; each scene's mean within 10%): Blender builds a scene of Principled materials (spheres: a 5 x 5
# metallic x roughness grid; metal-ground: coloured objects on a glossy metal ground), exports it with its glTF
# exporter and renders it with Cycles (no diffuse bounce, box filter, linear; scripts/blender_materials.py); drt
# renders the exported file with no diffuse bounce; then per object (Cycles' object index) the mean luminances,
# their ratio drt / Cycles and the pixels' correlation, as CSV lines on stdout. Needs Blender
# (scripts/install-deps.sh --cycles) and oiiotool. Usage (from the source folder):
#   scripts/blender_materials.sh SCENE [RES] [SPP] [OUTDIR]   (SCENE: spheres, metal-ground or glass; OUTDIR keeps the images)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { echo "usage: scripts/blender_materials.sh spheres|metal-ground|glass [RES] [SPP] [OUTDIR]" >&2; exit 2; }
scene=$1 res=${2:-320} spp=${3:-512}
command -v blender >/dev/null || { echo "blender_materials: no blender (scripts/install-deps.sh --cycles)" >&2; exit 2; }
command -v oiiotool >/dev/null || { echo "blender_materials: no oiiotool (openimageio-tools)" >&2; exit 2; }
[ -x build/bin/drt-render ] || { echo "blender_materials: build drt first (build/bin/drt-render)" >&2; exit 2; }
if [ $# -ge 4 ]; then out=$4; mkdir -p "$out"; else out=$(mktemp -d); trap 'rm -rf "$out"' EXIT; fi
blender -b --factory-startup -P scripts/blender_materials.py -- --make "$out" "$scene" --res "$res" --spp "$spp" \
  > "$out/blender.log" 2>&1 || { tail -20 "$out/blender.log" >&2; exit 2; }
build/bin/drt-render "$out/scene.gltf" -o "$out/drt.exr" --res "${res}x${res}" --spp "$spp" \
  --diffuse-bounces 0 > "$out/drt.log" 2>&1 || { cat "$out/drt.log" >&2; exit 2; }
# Cycles' layers as single-layer EXRs Blender's image loader reads: its colour and its object index.
oiiotool "$out/cycles.exr" --ch "R=ViewLayer.Combined.R,G=ViewLayer.Combined.G,B=ViewLayer.Combined.B" \
  -o "$out/cycles_rgb.exr"
oiiotool "$out/cycles.exr" --ch "R=ViewLayer.IndexOB.X,G=ViewLayer.IndexOB.X,B=ViewLayer.IndexOB.X" \
  -o "$out/index.exr"
# Both as sRGB PNGs side by side (Cycles left), the same conversion (no tone map).
oiiotool "$out/cycles_rgb.exr" --colorconvert linear sRGB -o "$out/cycles.png"
oiiotool "$out/drt.exr" --ch R,G,B --colorconvert linear sRGB -o "$out/drt.png"
oiiotool "$out/cycles.png" "$out/drt.png" --mosaic 2x1 -o "$out/side.png"
blender -b --factory-startup -P scripts/blender_materials.py -- --compare "$out" 2>/dev/null |
  sed -n 's/^blender_materials: //p'
