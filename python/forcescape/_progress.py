"""A one-line progress bar on stderr, drawn only when stderr is a terminal."""
import sys
import time


class Progress:
    def __init__(self, total, label, enabled=None):
        self.total = total if total is not None and total >= 0 else None
        self.label = label
        self.enabled = sys.stderr.isatty() if enabled is None else bool(enabled)
        self.n = 0
        self.t0 = time.monotonic()
        self.last = 0.0

    def step(self):
        self.n += 1
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self.last < 0.1 and self.n != self.total:
            return
        self.last = now
        rate = self.n / max(now - self.t0, 1e-9)
        if self.total:
            frac = self.n / self.total
            bar = "#" * int(30 * frac)
            sys.stderr.write(f"\r{self.label} [{bar:<30}] {self.n}/{self.total} {rate:.1f}/s")
        else:
            sys.stderr.write(f"\r{self.label} {self.n} {rate:.1f}/s")
        sys.stderr.flush()

    def close(self):
        if self.enabled and self.n:
            sys.stderr.write("\n")
            sys.stderr.flush()
