#!/usr/bin/env python3
"""Subject file (the input of make_human_exo.py --subject) from an OpenSim 4 model (.osim) of
the Gait10dof / Gait2354 family: pelvis, torso on a lumbar joint, femur, tibia on a moving-knee
CustomJoint, talus, calcaneus and toes per side (docs/model.md, "A subject's model").

    python3 models/osim_to_subject.py MODEL.osim [--sole-depth 0.095] [--heel -0.05] [--toe 0.17] > SUBJECT.json

What it does with the parts that a 7-link planar wearer has no place for:
- the upper body lumps pelvis and torso at lumbar extension 0, its frame on the hip axis in the
  pelvis's orientation; the torso is also written on its own ("torso"), so that a recorded lumbar
  angle can turn it (docs/inverse_dynamics.md, "The torso's own motion");
- the knee's moving centre is taken at knee angle 0 (full extension), the SimmSplines evaluated
  there as OpenSim does (a cubic spline with Forsythe-Malcolm-Moler end conditions) and scaled;
- talus, calcaneus and toes are welded into one foot in the talus frame (ankle angle 0);
- the sole is not in an .osim: heel and toe contact points are `--heel` and `--toe` (m, forward
  of the ankle) on a sole `--sole-depth` (m) below the ankle.
Only the sagittal plane is read (x forward, y up; z and the out-of-plane inertias are dropped).
Errors name the file, the element and what was expected.
"""
import argparse
import json
import math
import sys
import xml.etree.ElementTree as ET


class OsimError(Exception):
    pass


def numbers(text, n, where):
    try:
        v = [float(t) for t in (text or "").split()]
    except ValueError:
        raise OsimError(f"{where}: '{text}' is not a list of numbers")
    if len(v) < n or not all(math.isfinite(x) for x in v):
        raise OsimError(f"{where}: expected {n} finite numbers, got '{text}'")
    return v


def fmm_spline(x, y):
    """Cubic spline coefficients (b, c, d: y + b u + c u^2 + d u^3 on each interval) with the end
    conditions of Forsythe, Malcolm & Moler (1977): the third derivative at each end matches that of
    the cubic through the four end points (for two or three points: the line or parabola)."""
    n = len(x)
    b, c, d = [0.0] * n, [0.0] * n, [0.0] * n
    if n < 2:
        return b, c, d
    if n < 3:
        b[0] = b[1] = (y[1] - y[0]) / (x[1] - x[0])
        return b, c, d
    # tridiagonal system for sigma_i (c below) with the end conditions in rows 0 and n-1
    d[0] = x[1] - x[0]
    c[1] = (y[1] - y[0]) / d[0]
    for i in range(1, n - 1):
        d[i] = x[i + 1] - x[i]
        b[i] = 2.0 * (d[i - 1] + d[i])
        c[i + 1] = (y[i + 1] - y[i]) / d[i]
        c[i] = c[i + 1] - c[i]
    b[0], b[n - 1] = -d[0], -d[n - 2]
    c[0] = c[n - 1] = 0.0
    if n > 3:
        c[0] = c[2] / (x[3] - x[1]) - c[1] / (x[2] - x[0])
        c[n - 1] = c[n - 2] / (x[n - 1] - x[n - 3]) - c[n - 3] / (x[n - 2] - x[n - 4])
        c[0] = c[0] * d[0] ** 2 / (x[3] - x[0])
        c[n - 1] = -c[n - 1] * d[n - 2] ** 2 / (x[n - 1] - x[n - 4])
    for i in range(1, n):  # forward elimination
        t = d[i - 1] / b[i - 1]
        b[i] -= t * d[i - 1]
        c[i] -= t * c[i - 1]
    c[n - 1] /= b[n - 1]  # back substitution
    for i in range(n - 2, -1, -1):
        c[i] = (c[i] - d[i] * c[i + 1]) / b[i]
    b[n - 1] = (y[n - 1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[n - 1])
    for i in range(n - 1):  # polynomial coefficients
        b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i])
        d[i] = (c[i + 1] - c[i]) / d[i]
        c[i] = 3.0 * c[i]
    c[n - 1] = 3.0 * c[n - 1]
    d[n - 1] = d[n - 2]
    return b, c, d


def spline_value(x, y, t):
    b, c, d = fmm_spline(x, y)
    i = 0
    while i + 1 < len(x) - 1 and t >= x[i + 1]:
        i += 1
    u = t - x[i]
    return y[i] + u * (b[i] + u * (c[i] + u * d[i]))


