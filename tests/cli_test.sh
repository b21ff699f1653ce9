#!/usr/bin/env bash
# The command-line tool: exit codes, messages that name the problem, no output left on bad input,
# an existing results folder kept unless --force, a gait file round trip.
# Usage: cli_test.sh HEXO_BINARY WORK_DIR [SHARED_DATA_DIR [MODELS_DIR [PART]]]
# PART 1, 2 or 3 runs one third (ctest runs them side by side); without it, all three. Each part
# starts from the default run and the gait file made of it.
set -u
hexo="$1"
work="$2"
data="${3:-}"
models="${4:-}"
only="${5:-}"
part() { [ -z "$only" ] || [ "$only" = "$1" ]; }
trial="$data/opensim_gait10dof_subject01_walk"  # the shared real trial (parts 2 and 3)
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fails=0
check() {  # check NAME EXPECTED_RC ACTUAL_RC
  if [ "$2" != "$3" ]; then echo "FAIL: $1: exit code $3, expected $2"; fails=$((fails + 1)); else echo "ok: $1"; fi
}
contains() {  # contains NAME FILE TEXT
  if grep -q -- "$3" "$2"; then echo "ok: $1"; else echo "FAIL: $1: '$3' not in $(cat "$2")"; fails=$((fails + 1)); fi
}
no_data() {  # no_data NAME: a block that needs the shared data, which is missing: a failure in CI (which has it), else a skip
  if [ "${CI:-}" = true ]; then
    echo "FAIL: $1: no shared data at '$data', and CI has it"; fails=$((fails + 1))
  else
    echo "SKIP: $1 (no shared data at '$data'); the cli_opensim_data entry of ctest shows it as skipped"
  fi
}

"$hexo" id --help > help.txt; check "help" 0 $?
contains "help lists the exo delay and its default" help.txt "exo-delay FLOAT:FLOAT in \[0 - 0.2\]=0.01"

"$hexo" id --out good > good.txt; check "default run" 0 $?
[ -s good/id.csv ] && [ -s good/summary.json ]; check "default run writes id.csv and summary.json" 0 $?
[ "$(ls -A good | grep -c '\.tmp')" = 0 ]; check "no temporary files left" 0 $?
# a gait file made from the default run: time, pitch and the wearer's six angles (one cycle, read as a
# plain recording: no events, contacts from the feet's heights)
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; print "time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg"; next }
         { printf "%s,%s,%s,%s,%s,%s,%s,%s\n", $c["time_s"], $c["pitch_deg"], $c["human_hip_r_deg"], $c["human_knee_r_deg"], $c["human_ankle_r_deg"], $c["human_hip_l_deg"], $c["human_knee_l_deg"], $c["human_ankle_l_deg"] }' \
    good/id.csv > gait.csv

if part 1; then

[ ! -e good/id_moments.sto ]; check "no OpenSim files without --sto" 0 $?
"$hexo" id --samples 100 --sto --out sto > /dev/null; check "--sto" 0 $?
for f in id_moments.sto id_motion.mot id_grf.mot id_grf_exo.mot; do
  [ "$(sed -n 2p sto/$f)" = "version=1" ] && [ "$(sed -n 3p sto/$f)" = "nRows=100" ]; check "--sto writes $f with OpenSim's header" 0 $?
done
contains "moments under OpenSim's names" sto/id_moments.sto "hip_flexion_r_moment	knee_angle_r_moment	ankle_angle_r_moment"
contains "ground reactions in a _grf.mot's layout" sto/id_grf.mot "ground_force_vx	ground_force_vy	ground_force_vz	ground_force_px"
# id.csv: the support phase as a code beside the text, no empty cell (an unloaded foot's centre of pressure is 0)
[ "$(head -1 sto/id.csv | cut -d, -f1-3)" = "time_s,support,support_code" ]; check "support_code beside support" 0 $?
! grep -q ',,\|,$' sto/id.csv; check "no empty cell in id.csv" 0 $?
# hexo verify --sto: the reference's and the replay's motions as OpenSim motion files, the angles
# those of verify.csv, and hexo's own reader takes them back
"$hexo" verify --torques reference --fit none --samples 60 --sto --no-figures --out verify_sto > /dev/null; check "hexo verify --sto" 0 $?
python3 - verify_sto <<'PY'
import csv, sys
d = sys.argv[1]
def mot(path):
    lines = open(path).read().splitlines()
    end = lines.index("endheader")
    names = lines[end + 1].split("\t")
    return names, [[float(x) for x in l.split("\t")] for l in lines[end + 2:]]
rows = list(csv.DictReader(open(f"{d}/verify.csv")))
worst = 0.0
for run in ("ref", "sim"):
    names, vals = mot(f"{d}/verify_{'reference' if run == 'ref' else 'replay'}.mot")
    assert len(vals) == len(rows), (run, len(vals), len(rows))
    for who, prefix in (("human", ""), ("exo", "exo_")):
        for j, osim in (("hip_r", "hip_flexion_r"), ("knee_r", "knee_angle_r"), ("hip_l", "hip_flexion_l"), ("knee_l", "knee_angle_l")):
            c = names.index(prefix + osim)
            for r, v in zip(rows, vals):
                worst = max(worst, abs(float(r[f"{who}_{j}_{run}_deg"]) - v[c]))
ok = worst < 1e-6
print(("ok" if ok else "FAIL") + f": verify_reference.mot and verify_replay.mot hold verify.csv's angles (largest difference {worst:.2g} deg)")
sys.exit(0 if ok else 1)
PY
[ $? = 0 ] || fails=$((fails + 1))
"$hexo" id --gait verify_sto/verify_replay.mot --pelvis-to-hip 0 0 --fit none --no-figures --out verify_sto_back > /dev/null; check "hexo reads the replay's motion file back" 0 $?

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

"$hexo" id --gait gait.csv --out from_file > from_file.txt; check "gait file" 0 $?
# its events are found from the feet's heights, and what walking cannot have is warned of: here a swing
# foot that passes within the contact height (15 mm) of the ground is taken for a touch-down (the
# fitted default's swinging toes clear it by about 10 mm at mid-swing, MotionFitOptions::swing_clearance)
"$hexo" id --gait gait.csv --contact-height 0.015 --no-figures --out scuff > scuff.txt; check "gait file, a high contact height" 0 $?
contains "warns of a double support that hands nothing over" scuff.txt \
    "WARNING: the gait events found from the feet's heights are implausible: a double support at 0.371-0.437 s hands nothing over, the right foot alone"
contains "prints the support phases, there being no complete cycle" scuff.txt "no complete right cycle; support double 0-0.216 s, right 0.217-0.369 s"
contains "summary.json lists what is implausible" scuff/summary.json '"a double support at 0.371-0.437 s hands nothing over'
# one cycle whose phases walking can have: there is still no complete cycle to check them against
"$hexo" id --gait gait.csv --contact-height 0.007 --out one_cycle > one_cycle.txt; check "one cycle, events detected" 0 $?
contains "warns that the detected events could not be checked" one_cycle.txt \
    "WARNING: the gait events found from the feet's heights could not be checked: the recording holds no complete cycle"
! grep -q "WARNING: the gait events" good.txt; check "the default gait's own events draw no such warning" 0 $?
! grep -q "WARNING: the wearer's moments" good.txt; check "the default gait's moments are within adult walking's" 0 $?
! grep -q "WARNING: the motion fit did not converge" good.txt; check "the default gait's fit converges" 0 $?
# a coarse gait: fitted on its splines between the samples (GaitOptions::fit_grid_per_knot; on the
# samples alone, 60 iterations without converging at 20 samples a cycle and a base residual of 393 N)
"$hexo" id --samples 20 --no-figures --out coarse > coarse.txt; check "a coarse default gait runs to the end" 0 $?
contains "its fit converges, and says it ran between the samples too" coarse.txt \
    "iterations; on 80 points: the 20 samples and the splines between them): angles changed"
contains "summary.json gives the fit's points" coarse/summary.json '"points": 80'
! grep -q "NOT converged\|did not converge" coarse.txt; check "no warning of a fit that did not converge" 0 $?
python3 - coarse/summary.json <<'PY'; check "its base residual within OpenSim's guidance (20 N, 75 N m)" 0 $?
import json, sys
s = json.load(open(sys.argv[1]))
f, m = s["max_base_residual_N"], s["max_base_residual_Nm"]
print(f"coarse gait's base residual {f:.3g} N, {m:.3g} N m")
sys.exit(0 if f < 20 and m < 75 else 1)
PY
contains "warns that a recording without a pelvis path has its path fitted" from_file.txt "WARNING: gait.csv has no pelvis translation (pelvis_tx and pelvis_ty, or base_x_m and base_y_m): the body's path was fitted to the feet"
! grep -q "WARNING: .*\(pelvis translation\|stance feet\)" good.txt; check "the shipped gait draws neither the pelvis path's nor the treadmill's warning" 0 $?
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

