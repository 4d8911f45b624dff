#!/usr/bin/env bash
# Issue #9, item by item, against two `sortie` binaries: the one before the hardening landed
# (OLD, e.g. built from main's e052e25, the parent of the first `harden` commit) and the current
# one (NEW). Test-only: it prints a Markdown table (item | input | old | new) of what each binary
# did, measured, for docs/reliability.md. Every probe runs in its own scratch directory with a
# 20 s timeout and a 6 GiB address-space limit (so "hangs" and "exhausts memory" end).
#
#   OLD=/work/target-old/debug/sortie NEW=target/debug/sortie tests/regressions/issue9.sh
#
# Each cell is "exit N" (124 = killed by the timeout, 128+n = killed by signal n) and the first
# line of stderr that says something (or the noted stdout line), cut to 110 characters.
set -u
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
UI=$ROOT/compiler/tests/ui
OLD=${OLD:?set OLD to the pre-hardening sortie binary}
NEW=${NEW:?set NEW to the current sortie binary}
SCRATCH=$(mktemp -d /tmp/sortie-issue9.XXXXXX)
trap 'rm -rf "$SCRATCH"' EXIT

SMALL='mission "small" {
  area x -10 km .. 10 km, y -10 km .. 10 km
  duration 10 min
  step 3 s
  map { fr 0.005 /km^2 }
  uav hawk {
    start (0 km, 0 km) heading 0 deg speed 144 km/h
    speed 72 km/h .. 180 km/h  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
    guidance tps { waypoints [(5 km, 0 km)] }
  }
RULES
}'
small() { printf '%s\n' "${SMALL/RULES/$1}"; }
TRUCK_NAN='  target truck {
    start (1 km, 1 km) heading 90 deg
    speed(t) = 10 m/s
    heading(t) = 90 deg * sqrt(1 - t / 100 s)
  }'

# first informative line of a file
say() {
  grep -v -E '^\s*$|^\s*[|=]|^\s*-->|^\s*[0-9]+ \|' "$1" | head -1 | cut -c1-110 | sed 's/|/\\|/g'
}

# run_probe NAME BIN: the probe's body is the function probe_NAME, run in a fresh directory with
# S set to the binary; it prints its own summary line or leaves stderr for `say`.
run_probe() {
  local name=$1 bin=$2 d
  d=$(mktemp -d "$SCRATCH/$name.XXXX")
  (
    cd "$d" && touch Cargo.toml && mkdir -p specs golden
    ulimit -v 6291456
    S=$bin "probe_$name" >"$d/.summary" 2>"$d/.stderr"
  )
  local summary
  summary=$(head -1 "$d/.summary" | cut -c1-110 | sed 's/|/\\|/g')
  echo "${summary:-$(say "$d/.stderr")}"
}

# t CMD...: run with the timeout; print "exit N" then the command's first informative stderr line
t() {
  local rc
  timeout -s KILL 20 "$@" >.out 2>.err
  rc=$?
  [ $rc = 137 ] && rc="124 (timeout 20 s)"
  echo "exit $rc: $(say .err)$(grep -q . .err || head -c 110 .out | head -1)"
}

ROWS=()
row() { # row ITEM INPUT PROBE (ONLY=PROBE runs one probe)
  local old new
  [ -n "${ONLY:-}" ] && [ "$ONLY" != "$3" ] && return
  old=$(run_probe "$3" "$OLD")
  new=$(run_probe "$3" "$NEW")
  ROWS+=("| $1 | $2 | $old | $new |")
  echo "done: $3" >&2
}

