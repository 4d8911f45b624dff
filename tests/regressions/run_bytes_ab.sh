#!/bin/bash
# run_bytes_ab.sh A B SPEC... : fly each spec with two `sortie` binaries, `--format csv` and
# `--format json`, and compare the trajectory files and the summary byte for byte (an engine
# change meant to keep every output: docs/benchmarks.md, issue 16's swarm).
A=$1; B=$2; shift 2; n=0; bad=0
tmp=$(mktemp -d)
for f in "$@"; do
  for fmt in csv json; do
    rm -rf "$tmp/a" "$tmp/b"
    "$A" run -q --limit-samples 1e13 --format $fmt --out "$tmp/a" "$f" >"$tmp/sa" 2>&1; ra=$?
    "$B" run -q --limit-samples 1e13 --format $fmt --out "$tmp/b" "$f" >"$tmp/sb" 2>&1; rb=$?
    n=$((n + 1))
    if [ $ra != $rb ] || ! cmp -s "$tmp/sa" "$tmp/sb" || ! diff -rq "$tmp/a" "$tmp/b" >/dev/null; then
      echo "DIFFERENT $f $fmt (exit $ra, $rb)"; bad=$((bad + 1))
    fi
  done
done
rm -rf "$tmp"
echo "compared $n, different $bad"
[ $bad = 0 ]