# hexo verify's default: hexo id's torques on hexo id's (fitted) motion, replayed (docs/verifier.md,
# "Replaying hexo id's torques"): today the replay leaves the bands and its support exceeds the guidance
"$hexo" verify --samples 100 --no-figures --out verify_id > verify_id.txt; check "verify (hexo id's torques): outside the bands, as measured (docs/verifier.md)" 1 $?
contains "says whose torques it replays" verify_id.txt "torques: hexo id's, computed here with the same options"
contains "reports the residual support against the guidance" verify_id.txt "against OpenSim's guidance (20 N, 75 N m): EXCEEDED"
contains "says when the replay left the bands" verify_id.txt "the replay left the paper's bands at t ="
contains "says that a coarse table alone can do that (the default gait's table of 100 samples)" verify_id.txt "this table has 100 samples"
contains "summary: not within the guidance" verify_id/summary.json '"within_guidance": false'
contains "summary: the guidance's numbers" verify_id/summary.json '"peak_moment_over_guidance"'
contains "summary: the placement" verify_id/summary.json '"placement_change_max"'
contains "summary: each foot's ground force against the torques'" verify_id/summary.json '"ground_reference_vs_torques"'
contains "summary warns" verify_id/summary.json "exceeds OpenSim's guidance"
# the replay's angles are continuous tracks even where it falls (each within half a turn of the row
# before: a joint turned past 180 deg was a jump of 360 deg, and its error a wrap-around)
python3 - verify_id/verify.csv <<'PY'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["human_knee_r_sim_deg"] != ""]
cols = [c for c in rows[0] if c.endswith("_sim_deg")]
jump = max(abs(float(b[c]) - float(a[c])) for a, b in zip(rows, rows[1:]) for c in cols)
err_ok = all(abs(float(r[c[:-8] + "_sim_deg"]) - float(r[c[:-8] + "_ref_deg"]) - float(r[c[:-8] + "_err_deg"])) < 1e-6 for r in rows for c in cols)
print(("ok" if jump < 180 and err_ok else "FAIL") + f": the replay's angles have no jump of a turn (largest step {jump:.1f} deg) and err = sim - ref")
sys.exit(0 if jump < 180 and err_ok else 1)
PY
[ $? = 0 ] || fails=$((fails + 1))
# the same torques through an id.csv: the same placement and the same torque differences
"$hexo" id --samples 100 --no-figures --out id_for_verify > /dev/null
"$hexo" verify --samples 100 --no-figures --torques id_for_verify/id.csv --out verify_file > /dev/null; check "verify --torques id.csv runs to the end (exit 1 as above)" 1 $?
python3 - verify_id/summary.json verify_file/summary.json <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
da = a["replayed_vs_needed_torque_max_abs_diff_Nm"]; db = b["replayed_vs_needed_torque_max_abs_diff_Nm"]
pa = a["placement_change_max"]["human"]["base_y_mm"]; pb = b["placement_change_max"]["human"]["base_y_mm"]
ok = abs(da - db) < 1e-3 * da and abs(pa - pb) < 1e-6 and b["parameters"]["torques"].endswith("id_for_verify/id.csv")
print(("ok" if ok else "FAIL") + f": --torques id.csv: torque differences {db:.6g} N m against {da:.6g}, sink {pb:.6g} mm against {pa:.6g}")
sys.exit(0 if ok else 1)
PY
[ $? = 0 ] || fails=$((fails + 1))
"$hexo" verify --samples 60 --no-figures --torques id_for_verify/id.csv --out verify_file60 2> err.txt; check "an id.csv of other samples" 2 $?
contains "names the file and the time" err.txt "id_for_verify/id.csv: no row at time"
# a torque beyond what hexo id ever writes (1e30 N m in one cell): an input error, not a simulation
# that runs for seconds and fails
awk -F, 'BEGIN { OFS = "," } NR == 1 { for (i = 1; i <= NF; i++) if ($i == "human_hip_r_torque_Nm") c = i } NR == 10 { $c = "1e30" } { print }' \
    id_for_verify/id.csv > huge_torque.csv
"$hexo" verify --samples 100 --no-figures --torques huge_torque.csv --out verify_huge 2> err.txt; check "an id.csv with a torque of 1e30 N m" 2 $?
contains "names the file, the time, the column and the bound" err.txt "huge_torque.csv: row at t = .* s, column 'human_hip_r_torque_Nm': 1e+30 N m; expected a joint torque within +-1e+06 N m"

"$hexo" verify --torques reference --fit none --replay exo --samples 60 --out verify > verify.txt; check "verify (exo replay) within the bands" 0 $?
contains "summary says within the bands" verify/summary.json '"within_paper_bands": true'
contains "summary has the torque agreement" verify/summary.json "ne_vs_dae_torque_max_abs_diff_Nm"
contains "summary has the ground's share of the weight" verify/summary.json "ground_share_of_weight"
if grep -q "WARNING: the residual support carries most" verify.txt; then echo "FAIL: the default gait's reference is said not to walk"; fails=$((fails + 1)); else echo "ok: the default gait's reference walks"; fi
# its support is beyond OpenSim's guidance (the unfitted gait's heel impacts): said, in both places
contains "warns that the support holds the body beyond guidance" verify.txt "WARNING: the residual support holds the body beyond OpenSim's guidance, in the reference as in the replay"
contains "summary.json: the reference's support against the guidance" verify/summary.json '"peak_moment_over_guidance"'
# the issue's default scenario: wearer and exo torque-driven, the residual support the reference's own,
# on the fitted motion, at the default 250 samples. The open-loop replay's error moves with the motion,
# its sampling and the compiler's rounding (docs/verifier.md, "The symmetric default gait"): measured on
# 2026-12-24, GCC's build 0.03-0.60 deg over 100-250 samples but 1.3 deg and 13 N m at 80 and 3.2 deg at
# 60; Clang's sanitizer build 0.006-0.58 deg over 80-250 samples, its support departing by 6.1 N (6.4 %
# of its peak) at 100 samples, where this check ran until then. At 250 samples GCC's build tracks to
# 0.046 deg with the support departing by 0.26 N m and 1.1 N, Clang's to 0.13 deg, 0.72 N m and 3.0 N
# (3.1 %). So the bounds below are the project's goal of 0.5 deg and the tool's own verdict (under 5 %
# of the support's peak: it corrected nothing), not one build's figures.
"$hexo" verify --torques reference --out verify_both > verify_both.txt; check "verify (full replay) within the bands" 0 $?
contains "says how the support acts" verify_both.txt "residual support: the reference's elements"
contains "says how far the support departed" verify_both.txt "residual support in the replay: departed from the reference's by at most"
python3 - verify_both/summary.json <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
c = s["residual_support"]["replay_change"]
ok = (s["parameters"]["replay_support"] == "same" and c["pitch_moment_max_abs_Nm"] < 2 and c["base_force_max_abs_N"] < 5
      and s["max_abs_angle_error_deg"] < 0.5 and not c["support_corrected_the_replay"] and c["largest_fraction_of_peak"] < 0.05)
print(("ok" if ok else "FAIL") + ": summary: the support departed by under 2 N m and 5 N (5 % of its peak), every error under 0.5 deg: " + json.dumps(c))
sys.exit(0 if ok else 1)
PY
[ $? = 0 ] || fails=$((fails + 1))
# verify.csv: reference and replay side by side; the replay that tracks the angles tracks the
# strap forces and the ground reactions too (to 1 N of strap forces up to about 40 N, to 2 % of the
# ground forces' peak of about 900 N: at 250 samples GCC's build 0.10 N and 0.25 %, Clang's 0.28 N and 0.7 %)
python3 - verify_both/verify.csv <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ref = [c for c in rows[0] if c.endswith(("_Fx_N", "_Fy_N")) and "_ref_" in c]
straps = [c for c in ref if c.startswith("strap_")]
feet = [c for c in ref if c.startswith("grf_")]
diff = lambda cols: max(abs(float(r[c]) - float(r[c.replace("_ref_", "_sim_")])) for r in rows for c in cols)
peak = max(abs(float(r[c])) for r in rows for c in feet)
ok = len(straps) == 8 and len(feet) == 8 and diff(straps) < 1 and diff(feet) < 0.02 * peak and peak > 500
print(("ok" if ok else "FAIL") + f": verify.csv: {len(straps) // 2} straps, {len(feet) // 2} feet, replay - reference at most {diff(straps):.3g} N (straps), {diff(feet):.3g} N (feet, peak {peak:.0f} N)")
sys.exit(0 if ok else 1)
PY
[ $? = 0 ] || fails=$((fails + 1))
# the exo replay with an exo thigh 10 % too heavy in the Newton-Euler model: the straps to the
# wearer who follows the reference keep its angles near the band's edge, the support says it corrected
"$hexo" verify --torques reference --fit none --replay exo --samples 100 --wrong-mass-link E_thigh_r --out verify_exo_mass > verify_exo_mass.txt
contains "a wrong exo mass in the exo replay: the support warns" verify_exo_mass.txt "WARNING: the residual support departed by more than 5 % of its peak"
contains "summary: the support corrected the replay" verify_exo_mass/summary.json '"support_corrected_the_replay": true'
"$hexo" verify --torques reference --fit none --samples 60 --replay-support recorded --out verify_recorded > /dev/null; check "full replay with the support recorded (open loop): outside the bands" 1 $?
contains "summary: recorded, no change given" verify_recorded/summary.json '"replay_change": null'
# the straps left out of the Newton-Euler torques on purpose: the check fails, and the summary says it was asked to
"$hexo" verify --torques reference --fit none --samples 60 --replay exo --id-no-straps --no-figures --out verify_no_straps > /dev/null
check "the straps left out of the torques on purpose: outside the bands" 1 $?
contains "summary: the deliberate error recorded" verify_no_straps/summary.json '"id_no_straps": true'
contains "and a run without it records none" verify_recorded/summary.json '"id_no_straps": false'

fi

