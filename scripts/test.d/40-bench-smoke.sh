#!/usr/bin/env bash
# Smoke run of the issue-4 benchmark (scripts/bench.sh --quick): few repetitions, N <= 100
# instances, no OpenSim; with the test venv (.venv: fmpy, numpy, scipy). Checks that the
# pipeline runs end to end and writes its report; it asserts no timing. < 1 minute here.
# Then the muscle-set smoke run (scripts/bench.sh --sets --quick): Set1.fmu and Set10.fmu
# built (about 10 s each), N = 1, 10 stepped for 0.1 s (< 1 s); < 1 minute.
set -euo pipefail
cd "$(dirname "$0")/../.."
py=${BENCH_PYTHON:-.venv/bin/python}
out=target/bench/smoke
rm -rf "$out"
mkdir -p "$(dirname "$out")"
# Build first, outside the time limit: on a fresh 2-core machine compiling hillbench takes
# longer than the whole smoke run. The limits only catch a hang (the runs take 15-60 s).
cargo build --release -q -p bench -p package
BENCH_PYTHON=$py BENCH_OUT=$out timeout 600 bash scripts/bench.sh --quick >"$out.log" 2>&1 || {
  tail -40 "$out.log"
  exit 1
}
for f in contenders.json work.json scale.json summary.json report.md; do
  [ -s "$out/$f" ] || { echo "bench smoke: $out/$f missing" >&2; tail -40 "$out.log"; exit 1; }
done
grep -A4 '^## Targets' "$out/report.md"
echo "bench smoke: ok ($out/report.md)"

sets_out=target/bench/smoke-sets
rm -rf "$sets_out"
BENCH_OUT=$sets_out timeout 600 bash scripts/bench.sh --sets --quick >"$sets_out.log" 2>&1 || {
  tail -40 "$sets_out.log"
  exit 1
}
[ -s "$sets_out/sets.json" ] || { echo "bench smoke: $sets_out/sets.json missing" >&2; tail -40 "$sets_out.log"; exit 1; }
grep '^| 10 | hard | jumps | 1 | set ' "$sets_out/sets.md"
echo "bench smoke: muscle sets ok ($sets_out/sets.md)"
