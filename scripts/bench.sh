#!/usr/bin/env bash
# Issue-4 benchmark: HillMuscle (harness FMI 2/3, fmpy) against OpenSim 4.6 and scipy,
# solver work per communication step, and 1..1000 muscle instances — one run, one machine.
#
#   bash scripts/bench.sh            full run (installs a venv with opensim==4.6 in
#                                    target/bench/venv; results in results/bench/)
#   bash scripts/bench.sh --quick    smoke run: few repetitions, no OpenSim, N <= 100
#   bash scripts/bench.sh --sets [--quick]
#                                    muscle-set FMUs only (docs/performance.md, "Many
#                                    muscles in one FMU"): TOML tables of N = 1, 10, 100,
#                                    1000 muscles (--quick: 1, 10) in target/bench/sets,
#                                    SetN.fmu built for N <= BENCH_SETS_MAX_N (default
#                                    100; build times logged), then hillbench sets;
#                                    results in $BENCH_OUT/sets.{json,md}
#
# Environment: BENCH_OUT (default results/bench), BENCH_VENV (default target/bench/venv),
# BENCH_PYTHON (use this interpreter instead of creating the venv, e.g. .venv/bin/python
# for the smoke run).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
quick=()
sets=0
for a in "$@"; do
  case $a in
    --quick) quick=(--quick) ;;
    --sets) sets=1 ;;
    *) echo "bench.sh: unknown argument $a" >&2; exit 2 ;;
  esac
done
out=${BENCH_OUT:-$root/results/bench}
mkdir -p "$out"

if [ "$sets" = 1 ]; then
  tables=$root/target/bench/sets
  echo "==> hillbench and the muscle tables ($tables)"
  cargo build --release -q -p bench
  bin=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')/release/hillbench
  "$bin" set-tables "$tables" "${quick[@]}"
  : >"$out/sets_build.txt"
  # HillMuscle.fmu (the separate instances and the reference) and one SetN.fmu per table;
  # every package run also rebuilds Gait10dof18musc (its default set).
  # BENCH_SETS_MAX_N (default 100): Set1000 is not built by default, its rustc needs
  # more than 24 GB (docs/performance.md).
  max_n=${BENCH_SETS_MAX_N:-100}
  [ "${#quick[@]}" -gt 0 ] && max_n=10
  ns=()
  for n in 1 10 100 1000; do
    t=$tables/set$n.toml
    if [ "$n" -gt "$max_n" ] || [ ! -f "$t" ]; then continue; fi
    ns+=("$n")
    t0=$(date +%s.%N)
    cargo run --release -q -p package -- --muscles "$t" --name "Set$n" >/dev/null
    echo "package Set$n.fmu: $(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$t0" "$(date +%s.%N)") s wall" | tee -a "$out/sets_build.txt"
  done
  echo "==> machine"
  { lscpu | head -20; echo; uname -srm; rustc --version; } >"$out/sets_machine.txt"
  echo "==> hillbench sets $out ${quick[*]:-}"
  HILLBENCH_SET_N=$(IFS=,; echo "${ns[*]}") HILLBENCH_SET_TABLES=$tables \
    "$bin" sets "$out" "${quick[@]}" | tee "$out/sets.md"
  exit 0
fi

echo "==> package the FMUs (target/fmu) and build hillbench"
cargo run --release -q -p package >/dev/null
cargo build --release -q -p bench
bin=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')/release/hillbench

if [ -n "${BENCH_PYTHON:-}" ]; then
  py=$BENCH_PYTHON
else
  venv=${BENCH_VENV:-$root/target/bench/venv}
  echo "==> python venv $venv (bench/python/requirements.txt: opensim==4.6, fmpy, numpy, scipy, matplotlib)"
  [ -x "$venv/bin/python" ] || python3 -m venv "$venv"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r bench/python/requirements.txt
  py=$venv/bin/python
fi

echo "==> machine"
{ lscpu | head -20; echo; uname -srm; rustc --version; "$py" --version; } | tee "$out/machine.txt"

echo "==> Rust half: hillbench all $out ${quick[*]:-}"
"$bin" all "$out" "${quick[@]}"

echo "==> Python half: fmpy, scipy, OpenSim, errors, ratios, report"
"$py" bench/python/bench.py "$out" "${quick[@]}"
echo "report: $out/report.md   plot: $out/work_precision.png"
