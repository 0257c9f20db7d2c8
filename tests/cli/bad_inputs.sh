#!/usr/bin/env bash
# The bad-input and interruption battery, against the real executable.
#   tests/cli/bad_inputs.sh [SPREADLAB] [SOURCE_DIR]
# Bad input: exit status 2, exactly one line on stderr "spreadlab: error: ..." naming the file,
# key or line and what is wrong, and nothing written (the output directory does not exist).
# Output paths: under a file, under /proc -> 2. Full disk (a 4 KiB tmpfs, when this user may
# mount one): exit 1 (a failure, not bad input) with one line naming the file and "No space
# left on device", and no temporary file left behind.
# Runs (a tiny ci.toml case, ~10 s): SIGTERM -> checkpoint, exit 3; --resume -> the same
# state_hash as an uninterrupted run; SIGKILL after a checkpoint -> --resume from that
# checkpoint, same state_hash, and every file of the run directory readable (analyze works);
# SIGTERM while pouring -> the pour saved, exit 3; the same command continues it, same hash.
# Environment: SPREADLAB_CACHE (bed cache; default a folder under the work dir),
# CLI_SKIP_RUNS=1 skips the run part, CLI_KEEP=1 keeps the work dir.
set -u
EXE=$(realpath "${1:-build/bin/spreadlab}")
SRC=$(realpath "${2:-$(dirname "$0")/../..}")
WORK=$(mktemp -d "${TMPDIR:-/tmp}/spreadlab-cli.XXXXXX")
export SPREADLAB_CACHE=${SPREADLAB_CACHE:-$WORK/cache}
TFS=""
cleanup() {
  [ -n "$TFS" ] && umount "$TFS" 2>/dev/null
  [ "${CLI_KEEP:-0}" = 1 ] && echo "work dir kept: $WORK" || rm -rf "$WORK"
}
trap cleanup EXIT
cd "$WORK" || exit 1

PASS=0
FAIL=0
ok() { PASS=$((PASS + 1)); echo "ok   $1"; }
bad() { FAIL=$((FAIL + 1)); echo "FAIL $1"; [ -n "${2:-}" ] && echo "     $2"; }

# expect CODE PATTERN OUTDIR NAME -- CMD...: exit status CODE, exactly one stderr line matching
# the extended regex PATTERN (prefix "spreadlab: " always), OUTDIR (if not "-") not created.
expect() {
  local code=$1 pat=$2 out=$3 name=$4
  shift 5
  "$@" >"$WORK/stdout" 2>"$WORK/stderr" </dev/null
  local rc=$?
  local lines
  lines=$(grep -c . "$WORK/stderr")
  local msg
  msg=$(head -c 400 "$WORK/stderr" | tr '\n' '|')
  if [ "$rc" != "$code" ]; then
    bad "$name" "exit $rc, expected $code; stderr: $msg"
  elif [ "$lines" != 1 ]; then
    bad "$name" "$lines stderr lines, expected 1: $msg"
  elif ! grep -Eq "^spreadlab: .*($pat)" "$WORK/stderr"; then
    bad "$name" "message does not match /$pat/: $msg"
  elif [ "$out" != "-" ] && [ -e "$out" ]; then
    bad "$name" "$out was created: $(ls -A "$out" | head -5 | tr '\n' ' ')"
  else
    ok "$name: $(head -1 "$WORK/stderr" | cut -c1-150)"
  fi
}
E2() { expect 2 "$@"; }

CI="$SRC/assets/scenes/ci.toml"
TINY=(--set powder.clumps=80 --set run.layer_length_over_D=6 --set run.analysis_length_over_D=4
      --set output.checkpoint_minutes=0.002)  # 0.12 s: a quiet machine finishes this run in seconds

