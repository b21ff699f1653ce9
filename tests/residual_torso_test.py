#!/usr/bin/env python3
"""The residual reduction's torso (`hexo model --subject ... --residuals-gait ... --residuals-grf ...`,
docs/model.md, "The residual reduction's torso") on the shared trial. Usage:
    residual_torso_test.py SOURCE_DIR SHARED_DATA_DIR HEXO_BINARY WORK_DIR

1. The torso's shift from one cycle's force plates, against an oracle that is not hexo's: the
   same rule on OpenSim's own residual, -mean(pelvis_tilt_moment) / (m_T g) over the same samples
   (subject01_walk_ID.sto, OpenSim's inverse dynamics of the same data).
2. Held out: the model adjusted on the right cycle's plates gives the left cycle's moments from its
   kinematics alone (no force plates; their events only, given as times), and the model adjusted on
   the left cycle the right cycle's, against OpenSim's; each better than the subject's model as
   scaled (models/subject01_exo.urdf) on the same cycle.
Without the shared data: a skip (exit 77), and a failure in CI (CI=true)."""
import csv
import json
import os
import re
import subprocess
import sys

import numpy as np

src, data, hexo, work = sys.argv[1:5]
sys.path.insert(0, os.path.join(src, "scripts"))
import compare_opensim as cmp  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from script_checks import Checks  # noqa: E402

check = Checks()


trial = os.path.join(data, "opensim_gait10dof_subject01_walk")
mot = os.path.join(trial, "IK", "subject01_walk_IK.mot")
grf = os.path.join(trial, "ExperimentalData", "subject01_walk_grf.mot")
sto = os.path.join(trial, "ID", "Results", "subject01_walk_ID.sto")
if not all(os.path.isfile(f) for f in (mot, grf, sto)):
    print(f"residual_torso_test: the shared trial is not at {trial}")
    sys.exit(1 if os.environ.get("CI") == "true" else 77)
os.makedirs(work, exist_ok=True)
subject = os.path.join(src, "models", "subject01.json")
scaled = os.path.join(src, "models", "subject01_exo.urdf")
with open(subject) as f:
    m_torso = json.load(f)["torso"]["mass"]
G = 9.80665  # OpenSim's gravity (the trial's setup)

# the force plates' events (20 N, as hexo reads them): each foot's heel strikes and toe-offs
gh, grows = cmp.read_sto(grf)
gcol = {h: i for i, h in enumerate(gh)}
gt = [r[0] for r in grows]
events = {}
for side, col in (("right", "ground_force_vy"), ("left", "1_ground_force_vy")):
    loaded = [r[gcol[col]] > 20 for r in grows]
    events[side + "_strike"] = [gt[k] for k in range(1, len(gt)) if loaded[k] and not loaded[k - 1]]
    events[side + "_off"] = [gt[k] for k in range(1, len(gt)) if not loaded[k] and loaded[k - 1]]
event_args = []
for name, times in events.items():
    event_args += ["--events", name + "=" + ",".join(f"{x:.4f}" for x in times)]
cycles = {side: (events[side + "_strike"][0], events[side + "_strike"][1]) for side in ("right", "left")}

oh, orows = cmp.read_sto(sto)
ocol = {h: i for i, h in enumerate(oh)}
ots = [r[0] for r in orows]
mass = 72.6  # the subject's (SOURCE.md); hexo's subject model carries the same


def run(args, what):
    p = subprocess.run([hexo] + args, capture_output=True, text=True)
    check(what, p.returncode == 0, p.stderr.strip()[-300:])
    return p.stdout


# 1. the shift from each cycle's plates, against OpenSim's residual by the same rule
adjusted = {}
for side in ("right", "left"):
    out_urdf = os.path.join(work, f"subject01_{side}.urdf")
    text = run(["model", "--subject", subject, "--residuals-gait", mot, "--residuals-grf", grf, "--residuals-cycle", side,
                "--out", out_urdf, "--force"], f"hexo model --residuals-cycle {side}")
    m = re.search(r"torso's centre of mass moved (-?[0-9.]+) mm forward .*mean (-?[0-9.]+) -> (-?[0-9.e-]+) N m", text)
    check(f"{side}: the shift is printed", m is not None, text[-300:])
    if m is None:
        continue
    shift = float(m.group(1)) / 1000
    t0, t1 = cycles[side]
    tilt = [r[ocol["pelvis_tilt_moment"]] for r in orows if t0 - 1e-6 <= r[0] <= t1 + 1e-6]
    oracle = -sum(tilt) / len(tilt) / (m_torso * G)
    check(f"{side}: the torso moved {shift * 1000:.1f} mm, OpenSim's residual says {oracle * 1000:.1f} mm", abs(shift - oracle) < 0.003)
    check(f"{side}: the plates' mean residual moment taken out ({m.group(2)} -> {m.group(3)} N m)", abs(float(m.group(3))) < 0.5)
    with open(out_urdf) as f:
        com = re.search(r'<hexo:torso [^>]*com="(-?[0-9.e-]+) ', f.read())
    # the printed shift is rounded to 0.1 mm
    check(f"{side}: the URDF's torso carries it", com is not None and abs(float(com.group(1)) - (-0.0324 + shift)) < 6e-5,
          com.group(1) if com else "no <hexo:torso com>")
    adjusted[side] = out_urdf


