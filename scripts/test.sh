#!/usr/bin/env bash
# The project's one test command (README "Run every test"; .ci/run calls exactly this).
# Installs what it needs itself: Debian packages (apt-get), a Python venv with pinned
# packages (tests/python/requirements.txt), and the Rust crates (cargo).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

step() { printf '\n==> [%4ds] %s\n' "$SECONDS" "$*"; }

step "system packages"
if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
  need=()
  # libtbb12: ecospy's native library; valgrind: the memcheck run (scripts/test.d)
  for pkg in python3-venv libtbb12 valgrind; do
    dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
  done
  if [ ${#need[@]} -gt 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" || \
      echo "warning: apt-get could not install ${need[*]}" >&2
  fi
fi

step "python venv (.venv, pinned versions)"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
for req in tests/python/requirements*.txt; do
  .venv/bin/python -m pip install -q --disable-pip-version-check -r "$req"
done

step "cargo fmt / clippy"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings

step "package the FMUs (target/fmu/fmi2, target/fmu/fmi3) and the SSP packages (target/ssp)"
cargo run --release -p package

step "cargo test (unit + integration tests through the packaged FMUs)"
cargo test --workspace --release

step "pytest (fmpy, fmutool, reference implementation)"
HILLMUSCLE_REQUIRE_FMU=1 PATH="$root/.venv/bin:$PATH" .venv/bin/python -m pytest tests/python -q -ra --durations=15

# Further bounded campaigns (external masters, fuzzing, memcheck, soak, ...), one script each.
for extra in scripts/test.d/*.sh; do
  [ -e "$extra" ] || continue
  step "$extra"
  bash "$extra"
done
step "done"
