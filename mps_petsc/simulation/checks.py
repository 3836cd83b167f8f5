"""The Simulation's checks after each stage of a step: NaN/Inf, a particle out of the domain or
moving more than l0 in a step, raised as a RunError naming the particle (a part of Simulation,
simulation/step.py)."""
import math

import numpy as np

from ..mps.health import health
from ..parallel.comm import allreduce_max
from .errors import RunError


class Checks:
    def _check(self, P, stage, t, step):
        """NaN/Inf, a particle out of the domain, or one moving more than l0 in a step (Courant number
        above 1: the flow is blowing up or dt is too large), detected in the step they appear
        (collective). Also the largest displacement since the ghosts were built (self.moved)."""
        n = P.n_owned
        x0, x1, y0, y1 = self.limits
        flags, where = np.zeros(6), np.empty(3, np.int64)
        health(P.x, P.y, P.u, P.v, P.p, P.kind, n, P.bx, P.by, x0, x1, y0, y1, *self.side_tops,
               self.dt, self.l0, flags, where)
        glob = allreduce_max(self.comm, flags)
        self.spill_pending = bool(glob[5])   # dropped at the next step's start (simulation/spill.py)
        self.moved = math.sqrt(glob[4])
        self.max_courant = max(self.max_courant, self.courant(glob[3]))
        self.last_speed = glob[3]
        self.max_speed = max(self.max_speed, glob[3])
        if glob[:3].any():
            # a particle that left the domain in one jump is reported as the jump (the cause: dt too large)
            k = int(np.flatnonzero(glob[:3])[0])
            self._report(P, stage, t, step, k, int(where[k]), glob[3])

    def _report(self, P, stage, t, step, k, i, top):
        """Raise the RunError of check k (0 non-finite, 1 too fast, 2 out of the domain), naming the
        particle: the fastest over all ranks for k = 1, else the first rank's (i: this rank's
        particle of check k, -1 for none; collective)."""
        what = ("non-finite value",
                f"particle moved more than l0 in one step (Courant number {self.courant(top):.4g} > 1; "
                + ("lower time.courant_max)" if self.adaptive else "reduce time.dt or set time.adaptive = true)"),
                "particle left the domain")[k]
        local = (f"particle {P.gid[i]} at ({P.x[i]:.4g}, {P.y[i]:.4g}) m, "
                 f"u = ({P.u[i]:.3g}, {P.v[i]:.3g}) m/s, p = {P.p[i]:.4g} Pa") if i >= 0 else None
        every = self.comm.allgather((float(np.hypot(P.u[i], P.v[i])) if i >= 0 else -1.0, local))
        found = [f for _, f in every if f]
        named = max(every, key=lambda e: e[0])[1] if k == 1 else found[0]
        more = f" (and on {len(found) - 1} more ranks)" if len(found) > 1 else ""
        raise RunError(f"step {step}, t = {t:.5f} s, after the {stage}: {what}: {named}{more}")
