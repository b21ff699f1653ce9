#!/usr/bin/env bash
# The command-line tool: exit codes, messages that name the problem, no output left on bad input,
# an existing results folder kept unless --force, a gait file round trip.
# Usage: cli_test.sh HEXO_BINARY WORK_DIR [SHARED_DATA_DIR [MODELS_DIR]]
set -u
hexo="$1"
work="$2"
data="${3:-}"
models="${4:-}"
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

# a recording shorter than one gait cycle: half of it holds at most one right heel strike
head -n 501 gait.csv > half.csv
"$hexo" id --gait half.csv --cycle right --out half 2> err.txt; check "recording shorter than one cycle" 2 $?
contains "says no complete cycle" err.txt "no complete right gait cycle"
[ ! -e half ]; check "no output folder for it" 0 $?

# the same recording with a lab's own column names, the knees as flexion (the opposite sign), read
# through a column map: the same results
awk -F, 'function neg(x) { return substr(x, 1, 1) == "-" ? substr(x, 2) : "-" x }  # textually: no rounding
         BEGIN { OFS = "," } NR == 1 { print "t_s,trunk,hipR,kneeFlexR,ankleR,hipL,kneeFlexL,ankleL"; next }
         { $4 = neg($4); $7 = neg($7); print }' gait.csv > lab.csv
"$hexo" id --gait lab.csv --time-column t_s --angle-unit deg --column pitch=trunk --column hip_r=hipR --column knee_r=-kneeFlexR \
    --column ankle_r=ankleR --column hip_l=hipL --column knee_l=-kneeFlexL --column ankle_l=ankleL --out mapped > /dev/null
check "gait file with a column map" 0 $?
cmp -s mapped/id.csv from_file/id.csv; check "the column map gives the same results as hexo's own names" 0 $?
contains "summary records the map" mapped/summary.json '"knee_r=-kneeFlexR"'

sed '5s/^\([^,]*\),/0.0001,/' gait.csv > shuffled.csv
"$hexo" id --gait shuffled.csv --out bad2 2> err.txt; check "time not increasing" 2 $?
contains "names the row and the time column" err.txt "column 'time'"

"$hexo" verify --replay exo --samples 60 --out verify > verify.txt; check "verify (exo replay) within the bands" 0 $?
contains "summary says within the bands" verify/summary.json '"within_paper_bands": true'
contains "summary has the torque agreement" verify/summary.json "ne_vs_dae_torque_max_abs_diff_Nm"
contains "summary has the ground's share of the weight" verify/summary.json "ground_share_of_weight"
if grep -q "WARNING" verify.txt; then echo "FAIL: the default gait's reference is said not to walk"; fails=$((fails + 1)); else echo "ok: no warning on the default gait"; fi
# the issue's default scenario: wearer and exo torque-driven, the residual support the reference's own
"$hexo" verify --samples 100 --out verify_both > verify_both.txt; check "verify (full replay) within the bands" 0 $?
contains "says how the support acts" verify_both.txt "residual support: the reference's elements"
contains "says how far the support departed" verify_both.txt "residual support in the replay: departed from the reference's by at most"
python3 - verify_both/summary.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
c = s["residual_support"]["replay_change"]
ok = (s["parameters"]["replay_support"] == "same" and c["pitch_moment_max_abs_Nm"] < 1 and c["base_force_max_abs_N"] < 1
      and s["max_abs_angle_error_deg"] < 0.1 and not c["support_corrected_the_replay"] and c["largest_fraction_of_peak"] < 0.01)
