"""A run's progress on rank 0, on stderr: a bar redrawn in place on a terminal; in a batch log (stderr
not a terminal) one plain line every --progress-every seconds of wall time."""
import math
import sys
import time

BAR_REDRAW = 0.5   # s between two redraws of the terminal bar


def clock(seconds):
    """3 s, 4m05s, 2h07m; ? when not known yet."""
    if not math.isfinite(seconds):
        return "?"
    s = max(int(round(seconds)), 0)
    if s < 60:
        return f"{s} s"
    return f"{s // 60}m{s % 60:02d}s" if s < 3600 else f"{s // 3600}h{s % 3600 // 60:02d}m"


class Progress:
    """enabled: rank 0 and every > 0 (--progress-every 0 silences both forms). t_start: where the run
    (or a restart) began, so that the ETA counts from there."""

    def __init__(self, end, enabled, t_start=0.0, every=30.0, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        self.tty = self.stream.isatty()
        self.end, self.t_start = end, t_start
        self.enabled = enabled and every > 0
        self.every = BAR_REDRAW if self.tty else every
        self.t0 = time.monotonic()
        self.last = -math.inf if self.tty else self.t0   # the bar at once, the first log line after `every`

    def update(self, sim, its, final=False):
        now = time.monotonic()
        if not self.enabled or (final and not self.tty):   # in a log, the summary line on stdout ends the run
            return
        if now - self.last < self.every and not final:
            return
        self.last = now
        frac = min(sim.t / self.end, 1.0) if self.end > 0 else 1.0
        done = sim.t - self.t_start
        eta = (now - self.t0) * max(self.end - sim.t, 0.0) / done if done > 0 else math.nan
        if self.tty:
            bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
            self.stream.write(f"\r[{bar}] t={sim.t:.4f}/{self.end:g} s step {sim.step_no} dt={sim.dt:g} "
                              f"ksp {its:3d} ETA {eta:6.0f} s " + ("\n" if final else ""))
        else:
            self.stream.write(f"progress: t = {sim.t:.4f} of {self.end:g} s ({100 * frac:.0f}%), step {sim.step_no}, "
                              f"dt = {sim.dt:.3g} s, KSP {its} it, ETA {clock(eta)}\n")
        self.stream.flush()
