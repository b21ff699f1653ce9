#!/usr/bin/env python3
"""Writes models/human_exo.urdf from the numbers below (docs/model.md explains each), or a
subject's model from a subject file (models/subject01.json is one; docs/model.md, "A subject's model").

Run from the repository root:
  python3 models/make_human_exo.py > models/human_exo.urdf
  python3 models/make_human_exo.py --subject models/subject01.json > models/subject01_exo.urdf

Frames: x forward, y up, z to the subject's right (OpenSim's ground frame); every
joint turns about +z; all joint angles zero is upright standing with the feet flat.
"""
import json
import math
import sys

# ---- human: Zhang et al. 2019, Table 2 (mm, kg, kg*mm^2) converted to SI ----------
TABLE2 = {  # segment: (length l, mass m, centroid c, I about centroid)
    "head": (0.3237, 5.9, 0.1278, 32866.1e-6),
    "trunk": (0.6231, 30.0, 0.2804, 447026.8e-6),
    "arm": (0.7963, 3.5, 0.4107, 16403.8e-6),
    "thigh": (0.3605, 9.8, 0.2670, 163719.1e-6),
    "shank": (0.3854, 3.1, 0.2247, 25751.1e-6),
    "foot": (0.2572, 0.9, 0.0390, 3934.3e-6),
}

# Foot geometry (not in the paper): the foot length 257.2 mm is heel to toe; the ankle
# axis sits 50 mm in front of the heel and 70 mm above the sole.
HEEL_BACK, ANKLE_HEIGHT = 0.050, 0.070
CONTACT_RADIUS = 0.005


def upper_body():
    """Head, trunk and both arms lumped into one rigid upper body, frame at the hip axis.

    c is read from the lower end for the trunk (280.4 mm above the hip axis), from the
    vertex for the head and from the shoulder for the arms (hanging along the trunk)."""
    lt, mt, ct, It = TABLE2["trunk"]
    lh, mh, ch, Ih = TABLE2["head"]
    la, ma, ca, Ia = TABLE2["arm"]
    parts = [(mt, ct, It), (mh, lt + lh - ch, Ih), (2 * ma, lt - ca, 2 * Ia)]
    m = sum(p[0] for p in parts)
    y = sum(p[0] * p[1] for p in parts) / m
    I = sum(p[2] + p[0] * (p[1] - y) ** 2 for p in parts)
    return m, (0.0, y), I, lt + lh


def human_segments():
    m, c, I, length = upper_body()
    lth, mth, cth, Ith = TABLE2["thigh"]
    lsh, msh, csh, Ish = TABLE2["shank"]
    lf, mf, cf, If = TABLE2["foot"]
    toe = (lf - HEEL_BACK, -ANKLE_HEIGHT)
    heel = (-HEEL_BACK, -ANKLE_HEIGHT)
    u = (toe[0] / math.hypot(*toe), toe[1] / math.hypot(*toe))
    return {
        "upper_body": dict(mass=m, com=c, I=I, length=length),
        # thigh and shank: c measured from the distal joint (knee, ankle), see docs/model.md
        "thigh": dict(mass=mth, com=(0.0, -(lth - cth)), I=Ith, length=lth, joint=(0.0, -lth)),
        "shank": dict(mass=msh, com=(0.0, -(lsh - csh)), I=Ish, length=lsh, joint=(0.0, -lsh)),
        # foot: c measured from the ankle along the ankle-toe line (the paper's foot link)
        "foot": dict(mass=mf, com=(cf * u[0], cf * u[1]), I=If, length=lf, heel=heel, toe=toe),
    }


