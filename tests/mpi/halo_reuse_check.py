"""Run under mpirun: the coarse dam break, whose ghosts are rebuilt only once a particle has moved
REBUILD_DISTANCE. At every neighbour search, each rank's particles (owned and ghosts) must hold every
particle within the search radius of an owned one, at its owner's current position (brute force
over all particles). The run moves particles well under REBUILD_DISTANCE near the slab edges, so
the worst case is then made on purpose: from a fresh build at jittered positions, the particles of
even ranks move REBUILD_DISTANCE (the most the rule allows) in x and those of odd ranks the
opposite way, towards each other across every edge, and the same check must hold (a halo 0.5 l0
too narrow fails it). Exits 0 if every check held and the halo was reused between builds."""
import sys

import petsc4py

petsc4py.init(sys.argv[:1])
import numpy as np
from mpi4py import MPI

from mps_petsc.case.budget import REBUILD_DISTANCE
from mps_petsc.case.load import load_case
from mps_petsc.simulation.step import Simulation
from mps_petsc.simulation.warm_up import warm_up

comm = MPI.COMM_WORLD
case = load_case("cases/dam_break.toml", ["particles.l0=0.0146"])
sim = Simulation(case, comm)
warm_up()
failures, searches = [], [0]


class CheckedSearch(type(sim.search)):
    def __call__(self, x, y, n_rows, active=None):
        check(x, y, self.radius)
        return super().__call__(x, y, n_rows, active)


def check(x, y, radius):
    P = sim.parts
    n = P.n_owned
    owners = np.concatenate(comm.allgather(np.stack([P.gid[:n], P.x[:n], P.y[:n]])), axis=1)
    gid, gx, gy = owners[0].astype(np.int64), owners[1], owners[2]
    at = np.empty((2, gid.max() + 1))
    at[:, gid] = gx, gy
    local = P.gid.astype(np.int64)
    if not (np.array_equal(at[0, local], x) and np.array_equal(at[1, local], y)):
        failures.append(f"step {sim.step_no + 1}: rank {sim.rank}: a ghost is not at its owner's position")
    # every particle within the radius of an owned one must be here
    d2 = (x[:n, None] - gx[None, :]) ** 2 + (y[:n, None] - gy[None, :]) ** 2
    need = set(gid[(d2 <= radius ** 2).any(axis=0)])
    if not need <= set(local):
        failures.append(f"step {sim.step_no + 1}: rank {sim.rank}: {len(need - set(local))} neighbours missing")
    searches[0] += 1


sim.search.__class__ = CheckedSearch
steps = 400
for _ in range(steps):
    sim.step()
builds = sim.halo_builds
# the worst case a build must cover: neighbours converging across every slab edge, from positions
# off the lattice (on it, the edges' half-l0 gaps hide a halo up to 0.5 l0 too narrow)
P = sim.parts
P.x[:P.n_owned] += np.random.default_rng(sim.rank).uniform(-0.5, 0.5, P.n_owned) * sim.l0
sim.rebuild_halo()
P = sim.parts
P.x[:P.n_owned] += (1 if sim.rank % 2 == 0 else -1) * REBUILD_DISTANCE * sim.l0
sim.slabs.refresh(P, ("x", "y"))
check(P.x, P.y, sim.search.radius)
failures = sum(comm.allgather(failures), [])
if not 2 <= builds < steps // 2:
    failures.append(f"{builds} halo builds in {steps} steps: expected several, far fewer than steps")
if sim.rank == 0:
    print("\n".join(failures[:10]) if failures else
          f"ok on {sim.size} ranks: {searches[0]} searches, {builds} halo builds in {steps} steps, "
          f"converging particles covered")
sys.exit(1 if failures else 0)
