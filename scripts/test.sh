#!/usr/bin/env bash
# Sets everything up and runs the whole test suite:
#  1. the Release build and every GoogleTest suite (CTest);
#  2. an AddressSanitizer + UndefinedBehaviorSanitizer build (clang) running the loader tests;
#  3. the libFuzzer target of the scene and glTF loaders for a bounded time (DRT_FUZZ_SECONDS, default 60).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
log=$(mktemp)
trap 'rm -f "$log"' EXIT
ctest --test-dir build --output-on-failure --parallel 2 | tee "$log"

echo "== sanitizer build (ASan + UBSan) and loader tests"
CC=clang CXX=clang++ cmake -S . -B build-san -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDRT_SANITIZE=ON -DDRT_FUZZ=ON > /dev/null
cmake --build build-san --parallel --target scene_test bad_input_test drt-render scene_fuzz
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-san --output-on-failure -R "^(SceneJson|SceneGltf|BadInput)\." | tee -a "$log"

echo "== fuzzing the scene loaders for ${DRT_FUZZ_SECONDS:-60} s"
corpus=$(mktemp -d)
trap 'rm -rf "$corpus" "$log"' EXIT
cp scenes/cornell.json scenes/sampling.json scenes/engine.json "$corpus"/
find /usr/share/assimp/models/glTF2 \( -name '*.gltf' -o -name '*.glb' \) -size -64k -print0 2>/dev/null |
  while IFS= read -r -d '' f; do cp "$f" "$corpus/$(printf '%s' "$f" | md5sum | cut -c1-8)-$(basename "$f")"; done
./build-san/bin/scene_fuzz "$corpus" -max_total_time="${DRT_FUZZ_SECONDS:-60}" -max_len=65536 -rss_limit_mb=2048 \
  -timeout=10 -print_final_stats=1 2>&1 | tail -n 12
echo "fuzz: no crash in ${DRT_FUZZ_SECONDS:-60} s"

# One closing line over all of it: the CTest runs plus the fuzz run.
awk '/tests passed, [0-9]+ tests failed out of/ { f += $4; t += $NF } END { printf "%d passed, %d failed\n", t - f + 1, f }' "$log"