if part 2; then
# OpenSim files of a real recording, with force plates (skipped without the shared data)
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
  "$hexo" verify --torques reference --fit none --gait "$trial/IK/subject01_walk_IK.mot" --grf "$trial/ExperimentalData/subject01_walk_grf.mot" \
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
    "$hexo" verify --torques reference --fit none --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" \
        --grf "$trial/ExperimentalData/subject01_walk_grf.mot" --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 \
        --cycle right --replay exo --out verify_subject > verify_subject.txt
    check "subject model, real right cycle, exo replay within the bands" 0 $?
    # (the recording's own warning aside: it is a treadmill's, its pelvis stays in place; and the support's
    # beyond OpenSim's guidance, which the reference needs on this motion)
    contains "says the recording is a treadmill's" verify_subject.txt "WARNING: the stance feet move back at 1.1"
    if grep WARNING verify_subject.txt | grep -v "a treadmill's belt" | grep -qv "beyond OpenSim's guidance"; then echo "FAIL: subject model: $(grep WARNING verify_subject.txt)"; fails=$((fails + 1)); else echo "ok: subject model: the reference walks"; fi
    # the recording is a treadmill's: the forward model's ground moves at its belt's speed, and the
    # full replay (wearer and exo torque-driven) of both real cycles stays within the bands (on a
    # fixed ground the belt-carried feet slid and it fell: 179 and 191 deg); torques 0.1 % off do not
    for c in right left; do
      "$hexo" verify --torques reference --fit none --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" \
          --grf "$trial/ExperimentalData/subject01_walk_grf.mot" --input-cutoff 6 --cycle $c --no-figures --out verify_full_$c > verify_full_$c.txt
      check "subject model, real $c cycle, full replay within the bands" 0 $?
      contains "says the ground is a belt" verify_full_$c.txt "ground: a treadmill's belt, moving back at 1.1"
      contains "summary.json has the ground's speed" verify_full_$c/summary.json '"ground_speed_m_per_s": -1.1'
    done
    "$hexo" verify --torques reference --fit none --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" \
        --grf "$trial/ExperimentalData/subject01_walk_grf.mot" --input-cutoff 6 --cycle right --torque-scale 1.001 --no-figures \
        --out verify_full_wrong > /dev/null
    check "subject model, real right cycle, torques 0.1 % too large leave the bands" 1 $?
    # the subject's model describes its torso and the recording has lumbar_extension: hexo id turns
    # the torso; a column map can name the lumbar column, and a missing one is an error
    "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 \
        --input-cutoff 6 --out id_torso > id_torso.txt
    check "subject model, kinematics only" 0 $?
    contains "says the torso turns" id_torso.txt "torso: the recorded lumbar angle turns the model's torso"
    contains "summary says so too" id_torso/summary.json '"torso_motion": "the recorded lumbar angle'
    # the treadmill: the pelvis stays in place, the stance feet are carried back at the belt's speed
    contains "warns that the recording is a treadmill's" id_torso.txt "WARNING: the stance feet move back at 1.13 m/s while the recorded pelvis advances at -0.01 m/s: a treadmill's belt"
    contains "summary.json has the stance feet's speed" id_torso/summary.json '"stance_foot_speed_m_per_s": -1.1'
    contains "and the console the walking speed" id_torso.txt "(the pelvis's; over the ground under the feet 1.1"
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
    "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 \
        --cycle right --grf "$trial/ExperimentalData/subject01_walk_grf.mot" --out id_each --force > /dev/null
    check "--cycle right --force over a --cycle each folder" 0 $?
    [ -z "$(ls -A id_each | grep '^id_\(right\|left\)_')" ] && [ -f id_each/id.csv ] && [ -f id_each/summary.json ]
    check "no cycle file of the earlier run left" 0 $?
    "$hexo" verify --torques reference --fit none --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --cycle each --out verify_each 2> err.txt
    check "verify --cycle each" 2 $?
    contains "says verify takes one cycle" err.txt "hexo verify verifies one range of samples; give --cycle right, left or all"
    contains "no output folder then" <(ls -d verify_each 2>/dev/null || echo absent) "absent"
  fi
  # the force file cut short at a line's end, its header's nRows made to match (so it is a shorter file)
  head -n 700 "$trial/ExperimentalData/subject01_walk_grf.mot" > cut_grf.mot
  sed 's/^nRows=1501/nRows=693/' cut_grf.mot > short_grf.mot
  # gait events given as times (here the force plates' 20 N events), instead of detecting them
  "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 \
      --events right_strike=0.6183,1.8533 --events right_off=1.41 --events left_strike=1.2467,2.46 --events left_off=0.7883,2.0183 \
      --out events > events.txt; check "--events" 0 $?
  contains "says where the events come from" events.txt "gait events from --events: double support"
  # these events leave out the right toe-off at 0.165 s, so the right foot is taken as swinging from the start
  contains "warns of an event missing at the recording's start" events.txt "WARNING: --events: the right foot is taken as swinging from 0 to 0.618 s, before its first event"
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --events right_strike=9 --out events_bad 2> err.txt
  check "an event outside the recording" 2 $?
  contains "names the event and the recording's span" err.txt "--events 'right_strike=9': 9 s is outside the recording (0 to 2.5 s)"
  # detected events that walking cannot have are warned of: Table 2's legs on the subject's angles put the
  # feet centimetres off, and their heights (asked for by --contact-height) give no walking
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 --contact-height 0.01 --out events_odd > events_odd.txt
  contains "warns of implausible detected events" events_odd.txt "WARNING: the gait events found from the feet's heights are implausible"
  # and of the moments they give, which no adult needs to walk (the peak per kg, where it is)
  contains "warns of moments beyond adult walking's" events_odd.txt "WARNING: the wearer's moments pass what adults need to walk (below about 2 N m/kg at every joint; Winter 2009): hip_r "
  # without --contact-height the events come then from the feet's positions relative to the hip (Zeni et al.
  # 2008), which need neither the ground nor fitting segments: within two 60 Hz samples (35 ms) of the force
  # plates' (measured: 30 ms at most), and moments an adult's (hip_r 1.29 N m/kg where the heights' gave 4.4)
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 --no-figures --out events_zeni > events_zeni.txt
  check "the trial on Table 2's legs, events detected" 0 $?
  contains "says where its events come from" events_zeni.txt "gait events from the feet's positions relative to the hip (detected, Zeni et al. 2008; the feet's heights gave no walking)"
  if grep -q "are implausible\|pass what adults need" events_zeni.txt; then echo "FAIL: the feet's positions' events warned of"; fails=$((fails + 1)); else echo "ok: no implausible events, no moments beyond an adult's"; fi
  python3 - events_zeni/id.csv <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
t = [float(r["time_s"]) for r in rows]
code = [int(float(r["support_code"])) for r in rows]  # 1 right, 2 left, 3 double
on = [[c in (1, 3) for c in code], [c in (2, 3) for c in code]]
found = {"right_strike": [], "right_off": [], "left_strike": [], "left_off": []}
for side, name in ((0, "right"), (1, "left")):
    for k in range(1, len(t)):
        if on[side][k] != on[side][k - 1]:
            found[name + ("_strike" if on[side][k] else "_off")].append(t[k])
plates = {"right_strike": [0.6183, 1.8533], "right_off": [0.165, 1.41], "left_strike": [1.2467, 2.46], "left_off": [0.7883, 2.0183]}
worst = 0
for name, times in plates.items():
    for tp in times:
        if 0.1 < tp < t[-1] - 0.1:  # away from the recording's ends
            worst = max(worst, min(abs(tp - tf) for tf in found[name]) if found[name] else 1)
