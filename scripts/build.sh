#!/usr/bin/env bash
# Installs what is missing, checks that it is all there, then configures and builds drt
# (Release, binaries in build/bin/).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/check-deps.sh preflight
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build --parallel
