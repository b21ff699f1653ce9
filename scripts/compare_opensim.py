#!/usr/bin/env python3
"""Compares the wearer's joint moments of a `hexo id` run with an OpenSim inverse-dynamics table.

    python3 scripts/compare_opensim.py ID_CSV OPENSIM_ID_STO --mass-hexo M --mass-osim M
        [--offset S] [--from T0 --to T1] [--hip-residual] [--work IK_MOT]

Per joint (hip, knee, ankle; right and left) it prints the correlation r and the RMS difference of
the moments per kg of each body (hexo's signs are OpenSim's). `--offset` is added to hexo's time
before looking OpenSim's moment up (the default gait starts at subject01's right heel strike,
0.6183 s); `--from`/`--to` limit the comparison to that time range of OpenSim's clock.
`--work IK_MOT` (OpenSim's inverse kinematics, the angles its moments were computed on) also prints
each joint's positive and negative work per kg, P = moment x angular velocity (central differences of
the angles), integrated by the trapezoidal rule over the compared samples: hexo's from id.csv's
torques and angles, OpenSim's from its moments and IK angles at the same times.
Standard library only.
"""
import argparse
import csv
import math
import sys


def read_sto(path):
    with open(path) as f:
        lines = f.read().splitlines()
    end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    header = lines[end + 1].split()
    rows = [[float(x) for x in line.split()] for line in lines[end + 2:] if line.strip()]
    return header, rows


