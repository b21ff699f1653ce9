#!/usr/bin/env bash
# hexo id's exo modes and design parameters, and hexo sweep (docs/design_studies.md): exit codes, messages
# that name the option, and results checked against runs that do not use the code under test.
# Usage: design_test.sh HEXO_BINARY WORK_DIR [PART]: PART main (all but the verifying sweep), verify (the
# verifying sweep only, which runs the forward model: the slowest part under the sanitizers) or all (the default)
set -u
hexo="$1"
work="$2"
part="${3:-all}"
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fails=0
check() {  # check NAME EXPECTED_RC ACTUAL_RC
  if [ "$2" != "$3" ]; then echo "FAIL: $1: exit code $3, expected $2"; fails=$((fails + 1)); else echo "ok: $1"; fi
}
contains() {  # contains NAME FILE TEXT
  if grep -q -- "$3" "$2"; then echo "ok: $1"; else echo "FAIL: $1: '$3' not in $(cat "$2")"; fails=$((fails + 1)); fi
}
pycheck() {  # pycheck NAME PYTHON_EXPRESSION_EXITING_0_ON_SUCCESS
  if python3 -c "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fails=$((fails + 1)); fi
}
id="--samples 120 --fit none --no-figures"

if [ "$part" != verify ]; then
# ---- exo modes ----
"$hexo" id $id --exo-mode passive --out passive > passive.txt; check "passive" 0 $?
contains "the console table has the energetics" passive.txt "wearer vs without the exo"
pycheck "passive: the exo's hips and knees give no torque, the wearer's hips work more than without the exo" "
import json, sys
e = json.load(open('passive/summary.json'))['energetics']
ok = all(e['exo'][j]['peak_torque_Nm'] < 1e-9 for j in ('hip_r', 'knee_r', 'hip_l', 'knee_l'))
ok = ok and e['human_change_vs_without_exo']['hip_r']['positive_work_J'] > 0 and e['cycle_closed']
sys.exit(0 if ok else 1)"

"$hexo" id $id --exo-mode transparent --out transparent > /dev/null; check "transparent" 0 $?
"$hexo" id $id --exo-delay 0 --strap-stiffness 0 --strap-damping 0 --out loose > /dev/null; check "the paper's route with loose straps" 0 $?
pycheck "transparent: the wearer's torques are those of straps that carry nothing" "
import csv, sys
a = list(csv.DictReader(open('transparent/id.csv'))); b = list(csv.DictReader(open('loose/id.csv')))
cols = [c for c in a[0] if c.startswith('human_') and c.endswith('_torque_Nm')]
worst = max(abs(float(x[c]) - float(y[c])) for x, y in zip(a, b) for c in cols)
sys.exit(0 if len(a) == len(b) == 120 and len(cols) == 6 and worst < 1e-9 else 1)"

"$hexo" id $id --exo-mode assist --assist hip=0.3,knee=0.2 --out assist > /dev/null; check "assist" 0 $?
pycheck "assist: the exo's hip torque is 0.3 of the wearer's with the transparent exo" "
import csv, sys
a = list(csv.DictReader(open('assist/id.csv'))); t = list(csv.DictReader(open('transparent/id.csv')))
worst = max(abs(float(x['exo_hip_r_torque_Nm']) - 0.3 * float(y['human_hip_r_torque_Nm'])) for x, y in zip(a, t))
sys.exit(0 if worst < 1e-9 else 1)"

