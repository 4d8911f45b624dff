#!/bin/bash
# ab.sh ROUNDS BIN... : perf stat -r 40 of each binary in turn, ROUNDS times; task-clock, faults, wall
# Test-only (docs/benchmarks.md, issue 16 whole-process compile): /tmp/big.mission is
# sortie_dsl::testing::generated_spec(10_000, 100) written to a file.
R=$1; shift
for r in $(seq $R); do
  for b in "$@"; do
    out=$(perf stat -r 40 -e task-clock,page-faults $b compile --limit-samples 1e11 /tmp/big.mission 2>&1 >/dev/null)
    tc=$(echo "$out" | awk '/task-clock/{print $1}'); pf=$(echo "$out" | awk '/page-faults/{print $1}'); el=$(echo "$out" | awk '/elapsed/{print $1*1000}')
    printf "round %d %-28s task-clock %6s ms  faults %5s  wall %6.1f ms  load %s\n" $r $(basename $b) $tc $pf $el "$(cut -d' ' -f1 /proc/loadavg)"
  done
done