print(f"  the feet's positions' events: at most {worst * 1000:.0f} ms from the plates'")
sys.exit(0 if worst <= 0.035 else 1)
PY
  check "the feet's positions' events within 35 ms of the force plates'" 0 $?
  # a pelvis path without the hip axis's place in the pelvis frame: an input error, not kilonewton-metres
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --out no_offset 2> err.txt; check "pelvis path without --pelvis-to-hip" 2 $?
  contains "names the option" err.txt "give --pelvis-to-hip X Y"
  # a model that carries the offset (<hexo:pelvis>, from the .osim) needs no --pelvis-to-hip; one from
  # height and mass does not know it
  if [ -n "$models" ] && [ -f "$models/subject01_exo.urdf" ]; then
    "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --input-cutoff 6 --out id_torso_model > /dev/null
    check "a model that carries the pelvis offset, without --pelvis-to-hip" 0 $?
    cmp -s id_torso/id.csv id_torso_model/id.csv; check "the same results as with --pelvis-to-hip" 0 $?
  fi
  "$hexo" model --height 1.8034 --mass 72.6 --out winter_trial.urdf > /dev/null
  "$hexo" id --model winter_trial.urdf --gait "$trial/IK/subject01_walk_IK.mot" --out no_offset_winter 2> err.txt
  check "pelvis path, a model from height and mass, no --pelvis-to-hip" 2 $?
  contains "says neither knows it" err.txt "not known to the model or the command line"
  "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --ignore-pelvis-path --out ignored > ignored.txt; check "--ignore-pelvis-path" 0 $?
  contains "the motion is fitted to the feet" ignored.txt "motion fitted to the model"
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --grf short_grf.mot --out short 2> err.txt; check "force file shorter than the motion" 2 $?
  contains "no output folder then either" <(ls -d short 2>/dev/null || echo absent) "absent"
  contains "says what the force file covers" err.txt "but the motion needs"
  # without that, its header's row count says it was cut short
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --grf cut_grf.mot --out short 2> err.txt; check "a force file cut short" 2 $?
  contains "names the header's count and the rows read" err.txt "cut_grf.mot: line 3 of the header gives 1501 rows, but the file has 693 data rows: the file is cut short"
  head -n 60 "$trial/IK/subject01_walk_IK.mot" > cut_ik.mot
  "$hexo" id --gait cut_ik.mot --pelvis-to-hip -0.0724 -0.0677 --out short 2> err.txt; check "a motion file cut short" 2 $?
  contains "names it" err.txt "cut_ik.mot: line .* of the header gives 151 rows, but the file has 49 data rows"
  # frames missing (rows 61, 62 and 91 of the 60 Hz motion dropped, its header's count made to match): the
  # low-pass runs on a uniform grid across the gaps, and the torques stay the full recording's (measured:
  # within 0.60 N m; filtered as if uniformly sampled, as before, 211 N m at the first gap), with a warning
  awk '/endheader/ { h = NR } h && NR > h + 1 && (NR - h - 1 == 61 || NR - h - 1 == 62 || NR - h - 1 == 91) { next } { print }' \
      "$trial/IK/subject01_walk_IK.mot" | sed 's/^nRows=151/nRows=148/' > dropped_ik.mot
  for g in "$trial/IK/subject01_walk_IK.mot" dropped_ik.mot; do
    "$hexo" id --gait "$g" --pelvis-to-hip -0.0724 -0.0677 --grf "$trial/ExperimentalData/subject01_walk_grf.mot" --no-straps --no-figures \
        --out "frames_$(basename "$g" .mot)" > "frames_$(basename "$g" .mot).txt" 2>&1
    check "the trial with and without frames missing ($(basename "$g"))" 0 $?
  done
  contains "warns of the frames missing" frames_dropped_ik.txt "dropped_ik.mot: 2 step(s) of frames missing (or of a clock that jitters: 1.5 times its median step or more), the widest from 0.98333333 to 1.03333333 s (50 ms where its step is 16.7 ms, about 2 frame(s)); the low-pass ran on a uniform grid"
  python3 - frames_subject01_walk_IK/id.csv frames_dropped_ik/id.csv <<'PY'
import csv, sys
full = {round(float(r["time_s"]), 6): r for r in csv.DictReader(open(sys.argv[1]))}
worst = max(abs(float(r[c]) - float(full[round(float(r["time_s"]), 6)][c]))
            for r in csv.DictReader(open(sys.argv[2])) for c in r if c.startswith("human_") and c.endswith("_torque_Nm"))
sys.exit(0 if worst < 2 else 1)
PY
  check "the torques with frames missing are the full recording's (within 2 N m)" 0 $?
  # the times rounded to 4 decimals (steps of 0.0166 and 0.0167 s): taken as the non-uniform samples they
  # are, the torques stay the recording's (measured: within 0.14 N m; filtered as if uniform, 8.5 N m)
  awk 'BEGIN { OFS = "\t" } h { $1 = sprintf("%.4f", $1) } /^time/ { h = 1 } { print }' "$trial/IK/subject01_walk_IK.mot" > rounded_ik.mot
  "$hexo" id --gait rounded_ik.mot --pelvis-to-hip -0.0724 -0.0677 --grf "$trial/ExperimentalData/subject01_walk_grf.mot" --no-straps \
      --no-figures --out frames_rounded > frames_rounded.txt 2>&1; check "the trial with its times rounded to 4 decimals" 0 $?
  if grep -q "frames missing" frames_rounded.txt; then echo "FAIL: rounded times warned of as frames missing"; fails=$((fails + 1)); else echo "ok: rounded times are no frames missing"; fi
  python3 - frames_subject01_walk_IK/id.csv frames_rounded/id.csv <<'PY'
import csv, sys
full = list(csv.DictReader(open(sys.argv[1])))
rounded = list(csv.DictReader(open(sys.argv[2])))
worst = max(abs(float(a[c]) - float(b[c])) for a, b in zip(full, rounded) for c in a if c.startswith("human_") and c.endswith("_torque_Nm"))
sys.exit(0 if len(full) == len(rounded) and worst < 0.5 else 1)
PY
  check "the torques with rounded times are the recording's (within 0.5 N m)" 0 $?
  # a model too short for the recording (1.40 m legs on the 1.80 m subject's path): its support holds the
  # reference up, the ground carries 2 % of the weight, and however small the replay's errors this is no
  # verification of walking: exit 1
  "$hexo" model --height 1.40 --mass 40 --out short_legs.urdf > /dev/null
  "$hexo" verify --model short_legs.urdf --gait "$trial/IK/subject01_walk_IK.mot" --grf "$trial/ExperimentalData/subject01_walk_grf.mot" \
      --pelvis-to-hip -0.0724 -0.0677 --cycle right --torques reference --fit none --no-figures --out hanging > hanging.txt 2>&1
  check "a reference hanging on its support" 1 $?
  contains "says it is not walking" hanging.txt "but the reference is not walking (its support holds it up)"
  contains "summary: not walking" hanging/summary.json '"reference_walking": false'
  # a recording trimmed to start 68 ms before a heel strike: a strike given with --events is one however
  # little of its swing the recording holds (the detected ones need 0.1 s of it); and a time rounded to a
  # tenth of a millisecond off the recording's start is taken at it
  awk '/endheader/ { h = NR } !h || NR <= h + 1 { print; next } $1 >= 0.5499 && $1 <= 1.9001 { print }' "$trial/IK/subject01_walk_IK.mot" \
      | sed 's/^nRows=151/nRows=82/' > trimmed_ik.mot
  trimmed_events="--events right_off=1.41 --events left_strike=1.2467 --events left_off=0.7883"
  "$hexo" id --gait trimmed_ik.mot --pelvis-to-hip -0.0724 -0.0677 --events right_strike=0.6183,1.8533 $trimmed_events --cycle right \
      --no-figures --out trimmed > trimmed.txt 2>&1; check "a trimmed recording's given cycle" 0 $?
  contains "the cycle between the given strikes" trimmed.txt "right cycle: 0.63333333 to 1.86666667 s"
  "$hexo" id --gait trimmed_ik.mot --pelvis-to-hip -0.0724 -0.0677 --events right_strike=0.5497,1.8533 $trimmed_events --no-figures \
      --out trimmed_start > /dev/null 2>&1; check "an event 0.3 ms before the recording's start" 0 $?
  "$hexo" id --gait trimmed_ik.mot --pelvis-to-hip -0.0724 -0.0677 --events right_strike=0.549,1.8533 $trimmed_events --no-figures \
      --out trimmed_before 2> err.txt; check "an event 1 ms before it" 2 $?
  contains "names it" err.txt "0.549 s is outside the recording (0.55 to 1.9 s)"
  # given events that make a cycle no stride takes (a strike 32 ms after another): warned of
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --events right_strike=0.6183,0.65,1.8533 \
      --events right_off=0.165,0.64,1.41 --events left_strike=1.2467 --events left_off=0.7883 --no-figures --out short_cycle > short_cycle.txt 2>&1
  check "events of a 17 ms cycle run" 0 $?
  contains "and are warned of" short_cycle.txt "WARNING: the --events give a right cycle of 0.017 s from 0.63333333 s, which no stride of walking takes"
  # one cycle exactly, its strikes on the first and the last sample: given, they are its cycle
  awk '/endheader/ { h = NR } !h || NR <= h + 1 { print; next } $1 >= 0.6333 && $1 <= 1.8667 { print }' "$trial/IK/subject01_walk_IK.mot" \
      | sed 's/^nRows=151/nRows=75/' > one_cycle_ik.mot
  "$hexo" id --gait one_cycle_ik.mot --pelvis-to-hip -0.0724 -0.0677 --events right_strike=0%,100% $trimmed_events --cycle right \
      --no-figures --out one_cycle > one_cycle.txt 2>&1; check "a cycle whose given strikes are the recording's ends" 0 $?
  contains "the whole recording is the cycle" one_cycle.txt "right cycle: 0.63333333 to 1.86666667 s"
  # two force-plate rows swapped in the middle (first and last in place): refused, naming the rows
  awk '/endheader/ { h = NR } h && NR == h + 302 { held = $0; next } { print } h && NR == h + 303 { print held }' \
      "$trial/ExperimentalData/subject01_walk_grf.mot" > swapped_grf.mot
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --grf swapped_grf.mot --out swapped 2> err.txt; check "force-plate rows out of time order" 2 $?
  contains "names the file, the rows and the times" err.txt "swapped_grf.mot: row 302, column 'time': 0.5 s does not follow 0.5017 s (row 301)"
else
  no_data "OpenSim files"
fi

# --solver-check: the verification again with a finer solver; the summary says how far the errors moved
"$hexo" verify --torques reference --fit none --replay exo --samples 100 --solver-check --out solver_check > solver_check.txt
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
"$hexo" id --samples 200 --pivot-height -0.05 --no-figures --out pivot_below > pivot_below.txt; check "id --pivot-height below the centre of mass" 0 $?
contains "says a point under the centre of mass is below it" pivot_below.txt "aim 0.05 m below the wearer's centre of mass, 0.05 m below the exo's"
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

# a fitted motion the feet cannot carry is not a result: the raw 60 Hz trial fitted without its
# low-pass needs 3.6 kN from the base residual (14.7 kN at its peak) with the hip changed by 76 deg
if [ -f "$trial/IK/subject01_walk_IK.mot" ]; then
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --pelvis-to-hip -0.0724 -0.0677 --fit full --input-cutoff 0 --no-figures \
      --out fit_failed > /dev/null 2> err.txt; check "a failed motion fit: exit 3" 3 $?
  contains "says the feet do not carry it and what to try" err.txt "more than the wearer's weight .*(--input-cutoff)"
  contains "summary: partial" fit_failed/summary.json '"partial": true'
