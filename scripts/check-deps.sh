#!/usr/bin/env bash
# Checks that drt's system dependencies are in place and accounted for.
#
#   check-deps.sh preflight [san]    before a build: every tool, header, library and data file the
#                                    Release build (and with `san`, the sanitizer/fuzz build) needs is
#                                    present; each missing one is named in one line with its package.
#   check-deps.sh closure [--without PKG]... BUILD_DIR...
#                                    after the builds: asks dpkg -S which package owns every system
#                                    file they used (headers from Ninja's dependency log, shared
#                                    libraries from ldd, the clang sanitizer/fuzzer runtime from the
#                                    driver's link line, the compilers and build tools) and fails
#                                    when a package is neither in scripts/install-deps.sh nor a hard
#                                    dependency (Depends/Pre-Depends, no Recommends, as dpkg records
#                                    them for the installed packages) of one there.
#                                    --without drops a package from the list (the script's self-test).
set -euo pipefail
cd "$(dirname "$0")/.."

die() { echo "check-deps: $*" >&2; exit 2; }

# --- preflight -------------------------------------------------------------------------------------

# One file per need: path (globs allowed), the Debian package that provides it, what it is for.
release_needs=(
  "/usr/bin/cmake|cmake|CMake"
  "/usr/bin/ninja|ninja-build|the Ninja build tool"
  "/usr/bin/g++|build-essential|the C++ compiler"
  "/usr/bin/pkg-config|pkg-config|pkg-config (OpenImageIO is found through it)"
  "/usr/include/embree3/rtcore.h|libembree-dev|Embree 3 headers"
  "/usr/include/tbb/parallel_for.h|libtbb-dev|oneTBB headers"
  "/usr/include/glm/glm.hpp|libglm-dev|GLM"
  "/usr/include/OpenImageIO/imageio.h|libopenimageio-dev|OpenImageIO headers"
  "/usr/include/OpenEXR/ImfHeader.h|libopenexr-dev|OpenEXR headers"
  "/usr/include/tiny_gltf.h|libtinygltf-dev|tinygltf"
  "/usr/include/nlohmann/json.hpp|nlohmann-json3-dev|nlohmann-json"
  "/usr/include/CLI/CLI.hpp|libcli11-dev|CLI11"
  "/usr/include/gtest/gtest.h|libgtest-dev|GoogleTest"
  "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb|assimp-testmodels|the engine scene's model"
  "/usr/lib/python3/dist-packages/matplotlib/__init__.py|python3-matplotlib|drt-error --plot"
  "/usr/include/GLFW/glfw3.h|libglfw3-dev|GLFW (drt-view)"
  "/usr/include/imgui/imgui.h|libimgui-dev|Dear ImGui (drt-view)"
  "/usr/include/GL/gl.h|libgl-dev|OpenGL headers (drt-view)"
  "/usr/bin/xvfb-run|xvfb|the virtual X server drt-view's tests run in"
  "/usr/include/x86_64-linux-gnu/openmpi/mpi.h|libopenmpi-dev|Open MPI headers (drt-render across processes)"
  "/usr/bin/mpirun|openmpi-bin|mpirun (the MPI tests)"
  "/usr/bin/xauth|xauth|xauth (xvfb-run)"
  "/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so|libgl1-mesa-dri|Mesa's software OpenGL (llvmpipe) for drt-view's tests"
)
san_needs=(
  "/usr/bin/clang++|clang|clang (sanitizer and fuzz builds)"
  "/usr/bin/clang-format|clang-format|clang-format (the formatting check)"
  "@asan-x86_64.a|libclang-rt-14-dev|clang's AddressSanitizer runtime"
  "@asan_static-x86_64.a|libclang-rt-14-dev|clang's AddressSanitizer runtime"
  "@asan_cxx-x86_64.a|libclang-rt-14-dev|clang's AddressSanitizer C++ runtime"
  "@ubsan_standalone-x86_64.a|libclang-rt-14-dev|clang's UndefinedBehaviorSanitizer runtime"
  "@fuzzer-x86_64.a|libclang-rt-14-dev|libFuzzer"
)