def interp(t, ts, ys):
    if t <= ts[0]:
        return ys[0]
    if t >= ts[-1]:
        return ys[-1]
    lo, hi = 0, len(ts) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ts[mid] <= t:
            lo = mid
        else:
            hi = mid
    u = (t - ts[lo]) / (ts[hi] - ts[lo])
    return (1 - u) * ys[lo] + u * ys[hi]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("id_csv")
    ap.add_argument("opensim_sto")
    ap.add_argument("--mass-hexo", type=float, required=True, help="the wearer's mass in the hexo model (kg)")
    ap.add_argument("--mass-osim", type=float, required=True, help="the OpenSim subject's mass (kg)")
    ap.add_argument("--offset", type=float, default=0.0, help="added to hexo's time (s)")
    ap.add_argument("--from", dest="t0", type=float, default=-math.inf)
    ap.add_argument("--to", dest="t1", type=float, default=math.inf)
    ap.add_argument("--hip-residual", action="store_true",
                    help="also: in each side's single support (id.csv's support column), the stance hip's difference to "
                         "OpenSim against OpenSim's pelvis tilt residual there (docs/validation.md)")
    ap.add_argument("--work", metavar="IK_MOT",
                    help="also: each joint's positive and negative work per kg, hexo's against OpenSim's with these angles")
    a = ap.parse_args()
    header, rows = read_sto(a.opensim_sto)
    col = {h: i for i, h in enumerate(header)}
    ts = [r[0] for r in rows]
    with open(a.id_csv) as f:
        data = list(csv.DictReader(f))
    t = [float(r["time_s"]) + a.offset for r in data]
    keep = [i for i, tt in enumerate(t) if a.t0 <= tt <= a.t1 and ts[0] <= tt <= ts[-1]]
    if len(keep) < 3:
        sys.exit("compare_opensim: fewer than 3 samples of the run fall in OpenSim's table and the range given")
    print("joint     r       RMS (N m/kg)")
    for joint, osim in (("hip", "hip_flexion"), ("knee", "knee_angle"), ("ankle", "ankle_angle")):
        for side in "rl":
            h = [float(data[i][f"human_{joint}_{side}_torque_Nm"]) / a.mass_hexo for i in keep]
            o = [interp(t[i], ts, [r[col[f"{osim}_{side}_moment"]] for r in rows]) / a.mass_osim for i in keep]
            n = len(h)
            mh, mo = sum(h) / n, sum(o) / n
            sab = sum((x - mh) * (y - mo) for x, y in zip(h, o))
            saa = sum((x - mh) ** 2 for x in h)
            sbb = sum((y - mo) ** 2 for y in o)
            r = sab / math.sqrt(saa * sbb)
            rms = math.sqrt(sum((x - y) ** 2 for x, y in zip(h, o)) / n)
            print(f"{joint + '_' + side:<8}{r:6.3f}  {rms:6.3f}")
    if a.work:
        ik_header, ik_rows = read_sto(a.work)
        ik_col = {h: i for i, h in enumerate(ik_header)}
        ik_t = [r[0] for r in ik_rows]
        tk = [t[i] for i in keep]

        def work(power):  # trapezoidal, each interval split at a sign change of the power
            pos = neg = 0.0
            for k in range(len(tk) - 1):
                p0, p1, dt = power[k], power[k + 1], tk[k + 1] - tk[k]
                if p0 * p1 >= 0:
                    area = 0.5 * (p0 + p1) * dt
                    if area > 0:
                        pos += area
                    else:
                        neg += area
                else:
                    z = dt * p0 / (p0 - p1)
                    a0, a1 = 0.5 * p0 * z, 0.5 * p1 * (dt - z)
                    pos += max(a0, 0) + max(a1, 0)
                    neg += min(a0, 0) + min(a1, 0)
            return pos, neg

        def rate(angle):  # rad/s at the compared samples, central differences
            n = len(tk)
            return [(angle[min(k + 1, n - 1)] - angle[max(k - 1, 0)]) / (tk[min(k + 1, n - 1)] - tk[max(k - 1, 0)]) for k in range(n)]

        print("joint     positive work, negative work (J/kg): hexo | OpenSim")
        for joint, osim in (("hip", "hip_flexion"), ("knee", "knee_angle"), ("ankle", "ankle_angle")):
            for side in "rl":
                q = [math.radians(float(data[i][f"human_{joint}_{side}_deg"])) for i in keep]
                tau = [float(data[i][f"human_{joint}_{side}_torque_Nm"]) / a.mass_hexo for i in keep]
                qo = [math.radians(interp(x, ik_t, [r[ik_col[f"{osim}_{side}"]] for r in ik_rows])) for x in tk]
                mo = [interp(x, ts, [r[col[f"{osim}_{side}_moment"]] for r in rows]) / a.mass_osim for x in tk]
                hp, hn = work([m * w for m, w in zip(tau, rate(q))])
                op, on = work([m * w for m, w in zip(mo, rate(qo))])
                print(f"{joint + '_' + side:<8}{hp:+.3f} {hn:+.3f} | {op:+.3f} {on:+.3f}")
    if a.hip_residual:
        if "pelvis_tilt_moment" not in col:
            sys.exit("compare_opensim: --hip-residual needs OpenSim's pelvis_tilt_moment column")
        # What a kinematics-only run cannot see: OpenSim's pelvis residual is the part of the plates'
        # wrench the motion does not explain; in single support the stance hip carries the upper
        # body, so hexo's stance hip (balanced, no residual) should differ from OpenSim's by about
        # minus that residual.
        print("single support: stance hip, hexo - OpenSim (mean, RMS), OpenSim's pelvis tilt residual (mean), RMS of the "
              "difference plus the residual (N m/kg)")
        for side, name in (("r", "right"), ("l", "left")):
            ss = [i for i in keep if data[i]["support"] == name]
            if not ss:
                continue
            d = [float(data[i][f"human_hip_{side}_torque_Nm"]) / a.mass_hexo -
                 interp(t[i], ts, [r[col[f"hip_flexion_{side}_moment"]] for r in rows]) / a.mass_osim for i in ss]
            res = [interp(t[i], ts, [r[col["pelvis_tilt_moment"]] for r in rows]) / a.mass_osim for i in ss]
            n = len(ss)
            rms = lambda v: math.sqrt(sum(x * x for x in v) / n)
            print(f"hip_{side} ({n} samples): {sum(d) / n:+.3f}, {rms(d):.3f}; residual {sum(res) / n:+.3f}; "
                  f"difference plus residual {rms([x + y for x, y in zip(d, res)]):.3f}")


if __name__ == "__main__":
    main()