print(("ok" if ok else "FAIL") + ": summary: the support departed by under 1 N m and 1 N, every error under 0.1 deg: " + json.dumps(c))
sys.exit(0 if ok else 1)
PY
[ $? = 0 ] || fails=$((fails + 1))
# verify.csv: reference and replay side by side; the replay that tracks the angles tracks the
# strap forces and the ground reactions too (to 1 N of strap forces up to about 40 N, to 0.5 % of
# the ground forces' peak of about 2 kN at the heel impacts)
python3 - verify_both/verify.csv <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ref = [c for c in rows[0] if c.endswith(("_Fx_N", "_Fy_N")) and "_ref_" in c]
straps = [c for c in ref if c.startswith("strap_")]
feet = [c for c in ref if c.startswith("grf_")]
diff = lambda cols: max(abs(float(r[c]) - float(r[c.replace("_ref_", "_sim_")])) for r in rows for c in cols)
peak = max(abs(float(r[c])) for r in rows for c in feet)
ok = len(straps) == 8 and len(feet) == 8 and diff(straps) < 1 and diff(feet) < 0.005 * peak and peak > 500
print(("ok" if ok else "FAIL") + f": verify.csv: {len(straps) // 2} straps, {len(feet) // 2} feet, replay - reference at most {diff(straps):.3g} N (straps), {diff(feet):.3g} N (feet, peak {peak:.0f} N)")
sys.exit(0 if ok else 1)
PY
[ $? = 0 ] || fails=$((fails + 1))
# the exo replay with an exo thigh 10 % too heavy in the Newton-Euler model: the straps to the
# wearer who follows the reference keep its angles near the band's edge, the support says it corrected
"$hexo" verify --replay exo --samples 100 --wrong-mass-link E_thigh_r --out verify_exo_mass > verify_exo_mass.txt
contains "a wrong exo mass in the exo replay: the support warns" verify_exo_mass.txt "WARNING: the residual support departed by more than 5 % of its peak"
contains "summary: the support corrected the replay" verify_exo_mass/summary.json '"support_corrected_the_replay": true'
"$hexo" verify --samples 60 --replay-support recorded --out verify_recorded > /dev/null; check "full replay with the support recorded (open loop): outside the bands" 1 $?
contains "summary: recorded, no change given" verify_recorded/summary.json '"replay_change": null'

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
  # the verifier on the real right cycle: the force plates give only the events (heel strikes at
  # 0.618 and 1.853 s: the 60 Hz samples 0.633 to 1.867 s)
  "$hexo" verify --gait "$trial/IK/subject01_walk_IK.mot" --grf "$trial/ExperimentalData/subject01_walk_grf.mot" \
      --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 --cycle right --replay exo --out verify_real > verify_real.txt
  rc=$?
  [ "$rc" = 0 ] || [ "$rc" = 1 ]; check "verify on the real right cycle runs to the end (exit $rc)" 0 $?
  contains "says which cycle" verify_real.txt "right cycle 0.6333"
  contains "summary names the recording" verify_real/summary.json "subject01_walk_IK.mot"
  contains "summary gives the time range" verify_real/summary.json '"time_range_s"'
  # on Table 2's segments the subject's measured pelvis path lifts the feet off the ground: the
  # residual support carries the body, and the verifier says so
  contains "warns that the reference is not walking" verify_real.txt "WARNING: the residual support carries most of the weight"
  if [ -n "$models" ] && [ -f "$models/subject01_exo.urdf" ]; then
    # on the subject's own segments the feet carry the body, and the exo's replay holds
    "$hexo" verify --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" \
        --grf "$trial/ExperimentalData/subject01_walk_grf.mot" --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 \
        --cycle right --replay exo --out verify_subject > verify_subject.txt
    check "subject model, real right cycle, exo replay within the bands" 0 $?
    if grep -q WARNING verify_subject.txt; then echo "FAIL: subject model: $(grep WARNING verify_subject.txt)"; fails=$((fails + 1)); else echo "ok: subject model: the reference walks"; fi
    # the subject's model describes its torso and the recording has lumbar_extension: hexo id turns
    # the torso; a column map can name the lumbar column, and a missing one is an error
    "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 \
        --input-cutoff 6 --out id_torso > id_torso.txt
    check "subject model, kinematics only" 0 $?
    contains "says the torso turns" id_torso.txt "torso: the recorded lumbar angle turns the model's torso"
    contains "summary says so too" id_torso/summary.json '"torso_motion": "the recorded lumbar angle'
    "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 \
        --input-cutoff 6 --column lumbar=lumbar_extension --out id_torso_mapped > /dev/null
    cmp -s id_torso/id.csv id_torso_mapped/id.csv; check "lumbar=lumbar_extension by the column map: the same results" 0 $?
    "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --column lumbar=trunk_lean \
        --out id_torso_bad 2> err.txt
    check "a mapped lumbar column that is not there" 2 $?
    contains "names it" err.txt "missing column 'trunk_lean' (mapped to lumbar by --column)"
    # every complete cycle, one file each: the force plates' heel strikes give one right (0.633 to
    # 1.867 s: 75 samples) and one left cycle (1.250 to 2.467 s: 74 samples) in this recording
    "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" \
        --grf "$trial/ExperimentalData/subject01_walk_grf.mot" --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 \
        --cycle each --out id_each > id_each.txt
    check "--cycle each" 0 $?
    rows_r=$(($(wc -l < id_each/id_right_1.csv) - 1)); rows_l=$(($(wc -l < id_each/id_left_1.csv) - 1))
    [ "$rows_r" = 75 ] && [ "$rows_l" = 74 ]; check "one file per cycle, 75 and 74 samples ($rows_r, $rows_l)" 0 $?
    [ ! -e id_each/id_right_2.csv ] && [ ! -e id_each/id_left_2.csv ]; check "no incomplete cycle written" 0 $?
    contains "summary lists the cycles" id_each/summary.json '"file": "id_left_1.csv"'
    "$hexo" verify --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --cycle each --out verify_each 2> err.txt
    check "verify --cycle each" 2 $?
    contains "says verify takes one cycle" err.txt "hexo verify verifies one cycle"
    contains "no output folder then" <(ls -d verify_each 2>/dev/null || echo absent) "absent"
  fi
  head -n 700 "$trial/ExperimentalData/subject01_walk_grf.mot" > short_grf.mot
  # gait events given as times (here the force plates' 20 N events), instead of detecting them
  "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 \
      --events right_strike=0.6183,1.8533 --events right_off=1.41 --events left_strike=1.2467,2.46 --events left_off=0.7883,2.0183 \
      --out events > events.txt; check "--events" 0 $?
  contains "says where the events come from" events.txt "gait events from --events: double support"
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --events right_strike=9 --out events_bad 2> err.txt
  check "an event outside the recording" 2 $?
  contains "names the event and the recording's span" err.txt "--events 'right_strike=9': 9 s is outside the recording (0 to 2.5 s)"
  # detected events that walking cannot have are warned of (Table 2's legs on the subject's angles)
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 --out events_odd > events_odd.txt
  contains "warns of implausible detected events" events_odd.txt "WARNING: the gait events found from the feet's heights are implausible"
  # a pelvis path without the hip axis's place in the pelvis frame: an input error, not kilonewton-metres
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --out no_offset 2> err.txt; check "pelvis path without --pelvis-to-hip" 2 $?
  contains "names the option" err.txt "give --pelvis-to-hip X Y"
  "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --ignore-pelvis-path --out ignored > ignored.txt; check "--ignore-pelvis-path" 0 $?
  contains "the motion is fitted to the feet" ignored.txt "motion fitted to the model"
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --grf short_grf.mot --out short 2> err.txt; check "force file shorter than the motion" 2 $?
  contains "no output folder then either" <(ls -d short 2>/dev/null || echo absent) "absent"
  contains "says what the force file covers" err.txt "but the motion needs"
