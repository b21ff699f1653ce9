#!/usr/bin/env bash
# hexo id's exo modes and design parameters, and hexo sweep (docs/design_studies.md): exit codes, messages
# that name the option, and results checked against runs that do not use the code under test.
# Usage: design_test.sh HEXO_BINARY WORK_DIR
set -u
hexo="$1"
work="$2"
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
"$hexo" id $id --exo-mode passive --strap-stiffness 0 --out bad 2> err.txt; check "passive with slack straps" 2 $?
contains "names the strap option" err.txt "strap-stiffness"
[ ! -e bad ]; check "no output folder on bad input" 0 $?
"$hexo" verify --exo-mode passive --out bad 2> err.txt; check "hexo verify has no --exo-mode" 2 $?

# ---- design parameters ----
"$hexo" id $id --exo-mass-scale 2 --exo-knee-offset 20 0 --out design > /dev/null; check "exo mass scale and knee offset" 0 $?
pycheck "summary.json records the design" "
import json, sys
d = json.load(open('design/summary.json'))['parameters']['exo_design']
sys.exit(0 if abs(d['exo_mass_kg'] - 24) < 1e-9 and d['knee_offset_mm'] == [20, 0] else 1)"
"$hexo" id $id --exo-hip-offset 200 0 --out bad 2> err.txt; check "hip offset beyond 100 mm" 2 $?
contains "names the option" err.txt "exo-hip-offset"

echo "$fails failure(s)"
[ "$fails" = 0 ]