"$hexo" id $id --assist hip=0.3 --out bad 2> err.txt; check "--assist without the assist mode" 2 $?
contains "names --exo-mode assist" err.txt "needs --exo-mode assist"
"$hexo" id $id --exo-mode assist --assist hip=0.3,ankle=1 --out bad 2> err.txt; check "--assist with an unknown joint" 2 $?
contains "names the item" err.txt "'ankle=1'"
"$hexo" id $id --exo-mode passive --exo-delay 0.02 --out bad 2> err.txt; check "--exo-delay with a force mode" 2 $?
contains "says where the delay acts" err.txt "acts only with --exo-mode kinematic"
"$hexo" id $id --exo-mode passive --strap-damping 10 --out bad 2> err.txt; check "--strap-damping where it does nothing" 2 $?
contains "says where it acts" err.txt "the damping acts only with --exo-mode kinematic"
"$hexo" id $id --exo-mode transparent --strap-stiffness 1000 --out bad 2> err.txt; check "--strap-stiffness with the transparent exo" 2 $?
"$hexo" id $id --exo-mode passive --strap-stiffness 0 --out bad 2> err.txt; check "passive with slack straps" 2 $?
contains "names the strap option" err.txt "strap-stiffness"
[ ! -e bad ]; check "no output folder on bad input" 0 $?
"$hexo" verify --exo-mode passive --out bad 2> err.txt; check "hexo verify has no --exo-mode" 2 $?
"$hexo" id $id --exo-load wearer --out bad 2> err.txt; check "--exo-load wearer in the kinematic mode" 2 $?
contains "names the modes it acts in" err.txt "needs --exo-mode transparent, passive or assist"
"$hexo" id $id --exo-mode passive --exo-load wearer --exo-feet own --out bad 2> err.txt; check "--exo-feet with feet that carry nothing" 2 $?
contains "says why it does nothing there" err.txt "the exo's feet then carry nothing"
# the exo's feet bound to the wearer's shoes (the default) or on their own
"$hexo" id $id --out bound_feet > /dev/null; check "the exo's feet bound" 0 $?
"$hexo" id $id --exo-feet own --out own_feet > /dev/null; check "--exo-feet own" 0 $?
pycheck "bound: each foot pair within mu = 0.3 together, the wearer's columns unchanged; own: each exo foot within its own cone, the rest its base residual" "
import csv, json, sys
b = list(csv.DictReader(open('bound_feet/id.csv'))); o = list(csv.DictReader(open('own_feet/id.csv')))
f = lambda r, c: float(r[c])
pair = own = 0.0
for x, y in zip(b, o):
    for s in 'rl':
        fy = f(x, f'grf_human_{s}_Fy_N') + f(x, f'grf_exo_{s}_Fy_N')
        pair = max(pair, abs(f(x, f'grf_human_{s}_Fx_N') + f(x, f'grf_exo_{s}_Fx_N')) - 0.3 * fy)
        own = max(own, abs(f(y, f'grf_exo_{s}_Fx_N')) - 0.3 * f(y, f'grf_exo_{s}_Fy_N'))
human = all(x[c] == y[c] for x, y in zip(b, o) for c in x if c.startswith('human_') or c.startswith('grf_human_'))
res = lambda rows: sum(abs(f(r, 'exo_residual_Fx_N')) for r in rows) / len(rows)  # mean: 4.1 N bound, 7.9 N own (measured); the peak, 41.6 N either way, is not at a foot's clip
feet = [json.load(open(d + '/summary.json'))['parameters']['exo_feet'] for d in ('bound_feet', 'own_feet')]
sys.exit(0 if len(b) == len(o) == 120 and pair < 1e-6 and own < 1e-6 and human and res(b) < 0.7 * res(o) and feet == ['bound to the wearer\'s shoes', 'on their own'] else 1)"
# with the motion fit: the unfitted motion's single support puts the pivot point below the centre of mass
"$hexo" id --samples 120 --no-figures --exo-mode passive --exo-load wearer --out on_wearer > /dev/null; check "passive, the exo on the wearer" 0 $?
pycheck "the exo's feet carry nothing" "
import csv, sys
r = list(csv.DictReader(open('on_wearer/id.csv')))
cols = [c for c in r[0] if c.startswith('grf_exo_')]
sys.exit(0 if cols and all(float(x[c]) == 0 for x in r for c in cols) else 1)"
pycheck "the exo on the wearer: the wearer's pivot point estimated, the exo has none" "
import json, sys
d = json.load(open('on_wearer/summary.json'))
v = d['parameters']['virtual_pivot']
sys.exit(0 if v['exo_m_above_com'] is None and v['human_m_above_com'] != 0.2 and not any('pivot' in w for w in d['warnings']) else 1)"

# ---- design parameters ----
"$hexo" id $id --exo-mass-scale 2 --exo-knee-offset 20 0 --out design > design.txt; check "exo mass scale and knee offset" 0 $?
contains "warns that the kinematic mode's wearer does not feel the exo's mass" design.txt "WARNING: --exo-mass-scale in the kinematic mode changes the exo's torques, not the wearer's"
pycheck "summary.json records the design" "
import json, sys
d = json.load(open('design/summary.json'))['parameters']['exo_design']
sys.exit(0 if abs(d['exo_mass_kg'] - 24) < 1e-9 and d['knee_offset_mm'] == [20, 0] else 1)"
"$hexo" id $id --exo-hip-offset 200 0 --out bad 2> err.txt; check "hip offset beyond 100 mm" 2 $?
contains "names the option" err.txt "exo-hip-offset"

