"""`mps-flume run`: output folder, PETSc start-up, the time loop with output, summary.json."""
import json
import math
import os
import sys
import time

import numpy as np


def _prepare_out(out, overwrite):
    """None if usable (created, or emptied with --overwrite), else why not."""
    if os.path.exists(out) and not os.path.isdir(out):
        return f"--out {out}: exists and is not a folder"
    if os.path.isdir(out) and os.listdir(out) and not overwrite:
        return f"--out {out}: folder is not empty (use --overwrite to replace its results)"
    try:
        os.makedirs(out, exist_ok=True)
        probe = os.path.join(out, ".write-test")
        with open(probe, "w"):
            pass
        os.remove(probe)
    except OSError as e:
        return f"--out {out}: cannot write there ({e.strerror})"
    if overwrite:
        for name in ("probes.h5", "particles.h5", "particles.xdmf", "summary.json"):
            if os.path.exists(os.path.join(out, name)):
                os.remove(os.path.join(out, name))
    return None


class Progress:
    """One rank-0 line, redrawn at most twice a second; silent when stderr is not a terminal."""

    def __init__(self, end, enabled):
        self.end, self.enabled, self.t0, self.last = end, enabled and sys.stderr.isatty(), time.time(), 0.0

    def update(self, sim, its, final=False):
        now = time.time()
        if not self.enabled or (now - self.last < 0.5 and not final):
            return
        self.last = now
        frac = min(sim.t / self.end, 1.0)
        eta = (now - self.t0) * (1 - frac) / frac if frac > 0 else float("nan")
        bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
        sys.stderr.write(f"\r[{bar}] t={sim.t:.4f}/{self.end:g} s step {sim.step_no} dt={sim.dt:g} "
                         f"ksp {its:3d} ETA {eta:6.0f} s ")
        if final:
            sys.stderr.write("\n")
        sys.stderr.flush()


def time_step_problem(case, path):
    """A fixed dt past the stability limits fails before anything is written (never a silent blow-up)."""
    from .scene import make_scene
    t, l0 = case["time"], case["particles"]["l0"]
    if t["adaptive"]:
        return None
    c = make_scene(case).expected_speed * t["dt"] / l0
    if c > 1:
        return (f"{path}: time.dt: Courant number {c:.3g} > 1 at the scene's expected speed: particles "
                f"would cross l0 in a step; use dt <= {t['dt'] / c * t['courant_max']:.3g} or time.adaptive = true")
    nu = case["physics"]["nu"] if case["physics"]["viscosity"] else 0.0
    if nu > 0 and t["dt"] > 0.125 * l0**2 / nu:
        return (f"{path}: time.dt: above the explicit viscous limit 0.125 l0^2/nu = {0.125 * l0**2 / nu:.3g} s")
    return None


