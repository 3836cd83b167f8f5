"""The MPS time loop (fractional step, Koshizuka & Oka 1996) on N ranks; one rank is N = 1.

Per step: explicit viscosity (from the previous step's list) and gravity; checks; the halo at the
predicted positions (rebuilt with migration and cell order once a particle has moved
REBUILD_DISTANCE since the last build, else the ghosts refreshed); neighbour list; collision;
number density, free-surface rule and PPE on PETSc; ghost pressures; pressure gradient and
correction; checks; the next step's viscous term. Each phase is timed.
"""
import math
import os
import time
from collections import defaultdict
from contextlib import contextmanager

import numba
import numpy as np

from ..mps import kernels
from ..mps.gradient import pressure as gradient
from ..mps.shifting import fickian
from ..mps.source import density as density_source, hs, mixed
from ..mps.surface import asymmetry as surface_asymmetry, count as surface_count, density as surface_density
from ..mps.wall import dummy, support
from ..case.budget import REBUILD_DISTANCE, halo_columns
from ..parallel.comm import allreduce_max, allreduce_sum, node_size, world
from ..parallel.slabs import Slabs, particle_work, slab_edges
from ..mps.neighbors import NeighborSearch, neighbor_list
from ..particles import DUMMY, FLUID, KIND_NAMES, Particles
from ..solver.ppe import INT_TYPE, PressureSolver, SolveFailed, assemble
from ..mps.scratch import Scratch
from ..measure.probes import Probes, _gauge_strips, _pressure_sums
from ..measure.sensors import sensor_sums
from ..measure.wall_force import wall_force_sums
from ..scene.build import make_scene
from ..scene.wavemaker import make_wavemaker
from .errors import RunError

DT_FLOOR = 1e-3   # adaptive dt below this fraction of time.dt means a blow-up, not a flow to follow
PHASES = ("neighbors", "assembly", "solve", "halo", "probes", "other")


