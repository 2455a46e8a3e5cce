#!/usr/bin/env bash
# Installs what is missing, then configures and builds drt (Release, binaries in build/bin/).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build --parallel