def run(case, opts):
    from .cli import error
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    rank = comm.Get_rank()
    out = opts["out"]
    why = time_step_problem(case, opts["case"])
    if why:
        return error(why)
    import petsc4py
    petsc4py.init([sys.argv[0]] + opts["petsc"], comm=comm)
    from . import ppe
    try:  # before the output folder exists: bad solver options leave nothing behind
        ppe.apply_case_options(case["solver"]["options"], opts["case"])
    except ValueError as e:
        return error(str(e))
    why = _prepare_out(out, opts["overwrite"]) if rank == 0 else None
    why = comm.bcast(why, root=0)
    if why:
        return error(why)
    from .io import ProbeWriter, SnapshotWriter, write_json_atomic
    from .simulation import RunError, Simulation, warm_up

    t_start = time.perf_counter()
    sim = Simulation(case, comm)
    c = sim.courant(sim.scene.expected_speed)
    if rank == 0 and c > case["time"]["courant_max"] and not case["time"]["adaptive"]:
        print(f"warning: {opts['case']}: time.dt: Courant number {c:.3f} at the expected speed "
              f"{sim.scene.expected_speed:.3f} m/s is above time.courant_max {case['time']['courant_max']:g}",
              file=sys.stderr)
    warm_up()
    end = opts["end_time"] if opts["end_time"] is not None else case["time"]["end"]
    meta = {"case": case, "case_file": os.path.abspath(opts["case"]), "ranks": comm.Get_size(),
            "petsc_options": " ".join(opts["petsc"]), "solver": sim.solver.describe(),
            "l0": sim.l0, "dt": sim.dt, "n0": sim.n0, "lambda_laplacian": sim.lam_l,
            "still_water_level": sim.scene.still_water,
            "eta": "surface elevation above the still-water level (m)", "front": "surge front from the back wall (m)"}
    probes_w = snaps = None
    if rank == 0:
        probes_w = ProbeWriter(os.path.join(out, "probes.h5"), sim.probes.pressure_names,
                               sim.probes.gauge_names, sim.probes.front, meta)
        snaps = SnapshotWriter(os.path.join(out, "particles.h5"), os.path.join(out, "particles.xdmf"),
                               {"case": case, "l0": sim.l0})
    interval = case["output"]["interval"]
    next_snap = 0.0

    names = [(n, "Pa") for n in sim.probes.pressure_names] + [(n, "m") for n in sim.probes.gauge_names]
    peaks = np.full(len(names), -np.inf)
    peak_t = np.zeros(len(names))

    def sample():
        s = sim.probes.sample(sim.parts)
        if s is not None:
            probes_w.append(sim.t, *s)
            values = np.concatenate([s[0], s[1]])
            up = values > peaks
            peaks[up], peak_t[up] = values[up], sim.t

    def snapshot():
        fields = sim.gather_particles()
        if fields is not None:
            snaps.write(sim.t, sim.step_no, fields)

    sample()
    snapshot()
    next_snap += interval
    startup = time.perf_counter() - t_start
    comm.Barrier()
    t_loop = time.perf_counter()
    progress = Progress(end, rank == 0)
    failure = None
    try:
        while not sim.done(end):
            sim.step(end)
            with sim.phase("probes"):
                if sim.due_sample():
                    sample()
            if sim.t >= next_snap - 1e-9 * sim.dt or sim.done(end):
                snapshot()
                next_snap += interval * max(1, math.floor((sim.t - next_snap) / interval + 1e-9) + 1)
                if rank == 0:
                    probes_w.flush()
            if rank == 0:
                progress.update(sim, sim.ksp_its[-1])
    except RunError as e:
        failure = str(e)
    wall = time.perf_counter() - t_loop
    phases = sim.phase_seconds()
    counts_at_end = sim.rank_counts()
    if rank == 0:
        progress.update(sim, sim.ksp_its[-1] if sim.ksp_its else 0, final=True)
    its = np.array(sim.ksp_its or [0])
    summary = {
        "case": case["case"]["name"], "status": "failed" if failure else "ok", "error": failure,
        "particles": sim.n_global, "particles_by_kind": sim.kind_counts, "ranks": comm.Get_size(),
        "steps": sim.step_no, "end_time": sim.t, "dt": sim.dt_max, "adaptive_dt": sim.adaptive,
        "dt_min": sim.dt_min, "dt_mean": sim.t / max(sim.step_no, 1), "wall_time_s": wall,
        "step_s": wall / max(sim.step_no, 1), "startup_s": startup,
        "ksp_iterations": {"mean": float(its.mean()), "max": int(its.max())},
        "phase_seconds": phases, "solver": sim.solver.describe(),
        "probes": {n: {"max": float(peaks[k]), "t_max": float(peak_t[k]), "unit": u}
                   for k, (n, u) in enumerate(names)} if rank == 0 else {},
        "owned_per_rank": {"start": sim.counts_at_start, "end": counts_at_end},
        "imbalance": sim.max_imbalance, "imbalance_last": sim.imbalance, "rebalances": sim.rebalances,
        "max_courant": sim.max_courant, "max_speed": sim.max_speed,
        "pc_setups": sim.solver.setups, "n0": sim.n0, "lambda_laplacian": sim.lam_l,
    }
    if rank == 0:
        probes_w.close(steps=sim.step_no, end_time=sim.t, wall_time_s=wall, status=summary["status"])
        snaps.close()
        if case["scene"]["kind"] == "flume":
            from .analysis import analyze
            flume = analyze(os.path.join(out, "probes.h5"), sim.scene, case,
                            sim.probes.pressure_info, sim.probes.gauge_info)
            summary["flume"] = flume
            summary["impact_time"] = flume["impact_time"]
            for name, split in flume["probes"].items():
                summary["probes"].setdefault(name, {}).update(split)
        write_json_atomic(os.path.join(out, "summary.json"), summary)
        if failure:
            print(f"error: {failure} (outputs up to this step are in {out})", file=sys.stderr)
        else:
            solve_share = phases["solve"] / wall if wall > 0 else 0.0
            print(f"{case['case']['name']}: {sim.n_global} particles on {comm.Get_size()} rank(s), "
                  f"{sim.step_no} steps to t = {sim.t:.4f} s in {wall:.1f} s "
                  f"({1e3 * summary['step_s']:.2f} ms/step, PPE solve {100 * solve_share:.0f}%), "
                  f"KSP {sim.solver.describe()} {its.mean():.1f} it/step (max {its.max()}), "
                  f"max Courant {sim.max_courant:.3f}; start-up {startup:.1f} s; results in {out}")
    return 3 if failure else 0
