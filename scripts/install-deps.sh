#!/usr/bin/env bash
# Installs drt's build, test and benchmark dependencies from Debian 12 packages, without recommends, so
# everything a build or test uses must be listed here or be a hard dependency of something listed
# (scripts/check-deps.sh closure checks exactly that, reading this array).
# Idempotent: packages already present are left alone; apt-get runs only when something is missing.
# --cycles: also Blender (Cycles), for the benchmark comparison scripts/cycles_compare.sh only (nothing builds or
# tests against it, so the default install leaves it out).
# --mitsuba: also Mitsuba 3 (PyPI, pinned) in the venv .venv-mitsuba, with Debian's libllvm19 for its LLVM
# variants, for scripts/mitsuba_compare.py only (its smoke test skips when the venv is missing).
set -euo pipefail
cd "$(dirname "$0")/.."
with_cycles=0
with_mitsuba=0
for a in "$@"; do
  case "$a" in
    --cycles) with_cycles=1 ;;
    --mitsuba) with_mitsuba=1 ;;
    *) echo "install-deps: unknown option $a (only --cycles, --mitsuba)" >&2; exit 2 ;;
  esac
done

packages=(
  build-essential
  cmake
  ninja-build
  pkg-config
  libembree-dev
  libtbb-dev
  libglm-dev
  libopenimageio-dev
  openimageio-tools
  libopenexr-dev
  libtinygltf-dev
  nlohmann-json3-dev
  libcli11-dev
  libgtest-dev
  googletest
  libglfw3-dev
  libimgui-dev
  # drt-view's tests run it in a virtual X server with Mesa's software OpenGL (llvmpipe).
  xvfb
  xauth
  libgl1-mesa-dri
  # drt-render --mp4 (a video of a PNG sequence) and its test.
  ffmpeg
  # drt-render across processes and machines (MPI), and its tests (mpirun).
  libopenmpi-dev
  openmpi-bin
  # The engine scene and the glTF corpus tests read 2CylinderEngine and friends from here.
  assimp-testmodels
  # The sanitizer and fuzz builds: clang, and its runtime (ASan, UBSan, libFuzzer), which clang
  # only recommends.
  clang
  # The formatting check (clang-format --dry-run -Werror over the sources, .clang-format).
  clang-format
  libclang-rt-14-dev
  # drt-error --plot
  python3
  python3-matplotlib
  python3-numpy
  # dpkg-query and dpkg -S (check-deps.sh) and apt-get (this script): essential, named so the closure holds them
  dpkg
  apt
)

# The comparison with Blender Cycles (scripts/cycles_compare.sh, with --cycles only).
cycles_packages=(
  blender
)
# The comparison with Mitsuba 3 (scripts/mitsuba_compare.py, with --mitsuba only): Dr.Jit's LLVM backend
# loads libLLVM at run time, and the venv holds Mitsuba itself.
mitsuba_packages=(
  libllvm19
  python3-venv
)
mitsuba_pip=(mitsuba==3.9.1 drjit==1.5.0 numpy==2.4.6)
wanted=("${packages[@]}")
if [ "$with_cycles" = 1 ]; then wanted+=("${cycles_packages[@]}"); fi
if [ "$with_mitsuba" = 1 ]; then wanted+=("${mitsuba_packages[@]}"); fi

# Mitsuba's venv (after the packages: it needs python3-venv); pip runs only when a pin is missing.
make_mitsuba_venv() {
  [ "$with_mitsuba" = 1 ] || return 0
  if [ -x .venv-mitsuba/bin/python ] &&
     .venv-mitsuba/bin/python -c "import mitsuba, drjit, numpy; assert mitsuba.__version__ == '3.9.1'" 2>/dev/null; then
    echo "install-deps: .venv-mitsuba has Mitsuba 3.9.1"
    return 0
  fi
  /usr/bin/python3 -m venv .venv-mitsuba
  .venv-mitsuba/bin/pip install -q "${mitsuba_pip[@]}"
  echo "install-deps: .venv-mitsuba: ${mitsuba_pip[*]}"
}

missing=()
for p in "${wanted[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#wanted[@]} packages present"
  make_mitsuba_venv
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
make_mitsuba_venv