class Osim:
    def __init__(self, path):
        self.path = path
        try:
            self.root = ET.parse(path).getroot()
        except (OSError, ET.ParseError) as e:
            raise OsimError(f"{path}: not a readable OpenSim model ({e})")
        self.model = self.root.find("Model")
        if self.model is None:
            raise OsimError(f"{path}: no <Model> element (an OpenSim 4 .osim file expected)")

    def where(self, what):
        return f"{self.path}: {what}"

    def body(self, name):
        for b in self.model.iter("Body"):
            if b.get("name") == name:
                m = numbers(b.findtext("mass"), 1, self.where(f"<Body name=\"{name}\"> <mass>"))[0]
                com = numbers(b.findtext("mass_center"), 3, self.where(f"<Body name=\"{name}\"> <mass_center>"))
                inertia = numbers(b.findtext("inertia"), 3, self.where(f"<Body name=\"{name}\"> <inertia>"))
                if not m > 0 or not inertia[2] > 0:
                    raise OsimError(self.where(f"<Body name=\"{name}\">: mass and Izz must be > 0"))
                return m, (com[0], com[1]), inertia[2]  # Izz: about the sagittal normal
        raise OsimError(self.where(f"no <Body name=\"{name}\">"))

    def joint(self, child):
        """The joint whose child frame is on body `child`: (element, parent body, child-frame point in
        the parent body, the joint's point in the child body), sagittal components."""
        for j in self.model.iter():
            if not j.tag.endswith("Joint") or j.find("frames") is None:
                continue
            frames = {f.get("name"): f for f in j.find("frames")}
            pf, cf = frames.get(j.findtext("socket_parent_frame")), frames.get(j.findtext("socket_child_frame"))
            if pf is None or cf is None:
                continue
            if (cf.findtext("socket_parent") or "").split("/")[-1] != child:
                continue
            for f in (pf, cf):
                o = numbers(f.findtext("orientation"), 3, self.where(f"<{j.tag} name=\"{j.get('name')}\"> frame orientation"))
                if any(abs(a) > 1e-12 for a in o):
                    raise OsimError(self.where(f"<{j.tag} name=\"{j.get('name')}\">: a turned joint frame is not supported"))
            tp = numbers(pf.findtext("translation"), 3, self.where(f"<{j.tag} name=\"{j.get('name')}\"> parent translation"))
            tc = numbers(cf.findtext("translation"), 3, self.where(f"<{j.tag} name=\"{j.get('name')}\"> child translation"))
            parent = (pf.findtext("socket_parent") or "").split("/")[-1]
            return j, parent, (tp[0], tp[1]), (tc[0], tc[1])
        raise OsimError(self.where(f"no joint whose child frame is on body '{child}'"))

    def knee_translation(self, joint, angle):
        """A CustomJoint's translation1/2 at coordinate value `angle` (rad): MultiplierFunction x
        SimmSpline, Constant or LinearFunction; (0, 0) when the joint has no SpatialTransform."""
        st = joint.find("SpatialTransform")
        if st is None:
            return 0.0, 0.0
        out = []
        for name in ("translation1", "translation2"):
            ax = next((a for a in st.findall("TransformAxis") if a.get("name") == name), None)
            if ax is None:
                out.append(0.0)
                continue
            axis = numbers(ax.findtext("axis"), 3, self.where(f"{joint.get('name')} {name} <axis>"))
            if abs(abs(axis[0 if name == "translation1" else 1]) - 1) > 1e-9:
                raise OsimError(self.where(f"{joint.get('name')} {name}: axis {axis} is not along x/y"))
            out.append(self.function_value(ax, angle, f"{joint.get('name')} {name}") * axis[0 if name == "translation1" else 1])
        return out[0], out[1]

    def function_value(self, element, t, where):
        for f in element:
            if f.tag == "MultiplierFunction":
                scale = numbers(f.findtext("scale"), 1, self.where(where + " <scale>"))[0]
                inner = f.find("function")
                return scale * self.function_value(inner if inner is not None else f, t, where)
            if f.tag == "SimmSpline":
                x = numbers(f.findtext("x"), 2, self.where(where + " <x>"))
                y = numbers(f.findtext("y"), len(x), self.where(where + " <y>"))
                return spline_value(x, y[: len(x)], t)
            if f.tag == "Constant":
                return numbers(f.findtext("value"), 1, self.where(where + " <value>"))[0]
            if f.tag == "LinearFunction":
                a = numbers(f.findtext("coefficients"), 2, self.where(where + " <coefficients>"))
                return a[0] * t + a[1]
        raise OsimError(self.where(where + ": no SimmSpline, Constant, LinearFunction or MultiplierFunction"))


def lump(parts):
    """Mass, centre of mass and inertia about it of rigid parts [(m, (x, y), I_com)]."""
    m = sum(p[0] for p in parts)
    cx = sum(p[0] * p[1][0] for p in parts) / m
    cy = sum(p[0] * p[1][1] for p in parts) / m
    I = sum(p[2] + p[0] * ((p[1][0] - cx) ** 2 + (p[1][1] - cy) ** 2) for p in parts)
    return m, (cx, cy), I


def add(a, b):
    return (a[0] + b[0], a[1] + b[1])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1])