preflight() {
  local needs=("${release_needs[@]}")
  [ "${1:-}" = san ] && needs+=("${san_needs[@]}")
  local rtdir=""
  if command -v clang >/dev/null 2>&1; then rtdir="$(clang -print-resource-dir)/lib/linux"; fi
  local missing=0 entry path pkg what reported=""
  for entry in "${needs[@]}"; do
    IFS='|' read -r path pkg what <<<"$entry"
    if [[ $path == @* ]]; then
      [ -n "$rtdir" ] || continue # clang itself is missing: reported on its own line
      path="$rtdir/libclang_rt.${path#@}"
    fi
    # shellcheck disable=SC2206
    local found=($path)
    if [ ! -e "${found[0]}" ]; then
      # One line per missing package, naming the first file it would have provided.
      [[ " $reported " == *" $pkg "* ]] && continue
      reported+=" $pkg"
      echo "check-deps: missing $what ($path): install the Debian package $pkg (./scripts/install-deps.sh)" >&2
      missing=$((missing + 1))
    fi
  done
  [ "$missing" -eq 0 ] || exit 1
  echo "check-deps: preflight ok (${#needs[@]} files)"
}

# --- closure ---------------------------------------------------------------------------------------

# Every system file the given build trees used, one per line.
used_files() {
  local dir
  for dir in "$@"; do
    [ -f "$dir/build.ninja" ] || die "$dir is not a configured build tree"
    # Headers, from Ninja's record of what each object read.
    ninja -C "$dir" -t deps | sed -n 's/^    //p' | grep '^/usr/' || true
    # Shared libraries the binaries load.
    for bin in "$dir"/bin/*; do
      if [ -x "$bin" ]; then ldd "$bin" 2>/dev/null | awk '$3 ~ /^\// { print $3 }'; fi
    done
    # Compilers and tools named in the build tree's cache.
    sed -n 's/^CMAKE_\(CXX_COMPILER\|MAKE_PROGRAM\|COMMAND\):[A-Z]*=\(\/.*\)$/\2/p' "$dir/CMakeCache.txt"
    # Static runtime archives and start files: ask the compiler driver for its link line.
    local cxx sanitizers=()
    cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$dir/CMakeCache.txt")
    grep -q '^DRT_SANITIZE:BOOL=ON' "$dir/CMakeCache.txt" && sanitizers+=(address undefined)
    grep -q '^DRT_FUZZ:BOOL=ON' "$dir/CMakeCache.txt" && sanitizers+=(fuzzer)
    local flags=""
    [ ${#sanitizers[@]} -gt 0 ] && flags="-fsanitize=$(IFS=,; echo "${sanitizers[*]}")"
    echo 'int main() {}' >"$tmp/probe.cpp"
    "$cxx" $flags -### "$tmp/probe.cpp" -o "$tmp/probe" 2>&1 | tr ' ' '\n' | tr -d '"' | grep '^/' || true
  done | sort -u | while IFS= read -r f; do if [ -f "$f" ]; then echo "$f"; fi; done |
    # Drop "dir/../" (GCC's include paths are spelled with them), and the probe's own files.
    sed -e ':a' -e 's#/[^/.][^/]*/\.\./#/#' -e 'ta' | grep -v "^$tmp/" | sort -u
}

# "file package" for every file on stdin, from one dpkg -S over all of them; a file dpkg does not
# know under its own path is retried under its /usr-merged twin and its resolved path.
owners() {
  local files
  files=$(cat)
  local pass
  for pass in plain unmerged merged resolved; do
    [ -n "$files" ] || break
    local asked
    case $pass in
      plain) asked=$files ;;
      unmerged) asked=$(sed 's#^/usr/#/#' <<<"$files") ;;
      merged) asked=$(sed 's#^/#/usr/#' <<<"$files") ;;
      resolved) asked=$(xargs -r realpath <<<"$files") ;;
    esac
    # dpkg -S prints "pkg[:arch][, pkg2...]: /path"; map the asked path back to the used one.
    local found
    found=$(xargs -r -d '\n' dpkg -S <<<"$asked" 2>/dev/null | sed 's/^\([^:,]*\)[^ ]* \(.*\)$/\2 \1/' || true)
    paste -d' ' <(echo "$files") <(echo "$asked") | awk 'NR == FNR { owner[$1] = $2; next } ($2 in owner) { print $1, owner[$2] }' \
      <(echo "$found") - 
    files=$(paste -d' ' <(echo "$files") <(echo "$asked") | awk 'NR == FNR { owner[$1] = 1; next } !($2 in owner) { print $1 }' \
      <(echo "$found") -)
  done
}