# 2. held out: the other cycle's moments from its kinematics alone
def moments(model, cycle_side, name):
    out = os.path.join(work, name)
    run(["id", "--model", model, "--gait", mot, "--input-cutoff", "6", "--no-straps", "--no-figures", "--force", "--out", out]
        + event_args, f"hexo id, {name}")
    with open(os.path.join(out, "id.csv")) as f:
        res = list(csv.DictReader(f))
    t0, t1 = cycles[cycle_side]
    rows = [x for x in res if t0 <= float(x["time_s"]) <= t1]
    r, rms = {}, {}
    for joint, osim in (("hip", "hip_flexion"), ("knee", "knee_angle"), ("ankle", "ankle_angle")):
        for s in "rl":
            h = np.array([float(x[f"human_{joint}_{s}_torque_Nm"]) for x in rows]) / mass
            o = np.array([cmp.interp(float(x["time_s"]), ots, [q[ocol[f"{osim}_{s}_moment"]] for q in orows]) for x in rows]) / mass
            r[f"{joint}_{s}"] = float(np.corrcoef(h, o)[0, 1])
            rms[f"{joint}_{s}"] = float(np.sqrt(np.mean((h - o) ** 2)))
    return r, rms


for fit_side, test_side in (("right", "left"), ("left", "right")):
    if fit_side not in adjusted:
        continue
    r0, rms0 = moments(scaled, test_side, f"{test_side}_scaled")
    r1, rms1 = moments(adjusted[fit_side], test_side, f"{test_side}_adjusted_on_{fit_side}")
    line = ", ".join(f"{j} {r0[j]:.3f} -> {r1[j]:.3f} (RMS {rms0[j]:.3f} -> {rms1[j]:.3f})" for j in r1)
    # measured 2026-12-24: adjusted on the right cycle, the left cycle's r 0.911-0.984 (the scaled
    # model's 0.881-0.984), RMS at most 0.168 N m/kg (0.215); adjusted on the left, the right
    # cycle's r 0.917-0.988 (0.912-0.985), RMS at most 0.154 (0.174)
    check(f"{test_side} cycle from a model adjusted on the {fit_side}: every r >= 0.9 ({line})", min(r1.values()) >= 0.9)
    check(f"{test_side} cycle: every RMS <= 0.18 N m/kg (largest {max(rms1.values()):.3f}, scaled model {max(rms0.values()):.3f})",
          max(rms1.values()) <= 0.18)
    check(f"{test_side} cycle: better than the scaled model (worst r {min(r0.values()):.3f} -> {min(r1.values()):.3f}, largest RMS "
          f"{max(rms0.values()):.3f} -> {max(rms1.values()):.3f})",
          min(r1.values()) > min(r0.values()) and max(rms1.values()) < max(rms0.values()))

# 3. what the scaled model's kinematics-only hips miss in single support is OpenSim's own pelvis
# residual (docs/validation.md, "The hips in single support"): the stance hip's difference to
# OpenSim's, with that residual added, is far smaller than without it. Measured 2026-12-25 (the
# plates' events as above): RMS 0.238 -> 0.103 and 0.304 -> 0.053 N m/kg
# at the right hip, 0.125 -> 0.040 at the left.
for cycle_side in ("right", "left"):
    out = os.path.join(work, f"{cycle_side}_scaled", "id.csv")
    check(f"{cycle_side} cycle: the scaled model's run is there ({out})", os.path.isfile(out))
    if not os.path.isfile(out):
        continue
    with open(out) as f:
        res = list(csv.DictReader(f))
    t0, t1 = cycles[cycle_side]
    for s, stance in (("r", "right"), ("l", "left")):
        rows = [x for x in res if t0 <= float(x["time_s"]) <= t1 and x["support"] == stance]
        tt = [float(x["time_s"]) for x in rows]
        d = np.array([float(x[f"human_hip_{s}_torque_Nm"]) for x in rows]) / mass - np.array(
            [cmp.interp(v, ots, [q[ocol[f"hip_flexion_{s}_moment"]] for q in orows]) for v in tt]) / mass
        resid = np.array([cmp.interp(v, ots, [q[ocol["pelvis_tilt_moment"]] for q in orows]) for v in tt]) / mass
        a, b = float(np.sqrt(np.mean(d * d))), float(np.sqrt(np.mean((d + resid) ** 2)))
        check(f"{cycle_side} cycle, {stance} single support ({len(rows)} samples): hip_{s} off OpenSim's by RMS {a:.3f} N m/kg, "
              f"{b:.3f} with OpenSim's pelvis residual added", len(rows) >= 10 and b < 0.6 * a)

check.finish()
