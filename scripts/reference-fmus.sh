#!/usr/bin/env bash
# Build the FMI Reference FMUs (github.com/modelica/Reference-FMUs) from a checkout you
# provide and run tools/cosim/tests/reference_fmus.rs against them:
#
#   bash scripts/reference-fmus.sh SRC_DIR
#
# SRC_DIR is a Reference-FMUs source tree (its top-level CMakeLists.txt). Nothing is
# downloaded: the FMUs are built locally with cmake and the C compiler into
# target/reference-fmus/{fmi2,fmi3}/<Model>.fmu, with <Model>_out.csv (and _in.csv, see
# below) from the sources beside them; then
#   REFERENCE_FMUS_DIR=target/reference-fmus cargo test --release -p harness --test reference_fmus
# docs/harness.md, "Tests". Environment: CMAKE (default: cmake on PATH, else .venv/bin/cmake),
# REFERENCE_FMUS_CFLAGS (C flags for the FMUs; default -Wno-error=stringop-truncation with GCC).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

if [ $# -ne 1 ] || [ ! -f "$1/CMakeLists.txt" ]; then
  echo "usage: bash scripts/reference-fmus.sh SRC_DIR   (a Reference-FMUs source checkout)" >&2
  exit 2
fi
src=$(cd "$1" && pwd)

cmake=${CMAKE:-}
if [ -z "$cmake" ]; then
  if command -v cmake >/dev/null 2>&1; then
    cmake=cmake
  elif [ -x "$root/.venv/bin/cmake" ]; then
    cmake=$root/.venv/bin/cmake
  else
    echo "reference-fmus: no cmake (set CMAKE, or pip install cmake into .venv)" >&2
    exit 1
  fi
fi

# The sources build with -Werror; GCC >= 8 flags Resource/model.c's strncpy (bound equal
# to the buffer size) with -Wstringop-truncation, so that one warning is not an error.
cflags=${REFERENCE_FMUS_CFLAGS-}
if [ -z "${REFERENCE_FMUS_CFLAGS+x}" ] && "${CC:-cc}" --version 2>/dev/null | grep -q "Free Software Foundation"; then
  cflags=-Wno-error=stringop-truncation
fi

out=$root/target/reference-fmus
jobs=$(nproc 2>/dev/null || echo 2)
# The FMUs only (not the example programs); FMI 3 has three more models.
models2=(BouncingBall Dahlquist Feedthrough Resource Stair VanDerPol)
models3=("${models2[@]}" Clocks Roberts StateSpace)

for v in 2 3; do
  build=$out/build-fmi$v
  dest=$out/fmi$v
  echo "==> FMI $v: configure and build in $build"
  rm -rf "$build" "$dest"
  mkdir -p "$dest"
  "$cmake" -S "$src" -B "$build" -DFMI_VERSION=$v -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_FLAGS="$cflags" >/dev/null
  if [ $v = 2 ]; then models=("${models2[@]}"); else models=("${models3[@]}"); fi
  "$cmake" --build "$build" --parallel "$jobs" --target "${models[@]}" >/dev/null
  for m in "${models[@]}"; do
    cp "$build/fmus/$m.fmu" "$dest/"
    [ ! -f "$src/$m/${m}_out.csv" ] || cp "$src/$m/${m}_out.csv" "$dest/"
    # Sources with fmi-ls-ref.xml (2026 on) publish <Model>_out.csv as the "Output of the
    # default experiment", i.e. without inputs (Feedthrough's is all zeros although a
    # Feedthrough_in.csv is beside it); older ones made it with <Model>_in.csv applied.
    if [ -f "$src/$m/${m}_in.csv" ] && [ ! -f "$src/$m/fmi-ls-ref.xml" ]; then
      cp "$src/$m/${m}_in.csv" "$dest/"
    fi
  done
  echo "    $(ls "$dest"/*.fmu | wc -l) FMUs in $dest"
done

echo "==> cargo test --release -p harness --test reference_fmus"
REFERENCE_FMUS_DIR=$out cargo test --release -p harness --test reference_fmus -- --nocapture
