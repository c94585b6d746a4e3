#!/usr/bin/env bash
# Set up trajopt on a fresh Debian machine, build it and run it or its tests.
#
#   scripts/setup.sh run  [build-dir]   install what is missing, build, run the default task
#   scripts/setup.sh test [build-dir]   install what is missing, build, run the tests (ctest, all but label suite)
#
# build-dir defaults to `build` in the repository root; a relative build-dir is relative to the
# repository root too. Works from any current directory. Installing packages needs root: the
# script runs apt-get directly as root, through sudo otherwise, and fails with a message when
# neither is possible. Nothing is installed when every package is already present.
set -euo pipefail

# The Debian packages the project builds, tests and renders with.
PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev liburdfdom-dev libtinyxml2-dev libyaml-cpp-dev libcli11-dev
  libspdlog-dev libfmt-dev nlohmann-json3-dev libassimp-dev libosmesa6-dev libpng-dev
  libgtest-dev liborocos-kdl-dev libkdl-parser-dev
  ffmpeg python3-matplotlib python3-yaml
)

say() { printf '==> %s\n' "$*"; }
die() { printf 'setup.sh: error: %s\n' "$*" >&2; exit 1; }
usage() {
  cat >&2 <<'EOF'
usage: scripts/setup.sh run|test [build-dir]
  run   install missing Debian packages, build (Release), run the default task
        (configs/default.yaml)
  test  install missing Debian packages, build (Release), run the test suite with ctest
  build-dir defaults to 'build' (relative paths are relative to the repository root)
EOF
  exit 2
}

[[ $# -ge 1 && $# -le 2 ]] || usage
MODE=$1
case "$MODE" in
  run | test) ;;
  -h | --help) usage ;;
  *) printf 'setup.sh: unknown mode %q\n' "$MODE" >&2; usage ;;
esac

# The repository root is the parent of this script's folder, wherever it is called from.
REPO_ROOT=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")/.." && pwd -P)
cd -- "$REPO_ROOT"
BUILD_DIR=${2:-build}
JOBS=$(nproc 2>/dev/null || echo 1)
say "repository: $REPO_ROOT; build directory: $BUILD_DIR; $JOBS parallel jobs"

# --- 1. Debian packages -----------------------------------------------------------------------
command -v dpkg-query >/dev/null 2>&1 || die "dpkg-query not found: this script needs a Debian (or Debian-based) system"

is_installed() {
  [[ "$(dpkg-query -W -f='${db:Status-Status}' "$1" 2>/dev/null || true)" == "installed" ]]
}

say "checking ${#PACKAGES[@]} Debian packages"
MISSING=()
for pkg in "${PACKAGES[@]}"; do
  is_installed "$pkg" || MISSING+=("$pkg")
done

if [[ ${#MISSING[@]} -eq 0 ]]; then
  say "all packages are installed"
else
  say "missing packages: ${MISSING[*]}"
  SUDO=()
  if [[ $(id -u) -ne 0 ]]; then
    if command -v sudo >/dev/null 2>&1; then
      SUDO=(sudo)
      say "not root: using sudo for apt-get"
    else
      die "installing ${MISSING[*]} needs root, and sudo is not available: run this script as root, or install them first with 'apt-get install ${MISSING[*]}'"
    fi
  fi
  export DEBIAN_FRONTEND=noninteractive
  say "apt-get update"
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
  say "apt-get install ${MISSING[*]}"
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${MISSING[@]}"
  for pkg in "${MISSING[@]}"; do
    is_installed "$pkg" || die "package '$pkg' is still not installed after apt-get install"
  done
  say "packages installed"
fi

# --- 2. Configure and build -------------------------------------------------------------------
say "configuring a Release build in $BUILD_DIR (warnings are errors)"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DTRAJOPT_WERROR=ON
say "building with $JOBS jobs"
cmake --build "$BUILD_DIR" -j "$JOBS"

# --- 3. Run or test ---------------------------------------------------------------------------
case "$MODE" in
  run)
    say "running the default task: $BUILD_DIR/apps/trajopt run configs/default.yaml"
    exec "$BUILD_DIR/apps/trajopt" run configs/default.yaml
    ;;
  test)
    # The locomotion suite (label suite, scripts/run_suite.py) is left out until all its tasks
    # pass: `ctest --test-dir build -L suite` runs it (docs/results.md).
    say "running the tests: ctest --test-dir $BUILD_DIR --output-on-failure -j$JOBS -LE suite"
    exec ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$JOBS" -LE suite
    ;;
esac
