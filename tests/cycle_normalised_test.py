#!/usr/bin/env python3
"""A cycle-normalised recording with a model from stature and body mass only, against OpenSim's
inverse dynamics (the kinematics issue's third "done when"; docs/validation.md, "A cycle-normalised
recording"). Usage:
    cycle_normalised_test.py SOURCE_DIR SHARED_DATA_DIR HEXO_BINARY WORK_DIR

The recording is built here from the shared trial, as published and normative gait data come:
OpenSim's IK angles low-passed as OpenSim's ID tool did (3rd-order Butterworth at 6 Hz, forward and
backward), the right cycle (the force plates' heel strikes, 0.6183 to 1.8533 s), and the left one
(1.2467 to 2.46 s), each resampled to
0, 1, ..., 100 % of the cycle, the pelvis tilt and the six joint angles only (no pelvis path, no
lumbar angle), the force plates' events as % of the cycle (`--events`). The model is
`hexo model --height 1.8034 --mass 72.6` (the trial's subject, SOURCE.md), nothing else of the
subject. `hexo id --no-straps` (OpenSim has no exo), then r and RMS per joint as
scripts/compare_opensim.py computes them.
Without the shared data: a skip (exit 77), and a failure in CI (CI=true)."""
import csv
import math
import os
import subprocess
import sys

import numpy as np

src, data, hexo, work = sys.argv[1:5]
sys.path.insert(0, os.path.join(src, "scripts"))
import compare_opensim as cmp  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from script_checks import Checks  # noqa: E402

check = Checks()


# ---- a zero-lag Butterworth low-pass (the filter OpenSim's ID tool applies, docs/validation.md) ----
def butter3(fc, fs):
    """3rd-order Butterworth low-pass by the bilinear transform, prewarped at fc: coefficients in z^-1.
    H(s) = W^3 / ((s + W)(s^2 + W s + W^2)), s = K (1 - z^-1) / (1 + z^-1), K = 2 fs, W = K tan(pi fc / fs)."""
    K = 2 * fs
    W = K * math.tan(math.pi * fc / fs)
    m, p = np.array([1.0, -1.0]), np.array([1.0, 1.0])
    a = np.polymul(K * m + W * p, K * K * np.polymul(m, m) + W * K * np.polymul(m, p) + W * W * np.polymul(p, p))
    b = W ** 3 * np.polymul(p, np.polymul(p, p))
    return b / a[0], a / a[0]


def lfilter(b, a, x):
    y = np.zeros_like(x)
    for i in range(len(x)):
        y[i] = sum(b[k] * x[i - k] for k in range(len(b)) if i >= k) - sum(a[k] * y[i - k] for k in range(1, len(a)) if i >= k)
    return y


def filtfilt(x, fc, fs):
    b, a = butter3(fc, fs)
    n = len(x) // 2  # padded with half its length, reflected about the end values
    xp = np.concatenate([2 * x[0] - x[n:0:-1], x, 2 * x[-1] - x[-2:-n - 2:-1]])
    y = lfilter(b, a, lfilter(b, a, xp)[::-1])[::-1]
    return y[n:n + len(x)]


# the filter's own checks: unit gain at 0 Hz, half power at fc for one pass (a quarter forward-backward)
b, a = butter3(6.0, 60.0)
gain = lambda f: abs(np.polyval(b[::-1], np.exp(-2j * math.pi * f / 60.0)) / np.polyval(a[::-1], np.exp(-2j * math.pi * f / 60.0)))
check("Butterworth: unit gain at 0 Hz", abs(gain(0.0) - 1) < 1e-12, f"{gain(0.0)}")
check("Butterworth: half power at 6 Hz", abs(gain(6.0) ** 2 - 0.5) < 1e-12, f"{gain(6.0) ** 2}")
# a bilinear-transformed Butterworth of order 3: |H| = 1 / sqrt(1 + (tan(pi f / fs) / tan(pi fc / fs))^6)
want = lambda f: 1 / math.sqrt(1 + (math.tan(math.pi * f / 60.0) / math.tan(math.pi * 6.0 / 60.0)) ** 6)
check("Butterworth: 3rd-order magnitude at 3, 9, 15, 24 Hz", all(abs(gain(f) - want(f)) < 1e-12 for f in (3.0, 9.0, 15.0, 24.0)))

trial = os.path.join(data, "opensim_gait10dof_subject01_walk")
mot = os.path.join(trial, "IK", "subject01_walk_IK.mot")
sto = os.path.join(trial, "ID", "Results", "subject01_walk_ID.sto")
if not (os.path.exists(mot) and os.path.exists(sto)):
    if os.environ.get("CI") == "true":
        print(f"FAIL: no shared data at {trial}: CI has the data, a skip fails there")
        sys.exit(1)
    print(f"SKIP: the cycle-normalised recording (no shared data at {trial})")
    sys.exit(1 if check.fails else 77)
os.makedirs(work, exist_ok=True)

# ---- the recordings ----------------------------------------------------------------------------
header, rows = cmp.read_sto(mot)
col = {h: i for i, h in enumerate(header)}
t = np.array([r[0] for r in rows])
fs = (len(t) - 1) / (t[-1] - t[0])
angles = [("pitch", "pelvis_tilt"), ("hip_r", "hip_flexion_r"), ("knee_r", "knee_angle_r"), ("ankle_r", "ankle_angle_r"),
          ("hip_l", "hip_flexion_l"), ("knee_l", "knee_angle_l"), ("ankle_l", "ankle_angle_l")]
filtered = {name: filtfilt(np.array([r[col[name]] for r in rows]), 6.0, fs) for _, name in angles}
oh, orows = cmp.read_sto(sto)
ocol = {h: i for i, h in enumerate(oh)}
ots = [x[0] for x in orows]

