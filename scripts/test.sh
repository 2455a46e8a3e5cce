#!/usr/bin/env bash
# Sets everything up and runs the whole test suite:
#  1. the Release build and every GoogleTest suite (CTest);
#  2. an AddressSanitizer + UndefinedBehaviorSanitizer build (clang) running the loader tests;
#  3. the dependency check: every system file both builds used comes from scripts/install-deps.sh or a
#     hard dependency of it (and the check itself fails when clang's runtime is left off the list);
#  4. the formatting (clang-format, .clang-format) and size rules (scripts/check-size.py) of the sources;
#  5. the libFuzzer target of the scene and glTF loaders for a bounded time (DRT_FUZZ_SECONDS,
#     default 60; 0 skips it, and the summary says so).
# Every stage runs even when an earlier one fails; the last line counts passed, failed and skipped,
# and the exit status is non-zero when anything failed.
set -uo pipefail
cd "$(dirname "$0")/.."

passed=0 failed=0 skipped=0
stages=()
note() { stages+=("$1"); }
ok() { passed=$((passed + ${2:-1})); note "  ok      $1"; }
bad() { failed=$((failed + ${2:-1})); note "  FAILED  $1"; }
skip() { skipped=$((skipped + 1)); note "  skipped $1"; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Counts one CTest run from its log: "N% tests passed, F tests failed out of T".
ctest_stage() {
  local name=$1 log=$2 rc=$3 line f t
  line=$(grep -E 'tests passed, [0-9]+ tests? failed out of [0-9]+' "$log" | tail -n1)
  if [ -z "$line" ]; then
    bad "$name: CTest ran no tests (exit $rc)"
    return
  fi
  f=$(awk '{ print $4 }' <<<"$line")
  t=$(awk '{ print $NF }' <<<"$line")
  [ $((t - f)) -gt 0 ] && ok "$name: $((t - f)) of $t tests" $((t - f))
  [ "$f" -gt 0 ] && bad "$name: $f of $t tests" "$f"
  [ "$f" -gt 0 ] || [ "$rc" -eq 0 ] || bad "$name: CTest exited $rc"
}

if ! ./scripts/build.sh; then
  echo "test: the Release build failed; nothing was tested" >&2
  echo "0 passed, 1 failed, 0 skipped"
  exit 1
fi

echo "== Release tests"
ctest --test-dir build --output-on-failure --parallel 2 2>&1 | tee "$work/ctest.log"
ctest_stage "Release tests" "$work/ctest.log" "${PIPESTATUS[0]}"

echo "== formatting (clang-format --dry-run -Werror, .clang-format) and sizes (scripts/check-size.py)"
sources=$(git ls-files '*.cpp' '*.h' 2>/dev/null | grep -v '^scenes/' ||
  find apps common renderer sampling tests volumes -name '*.cpp' -o -name '*.h')
# shellcheck disable=SC2086
if clang-format --dry-run -Werror $sources >"$work/format.log" 2>&1; then ok "formatting"
else head -n 20 "$work/format.log"; bad "formatting: $(grep -c 'error:' "$work/format.log") lines differ from clang-format's"; fi
# shellcheck disable=SC2086
if python3 scripts/check-size.py $sources; then ok "sizes (files <= 600 lines, functions <= 120)"; else bad "sizes"; fi

echo "== sanitizer build (ASan + UBSan) and loader tests"
san_built=0
if ./scripts/check-deps.sh preflight san &&
  CC=clang CXX=clang++ cmake -S . -B build-san -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDRT_SANITIZE=ON \
    -DDRT_FUZZ=ON >/dev/null &&
  cmake --build build-san --parallel --target scene_test gltf_test image_test bad_input_test drt-render scene_fuzz; then
  san_built=1
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp" \
    ctest --test-dir build-san --output-on-failure -R "^(SceneJson|SceneGltf|Gltf[A-Za-z]*|Image|BadInput)\." 2>&1 | tee "$work/san.log"
  ctest_stage "sanitizer loader tests" "$work/san.log" "${PIPESTATUS[0]}"
else
  bad "sanitizer build"
fi

echo "== dependency check"
dirs=(build)
[ "$san_built" -eq 1 ] && dirs+=(build-san)
if ./scripts/check-deps.sh closure "${dirs[@]}"; then ok "dependency closure (${dirs[*]})"; else bad "dependency closure"; fi
# The check must catch the fresh-machine failure it was written for: clang's runtime left off the list.
if [ "$san_built" -eq 1 ]; then
  if ./scripts/check-deps.sh closure --without libclang-rt-14-dev build-san >"$work/self.log" 2>&1; then
    bad "dependency check self-test: a list without libclang-rt-14-dev was accepted"
  elif grep -q 'libclang-rt-14-dev' "$work/self.log"; then
    ok "dependency check self-test (a list without libclang-rt-14-dev is refused)"
  else
    bad "dependency check self-test: refused for another reason"; cat "$work/self.log"
  fi
fi

seconds=${DRT_FUZZ_SECONDS:-60}
echo "== fuzzing the scene loaders for $seconds s"
if [ "$seconds" -eq 0 ]; then
  skip "fuzz (DRT_FUZZ_SECONDS=0)"
elif [ "$san_built" -ne 1 ]; then
  bad "fuzz: no sanitizer build"
else
  corpus="$work/corpus"
  mkdir -p "$corpus" "$work/artifacts"
  cp scenes/cornell.json scenes/sampling.json scenes/engine.json "$corpus"/
  find /usr/share/assimp/models/glTF2 \( -name '*.gltf' -o -name '*.glb' \) -size -64k -print0 2>/dev/null |
    while IFS= read -r -d '' f; do cp "$f" "$corpus/$(printf '%s' "$f" | md5sum | cut -c1-8)-$(basename "$f")"; done
  LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp" ./build-san/bin/scene_fuzz "$corpus" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$work/artifacts/" >"$work/fuzz.log" 2>&1
  rc=$?
  tail -n 12 "$work/fuzz.log"
  runs=$(sed -n 's/^Done \([0-9]*\) runs.*/\1/p' "$work/fuzz.log")
  if [ "$rc" -eq 0 ] && [ -n "$runs" ] && [ "$runs" -gt 0 ]; then
    ok "fuzz: $runs runs in $seconds s, no crash"
  else
    mkdir -p out/fuzz-artifacts
    cp "$work"/artifacts/* out/fuzz-artifacts/ 2>/dev/null
    bad "fuzz: exit $rc, ${runs:-no completed} runs (crash inputs in out/fuzz-artifacts/)"
  fi
fi

echo "== summary"
printf '%s\n' "${stages[@]}"
echo "$passed passed, $failed failed, $skipped skipped"
[ "$failed" -eq 0 ]
