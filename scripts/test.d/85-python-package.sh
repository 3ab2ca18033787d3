#!/usr/bin/env bash
# The Python package (python/, docs/python.md): the wheel built with maturin 1.16 (PyPI),
# installed into a clean venv (target/python-package/venv, made anew each run, with only
# the wheel, pandas and pytest: tests/python-package/requirements.txt), and
# tests/python-package run there against the installed hillmuscle (not python/ in the
# checkout; no opensim, whose absence musculotendon_lengths must name). The set FMU is
# compared with the package tool's `--muscles subject01.osim --name X`.
#
# Build directory: the root workspace's target/ (the extension is its own cargo workspace,
# python/Cargo.toml, but shares the compiled dependencies), with HILLMUSCLE_PACKAGED
# telling python/build.rs to embed the package tool's target/fmu/fmi{2,3}/HillMuscle.fmu
# and target/release/libMuscleSet.so instead of running cargo itself (which would wait
# for this target directory's lock). Times: docs/python.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
work=$root/target/python-package
step() { printf '\n--> [%3ds] %s\n' "$SECONDS" "$*"; }

step "maturin 1.16 (build venv $work/build-venv)"
if ! "$work/build-venv/bin/maturin" --version 2>/dev/null | grep -q '^maturin 1\.16\.'; then
  python3 -m venv "$work/build-venv"
  "$work/build-venv/bin/python" -m pip install -q --disable-pip-version-check maturin==1.16.0
fi

step "the package tool's FMUs (what the wheel embeds): cargo run --release -p package -- --no-ssp"
cargo run -q --release -p package -- --no-ssp >/dev/null

export HILLMUSCLE_PACKAGED=$root/target
step "cargo fmt / clippy of the extension (python/Cargo.toml, not a root workspace member)"
cargo fmt --manifest-path python/Cargo.toml -- --check
cargo clippy -q --manifest-path python/Cargo.toml --target-dir "$root/target" --all-targets -- -D warnings

step "wheel (maturin build --release)"
t=$SECONDS
rm -rf "$work/wheels"
CARGO_TARGET_DIR=$root/target "$work/build-venv/bin/maturin" build --release \
  -m python/Cargo.toml -o "$work/wheels"
wheel_s=$((SECONDS - t))
unset HILLMUSCLE_PACKAGED

step "clean venv: the wheel, pandas, pytest"
t=$SECONDS
rm -rf "$work/venv"
python3 -m venv "$work/venv"
"$work/venv/bin/python" -m pip install -q --disable-pip-version-check \
  -r tests/python-package/requirements.txt "$work"/wheels/hillmuscle-*.whl
install_s=$((SECONDS - t))

step "reference: the package tool's subject01 set (target/python-package/reference)"
rm -rf "$work/reference"
cargo run -q --release -p package -- --muscles data/opensim/Gait10dof18musc/subject01.osim \
  --name X --out "$work/reference" >/dev/null

step "pytest tests/python-package (from $work, the installed hillmuscle)"
t=$SECONDS
mkdir -p "$work/cache"
(cd "$work" && HILLMUSCLE_REPO=$root HILLMUSCLE_PACKAGE_REFERENCE=$work/reference \
  HILLMUSCLE_CACHE_DIR=$work/cache PYTHONDONTWRITEBYTECODE=1 \
  "$work/venv/bin/python" -m pytest -q -ra -p no:cacheprovider "$root/tests/python-package")
test_s=$((SECONDS - t))
echo "85-python-package: wheel ${wheel_s} s, install ${install_s} s, tests ${test_s} s, total ${SECONDS} s"