# ---------------------------------------------------------------- scene files
printf '[blade\ngap_over_D = 2.0\n' >syntax.toml
E2 'syntax.toml:1: TOML syntax error' out "scene: syntax error" -- "$EXE" run syntax.toml --out out
printf '[blade]\ngap_over_D = "wide"\n' >type.toml
E2 "type.toml:2: key 'blade.gap_over_D': must be a number" out "scene: wrong type" -- "$EXE" run type.toml --out out
printf '[powder]\nclumps = 2.5\n' >type_int.toml
E2 "type_int.toml:2: key 'powder.clumps': must be an integer" out "scene: float for an integer" -- "$EXE" run type_int.toml --out out
printf '[blade]\ngap_over_D = -1.0\n' >range.toml
E2 "range.toml:2: key 'blade.gap_over_D': value -1.0 out of range" out "scene: out of range" -- "$EXE" run range.toml --out out
printf '[blade]\nspeed = nan\n' >nan.toml
E2 "nan.toml:2: key 'blade.speed': must be finite" out "scene: NaN" -- "$EXE" run nan.toml --out out
printf '[blade]\nspeed = inf\n' >inf.toml
E2 "inf.toml:2: key 'blade.speed': must be finite" out "scene: inf" -- "$EXE" run inf.toml --out out
printf '[blade]\ngap_ovr_D = 2.0\n' >unknown.toml
E2 "unknown.toml:2: unknown key 'blade.gap_ovr_D' \(did you mean 'blade.gap_over_D'\?\)" out "scene: unknown key, did you mean" -- "$EXE" run unknown.toml --out out
printf '[bladee]\nspeed = 0.1\n' >section.toml
E2 "section.toml:1: unknown section \[bladee\] \(did you mean 'blade'\?\)" out "scene: unknown section" -- "$EXE" run section.toml --out out
printf '[zzzzzz]\nq = 1\n' >section2.toml
E2 "section2.toml:1: unknown section \[zzzzzz\]" out "scene: unknown section, nothing close" -- "$EXE" run section2.toml --out out
printf '\x00\xff\xfe garbage' >binary.toml
E2 "binary.toml:1: TOML syntax error" out "scene: binary garbage" -- "$EXE" run binary.toml --out out
E2 "missing.toml: cannot open scene file" out "scene: missing file" -- "$EXE" run missing.toml --out out
E2 "--set blade.speed=fast: key 'blade.speed': must be a number" out "--set: wrong type" -- "$EXE" run "$CI" --set blade.speed=fast --out out
E2 "--set blade.sped=0.1: unknown key 'blade.sped' \(did you mean 'blade.speed'\?\)" out "--set: unknown key, did you mean" -- "$EXE" run "$CI" --set blade.sped=0.1 --out out
E2 "--set blade.speed: expected KEY=VALUE" out "--set: no value" -- "$EXE" run "$CI" --set blade.speed --out out
E2 "key 'run.seed': value -3.0 out of range" out "--set: out of range" -- "$EXE" run "$CI" --set run.seed=-3 --out out
E2 "--set run.spatial_order=maybe: key 'run.spatial_order': must be a boolean" out "--set: not a boolean" -- "$EXE" run "$CI" --set run.spatial_order=maybe --out out
E2 "--order: bogus not in \{morton,settled\}" - "bench: unknown --order" -- "$EXE" bench --order bogus
# effects the LAMMPS deck cannot express are refused before anything is poured or written
E2 "key 'contact.liquid_volume': capillary bridges have no LAMMPS equivalent" out "export lammps: capillary" -- "$EXE" export lammps "$CI" --set contact.liquid_volume=1e-17 --out out
E2 "key 'air.viscosity_multiplier': air drag .* has no LAMMPS equivalent" out "export lammps: air drag" -- "$EXE" export lammps "$CI" --set air.viscosity_multiplier=1 --out out

