#!/usr/bin/env bash
# Sets everything up and renders the default scene to out/cornell.exr and out/cornell.png.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
mkdir -p out
./build/bin/drt-render scenes/cornell.json -o out/cornell.exr -o out/cornell.png --report out/cornell-report.json
