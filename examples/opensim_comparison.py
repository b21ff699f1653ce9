#!/usr/bin/env python3
"""The README's default run and the comparison with OpenSim's inverse dynamics, from Python.

1. ``hexo id`` on the shipped model and default gait: prints what the README quotes and plots the
   wearer's and the exo's joint torques over the cycle (default_run.png).
2. OpenSim's example subject (../shared/data/opensim_gait10dof_subject01_walk): the subject's own
   model, the recorded motion, both force plates, OpenSim's 6 Hz filter; hexo's hip, knee and ankle
   moments of the right and the left cycle against OpenSim's ID tool's (opensim_comparison.png),
   with the RMS differences (N m/kg) and correlations of docs/validation.md.

Run: ``.venv/bin/python examples/opensim_comparison.py [--data DIR] [--out DIR]``
"""
import argparse
import pathlib

import matplotlib.pyplot as plt  # without a display, matplotlib draws with Agg (files only)
import numpy as np

import hexo

ROOT = pathlib.Path(__file__).resolve().parents[1]
JOINTS = [("hip", "hip_flexion"), ("knee", "knee_angle"), ("ankle", "ankle_angle")]


def read_sto(path):
    """An OpenSim Storage file as {column: array} (the header up to endheader skipped)."""
    lines = pathlib.Path(path).read_text().splitlines()
    start = next(i for i, l in enumerate(lines) if l.strip() == "endheader") + 1
    names = lines[start].split()
    values = np.loadtxt(lines[start + 1:], ndmin=2)
    return {n: values[:, c] for c, n in enumerate(names)}


def default_run(out):
    r = hexo.inverse_dynamics(hexo.load_system(), hexo.default_gait())
    s = r.summary
    print(f"default run: {len(r['time_s'])} samples, mean speed {s['mean_speed_m_per_s']:.2f} m/s, "
          f"largest strap force {s['max_strap_force_N']:.1f} N, base residual {s['max_base_residual_N']:.1e} N")
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    pct = 100 * (r["time_s"] - r["time_s"][0]) / hexo.default_gait().period_s
    for ax, (j, _) in zip(axes, JOINTS):
        for who, style in (("human", "-"), ("exo", "--")):
            ax.plot(pct, r[f"{who}_{j}_r_torque_Nm"], style, label=f"{who}, right")
        ax.set_ylabel(f"{j} torque (N m)")
        ax.grid(alpha=0.3)
    axes[0].legend()
    axes[-1].set_xlabel("% of the gait cycle (right heel strike to right heel strike)")
    fig.suptitle("hexo id, shipped model and default gait (OpenSim signs: hip + flexor, knee + extensor, ankle + dorsiflexor)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "default_run.png", dpi=120)


def opensim_comparison(data, out):
    trial = data / "opensim_gait10dof_subject01_walk"
    osim = read_sto(trial / "ID" / "Results" / "subject01_walk_ID.sto")
    system = hexo.load_system(ROOT / "models" / "subject01_exo.urdf")
    gait = hexo.read_gait(trial / "IK" / "subject01_walk_IK.mot", pelvis_to_hip=(-0.0724, -0.0677))
    mass = system.human_mass_kg
    fig, axes = plt.subplots(3, 2, figsize=(10, 8), sharex=True)
    print(f"subject01 ({mass:.1f} kg), hexo against OpenSim's ID, moments in N m/kg:")
    print(f"  {'cycle':6} {'joint':6} {'RMS diff':>9} {'r':>7}")
    for col, side in enumerate(("right", "left")):
        r = hexo.inverse_dynamics(system, gait, grf=trial / "ExperimentalData" / "subject01_walk_grf.mot", input_cutoff=6, cycle=side,
                                   no_straps=True)  # OpenSim has no exo: the wearer alone
        t = r["time_s"]
        pct = 100 * (t - t[0]) / (t[-1] - t[0])
        s = side[0]
        for row, (j, osim_name) in enumerate(JOINTS):
            ours = r[f"human_{j}_{s}_torque_Nm"] / mass
            theirs = np.interp(t, osim["time"], osim[f"{osim_name}_{s}_moment"]) / mass
            rms = float(np.sqrt(np.mean((ours - theirs) ** 2)))
            corr = float(np.corrcoef(ours, theirs)[0, 1])
            print(f"  {side:6} {j:6} {rms:9.3f} {corr:7.3f}")
            ax = axes[row, col]
            ax.plot(pct, theirs, "k-", lw=2.5, alpha=0.35, label="OpenSim ID")
            ax.plot(pct, ours, "C0-", lw=1.2, label="hexo")
            ax.set_title(f"{side} {j}: RMS diff {rms:.3f} N m/kg, r = {corr:.3f}", fontsize=9)
            ax.grid(alpha=0.3)
            if col == 0:
                ax.set_ylabel("moment (N m/kg)")
        axes[-1, col].set_xlabel(f"% of the {side} cycle ({t[0]:.3f} to {t[-1]:.3f} s)")
    axes[0, 0].legend()
    fig.suptitle("OpenSim's subject01: hexo (its own segments, both force plates, 6 Hz) against OpenSim's inverse dynamics",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "opensim_comparison.png", dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=pathlib.Path, default=ROOT.parent / "shared" / "data", help="the shared data folder")
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("."), help="where the figures go")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    default_run(a.out)
    opensim_comparison(a.data, a.out)
    print(f"wrote {a.out / 'default_run.png'} and {a.out / 'opensim_comparison.png'}")


if __name__ == "__main__":
    main()