def subject_segments(path):
    """The wearer's seven links from a subject file: per segment mass (kg), com (m, in the
    segment's frame: origin on its proximal joint, x forward, y up when standing), I (kg m^2,
    about the com) and the distal joint (thigh: knee, shank: ankle) or the foot's heel and toe
    (sole points, m); the upper body's frame is on the hip axis."""
    with open(path) as fh:
        d = json.load(fh)
    need = {"upper_body": ("mass", "com", "I", "length"), "thigh": ("mass", "com", "I", "knee"),
            "shank": ("mass", "com", "I", "ankle"), "foot": ("mass", "com", "I", "heel", "toe")}
    for seg, keys in need.items():
        for k in keys:
            if seg not in d or k not in d[seg]:
                sys.exit(f"{path}: segment '{seg}' needs '{k}'")
        if not d[seg]["mass"] > 0 or not d[seg]["I"] > 0:
            sys.exit(f"{path}: segment '{seg}': mass and I must be > 0")
    seg = lambda k: dict(mass=d[k]["mass"], com=tuple(d[k]["com"]), I=d[k]["I"])
    th, sh, ft, ub = seg("thigh"), seg("shank"), seg("foot"), seg("upper_body")
    ub["length"] = d["upper_body"]["length"]
    th.update(joint=tuple(d["thigh"]["knee"]), length=math.hypot(*d["thigh"]["knee"]))
    sh.update(joint=tuple(d["shank"]["ankle"]), length=math.hypot(*d["shank"]["ankle"]))
    heel, toe = tuple(d["foot"]["heel"]), tuple(d["foot"]["toe"])
    ft.update(heel=heel, toe=toe, length=toe[0] - heel[0])
    segs = {"upper_body": ub, "thigh": th, "shank": sh, "foot": ft}
    # optional: the torso inside the lumped upper body (mass, I about its com, the lumbar joint in
    # the upper body's frame, its com from that joint in its own frame, the lumbar angle lumped at)
    if "torso" in d:
        t = d["torso"]
        for k in ("mass", "I", "lumbar", "com"):
            if k not in t:
                sys.exit(f"{path}: 'torso' needs '{k}'")
        if not 0 < t["mass"] < ub["mass"] or not t["I"] > 0:
            sys.exit(f"{path}: 'torso': mass must be > 0 and below the upper body's, I > 0")
        segs["torso"] = dict(mass=t["mass"], I=t["I"], lumbar=tuple(t["lumbar"]), com=tuple(t["com"]),
                             lumped_angle=t.get("lumped_angle", 0.0))
    # optional: where the hip axis sits in the pelvis frame of the subject's recordings (an OpenSim
    # model's femur joint), so that a motion file's pelvis_tx/ty place the model's base
    if "pelvis_to_hip" in d:
        p = d["pelvis_to_hip"]
        if not (isinstance(p, list) and len(p) == 2 and all(isinstance(v, (int, float)) and abs(v) <= 1 for v in p)):
            sys.exit(f"{path}: 'pelvis_to_hip' must be [x, y] in m, each within 1 m")
        segs["pelvis_to_hip"] = (float(p[0]), float(p[1]))
    return segs, d.get("name", "subject")


# ---- exoskeleton: about 12 kg in all (suitX Phoenix), same segment lengths --------
def exo_segments(h):
    lth, lsh = h["thigh"]["length"], h["shank"]["length"]
    lf = h["foot"]["length"]
    rod = lambda m, l: m * l * l / 12.0
    return {
        # hip frame, backpack with battery and two hip actuators
        "upper_body": dict(mass=5.2, com=(-0.08, 0.10), I=0.12, length=0.45),
        # thigh tube with the knee module at its lower end
        "thigh": dict(mass=2.1, com=(0.0, -0.55 * lth), I=rod(2.1, lth), length=lth, joint=h["thigh"]["joint"]),
        "shank": dict(mass=0.9, com=(0.0, -0.40 * lsh), I=rod(0.9, lsh), length=lsh, joint=h["shank"]["joint"]),
        # foot plate under the shoe
        "foot": dict(mass=0.4, com=(0.05, -0.065), I=rod(0.4, lf), length=lf,
                     heel=h["foot"]["heel"], toe=h["foot"]["toe"]),
    }


STRAP_K = 3000.0  # N/m, Schiebl et al. 2025 (Sensors 25:4605): 2.1-4.5 N/mm translational pHEI stiffness
STRAP_C = 50.0    # N*s/m, a choice: damping ratio about 0.5 for the exo shank on one strap


def f(x):
    return f"{x:.7g}"


def inertial(seg, shape):
    I = seg["I"]
    # ixx/iyy are not used by the planar engine; chosen physical for the segment's shape
    ixx, iyy = {"long_y": (I, 0.2 * I), "long_x": (0.25 * I, I), "body": (I, 0.3 * I)}[shape]
    cx, cy = seg["com"]
    return (f'    <inertial>\n      <origin xyz="{f(cx)} {f(cy)} 0" rpy="0 0 0"/>\n'
            f'      <mass value="{f(seg["mass"])}"/>\n'
            f'      <inertia ixx="{f(ixx)}" ixy="0" ixz="0" iyy="{f(iyy)}" iyz="0" izz="{f(I)}"/>\n'
            f'    </inertial>\n')


def visual(seg, p0, p1, radius):
    (x0, y0), (x1, y1) = p0, p1
    L = math.hypot(x1 - x0, y1 - y0)
    ang = math.atan2(y1 - y0, x1 - x0)
    # a cylinder along the segment (URDF cylinders lie along z: rotate z onto the segment)
    return (f'    <visual>\n      <origin xyz="{f((x0 + x1) / 2)} {f((y0 + y1) / 2)} 0" rpy="{f(-math.pi / 2)} 0 {f(ang - math.pi / 2)}"/>\n'
            f'      <geometry><cylinder radius="{f(radius)}" length="{f(L)}"/></geometry>\n    </visual>\n')