model = os.path.join(work, "winter.urdf")
r = subprocess.run([hexo, "model", "--height", "1.8034", "--mass", "72.6", "--out", model, "--force"], capture_output=True, text=True)
check("hexo model --height 1.8034 --mass 72.6", r.returncode == 0, r.stderr)
mass = 72.6  # both bodies (the model's wearer: 0.678 + 2 (0.100 + 0.0465 + 0.0145) of it)
# Measured here (docs/validation.md), right / left cycle: r 0.796 / 0.803 (hip_r), 0.799 / 0.896 (hip_l),
# 0.872 / 0.708 (knee_r), 0.735 / 0.975 (knee_l), 0.971 / 0.800 (ankle_r), 0.774 / 0.988 (ankle_l); RMS
# 0.10-0.39 N m/kg (hexo's default low-pass, --input-cutoff auto, filters the recording once more at 6 Hz). The target, r >= 0.9 at every joint, is NOT met (the stance ankles and one
# knee only); the test asserts what is met, 0.008-0.03 under the lowest values (the motion fit before the
# inverse dynamics is still being changed, and has moved them by up to 0.06), so that a loss shows; the knees'
# margin is the smallest since the fit's vertical force rate rows went to 2 body weights a second (0.723 to
# 0.708, the left cycle's right knee; docs/motion_fit.md, "The vertical force's rate"). The hips'
# floor was 0.72 until the fit's contact rows went to 1 mm (docs/motion_fit.md, "The contact rows' scale"),
# which took the lowest hip from 0.743 to 0.792: 0.77 now, which the fit before that would have failed.
floor_r, ceil_rms = {"hip": 0.77, "knee": 0.70, "ankle": 0.75}, 0.42
worst = 1.0


def cycle(name, T0, T1, events, gait_file, events_line):
    """One cycle T0..T1 (s of the trial) resampled to 0..100 %, `events` {event: [times]} given in %."""
    global worst
    T = T1 - T0
    pct = np.arange(101.0)
    tt = T0 + pct / 100 * T
    series = []
    for _, col_name in angles:
        y = filtered[col_name]
        # cubic (Catmull-Rom) resampling of the 60 Hz samples to the 101 cycle points
        h = t[1] - t[0]
        k = np.clip(np.floor((tt - t[0]) / h + 1e-9).astype(int), 1, len(t) - 3)
        u = (tt - t[k]) / h
        p0, p1, p2, p3 = y[k - 1], y[k], y[k + 1], y[k + 2]
        series.append(0.5 * (2 * p1 + (p2 - p0) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u ** 2 + (3 * p1 - p0 - 3 * p2 + p3) * u ** 3))
    gait = os.path.join(work, gait_file)
    with open(gait, "w") as fh:
        fh.write("time," + ",".join(a + "_deg" for a, _ in angles) + "\n")
        for i in range(len(pct)):
            fh.write(f"{pct[i] / 100 * T:.6f}," + ",".join(f"{s[i]:.6f}" for s in series) + "\n")
    args = []
    for ev, times in events.items():
        args += ["--events", ev + "=" + ",".join(f"{(x - T0) / T * 100:.2f}%" for x in times)]
    out = os.path.join(work, "id_" + name)
    r = subprocess.run([hexo, "id", "--model", model, "--gait", gait, *args, "--no-straps", "--no-figures", "--out", out, "--force"],
                       capture_output=True, text=True)
    check(f"{name} cycle: hexo id on the cycle-normalised recording", r.returncode == 0, r.stderr)
    if r.returncode != 0:
        return
    print(r.stdout)
    check(f"{name} cycle: the motion fit converged", "NOT converged" not in r.stdout)
    check(f"{name} cycle: the given events are used", events_line in r.stdout, events_line)
    # against OpenSim's inverse dynamics of the same cycle
    with open(os.path.join(out, "id.csv")) as fh:
        res = list(csv.DictReader(fh))
    for joint, osim in (("hip", "hip_flexion"), ("knee", "knee_angle"), ("ankle", "ankle_angle")):
        for side in "rl":
            hx = np.array([float(x[f"human_{joint}_{side}_torque_Nm"]) / mass for x in res])
            ox = np.array([cmp.interp(float(x["time_s"]) + T0, ots, [o[ocol[f"{osim}_{side}_moment"]] for o in orows]) / mass for x in res])
            rr = float(np.corrcoef(hx, ox)[0, 1])
            rms = float(np.sqrt(np.mean((hx - ox) ** 2)))
            worst = min(worst, rr)
            check(f"{name} cycle, {joint}_{side}: r = {rr:.3f} >= {floor_r[joint]} (issue's target 0.9{': met' if rr >= 0.9 else ': not met'}), "
                  f"RMS {rms:.3f} N m/kg <= {ceil_rms}", rr >= floor_r[joint] and rms <= ceil_rms)


# the force plates' events (20 N; docs/validation.md): the right cycle from the right heel strikes, the
# left from the left ones; the printed double supports are those of the right foot's cycles
cycle("right", 0.6183, 1.8533, {"right_strike": [0.6183, 1.8533], "right_off": [1.41], "left_strike": [1.2467], "left_off": [0.7883]},
      "cycle_normalised.csv", "gait events from --events: double support 14 % and 14 % of the cycle from 0 s")
cycle("left", 1.2467, 2.46, {"left_strike": [1.2467, 2.46], "left_off": [2.0183], "right_strike": [1.8533], "right_off": [1.41]},
      "cycle_normalised_left.csv", "gait events from --events:")
print(f"lowest r {worst:.3f}; the issue asks r >= 0.9 at every joint: {'met' if worst >= 0.9 else 'NOT met'}")
check.finish()