# ---------------------------------------------------------------- layer.csv (patches)
printf 'x,y,z,volume\n1e-3,1e-5,1e-5,9e-14\n2e-3,2e-5,1e-5,9e-14\n3e-3,3e-5,1e-5,9e-14\n' >good_layer.csv
printf 'x,y,volume\n1,2,3\n' >l_missing.csv
E2 "l_missing.csv:1: missing column z \(header is 'x,y,volume'\)" out "layer.csv: missing column" -- "$EXE" patches l_missing.csv --gap-over-D 2 --out out
printf 'x,y,z,volume\n1e-3,1e-5,1e-5,9e-14\n2e-3,abc,1e-5,9e-14\n' >l_text.csv
E2 "l_text.csv:3: column 2 \(y\): 'abc' is not a number" out "layer.csv: non-numeric cell" -- "$EXE" patches l_text.csv --gap-over-D 2 --out out
printf 'x,y,z,volume\n1e-3,nan,1e-5,9e-14\n' >l_nan.csv
E2 "l_nan.csv:2: column 2 \(y\): 'nan' is not finite" out "layer.csv: NaN cell" -- "$EXE" patches l_nan.csv --gap-over-D 2 --out out
printf 'x,y,z,volume\n1e-3,1e-5,1e-5\n' >l_short.csv
E2 "l_short.csv:2: 3 cells, the header has 4" out "layer.csv: short row" -- "$EXE" patches l_short.csv --gap-over-D 2 --out out
printf 'x,y,z,volume\n1e-3,1e-5,,9e-14\n' >l_empty_cell.csv
E2 "l_empty_cell.csv:2: column 3 \(z\): empty cell" out "layer.csv: empty cell" -- "$EXE" patches l_empty_cell.csv --gap-over-D 2 --out out
: >l_empty.csv
E2 "l_empty.csv: empty file" out "layer.csv: empty file" -- "$EXE" patches l_empty.csv --gap-over-D 2 --out out
printf 'x,y,z,volume\n1e-3,1e-5,1e-5,-9e-14\n' >l_negvol.csv
E2 "l_negvol.csv:2: .*volume" out "layer.csv: negative volume" -- "$EXE" patches l_negvol.csv --gap-over-D 2 --out out
E2 "no_such_layer.csv: cannot open" out "layer.csv: missing file" -- "$EXE" patches no_such_layer.csv --gap-over-D 2 --out out
E2 "gap" out "layer.csv: gap at or below the critical gap" -- "$EXE" patches good_layer.csv --gap-over-D 1.0 --out out

# ---------------------------------------------------------------- flow.csv (jams)
printf 't_start,t_end,mass\n0,1e-5,1e-9\n1e-5,2e-5,0\n2e-5,3e-5,2e-9\n' >good_flow.csv
printf 't_start,mass\n0,1\n' >f_missing.csv
E2 "f_missing.csv:1: missing column t_end \(header is 't_start,mass'\)" out "flow.csv: missing column" -- "$EXE" jams f_missing.csv --t0 1e-3 --out out
printf 't_start,t_end,mass\n0,1e-5,heavy\n' >f_text.csv
E2 "f_text.csv:2: column 3 \(mass\): 'heavy' is not a number" out "flow.csv: non-numeric cell" -- "$EXE" jams f_text.csv --t0 1e-3 --out out
: >f_empty.csv
E2 "f_empty.csv: empty file" out "flow.csv: empty file" -- "$EXE" jams f_empty.csv --t0 1e-3 --out out
printf 't_start,t_end,mass\n' >f_header.csv
E2 "f_header.csv:1: no data rows" out "flow.csv: header only" -- "$EXE" jams f_header.csv --t0 1e-3 --out out
printf 't_start,t_end,mass\n1e-5,2e-5,0\n0,1e-5,1e-9\n2e-5,3e-5,0\n' >f_order.csv
E2 "f_order.csv:3: .*order" out "flow.csv: windows out of order" -- "$EXE" jams f_order.csv --t0 1e-3 --out out
printf 't_start,t_end,mass\n0,1e-5,1e-9\n0.5e-5,1.5e-5,0\n1.5e-5,2.5e-5,0\n' >f_overlap.csv
E2 "f_overlap.csv:3: .*overlap" out "flow.csv: overlapping windows" -- "$EXE" jams f_overlap.csv --t0 1e-3 --out out
printf 't_start,t_end,mass\n0,1e-5,1e-9\n2e-5,1e-5,0\n' >f_backwards.csv
E2 "f_backwards.csv:3: .*t_end" out "flow.csv: t_end before t_start" -- "$EXE" jams f_backwards.csv --t0 1e-3 --out out
printf 't_start,t_end,mass\n0,1e-5,-1e-9\n' >f_negmass.csv
E2 "f_negmass.csv:2: .*mass" out "flow.csv: negative mass" -- "$EXE" jams f_negmass.csv --t0 1e-3 --out out