else
  no_data "a failed motion fit"
fi
# force plates that cannot be the motion's: exit 2 naming the file, the column and the time, not
# torques of several N m/kg with exit 0 (the plates' feet swapped, positions in mm, a vertical force
# with its sign flipped), each made here from the trial's own file
if [ -f "$trial/ExperimentalData/subject01_walk_grf.mot" ]; then
  python3 - "$trial/ExperimentalData/subject01_walk_grf.mot" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines()
e = [k for k, l in enumerate(lines) if l.strip() == "endheader"][0]
head, hdr, rows = lines[:e + 1], lines[e + 1].split(), [l.split() for l in lines[e + 2:] if l.strip()]
def write(name, hdr2, rows2):
    open(name, "w").write("\n".join(head + ["\t".join(hdr2)] + ["\t".join(r) for r in rows2]) + "\n")
write("grf_swapped.mot", [h[2:] if h.startswith("1_") else "1_" + h if h.startswith("ground") else h for h in hdr], rows)
write("grf_mm.mot", hdr, [[str(float(v) * 1000) if "_p" in hdr[j] else v for j, v in enumerate(r)] for r in rows])
write("grf_pulls.mot", hdr, [[str(-abs(float(v))) if hdr[j] == "ground_force_vy" and 590 <= k <= 640 else v for j, v in enumerate(r)]
                             for k, r in enumerate(rows)])
PY
  for bad in swapped mm; do
    "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --grf grf_$bad.mot --no-figures \
        --out grf_$bad > /dev/null 2> err.txt; check "force plates ($bad): exit 2" 2 $?
    contains "names the file, the column and the time" err.txt "grf_$bad.mot: column '\(1_\)\?ground_force_px', t = "
    contains "says how far off the foot" err.txt "m off that foot's sole .*expected under the loaded foot, within 0.15 m"
    [ ! -e grf_$bad ]; check "nothing written ($bad)" 0 $?
  done
  "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --grf grf_pulls.mot --no-figures \
      --out grf_pulls > /dev/null 2> err.txt; check "a vertical plate force pulling the foot down: exit 2" 2 $?
  contains "names the row, the time, the column and the value" err.txt "grf_pulls.mot: row 591 (t = 0.9833 s), column 'ground_force_vy': -604.4137957 N; expected a vertical ground force >= -50 N"
else
  no_data "force plates that cannot be the motion's"
fi
# events that leave no foot on the ground for 0.43 s (the left toe-off long before the left heel
# strike): no ground reaction there, all of it the base residual, and a warning
if [ -f "$trial/IK/subject01_walk_IK.mot" ]; then
  "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --no-figures --cycle right \
      --events right_strike=0.633,1.867 left_off=0.79,2.02 left_strike=1.25 right_off=0.70 --out flight > flight.txt 2>&1
  check "events with a flight run" 0 $?
  contains "warns of the flight" flight.txt "WARNING: no foot is on the ground from 0.8 to 1.233 s (27 samples, by the given --events)"
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } $c["support"] == "none" { n++; if ($c["grf_human_l_Fy_N"] != 0 || $c["grf_human_r_Fy_N"] != 0) bad++ }
           END { exit !(n == 27 && bad == 0) }' flight/id.csv
  check "no ground reaction on a foot the events put in the air" 0 $?
else
  no_data "events with a flight"
fi
# compare_opensim.py --work: each joint's work from id.csv's torques and angles (central differences)
# against summary.json's energetics (hexo's own, from the motion's rates), on the default run without
# the straps (the wearer's torques then those without the exo); OpenSim's from its moments and angles
if [ -f "$trial/ID/Results/subject01_walk_ID.sto" ]; then
  "$hexo" id --no-straps --no-figures --out work_ns > /dev/null; check "the default run without straps" 0 $?
  python3 "$(dirname "$0")/../scripts/compare_opensim.py" work_ns/id.csv "$trial/ID/Results/subject01_walk_ID.sto" --mass-hexo 70.5 \
      --mass-osim 72.6 --offset 0.6183 --work "$trial/IK/subject01_walk_IK.mot" > work.txt; check "compare_opensim.py --work" 0 $?
  python3 - work.txt work_ns/summary.json <<'PY'
import json, sys
e = json.load(open(sys.argv[2]))["energetics"]["human"]
lines = [l.split() for l in open(sys.argv[1]) if l[:4] in ("hip_", "knee", "ankl")]
work = {l[0]: (float(l[1]), float(l[2])) for l in lines if "|" in l}
ok = len(work) == 6 and all(abs(work[j][0] * 70.5 - e[j]["positive_work_J"]) < 0.02 * e[j]["positive_work_J"] + 0.05 and
                            abs(work[j][1] * 70.5 - e[j]["negative_work_J"]) < 0.02 * abs(e[j]["negative_work_J"]) + 0.05 for j in work)
print(("ok" if ok else "FAIL") + ": --work's hexo columns are summary.json's energetics (within 2 %): " +
      ", ".join(f"{j} {work[j][0] * 70.5:.2f}/{e[j]['positive_work_J']:.2f} J" for j in sorted(work)))
sys.exit(0 if ok else 1)
PY
  [ $? = 0 ] || fails=$((fails + 1))
else
  no_data "compare_opensim.py --work"
fi
# an older SIMM/OpenSim header (datarows, no inDegrees line) over the trial's degrees: radians by
# OpenSim's default, so refused naming --angle-unit; with --angle-unit deg the same run as the .mot's own
if [ -f "$trial/IK/subject01_walk_IK.mot" ]; then
  awk 'BEGIN { print "Coordinates"; print "datacolumns 11"; print "datarows 151"; print "range 0 2.5" } /endheader/ { h = 1 } h { print }' \
      "$trial/IK/subject01_walk_IK.mot" > old_header.mot
  "$hexo" id --model "$models/subject01_exo.urdf" --gait old_header.mot --no-figures --out old_header 2> err.txt
  check "an older header's degrees without --angle-unit" 2 $?
  contains "says the file has no inDegrees line and names --angle-unit" err.txt "the file has no inDegrees line, so radians, OpenSim's default; --angle-unit deg if it holds degrees"
  "$hexo" id --model "$models/subject01_exo.urdf" --gait old_header.mot --angle-unit deg --no-figures --out old_header > /dev/null
  check "an older header with --angle-unit deg" 0 $?
  "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --no-figures --out new_header > /dev/null
  cmp -s old_header/id.csv new_header/id.csv; check "it gives the .mot's own run (the same file)" 0 $?
  # the pelvis path left out while the plates' centres of pressure lie in its frame: refused
  "$hexo" id --model "$models/subject01_exo.urdf" --gait "$trial/IK/subject01_walk_IK.mot" --ignore-pelvis-path \
      --grf "$trial/ExperimentalData/subject01_walk_grf.mot" --out no_path_grf 2> err.txt
  check "--ignore-pelvis-path with --grf" 2 $?
  contains "says why" err.txt "--grf with the pelvis path left out (--ignore-pelvis-path): the plates' centres of pressure lie in the recording's frame"
else
  no_data "an older header"
fi
# a motion file in radians whose header says degrees: the legs hardly move, and that is warned of
if [ -f "$trial/IK/subject01_walk_IK.mot" ]; then
  python3 - "$trial/IK/subject01_walk_IK.mot" <<'PY'
import math, sys
lines = open(sys.argv[1]).read().splitlines()
e = [k for k, l in enumerate(lines) if l.strip() == "endheader"][0]
hdr = lines[e + 1].split()
rows = [[v if h in ("time", "pelvis_tx", "pelvis_ty", "pelvis_tz") else repr(math.radians(float(v))) for h, v in zip(hdr, l.split())]
        for l in lines[e + 2:] if l.strip()]
open("radians_as_degrees.mot", "w").write("\n".join(lines[:e + 2] + ["\t".join(r) for r in rows]) + "\n")
PY
  "$hexo" id --model "$models/subject01_exo.urdf" --gait radians_as_degrees.mot --no-figures --out rad_deg > rad_deg.txt 2>&1
  rc=$?; [ "$rc" = 0 ] || [ "$rc" = 3 ]; check "radians read as degrees: runs or fails as a result (exit $rc), never silently" 0 $?
  contains "warns that the angles hardly move" rad_deg.txt "its hip, knee and ankle angles span at most 1.* deg, where walking's hips and knees move through 40-60 deg: are they radians"
else
  no_data "radians read as degrees"
fi
# --compare draws OpenSim's moments into the wearer's torque plot of the right cycle above (pictures)
if [ -n "$data" ] && [ -f "$data/opensim_gait10dof_subject01_walk/ID/Results/subject01_walk_ID.sto" ]; then
  "$hexo" id --gait "$trial/IK/subject01_walk_IK.mot" --grf "$trial/ExperimentalData/subject01_walk_grf.mot" \
      --pelvis-to-hip -0.0724 -0.0677 --input-cutoff 6 --cycle right \
      --compare "$data/opensim_gait10dof_subject01_walk/ID/Results/subject01_walk_ID.sto" --out cmp > /dev/null
  check "--compare with OpenSim's inverse dynamics" 0 $?
  contains "summary names the reference" cmp/summary.json '"compare": ".*subject01_walk_ID.sto"'
  ! cmp -s cmp/torques_human.png right_cycle/torques_human.png; check "the reference is drawn in the wearer's torque plot" 0 $?
  cmp -s cmp/torques_exo.png right_cycle/torques_exo.png; check "and not in the exo's" 0 $?