def share_cores(comm):
    """numba threads per rank: one unless NUMBA_NUM_THREADS asks for more, and never more than the
    node's cores split among its ranks, nor than the cores the rank is bound to (mpirun binds a rank
    to one core unless --bind-to none: two threads there took 1.4x longer). Ranks are the default way
    to use cores: on a loaded machine numba's threads wait for each other at every kernel (seen here:
    6x slower steps)."""
    per_rank = max(1, (os.cpu_count() or 1) // node_size(comm))
    bound = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else per_rank
    asked = numba.config.NUMBA_NUM_THREADS if "NUMBA_NUM_THREADS" in os.environ else 1
    numba.set_num_threads(max(1, min(per_rank, asked, bound)))
    return numba.get_num_threads()


class Simulation:
    def __init__(self, case, comm=world()):
        self.case, self.comm = case, comm
        self.rank, self.size = comm.Get_rank(), comm.Get_size()
        self.threads = share_cores(comm)
        m, ph = case["mps"], case["physics"]
        self.scene = scene = make_scene(case)
        l0 = self.l0 = scene.l0
        self.re_n, self.re_l = m["re_density"] * l0, m["re_laplacian"] * l0
        self.re_max = max(self.re_n, self.re_l)
        self.n0, self.lam = kernels.lattice_constants(m["re_density"], l0)
        self.n0_l, self.lam_l = kernels.lattice_constants(m["re_laplacian"], l0)
        self.lap_coef = 2 * kernels.DIM / (self.lam_l * self.n0_l)
        tc = case["time"]
        self.dt, self.rho = tc["dt"], ph["rho"]
        self.dt_max, self.adaptive, self.courant_target = tc["dt"], tc["adaptive"], tc["courant_max"]
        # probe rows every probe_every steps of dt_max; adaptive steps land on these times
        self.sample_interval = case["output"]["probe_every"] * tc["dt"]
        self.samples_done = 0
        self.sampled = False
        self.last_speed = 0.0
        self.dt_min = tc["dt"]
        self.nu = ph["nu"] if ph["viscosity"] else 0.0
        self.g = ph["g"]
        self.beta = m["beta"]
        self.re_s = (m["surface_radius"] or m["re_density"]) * l0
        self.n0_s, _ = kernels.lattice_constants(self.re_s / l0, l0)
        self.count_min = m["count_ratio"] * kernels.lattice_count(self.re_s / l0)
        self.asym_min = m["surface_asymmetry"] * surface_asymmetry.flat_asymmetry(self.re_s / l0)
        # shifting keeps to the surface's tangent where the neighbourhood is half a flat surface's asymmetry
        self.shift_surface = 0.5 * surface_asymmetry.flat_asymmetry(m["re_density"])

        counts, ppe_rows = scene.column_counts()
        self.n_global = int(counts.sum())
        # the scene's own histogram of work per lattice column: no particle exists yet
        edges = slab_edges(scene.column_x(), counts + ppe_rows, self.size)
        # the halo is 2 REBUILD_DISTANCE wider than the search radius, so that ghosts and cell order
        # are rebuilt only once a particle has moved that far (a few more ghosts, never searched)
        self.slabs = Slabs(comm, edges, halo_columns(case) * l0)
        self.halo_builds = 0
        self.set_particles(Particles(scene.build(self.slabs.lo, self.slabs.hi)))
        self.probes = Probes(case, scene, comm)
        self.wavemaker = make_wavemaker(case)
        self.solver = PressureSolver(comm, case["solver"]["pc_reuse"], case["solver"]["pc_rebuild_growth"])
        self.viscous_current = False  # ax, ay hold the viscous acceleration of the current positions
        self.kind_counts = {KIND_NAMES[k]: int(self.slabs.sum(int(np.sum(self.parts.kind == k))))
                            for k in KIND_NAMES}
        x0, x1, y0, _ = scene.box
        pad = (scene.layers + 1) * l0
        self.limits = (x0 - pad, x1 + pad, y0 - pad, y0 + 20 * (scene.box[3] - y0) + pad)
        self.search = NeighborSearch(self.re_max, (self.limits[0], self.limits[2]))
        self.scratch = Scratch()  # the PPE's arrays, reused once each step's matrix is destroyed
        self.total_work = self.slabs.sum(float(particle_work(self.parts.kind).sum()))
        self.imbalance = self.max_imbalance = self._imbalance()
        self.rebalances = 0
        self.counts_at_start = self.rank_counts()
        self.t, self.step_no = 0.0, 0
        self.timers = defaultdict(float)
        self.ksp_its = []
        self.max_courant = self.max_speed = 0.0
        # this rank's collision velocity changes summed over particles and steps: [du, dv] at walls,
        # [du, dv] between fluid particles, and the fluid ones' magnitudes (collision_impulse)
        self.collision_dv = np.zeros(5)

    @contextmanager
    def phase(self, name):
        t0 = time.perf_counter()
        yield
        self.timers[name] += time.perf_counter() - t0

    def courant(self, speed):
        return speed * self.dt / self.l0

    def viscous_limit(self):
        """Largest stable explicit viscous step, 0.125 l0^2 / nu (inf without viscosity)."""
        return 0.125 * self.l0**2 / self.nu if self.nu > 0 else np.inf

    def done(self, end):
        if self.adaptive:
            return self.t >= end - 1e-9 * self.dt_max
        return self.step_no >= math.ceil(end / self.dt_max - 1e-9)

    def due_sample(self):
        """Whether this step ends on a probe sample time."""
        return self.sampled if self.adaptive else self.step_no % self.case["output"]["probe_every"] == 0

    def _choose_dt(self, end):
        """Adaptive dt: keep the Courant number at the fastest speed (last step's, plus what gravity
        adds in one step) under courant_max and dt under the viscous limit, and split what is left
        to the next sample time (or the end) into equal steps, so records stay uniform."""
        mark = min((self.samples_done + 1) * self.sample_interval, end)
        left = mark - self.t
        # the fastest particle may gain g dt in the step itself: (v + g dt) dt = C l0 (g dt_max in place
        # of g dt made a large time.dt alone shrink the first steps below the floor, still water too)
        v, cl = self.last_speed, self.courant_target * self.l0
        courant_dt = 2 * cl / (v + math.sqrt(v * v + 4 * self.g * cl)) if v > 0 or self.g > 0 else np.inf
        limit = min(self.dt_max, self.viscous_limit(), courant_dt)
        if limit < DT_FLOOR * self.dt_max:
            why = ("the explicit viscous limit 0.125 l0^2/nu: lower physics.nu" if self.viscous_limit() <= courant_dt
                   else f"fastest particle {v:.3g} m/s: the flow is blowing up, or time.dt is over "
                        f"{1 / DT_FLOOR:g} times the step it needs")
            raise RunError(f"step {self.step_no + 1}, t = {self.t:.5f} s: the adaptive time step would fall to "
                           f"{limit:.3g} s, below {DT_FLOOR:g} of time.dt = {self.dt_max:g} s ({why})")
        parts = max(1, math.ceil(left / limit - 1e-9))
        self.dt = left / parts
        return mark if parts == 1 else None

    # --- one step -------------------------------------------------------------------------
    def step(self, end=np.inf):
        """One fractional step. The viscous acceleration was computed at the end of the previous
        step (particle fields ax, ay, from that step's neighbour list, so one search per step)."""
        landing = self._choose_dt(end) if self.adaptive else None
        sl, dt = self.slabs, self.dt
        if self.nu > 0 and not self.viscous_current:  # first step: a search at the start positions
            with self.phase("halo"):
                self.rebuild_halo()
            with self.phase("neighbors"):
                ptr, idx = self.search(self.parts.x, self.parts.y, self.parts.n_owned,
                                       self.parts.kind[:self.parts.n_owned] == FLUID)
            with self.phase("other"):
                self._viscous(self.parts, ptr, idx)
        P = self.parts
        with self.phase("other"):
            kernels.explicit_step(P.x, P.y, P.u, P.v, P.kind, P.n_owned, P.ax, P.ay, 0.0, -self.g, dt)
            if self.wavemaker:
                self.wavemaker.move(P, self.t, dt)
            self._check(P, "explicit step", self.t + dt, self.step_no + 1)
        par = self.case["parallel"]
        if self.size > 1 and self.step_no % par["rebalance_check_every"] == 0:
            with self.phase("halo"):
                self.imbalance = self._imbalance()
                self.max_imbalance = max(self.max_imbalance, self.imbalance)
                if self.imbalance > par["rebalance_threshold"]:
                    self.rebalance()
        with self.phase("halo"):  # ghosts at the predicted positions
            if self.halo_stale or self.moved > REBUILD_DISTANCE * self.l0:
                self.rebuild_halo()
            else:
                sl.refresh(self.parts, ("x", "y", "u", "v"))
            P = self.parts
        n = P.n_owned
        with self.phase("neighbors"):
            ptr, idx = self.search(P.x, P.y, n, self.active)
        col_cfg = self.case["collision"]
        if col_cfg["enabled"]:
            with self.phase("other"):
                split = self.scratch.get("collision_parts", 4 * n, np.float64).reshape(4, n)
                kernels.collision(P.x, P.y, P.u, P.v, P.kind, n, ptr, idx, col_cfg["distance"] * self.l0,
                                  col_cfg["wall_distance"] * self.l0, col_cfg["restitution"], dt, split)
                self.collision_dv[:4] += split.sum(axis=1)
                self.collision_dv[4] += np.hypot(split[2], split[3]).sum()
            with self.phase("halo"):
                sl.refresh(P, ("x", "y", "u", "v"))

        with self.phase("assembly"):
            solved = self.pressure_rows(P, ptr, idx)
        with self.phase("halo"):
            sl.refresh(P, ("solved",), extra={"solved": solved})
        with self.phase("assembly"):
            if self.m_global:
                A, rhs, guess = self.pressure_system(P, ptr, idx, solved)
        its = 0
        with self.phase("solve"):
            p_new = np.zeros(0)
            if self.m_global:
                try:
                    p_new, its = self.solver.solve(A, rhs, guess)
                except SolveFailed as e:
                    raise RunError(f"step {self.step_no + 1}, t = {self.t + dt:.5f} s: {e}") from None
                finally:
                    A.destroy()
        self.ksp_its.append(its)
        with self.phase("other"):
            p = P.p
            p[:n] = 0.0
            p[self.rows] = p_new
            if self.case["mps"]["clamp_negative"]:
                np.maximum(p[:n], 0.0, out=p[:n])
        with self.phase("halo"):
            sl.refresh(P, ("p",))
        if self.case["mps"]["dummy_pressure"]:
            with self.phase("other"):
                dummy.dummy_pressure(P.x, P.y, P.p, P.kind, n, ptr, idx, self.rho, self.g)
            with self.phase("halo"):
                sl.refresh(P, ("p",))
        with self.phase("other"):
            gx, gy = np.empty(n), np.empty(n)
            grad, dum = self.case["mps"]["gradient"], self.case["mps"]["dummy_pressure"]
            gradient.pressure_gradient(P.x, P.y, P.p, P.kind, n, ptr, idx, self.re_n, self.n0, gradient.FORMS[grad],
                                      dum, gx, gy, self.w_pair, self.case["mps"]["pmin_scale"])
            kernels.correct(P.x, P.y, P.u, P.v, P.kind, gx, gy, n, dt, self.rho)
        if self.case["mps"]["shifting"] > 0:
            self._shift(P, ptr, idx, solved, dt)
        with self.phase("other"):
            self.t = landing if landing is not None else self.t + dt
            self.sampled = landing is not None and landing == (self.samples_done + 1) * self.sample_interval
            self.samples_done += int(self.sampled)
            self.dt_min = min(self.dt_min, dt)
            self.step_no += 1
            self._check(P, "correction", self.t, self.step_no)
        if self.nu > 0:
            # the next step's viscous term, at the corrected positions, from this step's list: it
            # misses only pairs that came within re during the correction (w ~ 0 there)
            with self.phase("halo"):
                sl.refresh(P, ("x", "y", "u", "v"))
            with self.phase("other"):
                self._viscous(P, ptr, idx)

    def _shift(self, P, ptr, idx, solved, dt):
        """Fickian shifting at the corrected positions (this step's neighbour list: pairs within
        re_n of the predicted positions)."""
        with self.phase("halo"):
            self.slabs.refresh(P, ("x", "y", "u", "v"))
        with self.phase("other"):
            n = P.n_owned
            out = self.scratch.get("shift", 4 * n, np.float64).reshape(4, n)
            fickian.shifts(P.x, P.y, P.u, P.v, P.kind, solved, n, ptr, idx, self.re_n, self.n0,
                           self.case["mps"]["shifting"], self.l0, dt, self.shift_surface, out)
            fickian.apply(P.x, P.y, P.u, P.v, n, out)

    def set_particles(self, parts, halo_as_built=False):
        """Owned particles from outside the time loop. At the start, or a restart on another rank
        count, the ghosts are built at the next step. A restart on the same ranks (halo_as_built)
        takes the ghosts chosen at the last build (bx, by) back, so the run goes on as it would have."""
        self.parts = parts
        self.moved, self.halo_stale = 0.0, True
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
        self.solver.new_layout()
        # dummies need neighbours only to take their wall's pressure
        self.active = None if self.case["mps"]["dummy_pressure"] else P.kind[:P.n_owned] != DUMMY
        self.moved, self.halo_stale = 0.0, False

    def _viscous(self, P, ptr, idx):
        kernels.viscous_acceleration(P.x, P.y, P.u, P.v, P.kind, P.n_owned, ptr, idx, self.re_l,
                                     self.lap_coef, self.nu, P.ax, P.ay)
        self.viscous_current = True

    def number_rows(self):
        """PPE numbering, fixed between halo builds: every fluid and wall particle is a row, numbered
        globally (exclusive scan of the owned counts); the ghosts' numbers come from their owners."""
        P, n = self.parts, self.parts.n_owned
        self.rows = np.flatnonzero(P.kind[:n] != DUMMY)
        lo = self.slabs.exscan(self.rows.size)
        self.row_range = (lo, lo + self.rows.size)  # this rank's PPE rows (and its diagonal block's columns)
        self.m_global = self.slabs.sum(self.rows.size)
        self.col = np.full(P.size, -1, INT_TYPE)
        self.col[self.rows] = lo + np.arange(self.rows.size)
        self.slabs.refresh(P, ("col",), extra={"col": self.col})

    def pressure_rows(self, P, ptr, idx):
        """Number density at the predicted positions, and which rows are solved (owned rows of the
        returned mask). A fluid particle on the free surface (n < beta n0) gets the Dirichlet row
        p = 0. A wall particle is solved when wet (a fluid particle within re) and Dirichlet when
        dry: the free-surface rule is not applied to walls, whose missing neighbours are the dry
        side, not a surface. A p = 0 wall next to squeezed water would pull it into the bed, as seen
        at the flume's shoreline."""
        n = P.n_owned
        wet = self.scratch.get("wet", n, np.int8)
        # pair weights at re_n, reused by the PPE (same radius) and the gradient at these positions
        self.w_pair = self.scratch.get("w_pair", idx.size, np.float64)
        kernels.number_density(P.x, P.y, P.kind, n, ptr, idx, self.re_n, P.n, wet, self.w_pair)
        solved = np.zeros(P.size, np.int8)
        m = self.case["mps"]
        if m["surface_asymmetry"] > 0:
            ns = self.scratch.get("n_surface", n, np.float64)
            asym = self.scratch.get("asym_surface", n, np.float64)
            surface_asymmetry.density_asymmetry(P.x, P.y, n, ptr, idx, self.re_s, self.n0_s, ns, asym,
                                                self.w_pair if self.re_s == self.re_n else np.zeros(0))
            surface_asymmetry.unknowns(P.kind, ns, asym, wet, self.n0_s, self.beta, self.asym_min, n, solved)
        elif self.re_s == self.re_n and m["count_ratio"] == 0:
            surface_density.unknowns(P.kind, P.n, wet, self.beta * self.n0, n, solved)
        else:
            ns = self.scratch.get("n_surface", n, np.float64)
            cnt = self.scratch.get("count_surface", n, np.int64)
            surface_count.surface_density(P.x, P.y, P.kind, n, ptr, idx, self.re_s, ns, cnt)
            surface_count.unknowns_two_criteria(P.kind, ns, cnt, wet, self.beta * self.n0_s,
                                             self.count_min if m["count_ratio"] > 0 else np.inf, n, solved)
        return solved

    def pressure_system(self, P, ptr, idx, solved):
        """PETSc matrix of -lap p (owned rows), its rhs rho/dt^2 (n* - n0)/n0 and the guess. The ghosts'
        solved must be current."""
        blocks = assemble(P.x, P.y, P.kind, self.rows, ptr, idx, self.re_l, self.lap_coef, self.col, solved,
                          self.lap_coef * self.n0_l, *self.row_range, self.scratch,
                          self.w_pair if self.re_l == self.re_n else None)
        rhs, guess = np.empty(self.rows.size), np.empty(self.rows.size)
        src = self.case["mps"]["source"]
        if src == "density":
            density_source.ppe_source(self.rows, P.kind, solved, P.n, self.n0,
                               self.case["mps"]["relaxation"] * self.rho / self.dt**2, P.p, rhs, guess)
        elif src == "mixed":
            div = self.scratch.get("div", self.rows.size, np.float64)
            mixed.divergence(P.x, P.y, P.u, P.v, P.n_owned, ptr, idx, self.re_n, self.n0, self.rows, div)
            mixed.mixed_source(self.rows, P.kind, solved, P.n, self.n0, div, self.rho, self.dt,
                                    self.case["mps"]["source_gamma"], P.p, rhs, guess)
        else:
            hs.hs_source(P.x, P.y, P.u, P.v, P.kind, self.rows, solved, ptr, idx, self.re_n, P.n, self.n0,
                                 self.rho, self.dt, src == "hs_ecs", P.p, rhs, guess)
        if self.case["mps"]["wall_source"] == "support":
            support.scale_wall_source(P.x, P.y, P.kind, self.rows, solved, ptr, idx, self.re_l, rhs,
                                      self.w_pair if self.re_l == self.re_n else np.zeros(0))
        return self.solver.matrix(blocks, self.m_global), rhs, guess

    def collision_sums(self):
        """collision_dv summed over ranks (collective; a checkpoint stores it, rank 0 takes it back)."""
        return allreduce_sum(self.comm, self.collision_dv)

    def collision_impulse(self):
        """Momentum the collision model took from the water over the run, N s per metre of width (each
        particle rho l0^2 per metre): {"wall": [Jx, Jy], "fluid": [Jx, Jy], "fluid_abs": J} (collective).
        At walls J is the impulse the wall received (water running into the far wall: Jx > 0); between
        fluid particles the pairs cancel (J ~ 0 to rounding) and fluid_abs sums each particle's |m dv|."""
        m = self.rho * self.l0**2
        d = self.collision_sums()
        taken = -m * d[:4] + 0.0  # + 0.0: no -0.0 where nothing collided
        return {"wall": taken[:2].tolist(), "fluid": taken[2:].tolist(), "fluid_abs": float(m * d[4])}

    def _check(self, P, stage, t, step):
        """NaN/Inf, a particle out of the domain, or one moving more than l0 in a step (Courant number
        above 1: the flow is blowing up or dt is too large), detected in the step they appear
        (collective). Also the largest displacement since the ghosts were built (self.moved)."""
        n = P.n_owned
        x0, x1, y0, y1 = self.limits
        flags, where = np.zeros(5), np.empty(3, np.int64)
        kernels.health(P.x, P.y, P.u, P.v, P.p, P.kind, n, P.bx, P.by, x0, x1, y0, y1,
                       self.dt, self.l0, flags, where)
        glob = allreduce_max(self.comm, flags)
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

    # --- gathering for output -------------------------------------------------------------
    def gather_owned(self, names):
        """({field: owned values of rank 0, then rank 1, ...}, owned counts) on rank 0, (None, None)
        elsewhere (collective)."""
        n = self.parts.n_owned
        counts = self.comm.gather(n, root=0)
        out = {}
        for k in names:
            a = np.ascontiguousarray(self.parts.a[k][:n])
            buf = np.empty(sum(counts), a.dtype) if self.rank == 0 else None
            self.comm.Gatherv(a, (buf, counts) if self.rank == 0 else None, root=0)
            out[k] = buf
        return (out, np.array(counts, np.int64)) if self.rank == 0 else (None, None)

    def gather_particles(self, names=("x", "y", "u", "v", "p", "n", "kind", "body", "gid")):
        """Owned fields of all ranks on rank 0, sorted by global id (so output ignores the rank count)."""
        out, _ = self.gather_owned(names)
        if out is None:
            return None
        order = np.argsort(out["gid"], kind="stable")
        return {k: v[order] for k, v in out.items()}

    def phase_seconds(self):
        """Per-phase time, maximum over ranks."""
        local = np.array([self.timers[k] for k in PHASES])
        glob = allreduce_max(self.comm, local)
        return dict(zip(PHASES, glob.tolist()))


def warm_up():
    """Compile (or load from cache) every kernel on a tiny lattice, so step timings exclude it."""
    k = np.arange(16)
    x, y = [a.ravel().astype(float) for a in np.meshgrid(k * 0.1, k * 0.1)]
    n = x.size
    kind = np.zeros(n, np.int8)
    kind[:16] = 1
    kind[:8] = 2
    u, v, p, nd, ax, ay = np.zeros(n), np.zeros(n), np.linspace(0, 1, n), np.zeros(n), np.zeros(n), np.zeros(n)
    ptr, idx = neighbor_list(x, y, n, 0.25)
    kernels.viscous_acceleration(x, y, u, v, kind, n, ptr, idx, 0.25, 1.0, 1e-6, ax, ay)
    kernels.explicit_step(x, y, u, v, kind, n, ax, ay, 0.0, -9.81, 1e-3)
    kernels.collision(x, y, u, v, kind, n, ptr, idx, 0.05, 0.08, 0.2, 1e-3, np.zeros((4, n)))
    wet = np.zeros(n, np.int8)
    w_pair = np.empty(idx.size)
    kernels.number_density(x, y, kind, n, ptr, idx, 0.21, nd, wet, w_pair)
    col = np.arange(n, dtype=INT_TYPE)
    solved = np.zeros(n, np.int8)
    surface_density.unknowns(kind, nd, wet, 1.0, n, solved)
    rows = np.arange(n)
    assemble(x, y, kind, rows, ptr, idx, 0.25, 1.0, col, solved, 1.0, 0, n // 2)
    assemble(x, y, kind, rows, ptr, idx, 0.21, 1.0, col, solved, 1.0, 0, n // 2, None, w_pair)
    density_source.ppe_source(rows, kind, solved, nd, 1.0, 1.0, p, np.empty(n), np.empty(n))
    kernels.health(x, y, u, v, p, kind, n, x, y, 0.0, 1.0, 0.0, 1.0, 1e-3, 0.1, np.zeros(5), np.zeros(3, np.int64))
    dummy.dummy_pressure(x, y, p, kind, n, ptr, idx, 1000.0, 9.81)
    gx, gy = np.empty(n), np.empty(n)
    gradient.pressure_gradient(x, y, p, kind, n, ptr, idx, 0.21, 1.0, 1, True, gx, gy, w_pair, 1.0)
    shift = np.empty((4, n))
    fickian.shifts(x, y, u, v, kind, solved, n, ptr, idx, 0.21, 1.0, 2.0, 0.1, 1e-3, 0.1, shift)
    fickian.apply(x.copy(), y.copy(), u.copy(), v.copy(), n, shift)
    rows_div = np.empty(n)
    mixed.divergence(x, y, u, v, n, ptr, idx, 0.21, 1.0, rows, rows_div)
    mixed.mixed_source(rows, kind, solved, nd, 1.0, rows_div, 1000.0, 1e-3, 0.01, p, np.empty(n), np.empty(n))
    hs.hs_source(x, y, u, v, kind, rows, solved, ptr, idx, 0.21, nd, 1.0, 1000.0, 1e-3, True, p, np.empty(n), np.empty(n))
    cnt = np.zeros(n, np.int64)
    surface_count.surface_density(x, y, kind, n, ptr, idx, 0.21, nd, cnt)
    surface_count.unknowns_two_criteria(kind, nd, cnt, wet, 1.0, 10.0, n, solved)
    asym = np.zeros(n)
    surface_asymmetry.density_asymmetry(x, y, n, ptr, idx, 0.21, 1.0, nd, asym, w_pair)
    surface_asymmetry.density_asymmetry(x, y, n, ptr, idx, 0.21, 1.0, nd, asym, np.zeros(0))
    surface_asymmetry.unknowns(kind, nd, asym, wet, 1.0, 0.97, 0.5, n, solved)
    support.scale_wall_source(x, y, kind, rows, solved, ptr, idx, 0.25, np.ones(n), np.zeros(0))
    support.scale_wall_source(x, y, kind, rows, solved, ptr, idx, 0.21, np.ones(n), w_pair)
    kernels.correct(x, y, u, v, kind, gx, gy, n, 1e-3, 1000.0)
    sensor_sums(x, y, p, kind, n, np.array([0.5]), np.array([0.0]), np.array([0.1]), np.array([True]), 0.1,
                np.zeros((2, 1)))
    _pressure_sums(x, y, p, kind, n, np.array([0.5]), np.array([0.0]), 0.21, np.zeros((2, 1)))
    _gauge_strips(x, y, kind, n, np.array([0.5]), 0.1)
    wall_force_sums(x, y, p, kind, n, 0.5, 0.1, 0.0, np.zeros(2))
