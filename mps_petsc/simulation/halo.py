"""The Simulation's halo and balance: the owned particles handed to their slab's owner in cell
order, the ghosts (rebuilt or refreshed), the work per rank and the slab edges moved to even it (a
part of Simulation, simulation/step.py)."""
import numpy as np

from ..parallel.comm import allreduce_max
from ..parallel.slabs import particle_work
from ..particles import DUMMY, KIND_NAMES


class Halo:
    def set_particles(self, parts, halo_as_built=False):
        """Owned particles from outside the time loop. At the start, or a restart on another rank
        count, the ghosts are built at the next step. A restart on the same ranks (halo_as_built)
        takes the ghosts chosen at the last build (bx, by) back, so the run goes on as it would have."""
        self.parts = parts
        self.moved, self.halo_stale = 0.0, True
        self.spill_pending = None   # found from the positions at the next step (simulation/spill.py)
        if halo_as_built:
            self.parts = self.slabs.build_halo(parts, chosen_at="bx")
            self._halo_built()

    def rebuild_halo(self):
        """Hand particles to their slab's owner, store the owned ones in cell order, and take new
        ghosts; until a particle has moved REBUILD_DISTANCE l0 from where it was here (bx, by), steps
        only refresh the ghosts' positions and velocities (the halo is wide enough for that)."""
        sl = self.slabs
        P = sl.migrate(self.parts)
        P = P.owned_in_order(self.search.cell_order(P.x, P.y))
        P.bx[:], P.by[:] = P.x, P.y
        self.parts = sl.build_halo(P)
        self.halo_builds += 1
        self._halo_built()

    def _halo_built(self):
        """What stays fixed until the next halo build: PPE numbering, which rows need neighbours."""
        P = self.parts
        self.number_rows()
        self.solver.build_afresh()
        # dummies need neighbours only to take their wall's pressure
        self.active = None if self.case["mps"]["dummy_pressure"] else P.kind[:P.n_owned] != DUMMY
        self.moved, self.halo_stale = 0.0, False

    def _imbalance(self):
        """Work of the busiest rank over the mean work (1 is perfect balance)."""
        work = float(particle_work(self.parts.kind[:self.parts.n_owned]).sum())
        return allreduce_max(self.comm, work) / (self.total_work / self.size)

    def rank_counts(self):
        """Owned particles of every rank by kind: {kind name: [count of rank 0, 1, ...]}."""
        kind = self.parts.kind[:self.parts.n_owned]
        mine = [int(np.sum(kind == k)) for k in KIND_NAMES]
        every = self.comm.allgather(mine)
        return {name: [c[i] for c in every] for i, name in enumerate(KIND_NAMES.values())}

    def rebalance(self):
        """Move the slab edges to equalize the work; the halo build hands the particles to their new owners."""
        self.slabs.set_edges(self.slabs.balanced_edges(self.parts, self.l0))
        self.rebuild_halo()
        self.rebalances += 1
        self.imbalance = self._imbalance()