else
  echo "skipped: OpenSim files (no shared data at '$data')"
fi

# --solver-check: the verification again with a finer solver; the summary says how far the errors moved
"$hexo" verify --replay exo --samples 100 --solver-check --out solver_check > solver_check.txt
check "verify --solver-check" 0 $?
contains "says how far the errors move" solver_check.txt "solver check: with half the largest step"
python3 - solver_check/summary.json <<'PY'
import json, math, sys
c = json.load(open(sys.argv[1]))["solver_check"]
ok = c["ok"] and c["max_step_s"] == 0.0005 and c["rtol"] == 1e-9 and math.isfinite(c["error_change_max_deg"]) and 0 <= c["error_change_max_deg"] < 0.1
print(("ok" if ok else "FAIL") + ": summary's solver_check (the default gait's exo replay moves by well under 0.1 deg): " + json.dumps(c))
sys.exit(0 if ok else 1)
PY
[ $? = 0 ] || fails=$((fails + 1))

# double support's forces toward a virtual pivot point: estimated from the gait, or given
"$hexo" id --samples 200 --ds-horizontal pivot --out pivot > pivot.txt; check "id --ds-horizontal pivot" 0 $?
contains "says where the forces aim" pivot.txt "double support's forces aim"
contains "summary: estimated from single support" pivot/summary.json "the gait's single support (virtualPivotHeights)"
"$hexo" id --samples 200 --ds-horizontal pivot --pivot-height 0.25 --out pivot_given > pivot_given.txt; check "id --pivot-height" 0 $?
contains "says the height given" pivot_given.txt "aim 0.25 m above the wearer's centre of mass, 0.25 m above the exo's"
contains "summary: given" pivot_given/summary.json '"from": "--pivot-height"'
# 14 samples (17 ms) of the default run's fitted angles: too little single support to place the pivot
# point (no sample's force leans by 1 %): the literature's height, with a warning
head -15 gait.csv > tiny.csv
"$hexo" id --gait tiny.csv --ds-horizontal pivot --out pivot_tiny > pivot_tiny.txt; check "id --ds-horizontal pivot on 14 samples" 0 $?
contains "warns that the pivot point cannot be estimated" pivot_tiny.txt "WARNING: the virtual pivot point cannot be estimated from this gait"
contains "summary counts the warning" pivot_tiny/summary.json "the virtual pivot point cannot be estimated"
if grep -q 'WARNING: the pivot point estimated' pivot.txt; then echo "FAIL: the default gait's pivot point is warned of"; fails=$((fails + 1)); else echo "ok: no warning for the default gait's pivot point"; fi

