#!/usr/bin/env bash
# Issue-4 benchmark: HillMuscle (harness FMI 2/3, fmpy) against OpenSim 4.6 and scipy,
# solver work per communication step, and 1..1000 muscle instances — one run, one machine.
#
#   bash scripts/bench.sh            full run (installs a venv with opensim==4.6 in
#                                    target/bench/venv; results in results/bench/)
#   bash scripts/bench.sh --quick    smoke run: few repetitions, no OpenSim, N <= 100
#   bash scripts/bench.sh --sets [--quick]
#                                    muscle-set FMUs only (docs/batched.md): TOML tables
#                                    of N = 1, 10, 100, 1000, 10,000 muscles (--quick: 1,
#                                    10) in target/bench/sets, Gait10dof18musc repeated
#                                    (SetN) and random parameters (HardN), packaged for
#                                    N <= BENCH_SETS_MAX_N (default 10000; times logged),
#                                    then hillbench sets: every chunk path (off, scalar,
#                                    avx2, avx512) and separate instances; results in
#                                    $BENCH_OUT/sets.{json,md}
#   bash scripts/bench.sh --set-scale
#                                    packaging and running big sets (issue 17): N = 1000
#                                    and 10,000 (BENCH_SCALE_N) packaged with the prebuilt
#                                    set library (wall time and peak memory of the package
#                                    tool), then loaded, instantiated and run 1 s at 1 kHz;
#                                    results in $BENCH_OUT/set_scale.md
#
# Environment: BENCH_OUT (default results/bench), BENCH_VENV (default target/bench/venv),
# BENCH_PYTHON (use this interpreter instead of creating the venv, e.g. .venv/bin/python
# for the smoke run).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
quick=()
sets=0
scale=0
for a in "$@"; do
  case $a in
    --quick) quick=(--quick) ;;
    --sets) sets=1 ;;
    --set-scale) scale=1 ;;
    *) echo "bench.sh: unknown argument $a" >&2; exit 2 ;;
  esac
done
out=${BENCH_OUT:-$root/results/bench}
mkdir -p "$out"

if [ "$scale" = 1 ]; then
  ns=${BENCH_SCALE_N:-1000,10000}
  tables=$root/target/bench/scale
  fmus=$root/target/bench/fmu
  cargo build --release -q -p bench -p package -p muscle-set-fmu
  tdir=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')/release
  HILLBENCH_SET_N=$ns "$tdir/hillbench" set-tables "$tables"
  { echo "Packaging (the package tool alone, --no-build: the set library is prebuilt):"; echo
    echo "| N | wall [s] | peak memory [MB] | FMU size [MB] |"; echo "|---|---|---|---|"; } >"$out/set_scale_package.md"
  for n in ${ns//,/ }; do
    /usr/bin/time -f "%e %M" -o "$out/time.$n" "$tdir/package" --no-build \
      --muscles "$tables/set$n.toml" --name "Set$n" --out "$fmus" >/dev/null
    read -r wall kb <"$out/time.$n"; rm -f "$out/time.$n"
    size=$(python3 -c "import os,sys; print(f'{os.path.getsize(sys.argv[1]) / 1e6:.1f}')" "$fmus/fmi2/Set$n.fmu")
    echo "| $n | $wall | $((kb / 1024)) | $size |" | tee -a "$out/set_scale_package.md"
  done
  HILLBENCH_SET_N=$ns HILLBENCH_SET_TABLES=$tables HILLBENCH_SET_FMUS=$fmus \
    "$tdir/hillbench" set-scale "$out"
  { cat "$out/set_scale_package.md"; echo; echo "Running (fmi-import, FMI 2, one core):"; echo
    cat "$out/set_scale.md"; } >"$out/set_scale_report.md"
  cat "$out/set_scale_report.md"
  exit 0
fi

if [ "$sets" = 1 ]; then
  tables=$root/target/bench/sets
  echo "==> hillbench and the muscle tables ($tables)"
  cargo build --release -q -p bench
  bin=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')/release/hillbench
  "$bin" set-tables "$tables" "${quick[@]}"
  : >"$out/sets_build.txt"
  # One SetN.fmu and HardN.fmu per N around the prebuilt set library (no compiler per
  # set); BENCH_SETS_MAX_N (default 10000) limits N.
  max_n=${BENCH_SETS_MAX_N:-10000}
  [ "${#quick[@]}" -gt 0 ] && max_n=10
  ns=()
  for n in 1 10 100 1000 10000; do
    if [ "$n" -gt "$max_n" ] || [ ! -f "$tables/set$n.toml" ]; then continue; fi
    ns+=("$n")
    # the Gait10dof18musc repetition (Set) and the random-parameter table (Hard)
    for kind in set:Set hard:Hard; do
      t=$tables/${kind%%:*}$n.toml name=${kind##*:}$n
      t0=$(date +%s.%N)
      cargo run --release -q -p package -- --muscles "$t" --name "$name" >/dev/null
      echo "package $name.fmu: $(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$t0" "$(date +%s.%N)") s wall" | tee -a "$out/sets_build.txt"
    done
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
