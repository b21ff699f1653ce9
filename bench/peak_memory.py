#!/usr/bin/env python3
"""Peak memory of `hexo id` against the number of samples (docs/performance.md, "Memory").

Usage: bench/peak_memory.py HEXO_BINARY [SAMPLES ...]   (default samples: 10000 100000 1000000)

Runs `hexo id --samples N` on the default gait for each N, each in its own process, and prints its
peak resident set size (the kernel's maxrss of the child) and that over N: the memory per sample
is the slope between two rows (the constant part is the program, the model and the libraries)."""
import os
import subprocess
import sys
import tempfile
import time

hexo = sys.argv[1]
counts = [int(a) for a in sys.argv[2:]] or [10000, 100000, 1000000]
rows = []
with tempfile.TemporaryDirectory() as work:
    for n in counts:
        out = os.path.join(work, f"out_{n}")
        t0 = time.monotonic()
        pid = subprocess.Popen([hexo, "id", "--samples", str(n), "--out", out], stdout=subprocess.DEVNULL).pid
        _, status, usage = os.wait4(pid, 0)
        if os.waitstatus_to_exitcode(status) != 0:
            sys.exit(f"hexo id --samples {n} failed (exit {os.waitstatus_to_exitcode(status)})")
        rows.append((n, usage.ru_maxrss, time.monotonic() - t0))  # ru_maxrss in KiB on Linux
print(f"{'samples':>9} {'peak RSS (MiB)':>15} {'wall (s)':>9} {'KiB per sample since previous row':>34}")
for i, (n, kib, wall) in enumerate(rows):
    slope = f"{(kib - rows[i - 1][1]) / (n - rows[i - 1][0]):.3f}" if i else ""
    print(f"{n:>9} {kib / 1024:>15.1f} {wall:>9.2f} {slope:>34}")