else
  no_data "--compare"
fi
fi

if part 3; then
if [ -n "$only" ]; then  # the two verification folders of part 1 that this part reads (their checks are there)
  "$hexo" verify --torques reference --fit none --replay exo --samples 60 --out verify > /dev/null
  "$hexo" verify --torques reference --fit none --samples 100 --out verify_both > /dev/null
fi
# Bad files for the table below: finite but absurd model quantities (hexo/bounds.hpp), a model
# nested 50 000 deep (it overflowed the XML parser's stack), a gait with two columns of one name,
# one whose base path alternates 0 and 1e300
model="${models:-.}/human_exo.urdf"
sed '0,/<mass value="9.8"\/>/s//<mass value="1e300"\/>/' "$model" > m_mass.urdf
sed '0,/<origin xyz="0 -0.3605 0" rpy="0 0 0"\/>/s//<origin xyz="0 -1e300 0" rpy="0 0 0"\/>/' "$model" > m_origin.urdf
sed '0,/stiffness="3000"/s//stiffness="1e300"/' "$model" > m_stiff.urdf
python3 -c "print('<robot name=\"x\">' + '<a>' * 50000 + '</a>' * 50000 + '</robot>')" > m_deep.urdf
# models that load in URDF terms but are no legs: a knee at the hip (a thigh of no length), a heel
# sphere 0.5 m above the ankle, a heel ahead of the ankle (the sole all in front of it), a strap from
# the left shank to the exo's right thigh
sed '0,/<origin xyz="0 -0.3605 0" rpy="0 0 0"\/>/s//<origin xyz="0 0 0" rpy="0 0 0"\/>/' "$model" > m_zero_thigh.urdf
sed '0,/<origin xyz="-0.05 -0.065 0"\/>/s//<origin xyz="-0.05 0.5 0"\/>/' "$model" > m_heel_up.urdf
sed '0,/<origin xyz="-0.05 -0.065 0"\/>/s//<origin xyz="0.3 -0.065 0"\/>/' "$model" > m_heel_ahead.urdf
sed '0,/human_link="H_shank_l" exo_link="E_shank_l"/s//human_link="H_shank_l" exo_link="E_thigh_r"/' "$model" > m_strap_cross.urdf
sed '0,/<mass value="9.8"\/>/s//<mass value="9.8kg"\/>/' "$model" > m_mass_unit.urdf
sed '1s/$/,hip_r_deg/; 2,$s/$/,0/' gait.csv > dup.csv
awk -F, 'NR == 1 { print $0 ",base_x_m,base_y_m"; next } { print $0 "," (NR % 2 ? "1e300" : "0") ",0.9" }' gait.csv > base_absurd.csv

