"""Water thrown over the walls: a fluid particle past the domain's side at or above the walls' top
(a splash, a run-up jet that overturns) has left the water. It is taken out at the next step's
start and counted, and the run goes on, as DualSPHysics excludes particles that leave its domain;
one that leaves any other way (through a wall, below the bed, 20 times the scene's height up)
stops the run (simulation/checks.py). A part of Simulation, simulation/step.py."""
import math

import numpy as np

from ..mps.health import spilled_rows
from ..parallel.comm import allreduce_max, allreduce_sum
from ..particles import Particles


class Spill:
    def _spilled_mask(self, P):
        """Owned fluid particles past a side above its wall's top (the checks' rule, mps/health.py)."""
        x0, x1, _, y1 = self.limits
        out = np.zeros(P.n_owned, np.bool_)
        spilled_rows(P.x, P.y, P.kind, P.n_owned, x0, x1, y1, *self.side_tops, out)
        return out

    def drop_spilled(self):
        """At a step's start: take out this rank's spilled particles (collective; the halo is
        rebuilt before the next search). A start or restart finds them from the positions, so a
        restart drops them where the run it repeats did."""
        if self.spill_pending is None:
            self.spill_pending = bool(allreduce_max(self.comm, np.array([float(self._spilled_mask(self.parts).any())]))[0])
        if not self.spill_pending:
            return
        P = self.parts
        gone = self._spilled_mask(P)
        if gone.any():
            n = P.n_owned
            keep = ~gone
            self.spill_sums[0] += gone.sum()
            self.spill_sums[1] = max(self.spill_sums[1], -self.t)   # -(first time): a max over ranks
            self.parts = Particles({k: v[:n][keep] for k, v in P.a.items()})
        self.halo_stale, self.spill_pending = True, False

    def spill_totals(self):
        """[count, -(first time)] over ranks (collective; a checkpoint stores it, rank 0 takes it back)."""
        return np.array([allreduce_sum(self.comm, self.spill_sums[:1])[0],
                         allreduce_max(self.comm, self.spill_sums[1:])[0]])

    def spilled(self):
        """Fluid particles thrown over the walls and taken out: {"count": N, "volume_m2_per_m": N l0^2,
        "share": N over the fluid particles, "first_t": s or None} (collective)."""
        d = self.spill_totals()
        count = int(round(d[0]))
        return {"count": count, "volume_m2_per_m": count * self.l0**2,
                "share": count / max(self.kind_counts["fluid"], 1),
                "first_t": None if count == 0 or not math.isfinite(d[1]) else float(-d[1])}
