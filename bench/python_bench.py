#!/usr/bin/env python3
"""Samples per second through hexo's Python batch call, and how much of it is Python's.

hexo.inverse_dynamics(system, gait, fit="none") on the default gait with N samples (without the motion
fit, whose Gauss-Newton iterations would dominate the C++ part): the wall time of the call
(median of the repeats), and the part spent in C++ (summary["wall_time_s"]: kinematics, inverse
dynamics, the id table and the summary, timed inside the extension). The rest is the crossing:
option parsing, the copy of the model and gait into the run, the table's move into one NumPy
array, the column views and the summary's JSON.

Run: .venv/bin/python bench/python_bench.py [--repeats 7]
"""
import argparse
import statistics
import time

import hexo


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    a = ap.parse_args()
    system = hexo.load_system()
    print(f"{'samples':>8} {'call ms':>9} {'C++ ms':>8} {'outside C++':>12} {'samples/s':>11}")
    for n in (250, 1000, 10000, 100000):
        gait = hexo.default_gait(samples=n)
        hexo.inverse_dynamics(system, gait, fit="none")  # warm-up
        calls, inside = [], []
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            r = hexo.inverse_dynamics(system, gait, fit="none")
            calls.append(time.perf_counter() - t0)
            inside.append(r.summary["wall_time_s"])
        call, cpp = statistics.median(calls), statistics.median(inside)
        print(f"{n:8d} {1e3 * call:9.3f} {1e3 * cpp:8.3f} {100 * (call - cpp) / call:11.1f}% {n / call:11.3g}")


if __name__ == "__main__":
    main()