# Bad options and files, table-driven: each gives exit code 2, one message naming the option or the
# file and element, the value and what was expected, and no output folder. Fields: message part | arguments.
touch a_file
# a gait CSV whose columns name their units (for --angle-unit, which then acts on nothing)
printf 'time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg\n' > units.csv
for k in 0 1 2 3 4 5; do echo "0.0$k,0,0,0,0,0,0,0" >> units.csv; done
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
--strap-stiffness: value -5 is out of range; expected a finite number in [0, 1e+07]|id --strap-stiffness -5
--strap-damping: value -1 is out of range|id --strap-damping -1
--exo-delay: value nan is out of range|id --exo-delay nan
--exo-delay: value inf is out of range|id --exo-delay inf
--exo-delay: '1x' is not a number|id --exo-delay 1x
--contact-height: value 1 is out of range; expected a finite number in [0, 0.2]|id --contact-height 1
--input-cutoff: value -2 is out of range|id --input-cutoff -2
--split: bogus not in {ren,linear,lever}|id --split bogus
--ds-horizontal: sideways not in {share,com,pivot}|id --ds-horizontal sideways
--pivot-height needs --ds-horizontal pivot|id --ds-horizontal share --pivot-height 0.2
--frame-time with --no-figures: the frame it places is not drawn|id --frame-time 0.5 --no-figures
--exo-mode: an option of hexo id (the exo's modes and design, docs/design_studies.md), not of hexo verify|verify --exo-mode passive
--assist 'hip=0.3,hip=0.5': hip given twice|id --exo-mode assist --assist hip=0.3,hip=0.5
has no <hexo:torso>, so the lumbar angle would be read and not used|id --gait a_file --column lumbar=trunk
--samples 200 with --gait: it samples the default gait; a recording keeps its own samples|id --samples 200 --gait a_file
--strap-stiffness with --no-straps: hexo id then leaves the strap forces out|id --no-straps --strap-stiffness 5000
--strap-damping with --no-straps: hexo id then leaves the strap forces out|id --no-straps --strap-damping 5
has its contacts from its own gait events, so it would change nothing|id --contact-height 0.05
--ignore-pelvis-path: default (OpenSim subject01 right cycle, 6-harmonic Fourier fit, made symmetric) has no pelvis path|id --ignore-pelvis-path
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
--wrong-mass-link: the model has no link named 'nosuch'|verify --torques reference --wrong-mass-link nosuch
need a recorded --gait|verify --grf a_file
--column 'hipr=x': expected ANGLE=COLUMN or ANGLE=-COLUMN|id --gait gait.csv --column hipr=x
missing column 'KneeR' (mapped to knee_r by --column)|id --gait gait.csv --column knee_r=KneeR
--column, --angle-unit and --time-column need a recorded --gait|id --column hip_r=x
--angle-unit: grad not in {auto,deg,rad}|id --angle-unit grad
gives the unit of columns mapped by --column, and none is|id --gait units.csv --angle-unit rad
--input-cutoff 500 Hz: gait.csv is sampled at 809.717 Hz (1000 samples over 1.234 s); expected a cut-off below half of it, 404.858 Hz|id --gait gait.csv --input-cutoff 500
--input-cutoff filters a recorded --gait|id --input-cutoff 5
--pelvis-to-hip: gait.csv is not an OpenSim motion file|id --gait gait.csv --pelvis-to-hip 0 0
--cycle left: default (OpenSim subject01 right cycle, 6-harmonic Fourier fit, made symmetric): cycle selection: the gait is periodic|verify --cycle left
--strap-stiffness: value 1e8 is out of range; expected a finite number in [0, 1e+07]|verify --strap-stiffness 1e8
--split: it acts on the inverse dynamics whose torques hexo verify replays with --torques id; with --torques reference it would change nothing|verify --torques reference --split linear
--wrong-mass-link: it acts in the verification of the verifier's own Newton-Euler torques (--torques reference); with --torques id it would change nothing|verify --wrong-mass-link H_thigh_r
--torques: nosuch.csv is neither id, reference nor a readable file|verify --torques nosuch.csv
--no-straps with --torques reference: it would leave the straps out of the verifier's own Newton-Euler torques while its forward model keeps them, which is the deliberate error --id-no-straps|verify --torques reference --no-straps
m_mass.urdf: link 'H_thigh_r' <inertial>: mass 1e+300 kg; expected a segment's mass, 0.001 to 1000 kg|id --model m_mass.urdf
m_origin.urdf: joint 'H_knee_r': origin xyz="0 -1e+300 0" has a coordinate beyond +-10 m|id --model m_origin.urdf
m_stiff.urdf: <hexo:strap name="strap_shank_l">: stiffness="1e300" N/m; expected at most 1e+07 N/m|id --model m_stiff.urdf
m_deep.urdf: line 1: XML elements nested more than 64 deep|verify --model m_deep.urdf
m_zero_thigh.urdf: joint 'H_knee_r': origin 0 0 is 0 m from the joint of link 'H_thigh_r'; expected a segment of at least 0.05 m|id --model m_zero_thigh.urdf
m_heel_up.urdf: link 'H_foot_r' <collision name="H_heel_r">: the contact point is 0.5 m above the ankle standing; expected below it|id --model m_heel_up.urdf
m_heel_ahead.urdf: link 'H_foot_r': its contact points are all ahead of the ankle standing; expected a heel behind it (or below it) and a toe ahead of it|id --model m_heel_ahead.urdf
m_strap_cross.urdf: <hexo:strap name="strap_shank_l">: joins the wearer's left leg ('H_shank_l') to the exo's right leg ('E_thigh_r')|id --model m_strap_cross.urdf
m_mass_unit.urdf: link 'H_thigh_r' <mass>: value="9.8kg": '9.8kg' is not a number (in kg, without a unit)|id --model m_mass_unit.urdf
dup.csv: line 1: columns 3 and 9 are both named 'hip_r_deg'|id --gait dup.csv
base_absurd.csv: sample 2: base path x 1e+300 m (base_x_m, or pelvis_tx with --pelvis-to-hip) is beyond +-1e+05 m|id --gait base_absurd.csv
TABLE

# an empty argument (CLI11 used to loop for ever on `verify "" --bogus`: found by fuzz_options)
timeout 20 "$hexo" verify "" --bogus > /dev/null 2> err.txt; check "empty argument" 2 $?
contains "says which argument is empty" err.txt "argument 2 is empty"

# an output folder that cannot be created (a path through a regular file)
"$hexo" id --out a_file/sub > /dev/null 2> err.txt; check "output folder cannot be created" 2 $?
contains "names the folder" err.txt "a_file/sub"

# a simulation that fails: exit code 3, the time and the reason, results up to then kept and marked
# partial (at most 200 IDA steps between two output samples: the replay runs out of them at about 0.22 s)
"$hexo" verify --torques reference --fit none --samples 60 --max-steps 200 --out failed > /dev/null 2> err.txt; check "failed simulation" 3 $?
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
"$hexo" verify --torques reference --fit none --samples 60 --max-steps 20 --out failed_ref > /dev/null 2> err.txt; check "failed reference" 3 $?
contains "says the reference ran out of steps" err.txt "more than 20 steps before the next output"
contains "summary: the reference failed" failed_ref/summary.json '"message": "IDA failed (IDA_TOO_MUCH_WORK): more than 20 steps'
contains "summary: the replay was not run" failed_ref/summary.json '"message": "not run: the reference failed"'
# the same with hexo id's torques (the default): its reference (the motion placed on the contact
# model) stops at once; exit 3 with the rows it reached, and nothing of it reads as a result
"$hexo" verify --samples 60 --max-steps 10 --no-figures --out failed_id > /dev/null 2> err.txt; check "failed reference, hexo id's torques" 3 $?
contains "says the reference failed" failed_id/summary.json '"reason": "the reference failed at t = '
awk -F, 'NR > 1 { n++ } END { exit !(n >= 1 && n < 60) }' failed_id/verify.csv; check "verify.csv holds the rows the reference reached" 0 $?
python3 -c 'import json, sys; s = json.load(open(sys.argv[1])); sys.exit(not (s["partial"] and s["ground_reference_vs_torques"] is None and s["replayed_vs_needed_torque_rms_Nm"] is None))' failed_id/summary.json
check "the reference's comparisons null when it did not end" 0 $?
# a failed run reports no number that reads as a result: the errors, the bands, and (the reference
# failed) the torque check and the support are null, with partial and the reason
python3 - failed/summary.json failed_ref/summary.json <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
ok = all(s["partial"] and s["reason"] and s["angle_error_deg"] is None and s["max_abs_angle_error_deg"] is None
         and s["within_paper_bands"] is None for s in (a, b))
ok = ok and a["reason"].startswith("the replay failed at t = 0.2") and a["residual_support"]["replay_change"] is None
ok = ok and b["reason"].startswith("the reference failed") and b["ne_vs_dae_torque_max_abs_diff_Nm"] is None and b["residual_support"] is None
print(("ok" if ok else "FAIL") + ": failed runs: no error, band or support number, partial with the reason: " + a["reason"][:60] + " / " + b["reason"][:60])
sys.exit(0 if ok else 1)
PY
[ $? = 0 ] || fails=$((fails + 1))
# the largest strap stiffness that the option allows works from t = 0 (1e8 did not: the initial solve)
"$hexo" verify --torques reference --fit none --samples 40 --replay exo --strap-stiffness 1e7 --out stiff > /dev/null 2> err.txt
rc=$?; [ "$rc" = 0 ] || [ "$rc" = 1 ]; check "verify with the largest strap stiffness allowed runs (exit $rc)" 0 $?

# a result that is absurd (unfiltered, 2e-5 s samples whose hip angle jumps by 340 deg each: accelerations of
# 1e10 rad/s^2) is not written as a result: exit 3, the reason, summary partial, no torque ranges
python3 -c "
print('time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg')
for k in range(40): print(f'{k * 2e-5:.5f},0,{170 if k % 2 else -170},-5,2,-10,-20,0')" > spiky.csv
"$hexo" id --gait spiky.csv --input-cutoff 0 --out spiky > /dev/null 2> err.txt; check "an absurd inverse-dynamics result" 3 $?
contains "names the sample, the value and the bound" err.txt "human_hip_r_torque_Nm = .* N m (beyond +-1e+06 N m)"
contains "summary: partial" spiky/summary.json '"partial": true'
contains "summary: the reason" spiky/summary.json '"reason": "sample 1 (t = 0 s): human_hip_r_torque_Nm'
if grep -q torque_range spiky/summary.json; then echo "FAIL: an absurd run's summary has torque ranges"; fails=$((fails + 1)); else echo "ok: no torque range in it"; fi
# a motion no feet carry, unfitted: the wearer's right hip axis turned the other way (axis 0 0 -1, a
# model that loads) mirrors that hip's motion, and the base residual passes twice the body weight
awk '/name="H_hip_r"/ { hip = 1 } hip && /<axis/ { sub(/0 0 1/, "0 0 -1"); hip = 0 } { print }' "$models/human_exo.urdf" > hip_turned.urdf
grep -q 'xyz="0 0 -1"' hip_turned.urdf; check "the turned hip's model made" 0 $?
"$hexo" id --model hip_turned.urdf --fit none --no-figures --out hip_turned > /dev/null 2> err.txt; check "a residual beyond twice the weight: exit 3" 3 $?
contains "says how large and why" err.txt "the wearer's base residual is [0-9]* N, more than 2 times the wearer's weight (692 N): the motion (not fitted) is not one the feet can carry"
contains "summary: partial" hip_turned/summary.json '"partial": true'
if grep -q "1e+300\|1e300" good/summary.json; then echo "FAIL: a sentinel value in summary.json"; fails=$((fails + 1)); else echo "ok: no sentinel value in summary.json"; fi

# Outputs: a run's folder holds exactly that run's files, each protected without --force
rm verify/summary.json
"$hexo" verify --torques reference --fit none --replay exo --samples 60 --out verify > /dev/null 2> err.txt; check "verify.csv is protected without --force" 2 $?
contains "names it" err.txt "already holds results ("
contains "says how to replace them" err.txt "pass --force to replace them"
"$hexo" id --samples 100 --out verify --force > /dev/null; check "hexo id --force into a verify folder" 0 $?
[ "$(ls -A verify | sort | tr '\n' ' ')" = "id.csv summary.json " ]; check "it holds only that run's files ($(ls -A verify | tr '\n' ' '))" 0 $?
# the OpenSim files of --sto too: an earlier run's go when a run without --sto replaces it
"$hexo" id --samples 100 --no-figures --sto --out stale_sto > /dev/null; check "hexo id --sto" 0 $?
"$hexo" id --samples 100 --no-figures --out stale_sto --force > /dev/null; check "hexo id --force over a --sto run" 0 $?
[ "$(ls -A stale_sto | sort | tr '\n' ' ')" = "id.csv summary.json " ]; check "the earlier run's .sto and .mot files are gone ($(ls -A stale_sto | tr '\n' ' '))" 0 $?
# a second run into a folder in use: refused, naming the process (the first: IDA steps of 10 us, for
# many seconds; ended by SIGTERM, which leaves neither the folder it created nor its lock)
"$hexo" verify --torques reference --fit none --samples 250 --max-step 1e-5 --out busy > /dev/null 2>&1 &
first=$!
for _ in $(seq 100); do [ -s busy/.hexo.lock ] && break; sleep 0.1; done
"$hexo" id --out busy --force > /dev/null 2> err.txt; check "a second run into a folder in use" 2 $?
contains "names the process that holds it" err.txt "--out busy: in use by process $first"
kill -TERM "$first"; wait "$first"
[ ! -e busy ]; check "SIGTERM leaves no folder of the run it ended" 0 $?
# Ctrl-C (SIGINT) the same: sent through timeout, which gives its child the default SIGINT (a
# background job's is ignored, and hexo keeps a signal ignored on entry ignored)
timeout 120 "$hexo" verify --torques reference --fit none --samples 250 --max-step 1e-5 --out interrupted > /dev/null 2>&1 &
waiter=$!
for _ in $(seq 100); do [ -s interrupted/.hexo.lock ] && break; sleep 0.1; done
[ -s interrupted/.hexo.lock ]; check "the run to interrupt holds its folder" 0 $?
kill -INT "$waiter"; wait "$waiter"
[ ! -e interrupted ]; check "Ctrl-C leaves no empty folder" 0 $?
# SIGKILL cannot be caught: what a run killed while writing leaves (its staging folder, a temporary
# file of an older hexo; made here by hand, the moment is too short to hit) goes with the next run
"$hexo" verify --torques reference --fit none --samples 250 --max-step 1e-5 --out killed > /dev/null 2>&1 &
victim=$!
for _ in $(seq 100); do [ -s killed/.hexo.lock ] && break; sleep 0.1; done
kill -KILL "$victim"; wait "$victim" 2> /dev/null
[ -e killed/.hexo.lock ]; check "SIGKILL leaves the folder and its lock file" 0 $?
mkdir -p killed/.hexo-run-999999 && echo half > killed/.hexo-run-999999/id.csv && echo half > killed/.id.csv.tmp999999
"$hexo" id --samples 100 --out killed > /dev/null; check "the next run into a killed run's folder" 0 $?
[ "$(ls -A killed | sort | tr '\n' ' ')" = "id.csv summary.json " ]; check "leaves only its own files ($(ls -A killed | tr '\n' ' '))" 0 $?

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
mkdir -p picfail/frame.png/keep  # a folder (not empty, so not an earlier run's file to clear) where a picture goes
"$hexo" id --out picfail --force > /dev/null 2> err.txt; check "a picture that cannot be written" 3 $?
contains "names it and why" err.txt "frame.png: Is a directory"
[ -s picfail/id.csv ] && [ -s picfail/summary.json ]; check "the results are kept" 0 $?
"$hexo" id --no-figures --out nofig > /dev/null; check "--no-figures" 0 $?
[ -z "$(ls nofig | grep -E '\.(png|svg|gif|html)$')" ]; check "--no-figures writes no pictures and no page" 0 $?
"$hexo" id --samples 13 --no-figures --out fit_coarse > fit_coarse.txt; check "--samples 13, the fewest: fitted on the splines between them" 0 $?
! grep -q "did not converge" fit_coarse.txt; check "--samples 13: the fit converges" 0 $?
"$hexo" id --samples 12 --out fit_coarse_bad 2> err.txt; check "--samples under 13" 2 $?
contains "names the option and its range" err.txt "--samples: Value 12 not in range 13 to 1000000"
"$hexo" id --frame-time 9 --out frame_bad 2> err.txt; check "--frame-time outside the range" 2 $?
contains "names the option and the range" err.txt "frame-time 9: outside the written time range, expected 0 to"
"$hexo" id --compare nomoments.csv --out cmp_bad 2> err.txt; check "--compare: a missing file" 2 $?
contains "names the file" err.txt "nomoments.csv"
printf 'time,foo\n0,1\n1,2\n' > nomoments.csv
"$hexo" id --compare nomoments.csv --out cmp_bad 2> err.txt; check "--compare: no moment column" 2 $?
contains "names the expected columns" err.txt "hip_flexion_r_moment"
[ ! -e cmp_bad ]; check "no output folder on a bad --compare" 0 $?
"$hexo" id --compare nomoments.csv --no-figures --out cmp_bad 2> err.txt; check "--compare with --no-figures" 2 $?
# one hexo run drawn under another: id.csv itself (its text column `support` left out), here the
# default run with the exo's straps under the run without them
"$hexo" id --samples 100 --no-figures --out cmp_base > /dev/null
"$hexo" id --samples 100 --no-straps --compare cmp_base/id.csv --out cmp_idcsv > /dev/null 2> err.txt; check "--compare with hexo's own id.csv" 0 $?
contains "summary names it" cmp_idcsv/summary.json '"compare": "cmp_base/id.csv"'

# hexo model: a subject's model from stature and body mass (Winter 2009), loaded by hexo id
"$hexo" model --height 1.8034 --mass 72.6 --out winter.urdf > model.txt; check "hexo model --height --mass" 0 $?
contains "says what it wrote" model.txt "wearer 72.6 kg"
"$hexo" id --model winter.urdf --no-figures --out winter_id > /dev/null; check "hexo id on the model hexo model wrote" 0 $?
# peaks per kg of an adult's walking (hip about -0.8..0.6, knee -0.9..0.5, ankle -1.8..0.3 N m/kg, the
# kinematics issue's list), up to 1.5 times those magnitudes (the shipped model's ankle reaches -2.5:
# its push-off on the foot's tip, docs/motion_fit.md), and each joint moving
python3 - winter_id/summary.json <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))["torque_range"]["human"]
bounds = {"hip": (-1.2, 0.9), "knee": (-1.35, 0.75), "ankle": (-2.7, 0.45)}
bad = [f"{j}: {v['min_Nm_per_kg']:.2f} .. {v['max_Nm_per_kg']:.2f}" for j, v in p.items()
       if not (bounds[j[:-2]][0] <= v["min_Nm_per_kg"] and v["max_Nm_per_kg"] <= bounds[j[:-2]][1]
               and v["max_Nm_per_kg"] - v["min_Nm_per_kg"] > 0.4)]
