#!/bin/sh
# Studies over MPI ranks on this machine: the 200-run study and the dispatch rate with runs that
# simulate nothing, on 1 process with 1 and 2 threads and on 2 ranks (each 1 thread).
#   bench/sweep_mpi.sh [build]
set -eu
build=${1:-build}
here=$(dirname "$0")
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {  # run LABEL RUNS COMMAND...: wall time and runs/s
  label=$1 runs=$2; shift 2
  start=$(date +%s.%N)
  "$@" > /dev/null
  end=$(date +%s.%N)
  echo "$label" "$runs" "$start" "$end" | awk '{t = $4 - $3; printf "%-40s %7.2f s  %9.1f runs/s\n", $1, t, $2 / t}'
}
for study in paper_200 instant_100k; do
  runs=200; extra=""
  [ "$study" = instant_100k ] && runs=100000 && extra=--test-instant-runs
  run "$study/1-thread" $runs "$build/flotilla" sweep "$here/studies/$study.json" --out "$work/a$study" --no-plots $extra
  run "$study/2-threads" $runs "$build/flotilla" sweep "$here/studies/$study.json" --out "$work/b$study" --no-plots --threads 2 $extra
  run "$study/2-ranks" $runs mpirun -n 2 --oversubscribe "$build/flotilla" sweep "$here/studies/$study.json" --out "$work/c$study" --no-plots $extra
  run "$study/2-ranks,rank-0-dispatch-only" $runs mpirun -n 2 --oversubscribe "$build/flotilla" sweep "$here/studies/$study.json" \
    --out "$work/d$study" --no-plots --rank0-threads 0 $extra
  cmp "$work/a$study/results.csv" "$work/c$study/results.csv"
  cmp "$work/a$study/results.csv" "$work/d$study/results.csv"
done
echo "results.csv identical on 1 thread and 2 ranks"
