#!/usr/bin/env python3
"""Peak memory of `hexo id` against the number of samples (docs/performance.md, "Memory").

Usage: bench/peak_memory.py HEXO_BINARY [SAMPLES ...] [--no-figures] [--max-kib-per-sample B]
(default samples: 10000 100000 1000000)

Runs `hexo id --samples N` on the default gait for each N, each in its own process, and prints its
peak resident set size (the kernel's maxrss of the child) and that over N: the memory per sample
is the slope between two rows (the constant part is the program, the model and the libraries).
--no-figures passes that option on (the pictures hold a bounded number of samples: a constant).
--max-kib-per-sample B exits 1 when a slope is above B KiB (the test `peak_memory_per_sample`)."""
import argparse
import os
import subprocess
import sys
import tempfile
import time

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("hexo")
ap.add_argument("samples", nargs="*", type=int)
ap.add_argument("--no-figures", action="store_true")
ap.add_argument("--max-kib-per-sample", type=float)
args = ap.parse_args()
counts = args.samples or [10000, 100000, 1000000]
if args.max_kib_per_sample is not None and len(counts) < 2:
    sys.exit("--max-kib-per-sample needs at least two sample counts (a slope)")
rows = []
with tempfile.TemporaryDirectory() as work:
    for n in counts:
        out = os.path.join(work, f"out_{n}")
        t0 = time.monotonic()
        cmd = [args.hexo, "id", "--samples", str(n), "--out", out] + (["--no-figures"] if args.no_figures else [])
        pid = subprocess.Popen(cmd, stdout=subprocess.DEVNULL).pid
        _, status, usage = os.wait4(pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            sys.exit(f"hexo id --samples {n} failed (exit {os.waitstatus_to_exitcode(status)})")
        rows.append((n, usage.ru_maxrss, time.monotonic() - t0))  # ru_maxrss in KiB on Linux
print(f"{'samples':>9} {'peak RSS (MiB)':>15} {'wall (s)':>9} {'KiB per sample since previous row':>34}")
worst = 0.0
for i, (n, kib, wall) in enumerate(rows):
    slope = (kib - rows[i - 1][1]) / (n - rows[i - 1][0]) if i else None
    if slope is not None:
        worst = max(worst, slope)
    print(f"{n:>9} {kib / 1024:>15.1f} {wall:>9.2f} {'' if slope is None else f'{slope:.3f}':>34}")
if args.max_kib_per_sample is not None and worst > args.max_kib_per_sample:
    sys.exit(f"peak memory grows by {worst:.3f} KiB per sample, more than the {args.max_kib_per_sample} KiB allowed")
