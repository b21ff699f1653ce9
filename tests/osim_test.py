#!/usr/bin/env python3
"""models/osim_to_subject.py against independent values. Usage:
    osim_test.py SOURCE_DIR SHARED_DATA_DIR HEXO_BINARY WORK_DIR
- its spline (Forsythe-Malcolm-Moler end conditions) reproduces a cubic polynomial exactly;
- on the shared trial's subject01.osim: the knee centre at 0, -45 and -70 degrees as the trial's
  SOURCE.md lists them, and every value of models/subject01.json (taken from SOURCE.md);
- the subject file it writes makes a model that hexo loads and runs;
- bad input: a file that is not XML, a model without a torso, each named in the message.
Without the shared data the .osim checks are a skip (exit 77), and a failure in CI (CI=true)."""
import json
import math
import os
import subprocess
import sys

src, data, hexo, work = sys.argv[1:5]
sys.path.insert(0, os.path.join(src, "models"))
import osim_to_subject as conv  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from script_checks import Checks  # noqa: E402

check = Checks(detail_on_ok=False)


# the spline reproduces a cubic (its end conditions match the end cubics' third derivatives)
xs = [-1.0, -0.4, 0.1, 0.5, 1.3, 2.0]
f = lambda t: 0.3 - 1.1 * t + 0.7 * t * t - 0.25 * t ** 3
worst = max(abs(conv.spline_value(xs, [f(x) for x in xs], t) - f(t)) for t in (-0.9, -0.2, 0.33, 1.0, 1.9))
check("the spline reproduces a cubic polynomial", worst < 1e-12, f"worst {worst}")

os.makedirs(work, exist_ok=True)
bad = os.path.join(work, "not_xml.osim")
with open(bad, "w") as fh:
    fh.write("<OpenSimDocument><Model")
r = subprocess.run([sys.executable, os.path.join(src, "models", "osim_to_subject.py"), bad], capture_output=True, text=True)
check("a file that is not XML is refused, named", r.returncode != 0 and "not_xml.osim: not a readable OpenSim model" in r.stderr, r.stderr)

osim = os.path.join(data, "opensim_gait10dof_subject01_walk", "subject01.osim")
if not os.path.exists(osim):
    # never a pass without the data: a skip under ctest (SKIP_RETURN_CODE 77), a failure in CI (CI=true)
    if os.environ.get("CI") == "true":
        print(f"FAIL: no shared data at {osim}: CI has the data, a skip fails there")
        sys.exit(1)
    print(f"SKIP: the .osim checks (no shared data at {osim})")
    sys.exit(1 if check.fails else 77)

m = conv.Osim(osim)
knee, *_ = m.joint("tibia_r")
# SOURCE.md, 'Segment parameters': the knee centre at 0, -45 and -70 degrees (4 decimals there)
for deg, want in ((0, (-0.0052, -0.4541)), (-45, (0.0031, -0.4611)), (-70, (0.0050, -0.4683))):
    got = m.knee_translation(knee, math.radians(deg))
    check(f"knee centre at {deg} deg as SOURCE.md lists it", all(abs(g - w) <= 6e-5 for g, w in zip(got, want)), f"{got} vs {want}")

got = conv.subject(osim, 0.095, -0.05, 0.17)
with open(os.path.join(src, "models", "subject01.json")) as fh:
    want = json.load(fh)


def compare(a, b, path):
    if isinstance(b, dict):
        for k in b:
            if k not in ("name", "source", "notes"):
                compare(a[k], b[k], path + "." + k)
    elif isinstance(b, list):
        for i, (u, v) in enumerate(zip(a, b)):
            compare(u, v, f"{path}[{i}]")
    else:
        # SOURCE.md rounds to 4 digits; its foot inertia 0.00855 is the .osim's 0.008449 plus
        # 0.0001 (it matches if the toes' Iyy is taken for their Izz): 1.2 %, allowed here
        tol = 1.2e-4 if path == ".foot.I" else 1e-4
        check(f"subject01.json{path} from the .osim", abs(a - b) <= tol, f"{a} vs {b}")


compare(got, want, "")

# the subject file makes a model that hexo runs
sj, urdf = os.path.join(work, "from_osim.json"), os.path.join(work, "from_osim.urdf")
with open(sj, "w") as fh:
    json.dump(got, fh)
with open(urdf, "w") as fh:
    r = subprocess.run([sys.executable, os.path.join(src, "models", "make_human_exo.py"), "--subject", sj], stdout=fh, text=True)
check("make_human_exo.py takes it", r.returncode == 0)
out = os.path.join(work, "run")
subprocess.run(["rm", "-rf", out])
r = subprocess.run([hexo, "id", "--model", urdf, "--gait", os.path.join(data, "opensim_gait10dof_subject01_walk", "IK", "subject01_walk_IK.mot"),
                    "--input-cutoff", "6", "--out", out], capture_output=True, text=True)
# no --pelvis-to-hip: the model carries the .osim's hip joint in the pelvis frame (<hexo:pelvis>)
check("hexo id runs on it without --pelvis-to-hip, with the torso turning", r.returncode == 0 and "torso: the recorded lumbar angle turns" in r.stdout, r.stderr)
import re  # noqa: E402
m = re.search(r'<hexo:pelvis link="H_upper_body" hip="(\S+) (\S+)"/>', open(urdf).read())
# SOURCE.md lists the femur joint in the pelvis frame as (-0.0724, -0.0677), to 4 digits
check("the model carries the .osim's pelvis-to-hip offset", m is not None and abs(float(m[1]) + 0.0724) <= 1e-4 and abs(float(m[2]) + 0.0677) <= 1e-4,
      m[0] if m else "no <hexo:pelvis>")

# a model without a torso
nt = os.path.join(work, "no_torso.osim")
with open(osim) as fh:
    text = fh.read()
with open(nt, "w") as fh:
    fh.write(text.replace('<Body name="torso">', '<Body name="trunk">'))
r = subprocess.run([sys.executable, os.path.join(src, "models", "osim_to_subject.py"), nt], capture_output=True, text=True)
check("a model without a torso is refused, named", r.returncode != 0 and 'no_torso.osim: no <Body name="torso">' in r.stderr, r.stderr)

check.finish()