print("FAIL: the Winter model's moments per kg are not an adult's: " + "; ".join(bad) if bad else "ok: the Winter model's moments per kg are an adult's")
sys.exit(1 if bad else 0)
PY
[ $? = 0 ] || fails=$((fails + 1))
"$hexo" model --height 1.8034 --mass 72.6 --out winter.urdf 2> err.txt; check "hexo model does not replace a file without --force" 2 $?
contains "names --force" err.txt "give --force"
"$hexo" model --height 1.8034 --mass 72.6 --out winter.urdf --force > winter.txt; check "hexo model --force" 0 $?
if grep -q "WARNING" winter.txt; then echo "FAIL: an adult's model is warned of"; fails=$((fails + 1)); else echo "ok: no warning for an adult's model"; fi
"$hexo" model --height 1.0 --mass 25 --out child.urdf > child.txt; check "hexo model of a 25 kg child" 0 $?
contains "warns that the adult exo is half the child's mass" child.txt "WARNING: the exo's 12 kg is 48 % of the wearer's 25 kg"
if grep -q "body mass index" child.txt; then echo "FAIL: a child's build (25 kg/m^2) is warned of"; fails=$((fails + 1)); else echo "ok: a child's build is no odd one"; fi
"$hexo" model --height 1.0 --mass 300 --out heavy.urdf > heavy.txt; check "hexo model at 300 kg/m^2 writes the model" 0 $?
contains "warns of a build the table is not of" heavy.txt "WARNING: --height 1 m and --mass 300 kg give a body mass index of 300 kg/m^2, outside 16 to 40"
"$hexo" model --height 2.5 --mass 25 --out thin.urdf > thin.txt; check "hexo model at 4 kg/m^2 writes the model" 0 $?
contains "and of the other end" thin.txt "body mass index of 4 kg/m^2"
"$hexo" model --height 3.1 --mass 72.6 --out tall.urdf 2> err.txt; check "hexo model: a stature beyond a human's" 2 $?
contains "names the option, the value and the range" err.txt "\-\-height 3.1: expected a stature in m within \[1, 2.5\]"
"$hexo" model --height 1.8 --mass 12 --out light.urdf 2> err.txt; check "hexo model: a body mass below a human's" 2 $?
contains "names the option, the value and the range" err.txt "\-\-mass 12: expected a body mass in kg within \[25, 300\]"
"$hexo" model --height abc --mass 70 --out x.urdf 2> err.txt; check "hexo model: a stature that is no number" 2 $?
contains "names the option and the value" err.txt "\-\-height: 'abc' is not a finite number"
"$hexo" model --height 1.8 --mass 70 2> err.txt; check "hexo model without --out" 2 $?
contains "names --out" err.txt "\-\-out is required"
"$hexo" model --height 1.8 --out x.urdf 2> err.txt; check "hexo model without --mass" 2 $?
contains "names --mass" err.txt "\-\-mass is required"
[ ! -e tall.urdf ] && [ ! -e light.urdf ] && [ ! -e x.urdf ]; check "no model file on bad input" 0 $?
if [ -n "$models" ] && [ -f "$models/subject01.json" ]; then
  # the subject-file route writes what models/make_human_exo.py writes, line for line but the comment
  "$hexo" model --subject "$models/subject01.json" --out subject.urdf > subject.txt; check "hexo model --subject" 0 $?
  cmp -s <(sed 2d subject.urdf) <(sed 2d "$models/subject01_exo.urdf"); check "hexo model --subject writes make_human_exo.py's model" 0 $?
  contains "says the model carries the pelvis offset" subject.txt "hip axis in the recordings' pelvis frame: -0.0724 -0.0677 m"
  "$hexo" model --subject "$models/subject01.json" --height 1.8 --out both.urdf 2> err.txt; check "hexo model --subject with --height" 2 $?
  printf '{"upper_body": {"mass": 40}}' > bad_subject.json
  "$hexo" model --subject bad_subject.json --out bad_subject.urdf 2> err.txt; check "hexo model: an incomplete subject file" 2 $?
  contains "names the file, the segment and the entry" err.txt "bad_subject.json: segment 'upper_body' needs 'com'"
  # a subject file whose knee sits above the hip (the thigh's knee entry with its sign turned): refused,
  # naming the subject file (the model made from it), not the URDF it would write
  python3 -c 'import json, sys; s = json.load(open(sys.argv[1])); s["thigh"]["knee"][1] *= -1; json.dump(s, open("knee_up.json", "w"))' "$models/subject01.json"
  "$hexo" model --subject knee_up.json --out knee_up.urdf 2> err.txt; check "hexo model: a knee above the hip" 2 $?
  contains "names the subject file and the joint" err.txt "the model made from knee_up.json: joint 'H_knee_r': sits 0.4541 m above the joint of link 'H_thigh_r' standing"
  [ ! -e knee_up.urdf ]; check "nothing written for it" 0 $?
  # the residual reduction's torso: its options act only together and with a subject file
  "$hexo" model --height 1.8 --mass 70 --residuals-gait gait.csv --residuals-grf gait.csv --out rra.urdf 2> err.txt
  check "hexo model --residuals-gait without --subject" 2 $?
  contains "asks for a subject file" err.txt "give it with --subject"
  "$hexo" model --subject "$models/subject01.json" --residuals-gait gait.csv --out rra.urdf 2> err.txt
  check "hexo model --residuals-gait without its force plates" 2 $?
  contains "names the option it needs" err.txt "\-\-residuals-gait and \-\-residuals-grf go together"
  "$hexo" model --subject "$models/subject01.json" --residuals-cycle left --out rra.urdf 2> err.txt
  check "hexo model --residuals-cycle alone" 2 $?
  "$hexo" model --subject "$models/subject01.json" --residuals-gait gait.csv --residuals-grf gait.csv --out rra.urdf 2> err.txt
  check "hexo model --residuals-gait without a pelvis path" 2 $?
  contains "says what the recording lacks" err.txt "gait.csv: no pelvis path"
  [ ! -e rra.urdf ]; check "no model file from a refused residual reduction" 0 $?
fi

fi

echo "$fails failed"
[ "$fails" = 0 ]