# ---- hexo sweep ----
sw="--vary strap-stiffness=0:4000:3 --vary exo-mode=kinematic,passive"
fixed="-- --samples 60 --fit none"
"$hexo" sweep --out whole.csv $sw --threads 2 $fixed > sweep.txt 2> progress.txt; check "a sweep with a failing case ends with code 1" 1 $?
contains "the progress line" progress.txt "6/6 cases"
[ "$(($(wc -l < whole.csv) - 1))" = 6 ]; check "one row per case" 0 $?
pycheck "the failing case is a row with its error, the others have results" "
import csv, sys
r = {int(x['case']): x for x in csv.DictReader(open('whole.csv'))}
bad = r[1]  # stiffness 0, passive
ok = bad['status'] == 'bad input' and 'stiffness 0' in bad['error'] and bad['human_hip_r_peak_torque_Nm'] == ''
ok = ok and all(r[k]['status'] == 'ok' and float(r[k]['human_hip_r_peak_torque_Nm']) > 10 for k in (0, 2, 3, 4, 5))
ok = ok and r[3]['strap-stiffness'] == '2000' and r[3]['exo-mode'] == 'passive'
sys.exit(0 if ok else 1)"
"$hexo" id --samples 60 --fit none --no-figures --strap-stiffness 2000 --exo-mode passive --out case3 > /dev/null; check "case 3 by hexo id" 0 $?
pycheck "case 3's row is hexo id's summary" "
import csv, json, sys
r = {int(x['case']): x for x in csv.DictReader(open('whole.csv'))}[3]
e = json.load(open('case3/summary.json'))['energetics']
ok = all(abs(float(r['human_' + j + '_positive_work_J']) - e['human'][j]['positive_work_J']) < 1e-12 and
         abs(float(r['exo_' + j + '_peak_torque_Nm']) - e['exo'][j]['peak_torque_Nm']) < 1e-12 for j in ('hip_r', 'knee_l', 'ankle_r'))
