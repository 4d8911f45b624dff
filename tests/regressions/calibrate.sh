#!/usr/bin/env bash
# Calibration of the compiler's work and memory estimate (compiler/src/limits.rs) against the
# real cost of `sortie check` on this machine: wall time and peak resident memory measured by
# /usr/bin/time (GNU time, %e and %M). The estimate is read from the compiler's own refusal
# (E0501/E0502 with --limit-samples 1 --limit-memory 1), so nothing here re-implements it.
# Prints a Markdown table for docs/reliability.md. Test-only.
#
#   S=target/release/sortie tests/regressions/calibrate.sh [SPEC…]
set -u
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
S=${S:?set S to a sortie binary}
W=$(mktemp -d /tmp/sortie-calibrate.XXXXXX)
trap 'rm -rf "$W"' EXIT

# gen NAME DURATION STEP THREATS UAVS TARGETS: a TPS mission scaled along each axis.
gen() {
  local f=$W/$1.mission
  {
    echo "mission \"$1\" {"
    echo '  area x -50 km .. 50 km, y -50 km .. 50 km'
    echo "  duration $2"
    echo "  step $3"
    echo '  map {'
    echo '    fr 0.005 /km^2'
    awk -v n="$4" 'BEGIN{for(i=0;i<n;i++) printf "    threat t%d gaussian { mean (%d m, %d m) sigma (1 km, 1 km) }\n", i, (i*7919)%40000-20000, (i*104729)%40000-20000}'
    echo '  }'
    awk -v n="$6" 'BEGIN{for(i=0;i<n;i++) printf "  target g%d {\n    start (%d km, -40 km) heading 90 deg\n    speed(t) = 2 m/s\n    heading(t) = 90 deg\n  }\n", i, i-20}'
    awk -v n="$5" 'BEGIN{for(i=0;i<n;i++) printf "  uav u%d {\n    start (-45 km, %d km) heading 0 deg speed 30 m/s\n    speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s\n    guidance tps { waypoints [(45 km, %d km)] }\n  }\n", i, i-20, i-20}'
    echo '  rule r: always x(u0) < 49 km'
    echo '}'
  } >"$f"
  echo "$f"
}
# bbgrid NX NY NZ SAMPLES OUTSTEP: bb-delivery with another grid / draws / output step.
bbgrid() {
  local f=$W/bb-$1x$2x$3-n$4-o$5.mission
  sed -e "s/cells (200, 200, 250)/cells ($1, $2, $3)/" -e "s/samples 400/samples $4/" \
      -e "s/output step 120 s/output step $5 s/" -e '/check golden/d' "$ROOT/specs/bb-delivery.mission" >"$f"
  echo "$f"
}

SPECS=("$@")
if [ ${#SPECS[@]} = 0 ]; then
  for f in "$ROOT"/specs/*.mission; do SPECS+=("$f"); done
  SPECS+=("$(gen base "10 min" "1 s" 1 1 0)")
  SPECS+=("$(gen steps-x10 "100 min" "1 s" 1 1 0)")
  SPECS+=("$(gen steps-x100 "1000 min" "1 s" 1 1 0)")
  SPECS+=("$(gen threats-100 "10 min" "1 s" 100 1 0)")
  SPECS+=("$(gen threats-1000 "10 min" "1 s" 1000 1 0)")
  SPECS+=("$(gen uavs-10 "10 min" "1 s" 1 10 0)")
  SPECS+=("$(gen uavs-40 "10 min" "1 s" 1 40 0)")
  SPECS+=("$(gen targets-40-long "1000 min" "1 s" 1 1 40)")
  SPECS+=("$(bbgrid 100 100 100 400 120)")
  SPECS+=("$(bbgrid 200 200 250 2000 30)")
  SPECS+=("$(bbgrid 300 300 250 400 120)")
fi

to_bytes() { # "512 MiB" / "4.0 GiB" / "123 B"
  awk '{v=$1; u=$2; if(u=="GiB") v*=1073741824; else if(u=="MiB") v*=1048576; printf "%.0f", v}'
}

echo "| spec | est. work (samples) | est. memory | measured time (s) | measured peak RSS | RSS / est. memory | time per 10⁹ est. samples (s) |"
echo "|---|---|---|---|---|---|---|"
for f in "${SPECS[@]}"; do
  name=$(basename "$f" .mission)
  dir=$(dirname "$f")
  err=$("$S" compile "$f" --limit-samples 1 --limit-memory 1 2>&1 >/dev/null)
  work=$(grep -o -m1 'needs about [0-9.e+]* samples' <<<"$err" | awk '{print $3}')
  mem=$(grep -o -m1 'needs about [0-9.e+]* [GMK]*i*B of memory' <<<"$err" | sed 's/needs about //; s/ of memory//')
  membytes=$(to_bytes <<<"$mem")
  ( cd "$dir" && /usr/bin/time -f '%e %M' -o "$W/time" timeout -s KILL 120 "$S" check "$f" >/dev/null 2>"$W/err" )
  rc=$?
  read -r secs kib <"$W/time" 2>/dev/null || { secs=?; kib=0; }
  tail -1 "$W/time" | grep -q ' ' && read -r secs kib < <(tail -1 "$W/time")
  rss=$((kib * 1024))
  ratio=$(awk -v r="$rss" -v m="$membytes" 'BEGIN{ if (m > 0) printf "%.2f", r/m; else print "-" }')
  per=$(awk -v s="$secs" -v w="$work" 'BEGIN{ if (w > 0) printf "%.2f", s/(w/1e9); else print "-" }')
  note=""; [ "$rc" != 0 ] && [ "$rc" != 1 ] && note=" (exit $rc)"
  echo "| $name$note | $work | $mem | $secs | $((kib / 1024)) MiB | $ratio | $per |"
done
