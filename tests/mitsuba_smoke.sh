#!/usr/bin/env bash
# The Mitsuba 3 comparison (scripts/mitsuba_compare.py) end to end at a small size: both renderers render the
# engine view, and their images' mean brightness agrees within 25% (the same geometry, lights, camera and
# environment; the BSDFs differ a little: docs/results/mitsuba). Skipped (77) without .venv-mitsuba
# (scripts/install-deps.sh --mitsuba), as CI's default install has none.
# Usage: tests/mitsuba_smoke.sh DRT_RENDER
set -euo pipefail
cd "$(dirname "$0")/.."
drt=$1
if [ ! -x .venv-mitsuba/bin/python ]; then
  echo "mitsuba_smoke: skipped: no .venv-mitsuba (scripts/install-deps.sh --mitsuba)"
  exit 77
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
.venv-mitsuba/bin/python scripts/mitsuba_compare.py --rounds 1 --res 64 --spp 16 --integrators direct \
  --samplers independent --drt "$drt" --out-dir "$out"
.venv-mitsuba/bin/python - "$out/figures.json" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))["figures"]
drt, mi = f["drt"]["mean"], f["direct/independent"]["mean"]
print(f"mitsuba_smoke: mean drt {drt:.4f}, Mitsuba {mi:.4f}: {drt / mi:.3f}")
sys.exit(0 if drt > 0 and mi > 0 and 0.8 < drt / mi < 1.25 else 1)
PY