# ---------------------------------------------------------------- observations (gap diagnose)
# Each is refused before any simulation runs (the cache stays empty): a guard of `timeout` so a
# check that lets a bad file through fails here instead of running a diagnosis.
obs() { printf '{"observations":[{"observable":"%s","gap_over_D":%s,"speed":%s,"value":0.9%s}]}' "$@"; }
obs heap_volume 1.5 0.08 ',"sigma":0.1' >o_unknown.json
obs coverage 1.5 0.08 '' >o_nosigma.json
obs coverage 1.5 0.08 ',"sigma":-0.1' >o_negsigma.json
obs coverage 60 0.08 ',"sigma":0.1' >o_cannot.json
obs coverage 1.5 -0.08 ',"sigma":0.1' >o_speed.json
GD=(gap diagnose --scene "$CI" --cache "$WORK/gap-bad-cache" --out out)
E2 "o_unknown.json: observations\[0\] \(heap_volume\): unknown observable \(known: deposited_volume_per_area" out "observations: unknown observable" -- timeout 60 "$EXE" "${GD[@]}" --real o_unknown.json
E2 "o_nosigma.json: observations\[0\] \(coverage\): missing \"sigma\"" out "observations: missing sigma" -- timeout 60 "$EXE" "${GD[@]}" --real o_nosigma.json
E2 "o_negsigma.json: observations\[0\] \(coverage\): \"sigma\" is negative" out "observations: negative sigma" -- timeout 60 "$EXE" "${GD[@]}" --real o_negsigma.json
E2 "o_cannot.json: observations\[0\]: the scene cannot run gap_over_D=60" out "observations: a gap the scene cannot run" -- timeout 60 "$EXE" "${GD[@]}" --real o_cannot.json
E2 "o_speed.json: observations\[0\] \(coverage\): \"speed\" must be > 0" out "observations: a negative speed" -- timeout 60 "$EXE" "${GD[@]}" --real o_speed.json
obs coverage 1.5 0.08 ',"sigma":0.1' >o_good.json
E2 "--noise-pool: 'wide' is neither 'pooled' nor a number of degrees of freedom >= 0" out "gap diagnose: a bad --noise-pool" -- timeout 60 "$EXE" "${GD[@]}" --real o_good.json --noise-pool wide
E2 "--noise-pool: '-3' is neither 'pooled' nor a number" out "gap diagnose: a negative --noise-pool" -- timeout 60 "$EXE" "${GD[@]}" --real o_good.json --noise-pool -3
E2 "--likelihood: cauchy not in" out "gap diagnose: an unknown --likelihood" -- timeout 60 "$EXE" "${GD[@]}" --real o_good.json --likelihood cauchy
E2 "--likelihood student-t and --huber-k 2: two robust misfits at once" out "gap diagnose: Student's t and Huber together" -- timeout 60 "$EXE" "${GD[@]}" --real o_good.json --likelihood student-t --huber-k 2
E2 "--confirm-candidates: Value 50 not in range 0 to 20" out "gap diagnose: too many --confirm-candidates" -- timeout 60 "$EXE" "${GD[@]}" --real o_good.json --confirm-candidates 50
obs coverage 1.5 0.08 ',"sigma":0.1,"sigma_dof":-2' >o_negdof.json
E2 "o_negdof.json: observations\[0\] \(coverage\): \"sigma_dof\" \(degrees of freedom\) is negative" out "observations: negative sigma_dof" -- timeout 60 "$EXE" "${GD[@]}" --real o_negdof.json
GP=(gap power --scene "$CI" --cache "$WORK/gap-bad-cache" --out out)
E2 "gap power --strength 'stiffness=abc': 'abc' is not a number" out "gap power: a strength not a number" -- timeout 60 "$EXE" "${GP[@]}" --strength stiffness=abc
E2 "gap power --strength: unknown effect 'stiff' \(known: rolling_resistance" out "gap power: an unknown effect" -- timeout 60 "$EXE" "${GP[@]}" --strength stiff=3
E2 "gap power --strength stiffness: 30 is outside its range \[0.3, 10\]" out "gap power: a strength out of range" -- timeout 60 "$EXE" "${GP[@]}" --strength stiffness=30
E2 "gap power --strength 'stiffness': expected NAME=S1,S2" out "gap power: a strength without values" -- timeout 60 "$EXE" "${GP[@]}" --strength stiffness
E2 "gap power --observables: unknown observable 'heap_volume' \(known: deposited_volume_per_area" out "gap power: an unknown observable" -- timeout 60 "$EXE" "${GP[@]}" --observables coverage,heap_volume
E2 "gap selftest --observables: unknown observable 'heap_volume' \(known: deposited_volume_per_area" out "gap selftest: an unknown observable" -- timeout 60 "$EXE" gap selftest --scene "$CI" --cache "$WORK/gap-bad-cache" --observables coverage,heap_volume --out out
if [ -e "$WORK/gap-bad-cache" ] && [ -n "$(ls -A "$WORK/gap-bad-cache" 2>/dev/null)" ]; then
  bad "observations: no simulation ran for a bad file" "$(ls "$WORK/gap-bad-cache" | head -3 | tr '\n' ' ')"