closure() {
  local without=()
  while [ $# -gt 0 ]; do
    case "$1" in
      --without) without+=("$2"); shift 2 ;;
      *) break ;;
    esac
  done
  [ $# -gt 0 ] || die "closure needs at least one build directory"
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT

  # The install list: the packages=( ... ) array of scripts/install-deps.sh.
  sed -n '/^packages=(/,/^)/p' scripts/install-deps.sh | sed -e '1d;$d' -e 's/#.*//' | tr -s ' \t' '\n' |
    sed '/^$/d' >"$tmp/list"
  for p in "${without[@]}"; do grep -vx "$p" "$tmp/list" >"$tmp/l2" || true; mv "$tmp/l2" "$tmp/list"; done
  # Hard-dependency closure of the list, from dpkg's own records of the installed packages (no apt
  # lists needed): Depends and Pre-Depends, every alternative, virtual names through Provides.
  dpkg-query -W -f='${Package}\t${Depends}, ${Pre-Depends}\t${Provides}\n' >"$tmp/db"
  awk -F'\t' '
    function names(field, out,    n, parts, i, alts, j, a) {
      n = 0
      split(field, parts, ",")
      for (i in parts) {
        split(parts[i], alts, "|")
        for (j in alts) {
          a = alts[j]; sub(/\(.*\)/, "", a); gsub(/[ \t]/, "", a); sub(/:.*/, "", a)
          if (a != "") out[++n] = a
        }
      }
      return n
    }
    FILENAME == ARGV[1] {
      deps[$1] = $2
      np = names($3, prov)
      for (k = 1; k <= np; ++k) providers[prov[k]] = providers[prov[k]] " " $1
      next
    }
    { queue[++tail] = $1 }
    END {
      for (head = 1; head <= tail; ++head) {
        p = queue[head]
        if (p in seen) continue
        seen[p] = 1
        print p
        # A virtual name leads to the installed packages providing it.
        if (!(p in deps)) {
          split(providers[p], pv, " ")
          for (k in pv) if (pv[k] != "") queue[++tail] = pv[k]
          continue
        }
        nd = names(deps[p], d)
        for (k = 1; k <= nd; ++k) queue[++tail] = d[k]
      }
    }' "$tmp/db" "$tmp/list" | sort -u >"$tmp/closure"
  # Essential packages are on every Debian system.
  dpkg-query -W -f='${Package} ${Essential}\n' | awk '$2 == "yes" { print $1 }' >>"$tmp/closure"
  sort -u -o "$tmp/closure" "$tmp/closure"

  used_files "$@" >"$tmp/files"
  owners <"$tmp/files" >"$tmp/owners"
  local n bad
  n=$(wc -l <"$tmp/files")
  # Owners outside the closure, one line each.
  awk 'NR == FNR { ok[$1] = 1; next } !($2 in ok) {
         printf "check-deps: %s belongs to %s, which scripts/install-deps.sh does not install (add %s)\n", $1, $2, $2 }' \
    "$tmp/closure" "$tmp/owners" >"$tmp/bad"
  bad=$(wc -l <"$tmp/bad")
  cat "$tmp/bad" >&2
  local unowned=$((n - $(wc -l <"$tmp/owners")))
  [ "$n" -gt 0 ] || die "no system files found in $*"
  if [ "$bad" -gt 0 ]; then
    echo "check-deps: closure FAILED: $bad of $n system files come from packages outside the install list" >&2
    exit 1
  fi
  echo "check-deps: closure ok: $n system files, all from scripts/install-deps.sh or its hard dependencies" \
    "($(wc -l <"$tmp/list") listed, $(wc -l <"$tmp/closure") in the closure; $unowned not owned by a package)"
}

case "${1:-}" in
  preflight) shift; preflight "$@" ;;
  closure) shift; closure "$@" ;;
  *) die "usage: check-deps.sh preflight [san] | closure [--without PKG]... BUILD_DIR..." ;;
esac
