"""When the run loop writes a checkpoint (output/checkpoint.py): every output.checkpoint_interval
simulated seconds, every --checkpoint-wall seconds, at the end and on SIGTERM/SIGINT (output/stopper.py)."""
import math
import signal
import time

from ..simulation.errors import RunError
from .checkpoint import write
from .stopper import Stopper


def next_after(t, every, eps):
    """The first multiple of `every` after t (t itself counts as reached within eps)."""
    return every * (math.floor((t + eps) / every) + 1)


class Keeper:
    """When the run loop writes a checkpoint and what goes in beside the Simulation: the loop's own
    state (a callable returning a JSON-able dict), after flushing the outputs (a callable); the
    whole run's times over restarts; the stop on a signal."""

    def __init__(self, out, sim, loop, every, wall_every, flush, state):
        self.out, self.sim, self.every, self.flush, self.state = out, sim, every, flush, state
        self.next_t = loop.get("next_ckpt", every)
        self.totals = loop.get("totals", {"wall_time_s": 0.0, "startup_s": 0.0, "phase_seconds": {},
                                          "restarts": []})
        self.stopper = Stopper(sim.comm, wall_every)
        self.log = []  # (seconds, bytes) of every checkpoint this segment wrote
        self.startup = self.t_loop = 0.0

    def note_restart(self, header, loop, end):
        self.totals["restarts"].append({"t": self.sim.t, "step": self.sim.step_no, "ranks": self.sim.size,
                                        "ranks_before": header["ranks"] if header else None,
                                        "checkpoint": loop["reason"], "end_time": end})

    def start(self, startup):
        self.startup, self.t_loop = startup, time.perf_counter()
        self.stopper.install()

    def finish(self):
        self.stopper.uninstall()

    def after_step(self, final):
        """Collective, once a step: checkpoint if due (or final, or signalled); the signal or 0."""
        sim = self.sim
        signum, wall_due = self.stopper.poll()
        eps = 1e-9 * sim.dt
        t_due = self.every > 0 and sim.t >= self.next_t - eps
        if t_due:
            self.next_t = next_after(sim.t, self.every, eps)
        if signum or wall_due or t_due or final:
            self.save(f"signal {signal.Signals(signum).name}" if signum else
                      "interval" if t_due else "wall clock" if wall_due else "end")
            self.stopper.reset_wall()
        return signum

    def save(self, reason):
        """Outputs on the disk first, then the checkpoint that counts on them."""
        self.flush()
        sim = self.sim
        loop = dict(self.state(), next_ckpt=self.next_t, reason=reason,
                    totals=self.whole_run(time.perf_counter() - self.t_loop, sim.phase_seconds()))
        try:
            self.log.append(write(self.out, sim, loop))
        except OSError as e:
            raise RunError(f"step {sim.step_no}, t = {sim.t:.5f} s: {e}") from None
        # a run restarted here builds its first preconditioner afresh: so does this one (solver.pc_reuse)
        sim.solver.build_afresh()

    def whole_run(self, wall, phases):
        """Times of every segment so far, this one's included."""
        before = self.totals["phase_seconds"]
        return dict(self.totals, wall_time_s=self.totals["wall_time_s"] + wall,
                    startup_s=self.totals["startup_s"] + self.startup,
                    phase_seconds={k: before.get(k, 0.0) + v for k, v in phases.items()})

    def describe(self):
        return {"written": len(self.log), "write_s_max": max((c[0] for c in self.log), default=0.0),
                "bytes": self.log[-1][1] if self.log else 0}