sys.exit(0 if ok else 1)"
"$hexo" sweep --out s1.csv $sw --shard 1/2 $fixed > /dev/null 2>&1; check "shard 1/2 (cases 0, 2, 4)" 0 $?
"$hexo" sweep --out s2.csv $sw --shard 2/2 $fixed > /dev/null 2>&1; check "shard 2/2 (cases 1, 3, 5; 1 fails)" 1 $?
"$hexo" sweep merge --out merged.csv s2.csv s1.csv > merge.txt; check "merge the shards" 0 $?
"$hexo" sweep merge --out whole_sorted.csv whole.csv > /dev/null; check "merge the whole sweep" 0 $?
nowall() { python3 -c "
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
i = rows[0].index('wall_time_s')
for r in rows: print(','.join(r[:i] + r[i + 1:]))" "$1"; }
cmp -s <(nowall merged.csv) <(nowall whole_sorted.csv); check "two shards merged equal the whole sweep (but for wall times)" 0 $?
"$hexo" sweep merge --out part.csv s1.csv > merge.txt; check "a merge that misses cases ends with code 1" 1 $?
contains "names the missing cases" merge.txt "missing 3: 1 3 5"
# the motion fit shared by the cases that differ only in the exo (SharedFit), not by those whose fits differ
# (the output sampling acts on the fit): each case's row is hexo id's on its own, to the bit
"$hexo" sweep --out fitted.csv --threads 2 --vary samples=60,80 --vary strap-stiffness=1000,3000 --vary exo-mode=kinematic,passive > /dev/null 2>&1
check "a fitted sweep" 0 $?
for c in "60 1000 kinematic" "80 3000 kinematic" "60 3000 passive" "80 1000 passive"; do
  set -- $c
  "$hexo" id --samples $1 --strap-stiffness $2 --exo-mode $3 --no-figures --out "fitted_$1_$2_$3" > /dev/null
done
pycheck "each fitted case's row is hexo id's summary to the bit: the fit shared only where its inputs are the same" "
import csv, json, sys
rows = list(csv.DictReader(open('fitted.csv')))
ok = len(rows) == 8 and all(r['status'] == 'ok' for r in rows)
for c in ('60 1000 kinematic', '80 3000 kinematic', '60 3000 passive', '80 1000 passive'):
    n, k, m = c.split()
    r = [x for x in rows if x['samples'] == n and x['strap-stiffness'] == k and x['exo-mode'] == m][0]
    e = json.load(open(f'fitted_{n}_{k}_{m}/summary.json'))['energetics']
    for who in ('human', 'exo'):
        for j in ('hip_r', 'knee_l', 'ankle_r'):
            for q in ('peak_torque_Nm', 'positive_work_J', 'rms_torque_Nm'):
                ok = ok and float(r[f'{who}_{j}_{q}']) == e[who][j][q]
sys.exit(0 if ok else 1)"
# resume: the first shard's file, plus a row cut short by an interruption, then the whole sweep
cp s1.csv resumed.csv
printf '1,6,ok,,0.1,0,pass' >> resumed.csv
"$hexo" sweep --out resumed.csv $sw $fixed > resume.txt 2>&1; check "an existing file needs --resume or --force" 2 $?
contains "names --resume" resume.txt "resume"
"$hexo" sweep --out resumed.csv $sw --resume $fixed > resume.txt 2>&1; check "--resume" 1 $?
contains "skips the cases done" resume.txt "3 already in resumed.csv, 3 to run"
"$hexo" sweep merge --out resumed_sorted.csv resumed.csv > /dev/null; check "the resumed file has every case" 0 $?
cmp -s <(nowall resumed_sorted.csv) <(nowall whole_sorted.csv); check "resumed equals the whole sweep, nothing duplicated or lost" 0 $?
"$hexo" sweep --out other.csv --vary strap-stiffness=1000 --resume -- --samples 60 --fit none > /dev/null 2>&1
cp other.csv other2.csv
"$hexo" sweep --out other2.csv $sw --resume $fixed 2> err.txt > /dev/null; check "--resume into another sweep's file" 2 $?
contains "says it is another sweep" err.txt "another sweep"
"$hexo" sweep --out assist.csv --vary "assist=hip=0.1,knee=0.1;hip=0.3,knee=0.2" -- --samples 60 --fit none --exo-mode assist > /dev/null 2>&1
check "a sweep over assist shares (values with commas)" 0 $?
pycheck "each assist case has its share" "
import csv, sys
r = list(csv.DictReader(open('assist.csv')))
sys.exit(0 if sorted(x['assist'] for x in r) == ['hip=0.1,knee=0.1', 'hip=0.3,knee=0.2'] and all(x['status'] == 'ok' for x in r) else 1)"
cp s1.csv other3.csv
"$hexo" sweep --out other3.csv $sw --resume -- --samples 61 --fit none 2> err.txt > /dev/null; check "--resume with other hexo id options" 2 $?
contains "names the options" err.txt "ran with the hexo id options '--samples 60 --fit none'"
"$hexo" sweep --out s2b.csv $sw --shard 2/2 -- --samples 61 --fit none > /dev/null 2>&1
"$hexo" sweep merge --out mixed.csv s1.csv s2b.csv 2> err.txt > /dev/null; check "merging shards run with other hexo id options" 2 $?
contains "says they are not one sweep" err.txt "not one sweep"
# shards of two grids of as many cases (shard 2/2 of strap stiffnesses 2000, 4000, 6000 beside shard 1/2 of
# 1000, 3000, 5000), and a resume with a grid that differs only in a case not yet run: refused by the grid
"$hexo" sweep --out g1.csv --shard 1/2 --vary strap-stiffness=1000:5000:3 -- --samples 60 --fit none > /dev/null 2>&1
"$hexo" sweep --out g2.csv --shard 2/2 --vary strap-stiffness=2000:6000:3 -- --samples 60 --fit none > /dev/null 2>&1
"$hexo" sweep merge --out gm.csv g1.csv g2.csv 2> err.txt > /dev/null; check "merging shards of two grids" 2 $?
contains "names both grids" err.txt "is of the grid 'strap-stiffness=2000;4000;6000', g1.csv's of 'strap-stiffness=1000;3000;5000': not one sweep"
"$hexo" sweep --out g3.csv --vary strap-stiffness=1000,3000 -- --samples 60 --fit none > /dev/null 2>&1
"$hexo" sweep --out g3.csv --resume --vary strap-stiffness=1000,3000,5000 -- --samples 60 --fit none 2> err.txt > /dev/null
check "--resume with a grid that adds a case" 2 $?
contains "names the grids" err.txt "is of the grid 'strap-stiffness=1000;3000', this sweep's is 'strap-stiffness=1000;3000;5000': another sweep"
"$hexo" sweep --out bad.csv --vary strap-stiffness=1,-5 $fixed 2> err.txt; check "a bad value in --vary" 2 $?
contains "names the --vary" err.txt "vary strap-stiffness=-5"
[ ! -e bad.csv ]; check "no file on bad input" 0 $?
# a value that no case can take (its model check fails whatever the other parameters are) is refused
# before any case runs; a combination that fails while its values work elsewhere stays a row (above)
"$hexo" sweep --out bad.csv --vary strap-position.shank_r=120,900 $fixed 2> err.txt; check "a strap position beyond its segment" 2 $?
contains "names the value and the segment's range" err.txt "vary strap-position.shank_r=900: --strap-position 'shank_r=900': shank_r = 900 mm; expected 30 to"
"$hexo" sweep --out bad.csv --vary exo-link-mass.thigh=1,100 --vary exo-mode=kinematic,passive $fixed 2> err.txt; check "an exo link of 100 kg in every case" 2 $?
contains "names the value and the bound" err.txt "vary exo-link-mass.thigh=100: --exo-link-mass 'thigh=100': thigh = 100 kg; expected 0.01 to 50 kg"
printf 'x\n' > not_a_profile.csv
"$hexo" sweep --out bad.csv --vary assist-profile=not_a_profile.csv $fixed --exo-mode assist 2> err.txt; check "an assist profile that is none" 2 $?
contains "names the file and the column" err.txt "vary assist-profile=not_a_profile.csv: not_a_profile.csv: column 1 is 'x'"
"$hexo" sweep --out bad.csv --vary exo-mode=kinematic,passive $fixed --strap-stiffness 0 2> err.txt; check "a solved mode on straps of stiffness 0 in every case" 2 $?
contains "names the mode and the strap" err.txt "vary exo-mode=passive: --exo-mode passive: strap"
[ ! -e bad.csv ]; check "no file on a value no case takes" 0 $?
# the speed scale divides the gait's times: the plates' forces and events in seconds of the recording's
# clock cannot follow, and are refused (events in % can)
printf 'time,pitch_deg,hip_r_deg,knee_r_deg,ankle_r_deg,hip_l_deg,knee_l_deg,ankle_l_deg\n' > rec.csv
for k in $(seq 0 119); do awk -v k=$k 'BEGIN { t = k / 100; printf "%.2f,0,%.4f,%.4f,0,%.4f,%.4f,0\n", t, 20 * sin(5 * t), -30 * (1 + sin(5 * t)), -20 * sin(5 * t), -30 * (1 - sin(5 * t)) }' >> rec.csv; done
"$hexo" sweep --out bad.csv --vary speed-scale=1,1.2 -- --gait rec.csv --grf rec.csv 2> err.txt; check "the speed scale with force plates" 2 $?
contains "says the plates cannot be re-timed" err.txt "vary speed-scale with --grf: the gait's times are divided by the scale"
"$hexo" sweep --out bad.csv --vary speed-scale=1,1.2 -- --gait rec.csv --events right_strike=0.1 --events left_off=40% 2> err.txt; check "the speed scale with events in seconds" 2 $?
contains "names the event" err.txt "vary speed-scale with --events right_strike=0.1: the gait's times are divided by the scale"
# each row says where the wearer's double-support forces aim and how many warnings its input gave: at
# 5000 N/m the straps tilt the pivot point's estimate below the centre of mass and it is the wearer's own
# gait's (one warning), at 3000 N/m the estimate (none), each as hexo id's summary.json has it
"$hexo" sweep --out pivot.csv --vary strap-stiffness=3000,5000 -- --samples 120 > /dev/null 2>&1; check "a sweep over the straps' stiffness" 0 $?
"$hexo" id --samples 120 --strap-stiffness 5000 --no-figures --out stiff5000 > /dev/null 2>&1; check "its 5000 N/m case by hexo id" 0 $?
pycheck "the pivot point and the warnings in the rows" "
import csv, json, sys
r = {x['strap-stiffness']: x for x in csv.DictReader(open('pivot.csv'))}
s = json.load(open('stiff5000/summary.json'))
ok = r['3000']['input_warnings'] == '0' and float(r['3000']['human_pivot_m_above_com']) > 0.5
ok = ok and r['5000']['input_warnings'] == '1' and float(r['5000']['human_pivot_m_above_com']) == s['parameters']['virtual_pivot']['human_m_above_com']
ok = ok and s['parameters']['virtual_pivot']['human_with_straps_m_above_com'] < 0
sys.exit(0 if ok else 1)"
printf 'time_s,hip_r_Nm,knee_r_Nm,hip_l_Nm,knee_l_Nm\n0,10,-5,10,-5\n0.5,10,-5,10,-5\n1.0,10,-5,10,-5\n1.3,10,-5,10,-5\n' > timed.csv
"$hexo" sweep --out bad.csv --vary speed-scale=1,1.2 -- --samples 60 --exo-mode assist --assist-profile timed.csv 2> err.txt
check "the speed scale with an assist profile over time" 2 $?
contains "names the profile" err.txt "vary speed-scale with --assist-profile timed.csv: its torques are given over the recording's time (time_s)"
[ ! -e bad.csv ]; check "no file then either" 0 $?
"$hexo" sweep --out bad.csv --vary strap-stiffness=1 -- --out x 2> err.txt; check "an option that does nothing in a sweep" 2 $?
"$hexo" sweep --out bad.csv --vary strap-stiffness=1 --shard 3/2 $fixed 2> err.txt; check "a bad shard" 2 $?
contains "names --shard" err.txt "shard '3/2'"

# gait speed by time scaling: the same angles in half the time, the same path: twice the speed
"$hexo" sweep --out speed.csv --vary speed-scale=1,2 -- --samples 60 --fit none --exo-mode transparent > /dev/null 2>&1; check "speed-scale" 0 $?
pycheck "speed-scale 2 walks twice as fast" "
import csv, sys
r = {x['speed-scale']: x for x in csv.DictReader(open('speed.csv'))}
v1, v2 = float(r['1']['mean_speed_m_per_s']), float(r['2']['mean_speed_m_per_s'])
sys.exit(0 if v1 > 0.5 and abs(v2 / v1 - 2) < 1e-9 else 1)"
"$hexo" sweep --out bad.csv --vary speed-scale=0.1 $fixed 2> err.txt; check "a speed scale out of range" 2 $?
contains "names it" err.txt "speed-scale: value '0.1'"

# the summary plot
"$hexo" sweep plot whole_sorted.csv --x strap-stiffness --y human_hip_r_positive_work_J,exo_knee_r_peak_torque_Nm --out plot.png > plot.txt
check "hexo sweep plot" 0 $?
[ "$(head -c 8 plot.png | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ]; check "writes a PNG" 0 $?
contains "leaves out the case that did not run" plot.txt "5 cases, 2 lines"
"$hexo" sweep plot whole_sorted.csv --x strap-stiffness --y human_hip_r_positive_work_J --out plot.png 2> err.txt; check "sweep plot onto an existing picture" 2 $?
contains "names --force" err.txt "plot.png exists: --force to replace it"
"$hexo" sweep plot whole_sorted.csv --x strap-stiffness --y human_hip_r_positive_work_J --out plot.png --force > /dev/null; check "sweep plot --force" 0 $?
"$hexo" sweep plot whole_sorted.csv --x strap-stiffness --y nothing_J --out plot2.png 2> err.txt; check "an unknown result column" 2 $?
contains "names it and the columns there are" err.txt "--y nothing_J: not a result column"
"$hexo" sweep plot whole_sorted.csv --x exo-mode --y human_hip_r_positive_work_J --out plot2.png 2> err.txt; check "a parameter that is not a number" 2 $?
contains "names the value" err.txt "value 'kinematic'"

# ---- assist torque profile (--assist-profile) ----
printf '# a constant profile\ncycle_percent,hip_r_Nm,knee_r_Nm,hip_l_Nm,knee_l_Nm\n0,10,-5,10,-5\n25,10,-5,10,-5\n50,10,-5,10,-5\n75,10,-5,10,-5\n' > constant.csv
"$hexo" id $id --exo-mode assist --assist-profile constant.csv --out profile > /dev/null; check "assist profile" 0 $?
pycheck "a constant profile: the exo's hips give 10 N m and its knees -5 N m, the wearer the rest of the passive run's" "
import csv, sys
a = list(csv.DictReader(open('profile/id.csv'))); p = list(csv.DictReader(open('passive/id.csv')))
ok = len(a) == len(p) == 120
for x, y in zip(a, p):
    for j, c in (('hip_r', 10), ('knee_r', -5), ('hip_l', 10), ('knee_l', -5)):
        ok = ok and abs(float(x['exo_' + j + '_torque_Nm']) - c) < 1e-9
        ok = ok and abs(float(x['human_' + j + '_torque_Nm']) - (float(y['human_' + j + '_torque_Nm']) - c)) < 1e-9
sys.exit(0 if ok else 1)"
pycheck "summary.json records the profile" "
import json, sys
d = json.load(open('profile/summary.json'))['parameters']
sys.exit(0 if d['assist_profile'] == {'file': 'constant.csv', 'scale': 1.0} else 1)"
"$hexo" id $id --assist-profile constant.csv --out bad 2> err.txt; check "--assist-profile without the assist mode" 2 $?
contains "names --exo-mode assist" err.txt "needs --exo-mode assist"
"$hexo" id $id --exo-mode assist --assist-scale 2 --assist hip=0.1 --out bad 2> err.txt; check "--assist-scale without a profile" 2 $?
contains "says what it scales" err.txt "scales the torques of --assist-profile"
printf 'cycle_percent,hip_r_Nm,knee_r_Nm\n0,1,1\n20,1,1\n40,1,1500\n60,1,1\n' > big.csv
"$hexo" id $id --exo-mode assist --assist-profile big.csv --out bad 2> err.txt; check "a profile torque beyond the bounds" 2 $?
contains "names file, line, column and value" err.txt "big.csv: line 4: knee_r_Nm = 1500; expected within +-1000 N m"
printf 'cycle_percent,hip_torque\n0,1\n20,1\n40,1\n60,1\n' > col.csv
"$hexo" id $id --exo-mode assist --assist-profile col.csv --out bad 2> err.txt; check "a profile column of another name" 2 $?
contains "names the column" err.txt "col.csv: column 2 is 'hip_torque'"
printf 'time_s,hip_r_Nm\n0,1\n0.2,1\n0.4,1\n0.6,1\n' > short.csv
"$hexo" id $id --exo-mode assist --assist-profile short.csv --out bad 2> err.txt; check "a time profile that does not cover the gait" 2 $?
contains "names the time not covered" err.txt "short.csv: time_s covers 0 to 0.6 s, but the gait has a sample at"
"$hexo" sweep --out scale.csv --vary assist-scale=0,0.5 -- --samples 120 --fit none --exo-mode assist --assist-profile constant.csv > /dev/null 2>&1
check "a sweep over the profile's scale" 0 $?
pycheck "scale 0 is the passive exo, scale 0.5 gives the exo's hips 5 N m" "
import csv, json, sys
r = {x['assist-scale']: x for x in csv.DictReader(open('scale.csv'))}
e = json.load(open('passive/summary.json'))['energetics']
ok = all(abs(float(r['0']['human_' + j + '_positive_work_J']) - e['human'][j]['positive_work_J']) < 1e-9 for j in ('hip_r', 'knee_r', 'hip_l'))
ok = ok and abs(float(r['0']['exo_hip_r_peak_torque_Nm'])) < 1e-9 and abs(float(r['0.5']['exo_hip_r_peak_torque_Nm']) - 5) < 1e-9
sys.exit(0 if ok else 1)"

# ---- per-link exo masses and strap positions ----
"$hexo" id $id --exo-link-mass thigh=80 --out bad 2> err.txt; check "an exo link mass beyond the bounds" 2 $?
contains "names option, link and value" err.txt "exo-link-mass 'thigh=80': thigh = 80 kg; expected 0.01 to 50 kg"
"$hexo" id $id --strap-position shank_r=5 --out bad 2> err.txt; check "a strap on a joint" 2 $?
contains "names option, strap and value" err.txt "strap-position 'shank_r=5': shank_r = 5 mm; expected 30 to"
"$hexo" id $id --exo-mode passive --strap-position shank_r=250 --exo-link-mass foot=1 --out placed > /dev/null; check "strap position and link mass" 0 $?
"$hexo" sweep --out keyed.csv --vary exo-link-mass.thigh=1,3 --vary strap-position.shank_r=120,250 -- --samples 120 --fit none --exo-mode passive \
    > /dev/null 2>&1; check "a sweep over one link's mass and one strap's position" 0 $?
pycheck "the exo's mass follows its thigh masses (12 kg with 2.1 kg thighs), a case equals hexo id's run" "
import csv, json, sys
r = {(x['exo-link-mass.thigh'], x['strap-position.shank_r']): x for x in csv.DictReader(open('keyed.csv'))}
ok = len(r) == 4 and all(abs(float(r[(m, s)]['exo_mass_kg']) - (12 - 4.2 + 2 * float(m))) < 1e-9 for m in ('1', '3') for s in ('120', '250'))
sys.exit(0 if ok else 1)"
"$hexo" id $id --exo-mode passive --strap-position shank_r=250 --exo-link-mass thigh=3 --out keyed_case > /dev/null; check "hexo id with the case's options" 0 $?
pycheck "a keyed sweep case equals hexo id with the same option" "
import csv, json, sys
r = {(x['exo-link-mass.thigh'], x['strap-position.shank_r']): x for x in csv.DictReader(open('keyed.csv'))}[('3', '250')]
e = json.load(open('keyed_case/summary.json'))['energetics']
ok = all(abs(float(r['human_' + j + '_peak_torque_Nm']) - e['human'][j]['peak_torque_Nm']) < 1e-12 for j in ('hip_r', 'knee_r', 'knee_l'))
ok = ok and r['strap_shank_r_max_force_N'] != '' and float(r['strap_shank_r_max_force_N']) > 0
sys.exit(0 if ok else 1)"
"$hexo" sweep --out bad.csv --vary exo-link-mass.thigh=1 -- --samples 60 --exo-link-mass shank=1 2> err.txt; check "a keyed parameter and its option after --" 2 $?
contains "names both" err.txt "vary exo-link-mass.thigh and --exo-link-mass after '--'"
"$hexo" sweep --out bad.csv --vary assist=hip=0.1 --vary assist.knee=0.2 -- --samples 60 --exo-mode assist 2> err.txt; check "an option varied whole and by item" 2 $?
contains "says to give it one way" err.txt "give the items of --assist one way"
"$hexo" sweep --out items.csv --vary assist.hip=0,0.3 --vary assist.knee=0.2 -- --samples 60 --fit none --exo-mode assist > /dev/null 2>&1
check "a sweep over the items of --assist" 0 $?
pycheck "the items joined into one --assist" "
import csv, sys
r = {x['assist.hip']: x for x in csv.DictReader(open('items.csv'))}
sys.exit(0 if set(r) == {'0', '0.3'} and all(x['status'] == 'ok' for x in r.values()) and abs(float(r['0']['exo_hip_r_peak_torque_Nm'])) < 1e-9
         and float(r['0']['exo_knee_r_peak_torque_Nm']) > 1 and float(r['0.3']['exo_hip_r_peak_torque_Nm']) > 1 else 1)"

fi

if [ "$part" != main ]; then
fixed="-- --samples 60 --fit none"
# ---- a verifying sweep (--verify): two cases, about 1 s each ----
"$hexo" sweep --out verify.csv --verify --threads 2 --vary contact-stiffness=100,200 -- --samples 250 --fit none > /dev/null 2>&1
check "a verifying sweep" 0 $?
"$hexo" verify --samples 250 --fit none --no-figures --out verified > /dev/null; check "hexo verify on the same input (outside the bands: 1)" 1 $?
pycheck "the case at Table 3's stiffness is hexo verify's own run; the other differs" "
import csv, json, sys
r = {x['contact-stiffness']: x for x in csv.DictReader(open('verify.csv'))}
d = json.load(open('verified/summary.json'))
err = d['angle_error_deg']; rep = d['residual_support']
def worst(who, j): return max(abs(err[who][j + s][m]) for s in ('_r', '_l') for m in ('min', 'max'))
a = r['100']
ok = all(abs(float(a['verify_' + w + '_' + j + '_max_error_deg']) - worst(w, j)) < 1e-9 for w in ('human', 'exo') for j in ('hip', 'knee'))
ok = ok and all(abs(float(a['verify_' + w + '_support_peak_force_N']) - rep[w]['replay']['peak_force_N']) < 1e-9 for w in ('human', 'exo'))
ok = ok and a['verify_within_guidance'] == ('true' if rep['human']['replay']['within_guidance'] and rep['exo']['replay']['within_guidance'] else 'false')
ok = ok and a['verify_within_paper_bands'] == ('true' if d['within_paper_bands'] else 'false')
ok = ok and float(r['200']['verify_human_hip_max_error_deg']) != float(a['verify_human_hip_max_error_deg'])
sys.exit(0 if ok else 1)"
"$hexo" sweep --out soft.csv --verify --vary contact-stiffness=1 -- --samples 100 --fit none > /dev/null 2>&1
check "a verification that does not end fails its case (exit 1)" 1 $?
pycheck "its row says why, keeps the inverse dynamics' results and leaves the verification's empty" "
import csv, sys
(r,) = list(csv.DictReader(open('soft.csv')))
ok = r['status'] == 'failed' and 'the verification' in r['error'] and 'fell through the floor' in r['error']
ok = ok and float(r['human_hip_r_peak_torque_Nm']) > 10 and r['verify_human_hip_max_error_deg'] == '' and r['verify_within_guidance'] == ''
sys.exit(0 if ok else 1)"
# a case that hexo id ends with exit 3 (straps of 1e5 N/m with the 10 ms delay: a base residual beyond
# the weight) is a failed case with hexo id's reason, not a row of results
"$hexo" sweep --out absurd.csv --vary strap-stiffness=3000,100000 -- --samples 250 > /dev/null 2>&1
check "a sweep with a case hexo id refuses (exit 1)" 1 $?
"$hexo" id --samples 250 --strap-stiffness 100000 --no-figures --out absurd_id > /dev/null 2> absurd_id.txt
check "hexo id refuses that case (exit 3)" 3 $?
contains "and says the straps are the cause" absurd_id.txt "the straps pull with up to [0-9]* N here (1e+05 N/m, stretched by the exo's delay behind the wearer): stiffer straps need a smaller --exo-delay"
pycheck "its row is failed with hexo id's reason, the other ok" "
import csv, sys
rows = {r['strap-stiffness']: r for r in csv.DictReader(open('absurd.csv'))}  # in the order the cases ended
a, b = rows['3000'], rows['100000']
reason = open('absurd_id.txt').read()
ok = a['status'] == 'ok' and b['status'] == 'failed' and \"more than the wearer's weight\" in b['error'] and \"more than the wearer's weight\" in reason
sys.exit(0 if ok else 1)"
# in a verifying sweep the straps' stiffness acts in the forward model even with --no-straps (which
# leaves them out of the inverse dynamics alone), so it is not refused there as it is for hexo id
"$hexo" sweep --out nostraps_verify.csv --verify --vary strap-stiffness=1000,3000 -- --no-straps --samples 60 --fit none > /dev/null 2>&1
rc=$?; [ "$rc" = 0 ] || [ "$rc" = 1 ]; check "a verifying sweep of strap stiffness with --no-straps runs (exit $rc)" 0 $?
"$hexo" id --no-straps --strap-stiffness 1000 --samples 60 --out nostraps_id 2> err.txt; check "hexo id refuses it" 2 $?
"$hexo" sweep --out bad.csv --vary contact-mu=0.5 $fixed 2> err.txt; check "a contact parameter without --verify" 2 $?
contains "says it needs --verify" err.txt "add --verify"
"$hexo" sweep --out bad.csv --verify --vary contact-exponent=5 $fixed 2> err.txt; check "a contact parameter out of range" 2 $?
contains "names it" err.txt "contact-exponent: value '5'; expected a number in \[1, 3\]"
"$hexo" sweep --out bad.csv --verify --vary exo-mode=kinematic,passive $fixed 2> err.txt; check "--verify with a solved exo mode" 2 $?
contains "says why" err.txt "exo-mode=passive: --verify replays the paper's route"
fi

echo "$fails failure(s)"
[ "$fails" = 0 ]
