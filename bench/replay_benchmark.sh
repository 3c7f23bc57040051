#!/usr/bin/env bash
# bench/replay_benchmark.sh [OUT]: the runs the replay page's targets name, then their pages in
# headless Chromium (bench/replay_browser.mjs): the paper's run; a generated lattice of 1,000
# vessels (10 s, a sample every 0.1 s); one of 100,000 vessels (0.2 s, a sample every 0.02 s:
# its run alone takes minutes). OUT defaults to a temporary directory.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-$(mktemp -d "${TMPDIR:-/tmp}/flotilla_replay_bench.XXXXXX")}"
mkdir -p "$out"
flotilla=build/flotilla
$flotilla run scenes/paper_four_usv.xml --no-plots --out "$out/paper" >/dev/null
for n in 1000 100000; do
  [ -f "$out/lattice_$n.xml" ] || $flotilla generate --vessels $n --shape lattice --out "$out/lattice_$n.xml" >/dev/null
done
[ -f "$out/fleet_1000/replay.html" ] || $flotilla run "$out/lattice_1000.xml" --duration 10 --sample-period 0.1 --threads 2 --no-plots --out "$out/fleet_1000" >/dev/null
if [ ! -f "$out/fleet_100000/replay.html" ]; then
  /usr/bin/time -f "100,000 vessels: the run with its replay took %e s, %M kB" \
    $flotilla run "$out/lattice_100000.xml" --duration 0.2 --sample-period 0.02 --threads 2 --no-plots --out "$out/fleet_100000" >/dev/null
  /usr/bin/time -f "100,000 vessels: flotilla replay took %e s, %M kB" $flotilla replay "$out/fleet_100000" >/dev/null
fi
node bench/replay_browser.mjs "$out/paper" "$out/fleet_1000" "$out/fleet_100000"