# a periodic gait is one cycle already
"$hexo" id --cycle left --out periodic 2> err.txt; check "cycle selection on the periodic default gait" 2 $?
contains "says it is periodic" err.txt "periodic"

# Bad options, table-driven: each gives exit code 2, one message naming the option, the value and
# what was expected, and no output folder. Fields: message part | arguments.
touch a_file
while IFS='|' read -r want args; do
  [ -z "$want" ] && continue
  rm -rf opt_out
  # shellcheck disable=SC2086  # the arguments are split on purpose
  "$hexo" $args --out opt_out > /dev/null 2> err.txt
  rc=$?
  name="option: $args"
  check "$name" 2 $rc
  if grep -qF -- "$want" err.txt; then echo "ok: $name: says '$want'"; else echo "FAIL: $name: '$want' not in $(cat err.txt)"; fails=$((fails + 1)); fi
  [ "$(grep -c . err.txt)" -le 2 ]; check "$name: one message (and the --help hint)" 0 $?
  [ ! -e opt_out ]; check "$name: no output folder" 0 $?
done <<'TABLE'
--bogus|id --bogus
not in range 13 to 1000000|id --samples 5
--samples: Value abc not in range 13 to 1000000|id --samples abc
--strap-stiffness: value -5 is out of range; expected a finite number in [0, 1e+08]|id --strap-stiffness -5
--strap-damping: value -1 is out of range|id --strap-damping -1
--exo-delay: value nan is out of range|id --exo-delay nan
--exo-delay: value inf is out of range|id --exo-delay inf
--exo-delay: '1x' is not a number|id --exo-delay 1x
--contact-height: value 1 is out of range; expected a finite number in [0, 0.2]|id --contact-height 1
--input-cutoff: value -2 is out of range|id --input-cutoff -2
--split: bogus not in {ren,linear,lever}|id --split bogus
--ds-horizontal: sideways not in {share,com,pivot}|id --ds-horizontal sideways
--pivot-height needs --ds-horizontal pivot|id --ds-horizontal share --pivot-height 0.2
--pivot-height: value 9 is out of range|id --ds-horizontal pivot --pivot-height 9
--cycle: up not in {all,right,left,each}|id --cycle up
--pelvis-to-hip: At least 2 required but received 1|id --pelvis-to-hip 0.1
--pelvis-to-hip: value nan is out of range|id --pelvis-to-hip 0.1 nan
--model: File does not exist: no_such.urdf|id --model no_such.urdf
--gait: File does not exist: no_such.csv|id --gait no_such.csv
/dev/zero: the model file is not a regular file|id --model /dev/zero
/dev/zero: the table file is not a regular file|id --gait /dev/zero
need a recorded --gait|id --grf a_file
--rtol: value 0 is out of range; expected a finite number in [1e-12, 0.001]|verify --rtol 0
--rtol: value 1 is out of range|verify --rtol 1
--rtol: value nan is out of range|verify --rtol nan
--replay: nobody not in {both,human,exo}|verify --replay nobody
--replay-support: open not in {same,recorded}|verify --replay-support open
--max-step: value 0 is out of range|verify --max-step 0
--max-steps: Value 0 not in range 1 to 100000000|verify --max-steps 0
--support-omega: value -1 is out of range|verify --support-omega -1
--torque-scale: value nan is out of range|verify --torque-scale nan
--wrong-mass-factor: value -1 is out of range; expected a finite number in [0.01, 100]|verify --wrong-mass-factor -1
--wrong-mass-link: the model has no link named 'nosuch'|verify --wrong-mass-link nosuch
need a recorded --gait|verify --grf a_file
--column 'hipr=x': expected ANGLE=COLUMN or ANGLE=-COLUMN|id --gait gait.csv --column hipr=x
missing column 'KneeR' (mapped to knee_r by --column)|id --gait gait.csv --column knee_r=KneeR
--column, --angle-unit and --time-column need a recorded --gait|id --column hip_r=x
--angle-unit: grad not in {auto,deg,rad}|id --angle-unit grad
TABLE

