"""The tally of named checks that the data-driven test scripts share (tests/*_test.py)."""
import sys


class Checks:
    """check(what, ok, detail) prints "ok: WHAT (DETAIL)" or "FAIL: ..." and counts the failures;
    with detail_on_ok False the detail is printed on a failure only."""

    def __init__(self, detail_on_ok=True):
        self.fails = 0
        self.detail_on_ok = detail_on_ok

    def __call__(self, what, ok, detail=""):
        shown = detail and (self.detail_on_ok or not ok)
        print(("ok: " if ok else "FAIL: ") + what + (f" ({detail})" if shown else ""))
        self.fails += 0 if ok else 1

    def finish(self):
        print(f"{self.fails} failed")
        sys.exit(1 if self.fails else 0)
