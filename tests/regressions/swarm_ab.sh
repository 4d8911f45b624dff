#!/bin/bash
# swarm_ab.sh ROUNDS "ARGS" BIN... : `perf stat -e task-clock BIN ARGS` of each binary in turn,
# ROUNDS times, then each binary's median CPU time (docs/benchmarks.md, issue 16's swarm; BIN
# is a copy of engine/examples/swarm_flight, ARGS e.g. "1000 1" or "1000 1 nodec").
rounds=$1; shift; args=$1; shift
for i in $(seq "$rounds"); do for b in "$@"; do
  # shellcheck disable=SC2086
  perf stat -x, -e task-clock "$b" $args 2>&1 >/dev/null | awk -F, -v b="$(basename "$b")" '/task-clock/{print b, $1}'
done; done | python3 -c '
import sys, collections, statistics
d = collections.defaultdict(list)
for l in sys.stdin:
    b, v = l.split(); d[b].append(float(v))
for b, v in d.items():
    print(f"{b}: median {statistics.median(v):.1f} ms  all {[round(x) for x in v]}")
'