def write(prefix, segs, lateral_hip, out, radius):
    P = prefix
    out.append(f'  <link name="{P}_upper_body">\n' + inertial(segs["upper_body"], "body") +
               visual(segs["upper_body"], (0, 0), (0, segs["upper_body"]["length"]), radius * 2.5) + '  </link>\n')
    out.append(f'  <joint name="{P}_base" type="planar">\n    <parent link="ground"/>\n'
               f'    <child link="{P}_upper_body"/>\n    <axis xyz="0 0 1"/>\n  </joint>\n')
    for side, z in (("r", lateral_hip), ("l", -lateral_hip)):
        th, sh, ft = segs["thigh"], segs["shank"], segs["foot"]
        out.append(f'  <link name="{P}_thigh_{side}">\n' + inertial(th, "long_y") + visual(th, (0, 0), th["joint"], radius) + '  </link>\n')
        out.append(f'  <link name="{P}_shank_{side}">\n' + inertial(sh, "long_y") + visual(sh, (0, 0), sh["joint"], radius * 0.8) + '  </link>\n')
        coll = ""
        for name, pt in (("heel", ft["heel"]), ("toe", ft["toe"])):
            coll += (f'    <collision name="{P}_{name}_{side}">\n      <origin xyz="{f(pt[0])} {f(pt[1] + CONTACT_RADIUS)} 0"/>\n'
                     f'      <geometry><sphere radius="{f(CONTACT_RADIUS)}"/></geometry>\n    </collision>\n')
        out.append(f'  <link name="{P}_foot_{side}">\n' + inertial(ft, "long_x") + visual(ft, ft["heel"], ft["toe"], radius * 0.6) + coll + '  </link>\n')
        for jn, parent, child, xyz in (("hip", "upper_body", "thigh", (0, 0, z)), ("knee", "thigh", "shank", (*th["joint"], 0)),
                                       ("ankle", "shank", "foot", (*sh["joint"], 0))):
            out.append(f'  <joint name="{P}_{jn}_{side}" type="revolute">\n    <parent link="{P}_{parent}_{side if parent != "upper_body" else ""}"/>\n'
                       .replace("_upper_body_\"", "_upper_body\"") +
                       f'    <child link="{P}_{child}_{side}"/>\n    <origin xyz="{f(xyz[0])} {f(xyz[1])} {f(xyz[2])}" rpy="0 0 0"/>\n'
                       f'    <axis xyz="0 0 1"/>\n    <limit lower="-2.5" upper="2.5" effort="1000" velocity="30"/>\n  </joint>\n')


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--subject":
        h, name = subject_segments(sys.argv[2])
        origin = f'<!-- Generated by models/make_human_exo.py --subject {sys.argv[2]} ({name}); docs/model.md. -->\n'
    elif len(sys.argv) == 1:
        h, origin = human_segments(), '<!-- Generated by models/make_human_exo.py; docs/model.md explains every number. -->\n'
    else:
        sys.exit("usage: make_human_exo.py [--subject SUBJECT.json] > MODEL.urdf")
    e = exo_segments(h)
    out = ['<?xml version="1.0"?>\n',
           origin,
           '<!-- Frames: x forward, y up, z to the right; joints turn about +z; SI units. -->\n',
           '<robot name="human_exo" xmlns:hexo="urn:hexo:urdf-extensions">\n',
           '  <link name="ground"/>\n']
    write("H", h, 0.09, out, 0.05)
    write("E", e, 0.16, out, 0.02)
    for P, name in (("H", "human"), ("E", "exo")):
        out.append(f'  <hexo:system name="{name}" upper_body="{P}_upper_body" thigh_r="{P}_thigh_r" shank_r="{P}_shank_r" '
                   f'foot_r="{P}_foot_r" thigh_l="{P}_thigh_l" shank_l="{P}_shank_l" foot_l="{P}_foot_l"/>\n')
    # The paper's four straps (eqs. 16-26), attached at both segments' centroids.
    for seg, side in (("shank", "l"), ("thigh", "l"), ("thigh", "r"), ("shank", "r")):
        out.append(f'  <hexo:strap name="strap_{seg}_{side}" human_link="H_{seg}_{side}" exo_link="E_{seg}_{side}" '
                   f'stiffness="{f(STRAP_K)}" damping="{f(STRAP_C)}"/>\n')
    if "torso" in h:
        t = h["torso"]
        out.append(f'  <hexo:torso link="H_upper_body" mass="{f(t["mass"])}" inertia="{f(t["I"])}" '
                   f'lumbar="{f(t["lumbar"][0])} {f(t["lumbar"][1])}" com="{f(t["com"][0])} {f(t["com"][1])}" '
                   f'lumped_angle="{f(t["lumped_angle"])}"/>\n')
    if "pelvis_to_hip" in h:
        px, py = h["pelvis_to_hip"]
        out.append(f'  <hexo:pelvis link="H_upper_body" hip="{f(px)} {f(py)}"/>\n')
    out.append('</robot>\n')
    print("".join(out), end="")


if __name__ == "__main__":
    main()