else
  ok "observations: no simulation ran for a bad file"
fi

# ---------------------------------------------------------------- commands and options
# Known gap (app/main.cpp): CLI11 answers an unknown command with "A subcommand is required",
# which does not name the word; exit 2 and one line are checked, the wording is reported.
expect 2 "frobnicate|A subcommand is required" - "unknown command" -- "$EXE" frobnicate
grep -q frobnicate "$WORK/stderr" || echo "GAP  unknown command: the message does not name 'frobnicate' (app/main.cpp)"
E2 "--frob" out "unknown option" -- "$EXE" run "$CI" --frob --out out
E2 "--gap-over-D" out "missing required option" -- "$EXE" patches good_layer.csv --out out
E2 "--t0" out "option value not a number" -- "$EXE" jams good_flow.csv --t0 soon --out out
E2 "--threads" out "negative thread count" -- "$EXE" run "$CI" --threads -2 --out out
E2 "--set-list run.sed=1,2: unknown key 'run.sed' \(did you mean 'run.seed'\?\)" out "sweep: unknown key" -- "$EXE" sweep "$CI" --set-list run.sed=1,2 --out out
E2 "key 'blade.gap_over_D': value -2.0 out of range" out "sweep: a bad value in the list" -- "$EXE" sweep "$CI" --set-list blade.gap_over_D=2.0,-2.0 --out out
E2 "listed twice" out "sweep: a value listed twice" -- "$EXE" sweep "$CI" --set-list run.seed=1,1 --out out
E2 "also swept" out "sweep: --set of a swept key" -- "$EXE" sweep "$CI" --set-list run.seed=1,2 --set run.seed=3 --out out
E2 "--set-list" out "sweep: no --set-list" -- "$EXE" sweep "$CI" --out out

# ---------------------------------------------------------------- output paths
echo "a file" >afile
E2 "afile/sub: cannot create directory" - "output under a file (patches)" -- "$EXE" patches good_layer.csv --gap-over-D 2 --out afile/sub
E2 "afile/run: cannot create directory" - "output under a file (run)" -- "$EXE" run "$CI" "${TINY[@]}" --out afile/run
E2 "afile/sw: cannot create directory" - "output under a file (sweep)" -- "$EXE" sweep "$CI" --set-list run.seed=1,2 --out afile/sw
E2 "/proc/spreadlab-cli-test: cannot create directory" /proc/spreadlab-cli-test "output under /proc" -- "$EXE" jams good_flow.csv --t0 1e-3 --out /proc/spreadlab-cli-test
if [ "$(id -u)" != 0 ]; then
  mkdir ro && chmod 555 ro
  E2 "ro/out: cannot create directory" ro/out "output in a read-only directory" -- "$EXE" jams good_flow.csv --t0 1e-3 --out ro/out
fi