# an empty argument (CLI11 used to loop for ever on `verify "" --bogus`: found by fuzz_options)
timeout 20 "$hexo" verify "" --bogus > /dev/null 2> err.txt; check "empty argument" 2 $?
contains "says which argument is empty" err.txt "argument 2 is empty"

# an output folder that cannot be created (a path through a regular file)
"$hexo" id --out a_file/sub > /dev/null 2> err.txt; check "output folder cannot be created" 2 $?
contains "names the folder" err.txt "a_file/sub"

# a simulation that fails: exit code 3, the time and the reason, results up to then kept and marked
# partial (at most 350 IDA steps between two output samples: the replay runs out of them at about 0.22 s)
"$hexo" verify --samples 60 --max-steps 350 --out failed > /dev/null 2> err.txt; check "failed simulation" 3 $?
contains "says when" err.txt "simulation failed at t = 0.2"
contains "says why" err.txt "IDA failed (IDA_TOO_MUCH_WORK)"
contains "with IDA's own words" err.txt "mxstep steps taken before reaching tout"
[ "$(grep -c . err.txt)" = 1 ]; check "in one message (IDA prints nothing itself)" 0 $?
contains "summary marked partial" failed/summary.json '"partial": true'
contains "summary gives the failure time" failed/summary.json '"failed_at_s": 0.2'
awk -F, 'NR > 1 && $3 != "" { n++ } END { exit !(n >= 2 && n < 60) }' failed/verify.csv; check "verify.csv keeps the rows up to the failure" 0 $?
awk -F, 'NR == 61 && $3 == "" { ok = 1 } END { exit !ok }' failed/verify.csv; check "and leaves the rest empty" 0 $?
[ "$(ls -A failed | grep -c '\.tmp')" = 0 ]; check "no temporary files left after a failure" 0 $?
# the same budget in the reference (stepped one step at a time): 20 steps do not reach the first output
"$hexo" verify --samples 60 --max-steps 20 --out failed_ref > /dev/null 2> err.txt; check "failed reference" 3 $?
contains "says the reference ran out of steps" err.txt "more than 20 steps before the next output"
contains "summary: the reference failed" failed_ref/summary.json '"message": "IDA failed (IDA_TOO_MUCH_WORK): more than 20 steps'
contains "summary: the replay was not run" failed_ref/summary.json '"message": "not run: the reference failed"'

