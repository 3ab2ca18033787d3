#!/usr/bin/env bash
# Reliability campaign, bounded for CI (docs/robustness.md): fuzzing of the FMI 2 and
# FMI 3 C APIs (cargo-fuzz / libFuzzer with AddressSanitizer, 60 s per Co-Simulation
# target, 30 s per Model Exchange target), the
# valgrind memcheck of every FMU's lifecycle, and the 1e7-step soak. Budget: <= 8 min
# on 2 cores including the cargo-fuzz install and the builds. Run after `cargo test`
# (which already runs the singular-regime, thread and 1e6-step soak tests).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
FUZZ_SECONDS=${FUZZ_SECONDS:-60}
CARGO_FUZZ_VERSION=0.13.2
step() { printf '\n--> [%3ds] %s\n' "$SECONDS" "$*"; }

# cargo-fuzz uses nightly-only rustc flags (-Zsanitizer, sancov passes); no nightly
# toolchain can be fetched here, so the stable compiler is told to accept them, for the
# fuzz builds only: cargo counts RUSTC_BOOTSTRAP in its fingerprints, so exported it
# would rebuild the release workspace for the memcheck and the soak below, and again for
# every later script.
fuzz_cargo() { RUSTC_BOOTSTRAP=1 cargo fuzz "$@"; }

step "cargo-fuzz $CARGO_FUZZ_VERSION"
if ! cargo fuzz --version 2>/dev/null | grep -q "$CARGO_FUZZ_VERSION"; then
  cargo install -q cargo-fuzz --version "$CARGO_FUZZ_VERSION" --locked
fi

# FUZZ_TARGET_DIR: build directory of the fuzz targets (default: fuzz/target)
fuzz_dir=()
[ -n "${FUZZ_TARGET_DIR:-}" ] && fuzz_dir=(--target-dir "$FUZZ_TARGET_DIR")

step "build the fuzz targets (HillMuscle, AddressSanitizer)"
fuzz_cargo build -O "${fuzz_dir[@]}"

corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
fuzz() { # target seconds [cargo-fuzz options...]
  local t=$1 secs=$2
  shift 2
  mkdir -p "$corpus/$t"
  if ! fuzz_cargo run -O "${fuzz_dir[@]}" "$@" "$t" "$corpus/$t" "fuzz/seeds/$t" -- \
      -max_total_time="$secs" -max_len=2048 -print_final_stats=1 \
      >"$corpus/$t.log" 2>&1; then
    tail -n 60 "$corpus/$t.log" >&2
    echo "fuzz target $t: FINDING (artifact in fuzz/artifacts/$t; reproduce with" \
      "FMI_FUZZ_TRACE=1 cargo fuzz run $t <artifact>)" >&2
    return 1
  fi
  grep -E "^#[0-9]+[[:space:]]+DONE|stat::number_of_executed_units" "$corpus/$t.log" | sed "s/^/  $t: /"
}

step "fuzz fmi2 and fmi3 in parallel, ${FUZZ_SECONDS} s each"
fuzz fmi2 "$FUZZ_SECONDS" & p2=$!
fuzz fmi3 "$FUZZ_SECONDS" & p3=$!
rc=0
wait $p2 || rc=1
wait $p3 || rc=1
[ $rc -eq 0 ] || exit 1

step "fuzz fmi2_me and fmi3_me (Model Exchange) in parallel, $((FUZZ_SECONDS / 2)) s each"
fuzz fmi2_me $((FUZZ_SECONDS / 2)) & p2=$!
fuzz fmi3_me $((FUZZ_SECONDS / 2)) & p3=$!
wait $p2 || rc=1
wait $p3 || rc=1
[ $rc -eq 0 ] || exit 1

step "fuzz state_bytes, $((FUZZ_SECONDS / 2)) s"
fuzz state_bytes $((FUZZ_SECONDS / 2))

# The partner FMUs export the same C symbols, so each needs its own fuzz build; only
# when the budget allows it (the long campaign covers them, docs/robustness.md).
if [ "$SECONDS" -lt 270 ]; then
  for model in limb load; do
    step "fuzz fmi3 on $model, 15 s"
    fuzz fmi3 15 --no-default-features --features "$model"
  done
else
  step "partner FMUs skipped (budget), see docs/robustness.md"
fi

step "valgrind memcheck (scripts/memcheck.sh)"
bash "$root/scripts/memcheck.sh"

step "soak: 1e7 steps at 1 kHz"
if ! cargo test -q --release --test soak -- --ignored --nocapture \
    soak_1e7_steps >"$corpus/soak.log" 2>&1; then
  cat "$corpus/soak.log" >&2
  exit 1
fi
grep -E "^soak: [0-9]|max \|L|after 10000000" "$corpus/soak.log"

step "robustness campaign done"