# ---------------------------------------------------------------- full disk
mkdir -p tfs
if mount -t tmpfs -o size=4k tmpfs tfs 2>/dev/null; then
  TFS=$WORK/tfs
  head -c 1048576 /dev/zero >tfs/fill 2>/dev/null  # fill it up
  expect 1 "tfs/out/(jams.json|jams.csv|[a-z_.]+): write failed: No space left on device" - "full disk (jams)" -- "$EXE" jams good_flow.csv --t0 1e-3 --out tfs/out
  if ls tfs/out 2>/dev/null | grep -q '\.tmp\.'; then bad "full disk: no temporary file left" "$(ls tfs/out)"; else ok "full disk: no temporary file left"; fi
  expect 1 "scene.toml: write failed: No space left on device" - "full disk (run)" -- "$EXE" run "$CI" "${TINY[@]}" --out tfs/run
  if ls tfs/run 2>/dev/null | grep -q '\.tmp\.'; then bad "full disk (run): no temporary file left" "$(ls tfs/run)"; else ok "full disk (run): no temporary file left"; fi
  umount tfs && TFS=""
else
  echo "skip full disk: cannot mount a tmpfs here (not root / no CAP_SYS_ADMIN)"
fi

# ---------------------------------------------------------------- runs: SIGTERM, SIGKILL, resume
hash_of() { sed -n 's/.*"state_hash": *"\([0-9a-fA-F]*\)".*/\1/p' "$1/summary.json" 2>/dev/null | head -1; }
wait_for() {  # wait_for FILE PID SECONDS: until FILE exists (0) or PID exits / time runs out (1)
  local i=0
  while [ $i -lt $(($3 * 10)) ]; do
    [ -e "$1" ] && return 0
    kill -0 "$2" 2>/dev/null || return 1
    sleep 0.1
    i=$((i + 1))
  done
  return 1
}
if [ "${CLI_SKIP_RUNS:-0}" != 1 ]; then
  T0=$SECONDS
  if "$EXE" run "$CI" "${TINY[@]}" --quiet --out full >full.log 2>&1; then
    H=$(hash_of full)
    ok "uninterrupted run: state hash $H ($((SECONDS - T0)) s)"
  else
    bad "uninterrupted run" "$(tail -3 full.log)"
    H=none
  fi

  # SIGTERM after the first periodic checkpoint.
  "$EXE" run "$CI" "${TINY[@]}" --out term >term.log 2>&1 &
  PID=$!
  if wait_for term/checkpoint.bin $PID 120; then
    kill -TERM $PID
    wait $PID
    rc=$?
    if [ $rc = 3 ] && [ -s term/checkpoint.bin ] && [ ! -e term/summary.json ] && grep -q "checkpoint written" term.log; then
      ok "SIGTERM: exit 3, checkpoint written, no summary"
    else
      bad "SIGTERM: exit 3, checkpoint written" "exit $rc; $(tail -2 term.log | tr '\n' '|')"
    fi
    if "$EXE" run "$CI" "${TINY[@]}" --resume --out term >term_resume.log 2>&1 && grep -q "resuming at step [1-9]" term_resume.log; then
      if [ "$(hash_of term)" = "$H" ]; then ok "SIGTERM + --resume: same state hash as uninterrupted ($H)"; else bad "SIGTERM + --resume: same state hash" "$(hash_of term) != $H"; fi
    else
      bad "SIGTERM + --resume completes" "$(tail -3 term_resume.log | tr '\n' '|')"
    fi
  else
    wait $PID
    bad "SIGTERM: run reached its first checkpoint" "$(tail -3 term.log | tr '\n' '|')"
  fi

  # SIGTERM while pouring (the bed not cached): the pour is saved (exit 3), and the same
  # command continues it to the uninterrupted run's state hash.
  "$EXE" run "$CI" "${TINY[@]}" --set bed.cache=false --out pour >pour.log 2>&1 &
  PID=$!
  i=0
  while [ $i -lt 1200 ] && kill -0 $PID 2>/dev/null && ! ls "$SPREADLAB_CACHE"/beds/*.partial >/dev/null 2>&1; do
    sleep 0.1
    i=$((i + 1))
  done
  kill -TERM $PID 2>/dev/null
  wait $PID
  rc=$?
  if [ $rc = 3 ] && ls "$SPREADLAB_CACHE"/beds/*.partial >/dev/null 2>&1 && grep -q "interrupted while pouring" pour.log; then
    ok "SIGTERM while pouring: exit 3, the pour saved"
    if "$EXE" run "$CI" "${TINY[@]}" --set bed.cache=false --out pour >pour2.log 2>&1 && grep -q "continuing the pour" pour2.log &&
       [ "$(hash_of pour)" = "$H" ] && ! ls "$SPREADLAB_CACHE"/beds/*.partial >/dev/null 2>&1; then
      ok "pour continued: same state hash as uninterrupted ($H), partial removed"
    else
      bad "pour continued: same state hash" "$(hash_of pour) vs $H; $(tail -2 pour2.log | tr '\n' '|')"
    fi
  else
    bad "SIGTERM while pouring: exit 3, pour saved" "exit $rc; $(tail -2 pour.log | tr '\n' '|')"
  fi

  # SIGKILL after a periodic checkpoint: no signal handler runs.
  "$EXE" run "$CI" "${TINY[@]}" --out kill >kill.log 2>&1 &
  PID=$!
  if wait_for kill/checkpoint.bin $PID 120; then
    # at once: the tiny run may finish (and remove its checkpoint) within a second
    kill -KILL $PID
    wait $PID 2>/dev/null
    if "$EXE" run "$CI" "${TINY[@]}" --resume --out kill >kill_resume.log 2>&1 && grep -q "resuming at step [1-9]" kill_resume.log; then
      if [ "$(hash_of kill)" = "$H" ]; then ok "SIGKILL + --resume from the last checkpoint: same state hash ($H)"; else bad "SIGKILL + --resume: same state hash" "$(hash_of kill) != $H"; fi
    else
      bad "SIGKILL + --resume completes" "$(tail -3 kill_resume.log | tr '\n' '|')"
    fi
    # Every file readable: the run's own reader (analyze) over all of it, and the scene.
    if "$EXE" analyze kill >kill_analyze.log 2>&1 && "$EXE" run kill/scene.toml --set blade.speed=fast --out x 2>&1 | grep -q "blade.speed"; then
      ok "SIGKILL: every file of the resumed run is readable (analyze, scene.toml)"
    else
      bad "SIGKILL: files readable" "$(tail -3 kill_analyze.log | tr '\n' '|')"
    fi
    if [ -e kill/checkpoint.bin ]; then bad "SIGKILL: checkpoint removed at the end"; else ok "SIGKILL: checkpoint removed at the end"; fi
  else
    wait $PID
    bad "SIGKILL: run reached its first checkpoint" "$(tail -3 kill.log | tr '\n' '|')"
  fi

  # sweep: two seeds side by side (child processes, --threads 1 each), analyze of each, the
  # cross-run analyses; seed 1 is the uninterrupted run above (same hash: thread count does not
  # matter); a rerun skips the finished runs and their analyses.
  T0=$SECONDS
  if "$EXE" sweep "$CI" --set-list run.seed=1,2 "${TINY[@]}" --jobs 2 --out sw >sweep.log 2>&1 &&
     [ -s "sw/run.seed=2/summary.json" ] && [ -s "sw/run.seed=1/analysis/summary.json" ] &&
     [ -s sw/sweep_summary.json ] && [ -s sw/sweep.json ] && [ -s "sw/logs/run.seed=2.log" ]; then
    ok "sweep: 2 runs, analyses, cross-run files ($((SECONDS - T0)) s)"
  else
    bad "sweep: 2 runs, analyses, cross-run files" "$(tail -5 sweep.log | tr '\n' '|')"
  fi
  if [ "$(hash_of "sw/run.seed=1")" = "$H" ]; then ok "sweep: run.seed=1 has the uninterrupted run's hash"; else bad "sweep: run.seed=1 hash" "$(hash_of "sw/run.seed=1") != $H"; fi
  if "$EXE" sweep "$CI" --set-list run.seed=1,2 "${TINY[@]}" --jobs 2 --out sw >sweep2.log 2>&1 &&
     [ "$(grep -c 'finished earlier, skipped' sweep2.log)" = 2 ] && ! grep -q 'analyzing' sweep2.log; then
    ok "sweep: a rerun skips the finished runs and analyses"
  else
    bad "sweep: rerun skips" "$(tail -5 sweep2.log | tr '\n' '|')"
  fi
  E2 "was run with other scene values" - "sweep: a changed --set for existing runs" -- "$EXE" sweep "$CI" --set-list run.seed=1,2 "${TINY[@]}" --set blade.speed=0.2 --out sw

  # A corrupt checkpoint is bad input, not a crash.
  mkdir -p corrupt
  head -c 100 /dev/urandom >corrupt/checkpoint.bin
  E2 "checkpoint" - "corrupt checkpoint: --resume refuses" -- "$EXE" run "$CI" "${TINY[@]}" --resume --quiet --out corrupt
  E2 "no checkpoint" - "--resume without a checkpoint" -- "$EXE" run "$CI" "${TINY[@]}" --resume --quiet --out nothing_here

  # gap: the pipeline end to end with real runs of the tiny case (--fidelity paper: the scene as
  # given): a blind selftest trial (cohesion hidden; 2 gaps, the second withheld), then a user's
  # path: one measured run, gap observe, gap diagnose (the model runs come from the cache).
  GT=(--scene "$CI" "${TINY[@]}" --fidelity paper --effects cohesion --grid 1 --replicates 1
      --baseline-replicates 2 --jobs 2 --cache "$WORK/gap-cache")
  T0=$SECONDS
  if "$EXE" gap selftest "${GT[@]}" --trials 1 --truth-replicates 1 --gaps 1.5 2.0 --out gst >gst.log 2>&1 &&
     grep -q '"n_trials": 1' gst/selftest.json && grep -q '"hidden_effect": "cohesion"' gst/selftest.json &&
     [ -s gst/trial1/report.md ] && [ -s gst/trial1/gap_map.png ] && [ -s gst/trial1/gap_report.json ]; then
    ok "gap selftest: one blind trial with real runs ($((SECONDS - T0)) s): $(tail -1 gst.log | cut -c1-90)"
  else
    bad "gap selftest: one blind trial with real runs" "$(tail -5 gst.log | tr '\n' '|')"
  fi
  T0=$SECONDS
  if "$EXE" run "$CI" "${TINY[@]}" --set material.cohesion_multiplier=8 --set run.seed=77 --quiet --out greal >greal.log 2>&1 &&
     "$EXE" gap observe greal --out gobs.json >gobs.log 2>&1 && grep -q '"observable": "coverage"' gobs.json &&
     "$EXE" gap diagnose "${GT[@]}" --real gobs.json --out gdiag >gdiag.log 2>&1 &&
     grep -q '"best_effect"' gdiag/gap_report.json && grep -q '^## 1. Where does the gap lie' gdiag/report.md &&
     grep -q '^## 2. Which unmodelled effect causes it' gdiag/report.md && grep -q '^## 3. How far does the gap shrink' gdiag/report.md; then
    ok "gap observe + diagnose of a measured run ($((SECONDS - T0)) s): $(tail -1 gdiag.log | cut -c1-90)"
  else
    bad "gap observe + diagnose of a measured run" "$(tail -3 gobs.log gdiag.log greal.log 2>/dev/null | tr '\n' '|')"
  fi

  # validate: a report from the run, then the same report from its archive alone (the run folder
  # moved away), and the archive plus the run counted once.
  FIND="$SRC/tests/fixtures/paper-findings.json"
  if "$EXE" analyze greal >val.log 2>&1 && "$EXE" validate greal --findings "$FIND" --out val1 >>val.log 2>&1 &&
     ls val1/validation/runs/*/archive.json >/dev/null 2>&1 && mv greal greal-away &&
     "$EXE" validate val1/validation/runs --findings "$FIND" --out val2 >>val.log 2>&1 &&
     cmp -s val1/validation/findings.csv val2/validation/findings.csv && cmp -s val1/validation/values.csv val2/validation/values.csv &&
     mv greal-away greal && "$EXE" validate val1/validation/runs greal --findings "$FIND" --out val3 >val3.log 2>&1 &&
     grep -q "is the same run as" val3.log && [ "$(wc -l <val3/validation/deposit.csv)" = 2 ]; then
    ok "validate: the report regenerates from its archive alone; archive + run count once"
  else
    bad "validate: the report regenerates from its archive alone" "$(tail -3 val.log val3.log 2>/dev/null | tr '\n' '|')"
  fi
fi

echo "cli battery: $PASS passed, $FAIL failed"
[ $FAIL = 0 ]
