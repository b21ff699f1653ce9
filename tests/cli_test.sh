#!/usr/bin/env bash
# The command-line tool: exit codes, messages that name the problem, no output left on bad input,
# an existing results folder kept unless --force, a gait file round trip.
# Usage: cli_test.sh HEXO_BINARY WORK_DIR [SHARED_DATA_DIR]
set -u
hexo="$1"
work="$2"
data="${3:-}"
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fails=0
check() {  # check NAME EXPECTED_RC ACTUAL_RC
  if [ "$2" != "$3" ]; then echo "FAIL: $1: exit code $3, expected $2"; fails=$((fails + 1)); else echo "ok: $1"; fi
}
contains() {  # contains NAME FILE TEXT
  if grep -q -- "$3" "$2"; then echo "ok: $1"; else echo "FAIL: $1: '$3' not in $(cat "$2")"; fails=$((fails + 1)); fi
}

"$hexo" id --help > help.txt; check "help" 0 $?
contains "help lists the exo delay and its default" help.txt "exo-delay FLOAT:FLOAT in \[0 - 0.2\]=0.01"

"$hexo" id --out good > /dev/null; check "default run" 0 $?
[ -s good/id.csv ] && [ -s good/summary.json ]; check "default run writes id.csv and summary.json" 0 $?
[ "$(ls -A good | grep -c '\.tmp')" = 0 ]; check "no temporary files left" 0 $?

cp good/id.csv before.csv
"$hexo" id --out good 2> err.txt; check "existing results are not replaced without --force" 2 $?
contains "names --force" err.txt "force"
cmp -s before.csv good/id.csv; check "existing results untouched" 0 $?

"$hexo" id --bogus 2> err.txt; check "unknown option" 2 $?
contains "names the option" err.txt "bogus"

printf 'time,pitch_deg,hip_r_deg\n0,0,0\n' > bad.csv
"$hexo" id --gait bad.csv --out bad_out 2> err.txt; check "gait file without a column" 2 $?
contains "names the column" err.txt "knee_r_deg"
[ ! -e bad_out ]; check "no output folder on bad input" 0 $?

# a gait file made from the default run: time, pitch and the wearer's six angles (one cycle, read as a
# plain recording: no events, contacts from the feet's heights)
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; print "time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg"; next }
         { printf "%s,%s,%s,%s,%s,%s,%s,%s\n", $c["time_s"], $c["pitch_deg"], $c["human_hip_r_deg"], $c["human_knee_r_deg"], $c["human_ankle_r_deg"], $c["human_hip_l_deg"], $c["human_knee_l_deg"], $c["human_ankle_l_deg"] }' \
    good/id.csv > gait.csv
"$hexo" id --gait gait.csv --out from_file > /dev/null; check "gait file" 0 $?
rows=$(($(wc -l < from_file/id.csv) - 1))
[ "$rows" = 1000 ]; check "one output row per gait sample ($rows)" 0 $?

sed '5s/^\([^,]*\),/0.0001,/' gait.csv > shuffled.csv
"$hexo" id --gait shuffled.csv --out bad2 2> err.txt; check "time not increasing" 2 $?
contains "names the row and the time column" err.txt "column 'time'"

"$hexo" verify --replay exo --samples 60 --out verify > verify.txt; check "verify (exo replay) within the bands" 0 $?
contains "summary says within the bands" verify/summary.json '"within_paper_bands": true'
contains "summary has the torque agreement" verify/summary.json "ne_vs_dae_torque_max_abs_diff_Nm"

# OpenSim files of a real recording, with force plates (skipped without the shared data)
trial="$data/opensim_gait10dof_subject01_walk"
if [ -n "$data" ] && [ -f "$trial/IK/subject01_walk_IK.mot" ]; then
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --grf "$trial/ExperimentalData/subject01_walk_grf.mot" \
      --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 --out opensim > /dev/null; check "OpenSim motion and force files" 0 $?
  rows=$(($(wc -l < opensim/id.csv) - 1))
  [ "$rows" = 151 ]; check "one row per motion sample ($rows)" 0 $?
  contains "summary names the force file" opensim/summary.json "subject01_walk_grf.mot"
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --grf "$trial/ExperimentalData/subject01_walk_grf.mot" \
      --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 --cycle right --out right_cycle > /dev/null; check "one right cycle" 0 $?
  rows=$(($(wc -l < right_cycle/id.csv) - 1))
  # force-plate heel strikes (20 N) at 0.618 and 1.853 s: the 60 Hz samples 0.633 to 1.867 s
  [ "$rows" = 75 ]; check "the right cycle's 75 samples ($rows)" 0 $?
  contains "summary gives the cycle's time range" right_cycle/summary.json '"written_time_range_s"'
  head -n 700 "$trial/ExperimentalData/subject01_walk_grf.mot" > short_grf.mot
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --grf short_grf.mot --out short 2> err.txt; check "force file shorter than the motion" 2 $?
  contains "no output folder then either" <(ls -d short 2>/dev/null || echo absent) "absent"
  contains "says what the force file covers" err.txt "but the motion needs"
else
  echo "skipped: OpenSim files (no shared data at '$data')"
fi

# a periodic gait is one cycle already
"$hexo" id --cycle left --out periodic 2> err.txt; check "cycle selection on the periodic default gait" 2 $?
contains "says it is periodic" err.txt "periodic"

echo "$fails failed"
[ "$fails" = 0 ]