# --- 1. Verdicts that lie ---
verdict() { echo "exit $1: $(grep -m1 -E "$2" .out | sed 's/^ *//' | cut -c1-100 | sed 's/|/\\|/g')$(say .err)"; }
probe_nan_law() { small "$TRUCK_NAN
  rule near: always [60 s, 300 s] dist(hawk, truck) <= 100 km" >specs/a.mission; "$S" check specs/a.mission >.out 2>.err; verdict $? near; }
probe_nan_signal() { small '  rule root: always sqrt(x(hawk) / 1 m) < 10000' | sed 's/start (0 km, 0 km)/start (-5 km, 0 km)/' >specs/a.mission; "$S" check specs/a.mission >.out 2>.err; verdict $? root; }
probe_empty_window() { small '  rule late: always [380 s, 400 s] ptem(hawk) > 1 /km^2' >specs/a.mission; "$S" check specs/a.mission >.out 2>.err; verdict $? late; }
probe_json_margins() { small '  rule late: always [380 s, 400 s] ptem(hawk) > 1 /km^2
  check separation(all) >= 100 m' >specs/a.mission; "$S" check specs/a.mission --format json >o.json 2>/dev/null; echo "exit $?: $(grep -c -i -E '"margin[a-z_]*": *(null|nan|inf|-inf)|: *-?(nan|inf)\b' o.json) non-finite/null margin fields in the JSON"; }

# --- 2. Bounded work ---
ui_check() { cp "$UI/$1.mission" specs/a.mission; /usr/bin/time -f '%e s, max RSS %M KiB' -o .time timeout -s KILL 20 "$S" check specs/a.mission >.out 2>.err; local rc=$?; [ $rc = 137 ] && rc="124 (timeout 20 s)"; echo "exit $rc, $(tail -1 .time): $(say .err)"; }
probe_bearing() { ui_check limit_bearing_huge; }
probe_step() { ui_check limit_step_floor; }
probe_dstep() { ui_check limit_dynamics_step_floor; }
probe_duration() { ui_check limit_duration_work; }
probe_cells() { ui_check predict_cells_memory; }
probe_ostep() { ui_check predict_output_step_work; }
probe_samples() { ui_check predict_samples_memory; }
probe_sigma() { ui_check limit_sigma_subnormal; }
probe_diffusion() { ui_check predict_diffusion_huge; }
probe_polygon() {
  { echo 'mission "poly" {'; echo '  area x -10 km .. 10 km, y -10 km .. 10 km'; echo '  duration 10 min'; echo '  step 3 s'
    echo '  map {'; echo '    fr 0.005 /km^2'; printf '    zone big polygon ['
    awk 'BEGIN{n=100000; for(i=0;i<n;i++){a=2*3.141592653589793*i/n; printf "%s(%.6f km, %.6f km)", (i?", ":""), 8+cos(a), 8+sin(a)}}'
    echo ']'; echo '  }'; echo '}'; } >specs/a.mission
  /usr/bin/time -f '%e s, max RSS %M KiB' -o .time timeout -s KILL 20 "$S" check specs/a.mission >.out 2>.err; local rc=$?; [ $rc = 137 ] && rc="124 (timeout 20 s)"; echo "exit $rc, $(tail -1 .time): $(say .err)"; }
probe_threats() {
  { echo 'mission "many" {'; echo '  area x -10 km .. 10 km, y -10 km .. 10 km'; echo '  duration 10 min'; echo '  step 3 s'; echo '  map {'; echo '    fr 0.005 /km^2'
    awk 'BEGIN{for(i=0;i<100000;i++) printf "    threat t%d gaussian { mean (%d m, %d m) sigma (1 km, 1 km) }\n", i, i%9000, int(i/11)%9000}'
    echo '  }'; echo '  uav hawk {'; echo '    start (0 km, 0 km) heading 0 deg speed 144 km/h'; echo '    speed 72 km/h .. 180 km/h  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s'; echo '    guidance tps { waypoints [(5 km, 0 km)] }'; echo '  }'; echo '}'; } >specs/a.mission
  /usr/bin/time -f '%e s, max RSS %M KiB' -o .time timeout -s KILL 20 "$S" check specs/a.mission >.out 2>.err; local rc=$?; [ $rc = 137 ] && rc="124 (timeout 20 s)"; echo "exit $rc, $(tail -1 .time): $(say .err)"; }
probe_rules() {
  small "$(awk 'BEGIN{for(i=0;i<1000000;i++) printf "  rule r%d: always x(hawk) < 100 km\n", i}')" >specs/a.mission
  /usr/bin/time -f '%e s, max RSS %M KiB' -o .time timeout -s KILL 20 "$S" check specs/a.mission >.out 2>.err; local rc=$?; [ $rc = 137 ] && rc="124 (timeout 20 s)"; echo "exit $rc, $(tail -1 .time): $(say .err)"; }
probe_devzero() { /usr/bin/time -f '%e s, max RSS %M KiB' -o .time timeout -s KILL 20 "$S" compile /dev/zero >.out 2>.err; local rc=$?; [ $rc = 137 ] && rc="124 (timeout 20 s)"; echo "exit $rc, $(tail -1 .time): $(say .err)"; }
probe_long_line() { { echo 'mission "x" {'; printf '  area x -10 km .. 10 km, y -10 km .. 10 km duration 10 min step 3 s map { fr 0.005 /km^2 } bogus '; head -c 21000000 /dev/zero | tr '\0' 'a'; echo; echo '}'; } >specs/a.mission
  timeout -s KILL 20 "$S" compile specs/a.mission >.out 2>.err; echo "exit $?, stderr $(stat -c %s .err) bytes"; }
probe_big_csv() { small '' >specs/a.mission
  { echo 't_s,x_m,y_m'; awk 'BEGIN{for(i=0;i<2500000;i++) printf "%d,0,0\n", i}'; } >hawk.csv
  /usr/bin/time -f '%e s, max RSS %M KiB' -o .time timeout -s KILL 20 "$S" check specs/a.mission --trajectories hawk.csv >.out 2>.err; local rc=$?; [ $rc = 137 ] && rc="124 (timeout 20 s)"; echo "exit $rc, $(tail -1 .time): $(say .err)"; }

# --- 3. Files ---
probe_bless_symlink() { small '  check golden "../golden/a.json" within 1 m' >specs/a.mission; echo precious >victim.txt
  python3 -c 'import os; n=int(open("/proc/sys/kernel/ns_last_pid").read()); [os.symlink("../victim.txt", "golden/.a.json.tmp-%d" % p) for p in range(n + 1, n + 400)]' 
  "$S" check specs/a.mission --bless >/dev/null 2>.err; echo "exit $?; victim.txt now: $(head -c 40 victim.txt | head -1 | cut -c1-30)"; }
probe_golden_outside() { mkdir -p proj/specs && touch proj/Cargo.toml && small '  check golden "../../outside.json" within 1 m' >proj/specs/a.mission
  "$S" check proj/specs/a.mission --bless >/dev/null 2>.err; echo "exit $?; outside.json written: $([ -e outside.json ] && echo yes || echo no); $(say .err)"; }
probe_golden_twice() { small '  check golden "../golden/same.json" within 1 m' >specs/a.mission; sed 's/"small"/"other"/; s/(5 km, 0 km)/(0 km, 5 km)/' specs/a.mission >specs/b.mission
  "$S" check specs/a.mission specs/b.mission --bless >/dev/null 2>.err; echo "exit $?; same.json holds mission $(grep -o -m1 '"mission": *"[a-z]*"' golden/same.json); $(say .err)"; }
probe_report_input() { small '' >specs/a.mission; cp specs/a.mission before
  "$S" check specs/a.mission --format markdown --report specs/a.mission >/dev/null 2>.err; echo "exit $?; spec overwritten: $(cmp -s before specs/a.mission && echo no || echo yes); $(say .err)"; }
probe_fmt_readonly() { small '' | sed 's/  duration/    duration/' >a.mission; chmod 444 a.mission; cp a.mission before
  "$S" fmt a.mission 2>.err; echo "exit $?; changed: $(cmp -s before a.mission && echo no || echo yes); $(say .err)"; }
probe_fmt_symlink() { mkdir real; small '' | sed 's/  duration/    duration/' >real/a.mission; ln -s real/a.mission link.mission
  "$S" fmt link.mission 2>.err; echo "exit $?; link.mission is $([ -L link.mission ] && echo a symlink || echo a regular file); target formatted: $(grep -q '^    duration' real/a.mission && echo no || echo yes)"; }
probe_fmt_hardlink() { small '' | sed 's/  duration/    duration/' >a.mission; ln a.mission b.mission
  "$S" fmt a.mission 2>.err; echo "exit $?; links: $(stat -c %h a.mission); b.mission formatted: $(grep -q '^    duration' b.mission && echo no || echo yes)"; }
probe_fmt_mode() { small '' | sed 's/  duration/    duration/' >a.mission; chmod 600 a.mission
  "$S" fmt a.mission 2>.err; echo "exit $?; mode after: $(stat -c %a a.mission) (was 600)"; }
probe_golden_write_fails() { small '  check golden "../golden/a.json" within 1 m' >specs/a.mission; mkdir -p golden/a.json
  "$S" check specs/a.mission --bless >/dev/null 2>.err; echo "exit $?: $(say .err)"; }
probe_run_sigint() { python3 -c '
th = "".join("    threat a%d gaussian { mean (%d km, %d km) sigma (1 km, 1 km) }\n" % (i, i * 7 % 90 - 45, i * 13 % 90 - 45) for i in range(300))
print("mission \"long\" {\n  area x -100 km .. 100 km, y -100 km .. 100 km\n  duration 6 h\n  step 0.5 s\n  map {\n    fr 0.005 /km^2\n" + th + "  }\n  uav hawk {\n    start (0 km, 0 km) heading 0 deg speed 20 m/s\n    speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s\n    guidance tps { waypoints [(90 km, 90 km)]  heading points 11  speed points 11 }\n  }\n}")' >a.mission
  # SIGTERM: a non-interactive shell starts background jobs with SIGINT ignored
  "$S" run a.mission --out out >/dev/null 2>.err & local pid=$!; sleep 1.5; kill -TERM $pid; wait $pid; local rc=$?
  echo "exit $rc; out/: $(ls -A out 2>/dev/null | tr '\n' ' ' | cut -c1-60)$([ -e out ] || echo absent)"; }

probe_run_sigterm_write() { python3 -c '
tg = "".join("  target t%d {\n    start (%d km, 0 km) heading 0 deg\n    speed(t) = 1 m/s\n    heading(t) = 0 deg\n  }\n" % (i, i) for i in range(20))
print("mission \"w\" {\n  area x -100 km .. 100 km, y -100 km .. 100 km\n  duration 6 h\n  step 1 s\n  map {\n    fr 0.005 /km^2\n  }\n" + tg + "  uav hawk {\n    start (0 km, 0 km) heading 0 deg speed 20 m/s\n    speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s\n    guidance tps { waypoints [(90 km, 90 km)]  heading points 11  speed points 11 }\n  }\n}")' >a.mission
  mkdir out; echo '{"complete": true}' >out/manifest.json
  "$S" run a.mission --out out >/dev/null 2>.err & local pid=$!
  until ls -A out | grep -q -v manifest.json || ! kill -0 $pid 2>/dev/null; do :; done; kill -TERM $pid; wait $pid; local rc=$?
  echo "exit $rc; out/ has $(ls -A out | grep -c 'csv$') csv, $(ls -A out | grep -c 'tmp') temp, manifest: $([ -e out/manifest.json ] && echo yes || echo no)"; }

# --- 4. No panic ---
probe_standoff_nan() { sed 's/heading(t) = 90 deg$/heading(t) = 90 deg * sqrt(1 - t \/ 100 s)/; /check golden/d' "$ROOT/specs/indect-standoff.mission" >specs/a.mission; t "$S" check specs/a.mission; }
probe_fmt_pipe() { for i in 1 2 3; do small '' | sed 's/  duration/    duration/' >"a$i.mission"; done
  bash -c '(sleep 0.5; "$0" fmt --check a1.mission a2.mission a3.mission 2>.err; echo $? >.rc) | true' "$S"; echo "exit $(cat .rc): $(say .err)"; }
probe_stderr_pipe() { echo 'mission "x" { bogus }' >a.mission
  bash -c '(sleep 0.5; "$0" compile a.mission 2>&1; echo $? >.rc) | true' "$S" 2>/dev/null; echo "exit $(cat .rc)"; }

# --- 5. Semantically invalid specs, flags, formats ---
ui_compile() { cp "$UI/$1.mission" a.mission; t "$S" compile a.mission; }
for u in window_after_duration altitude_negative waypoint_outside_area rendezvous_outside_area predict_band_swapped predict_weights_negative predict_alpha_out_of_range predict_clearance_negative predict_diffusion_zero limit_fr_subnormal target_speed_negative target_speed_nan target_speed_infinite target_start_speed_negative target_speed_law_constant_negative; do
  eval "probe_ui_$u() { ui_compile $u; }"
done
probe_from_outside() { cp "$UI/predict_from_outside_grid.mission" a.mission; "$S" compile a.mission >/dev/null 2>.err; local c=$?; timeout -s KILL 60 "$S" check a.mission >/dev/null 2>.err2; echo "compile exit $c, check exit $?: $(say .err2)"; }
probe_missing_traj() { small '' >a.mission; t "$S" check a.mission --trajectories hawk.csv; }
probe_header_csv() { small '' >a.mission; echo 't_s,x_m,y_m' >hawk.csv; t "$S" check a.mission --trajectories hawk.csv; }
probe_bom() { { printf '\xef\xbb\xbf'; small ''; } >a.mission; t "$S" compile a.mission; }
probe_backtick() { small '' | sed 's/mission "small"/mission "x` <img src=y onerror=alert(1)> `"/' >a.mission
  "$S" check a.mission --format markdown >r.md 2>.err; echo "exit $?; report line: $(grep -m1 'img' r.md | cut -c1-70)"; }

row "1 NaN passes" 'target law `90 deg * sqrt(1 - t / 100 s)`, rule on `dist(hawk, truck)`' nan_law
row "1 NaN passes" '`always sqrt(x(hawk) / 1 m) < 10000`, hawk from x = -5 km' nan_signal
row "1 empty window" '`always [380 s, 400 s] ptem(hawk) > 1 /km^2`, hawk done at ~125 s' empty_window
row "1 non-finite margins" 'empty-window rule + `separation(all)` of one UAV, `--format json`' json_margins
row "2 bounded work" '`bearing 1e20 deg`' bearing
row "2 bounded work" '`step 1e-9 s`' step
row "2 bounded work" '`dynamics step 1e-9 s`' dstep
row "2 bounded work" '`duration 1e9 s`' duration
row "2 bounded work" 'prediction `cells (2000, 2000, 250)`' cells
row "2 bounded work" 'prediction `output step 0.001 s`' ostep
row "2 bounded work" 'prediction `samples 10000000`' samples
row "2 bounded work" 'a 100,000-vertex polygon' polygon
row "2 bounded work" '100,000 threats' threats
row "2 bounded work" '1,000,000 rules' rules
row "2 bounded work" '`sigma (3 km, 1e-320 km)`' sigma
row "2 bounded work" '`diffusion 1e300 m^2/s`' diffusion
row "2 bounded work" 'a 2.5·10⁶-row `--trajectories` CSV' big_csv
row "2 bounded work" '`/dev/zero` as the spec' devzero
row "2 bounded work" 'a 21 MB line with an error' long_line
row "3 files" '`--bless` with `golden/.a.json.tmp-PID` symlinks planted' bless_symlink
row "3 files" 'golden `../../outside.json` (leaves the project)' golden_outside
row "3 files" 'two specs blessing one golden' golden_twice
row "3 files" '`--report` equal to the spec' report_input
row "3 files" '`fmt` a read-only file' fmt_readonly
row "3 files" '`fmt` through a symlink' fmt_symlink
row "3 files" '`fmt` a file with 2 hard links' fmt_hardlink
row "3 files" '`fmt` a mode-600 file' fmt_mode
row "3 files" 'golden write fails (the golden path is a directory)' golden_write_fails
row "3 files" 'SIGTERM 1.5 s into `run --out out` (6 h flight)' run_sigint
row "3 files" 'SIGTERM as the first of 21 files appears (an old manifest in `out/`)' run_sigterm_write
row "4 no panic" 'indect-standoff with the truck heading `90 deg * sqrt(1 - t / 100 s)`' standoff_nan
row "4 no panic" '`fmt --check` on 3 files, stdout closed' fmt_pipe
row "4 no panic" '`compile bad 2>&1`, pipe closed' stderr_pipe
for u in window_after_duration altitude_negative waypoint_outside_area rendezvous_outside_area predict_band_swapped predict_weights_negative predict_alpha_out_of_range predict_clearance_negative predict_diffusion_zero limit_fr_subnormal target_speed_negative target_speed_nan target_speed_infinite target_start_speed_negative target_speed_law_constant_negative; do
  row "5 semantic" "ui \`$u\`" "ui_$u"
done
row "5 compile/check agree" 'ui `predict_from_outside_grid`: `compile` then `check`' from_outside
row "5 flags" 'missing `--trajectories hawk.csv` (a vehicle of the spec)' missing_traj
row "5 formats" 'header-only trajectory CSV' header_csv
row "5 formats" 'a UTF-8 BOM before the spec' bom
row "5 formats" 'mission name with a backtick and `<img …>`, Markdown report' backtick

echo "| item | input | old (e052e25) | new |"
echo "|---|---|---|---|"
printf '%s\n' "${ROWS[@]}"