# pictures (docs/pictures.md): index.html references every picture in the folder, every reference
# exists, the PNGs and GIFs are what their names say
page_ok() {  # page_ok NAME DIR MIN_PICTURES
  local dir="$2" bad=0 n=0
  [ -s "$dir/index.html" ] || { echo "FAIL: $1: no index.html"; fails=$((fails + 1)); return; }
  grep -oE '(src|href)="[^"]+"' "$dir/index.html" | sed -E 's/^(src|href)="(.*)"$/\2/' | sort -u > "$dir.refs"
  while read -r ref; do
    case "$ref" in /* | *://* | *..*) echo "  not a relative link inside the folder: $ref"; bad=1 ;; esac
    [ -f "$dir/$ref" ] || { echo "  referenced, missing: $ref"; bad=1; }
  done < "$dir.refs"
  for f in "$dir"/*.png "$dir"/*.svg "$dir"/*.gif; do
    [ -e "$f" ] || continue
    n=$((n + 1))
    grep -qxF "$(basename "$f")" "$dir.refs" || { echo "  not on the page: $(basename "$f")"; bad=1; }
    case "$f" in
      *.png) [ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || { echo "  not a PNG: $f"; bad=1; } ;;
      *.gif) [ "$(head -c 6 "$f")" = GIF89a ] || { echo "  not a GIF: $f"; bad=1; } ;;
      *.svg) grep -q '</svg>' "$f" || { echo "  not a whole SVG: $f"; bad=1; } ;;
    esac
  done
  [ "$n" -ge "$3" ] || { echo "  $n pictures, expected at least $3"; bad=1; }
  if [ "$bad" = 0 ]; then echo "ok: $1 ($n pictures)"; else echo "FAIL: $1"; fails=$((fails + 1)); fi
}
page_ok "hexo id: the page shows every picture" good 15
contains "hexo id: the page has the summary" good/index.html "max_base_residual_N"
contains "hexo id: summary.json lists the pictures" good/summary.json '"strip.png"'
page_ok "hexo verify: the page shows every picture" verify_both 13
contains "hexo verify: the page has the errors" verify_both/index.html "angle_error_deg / human / hip_r / max"
mkdir -p picfail/frame.png  # a folder where a picture goes: it cannot be written
"$hexo" id --out picfail --force > /dev/null 2> err.txt; check "a picture that cannot be written" 3 $?
contains "names it and why" err.txt "frame.png: Is a directory"
[ -s picfail/id.csv ] && [ -s picfail/summary.json ]; check "the results are kept" 0 $?
"$hexo" id --no-figures --out nofig > /dev/null; check "--no-figures" 0 $?
[ -z "$(ls nofig | grep -E '\.(png|svg|gif|html)$')" ]; check "--no-figures writes no pictures and no page" 0 $?
"$hexo" id --frame-time 9 --out frame_bad 2> err.txt; check "--frame-time outside the range" 2 $?
contains "names the option and the range" err.txt "frame-time 9: outside the written time range, expected 0 to"
"$hexo" id --compare nomoments.csv --out cmp_bad 2> err.txt; check "--compare: a missing file" 2 $?
contains "names the file" err.txt "nomoments.csv"
printf 'time,foo\n0,1\n1,2\n' > nomoments.csv
"$hexo" id --compare nomoments.csv --out cmp_bad 2> err.txt; check "--compare: no moment column" 2 $?
contains "names the expected columns" err.txt "hip_flexion_r_moment"
[ ! -e cmp_bad ]; check "no output folder on a bad --compare" 0 $?
"$hexo" id --compare nomoments.csv --no-figures --out cmp_bad 2> err.txt; check "--compare with --no-figures" 2 $?
if [ -n "$data" ] && [ -f "$data/opensim_gait10dof_subject01_walk/ID/Results/subject01_walk_ID.sto" ]; then
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --grf "$trial/ExperimentalData/subject01_walk_grf.mot" \
      --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 --cycle right \
      --compare "$data/opensim_gait10dof_subject01_walk/ID/Results/subject01_walk_ID.sto" --out cmp > /dev/null
  check "--compare with OpenSim's inverse dynamics" 0 $?
  contains "summary names the reference" cmp/summary.json '"compare": ".*subject01_walk_ID.sto"'
  ! cmp -s cmp/torques_human.png right_cycle/torques_human.png; check "the reference is drawn in the wearer's torque plot" 0 $?
  cmp -s cmp/torques_exo.png right_cycle/torques_exo.png; check "and not in the exo's" 0 $?
else
  echo "FAIL: the OpenSim trial is missing ($data)"; fails=$((fails + 1))
fi

echo "$fails failed"
[ "$fails" = 0 ]