def subject(path, sole_depth, heel_x, toe_x):
    o = Osim(path)
    pelvis, torso = o.body("pelvis"), o.body("torso")
    femur, tibia = o.body("femur_r"), o.body("tibia_r")
    talus, calcn, toes = o.body("talus_r"), o.body("calcn_r"), o.body("toes_r")
    _, parent, hip, hip_c = o.joint("femur_r")
    if parent != "pelvis":
        raise OsimError(o.where(f"femur_r hangs from '{parent}', expected the pelvis"))
    _, parent, lumbar_p, lumbar_c = o.joint("torso")
    if parent != "pelvis":
        raise OsimError(o.where(f"torso hangs from '{parent}', expected the pelvis"))
    kj, _, knee_p, knee_c = o.joint("tibia_r")
    kt = o.knee_translation(kj, 0.0)
    _, _, ankle_p, ankle_c = o.joint("talus_r")
    _, _, subtalar_p, subtalar_c = o.joint("calcn_r")
    _, _, mtp_p, mtp_c = o.joint("toes_r")
    # upper body: frame on the hip axis (the femur's joint point), pelvis orientation, lumbar 0
    hip_axis = hip                                   # the hip joint's point in the pelvis frame
    lumbar = sub(lumbar_p, hip_axis)                 # lumbar joint from the hip axis
    torso_com = sub(torso[1], lumbar_c)              # torso's centre of mass from its joint
    m_u, c_u, I_u = lump([(pelvis[0], sub(pelvis[1], hip_axis), pelvis[2]), (torso[0], add(lumbar, torso_com), torso[2])])
    # thigh: frame at the hip; the knee's centre at full extension
    knee = sub(add(knee_p, kt), hip_c)               # the knee joint's point from the thigh's (the hip's)
    thigh_com = sub(femur[1], hip_c)
    # shank: frame at the knee centre
    ankle = sub(ankle_p, knee_c)
    shank_com = sub(tibia[1], knee_c)
    # foot: talus, calcaneus and toes welded, frame at the ankle (talus frame)
    calcn_origin = sub(sub(subtalar_p, ankle_c), subtalar_c)
    toes_origin = sub(add(calcn_origin, mtp_p), mtp_c)
    m_f, c_f, I_f = lump([(talus[0], sub(talus[1], ankle_c), talus[2]), (calcn[0], add(calcn_origin, calcn[1]), calcn[2]),
                          (toes[0], add(toes_origin, toes[1]), toes[2])])
    r = lambda v: round(v, 6)
    name = o.model.get("name") or "subject"
    return {
        "name": name,
        "source": f"{path.split('/')[-1]} (OpenSim model '{name}'), read by models/osim_to_subject.py",
        "notes": [
            "upper body: pelvis and torso lumped at lumbar extension 0, frame on the hip axis, pelvis frame orientation; the hip axis is "
            f"({r(hip_axis[0])}, {r(hip_axis[1])}) in the pelvis frame (pelvis_to_hip: the model carries it for the motion files)",
            f"knee: the moving knee centre taken at full extension ({r(knee[0])}, {r(knee[1])})",
            f"foot: talus, calcaneus and toes welded; heel and toe contact points on a sole {sole_depth} m below the ankle (not in the .osim)",
            f"torso: inside upper_body, lumped at lumbar extension 0",
        ],
        "upper_body": {"mass": r(m_u), "com": [r(c_u[0]), r(c_u[1])], "I": r(I_u), "length": 0.8},
        "thigh": {"mass": r(femur[0]), "com": [r(thigh_com[0]), r(thigh_com[1])], "I": r(femur[2]), "knee": [r(knee[0]), r(knee[1])]},
        "shank": {"mass": r(tibia[0]), "com": [r(shank_com[0]), r(shank_com[1])], "I": r(tibia[2]), "ankle": [r(ankle[0]), r(ankle[1])]},
        "foot": {"mass": r(m_f), "com": [r(c_f[0]), r(c_f[1])], "I": r(I_f), "heel": [heel_x, -sole_depth], "toe": [toe_x, -sole_depth]},
        "torso": {"mass": r(torso[0]), "I": r(torso[2]), "lumbar": [r(lumbar[0]), r(lumbar[1])], "com": [r(torso_com[0]), r(torso_com[1])],
                  "lumped_angle": 0.0},
        "pelvis_to_hip": [r(hip_axis[0]), r(hip_axis[1])],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("osim")
    ap.add_argument("--sole-depth", type=float, default=0.095, help="sole below the ankle, m (default 0.095)")
    ap.add_argument("--heel", type=float, default=-0.05, help="heel contact point forward of the ankle, m (default -0.05)")
    ap.add_argument("--toe", type=float, default=0.17, help="toe contact point forward of the ankle, m (default 0.17)")
    a = ap.parse_args()
    for v, n in ((a.sole_depth, "--sole-depth"), (a.heel, "--heel"), (a.toe, "--toe")):
        if not math.isfinite(v) or abs(v) > 1:
            sys.exit(f"osim_to_subject.py: {n} {v}: expected a finite length within 1 m")
    if not a.sole_depth > 0 or not a.toe > a.heel:
        sys.exit("osim_to_subject.py: expected --sole-depth > 0 and --toe ahead of --heel")
    try:
        s = subject(a.osim, a.sole_depth, a.heel, a.toe)
    except OsimError as e:
        sys.exit(f"osim_to_subject.py: {e}")
    print(json.dumps(s, indent=2))


if __name__ == "__main__":
    main()
