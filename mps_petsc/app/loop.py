"""The time loop of `mps-flume run`, after PETSc's start-up (app/run.py): the PETSc flags' check, the output
folder (or the checkpoint to continue), the steps with probes, snapshots and checkpoints, summary.json."""
import math
import os
import resource
import signal
import sys
import time

import numpy as np
from mpi4py import MPI

from ..case import budget
from ..measure.resample import Resampler
from ..output import checkpoint
from ..output.atomic import write_json_atomic
from ..output.keeper import Keeper
from ..output.probes import ProbeWriter
from ..output.snapshots import SnapshotWriter
from ..post.analysis import analyze
from ..post.force import analyze_force
from ..post.overtopping import analyze_overtopping
from ..simulation.errors import RunError
from ..simulation.step import Simulation
from ..simulation.warm_up import warm_up
from ..solver import options, ppe
from .errors import error
from .progress import Progress


def _prepare_out(out, overwrite):
    """None if usable (created, or emptied with --overwrite), else why not."""
    if os.path.exists(out) and not os.path.isdir(out):
        return f"--out {out}: exists and is not a folder"
    if os.path.isdir(out) and os.listdir(out) and not overwrite:
        return f"--out {out}: folder is not empty (use --overwrite to replace its results)"
    created, d = [], os.path.abspath(out)
    while not os.path.exists(d):              # the folders this call makes, undone if it fails
        created.append(d)
        d = os.path.dirname(d)
    try:
        os.makedirs(out, exist_ok=True)
        probe = os.path.join(out, ".write-test")
        with open(probe, "w"):
            pass
        os.remove(probe)
    except OSError as e:
        for d in created:
            try:
                os.rmdir(d)
            except OSError:
                pass
        return f"--out {out}: cannot write there ({e.strerror})"
    if overwrite:
        for name in ("probes.h5", "particles.h5", "particles.xdmf", "summary.json", "checkpoint.h5",
                     "checkpoint.h5.tmp", "estimate.json", "estimate.h5"):  # (the report's estimate: of the old run)
            if os.path.exists(os.path.join(out, name)):
                os.remove(os.path.join(out, name))
    return None


def run(case, opts, comm):
    """The rest of the refusals (exit 2: PETSc flags, then the folder), then the run (0, 3 if it failed,
    128 + signal if stopped)."""
    rank = comm.Get_rank()
    out = opts["out"]
    try:
        ppe.apply_case_options(case["solver"]["options"], opts["case"])
    except ValueError as e:
        return error(str(e))
    if why := options.check(comm, case["solver"]["options"]):
        return error(f"{opts['case']}: {why}")
    end = opts["end_time"] if opts["end_time"] is not None else case["time"]["end"]
    restart = opts.get("restart", False)
    why = header = None
    if rank == 0:
        why, header = checkpoint.check_restart(out, case, end) if restart else (_prepare_out(out, opts["overwrite"]), None)
    why = comm.bcast(why, root=0)
    if why:
        return error(why)
    if rank == 0 and header and header.get("keys_new_since"):
        print(f"warning: {out}: the checkpoint predates {', '.join(header['keys_new_since'])}: the run goes on "
              f"with their defaults from t = {header['t']:.6g} s", file=sys.stderr, flush=True)
    if rank == 0:
        print(f"{case['case']['name']}: {'at least ' if case['time']['adaptive'] else ''}"
              f"{budget.steps(case, end):.0f} steps; memory "
              f"{budget.describe(case, comm.Get_size())}", flush=True)
    t_start = time.perf_counter()
    sim = Simulation(case, comm)
    c = sim.courant(sim.scene.expected_speed)
    if rank == 0 and c > case["time"]["courant_max"] and not case["time"]["adaptive"]:
        print(f"warning: {opts['case']}: time.dt: Courant number {c:.3f} at the expected speed "
              f"{sim.scene.expected_speed:.3f} m/s is above time.courant_max {case['time']['courant_max']:g}",
              file=sys.stderr)
    warm_up()
    loop = checkpoint.restore(out, sim, header) if restart else {}  # the loop's state at the checkpoint
    meta = {"case": case, "case_file": os.path.abspath(opts["case"]), "ranks": comm.Get_size(),
            "petsc_options": " ".join(opts["petsc"]), "solver": sim.solver.describe(),
            "l0": sim.l0, "dt": sim.dt, "n0": sim.n0, "lambda_laplacian": sim.lam_l,
            "still_water_level": sim.scene.still_water,
            "eta": "surface elevation above the still-water level (m)", "front": "surge front from the back wall (m)"}
    probes_w = snaps = None
    resume_at = sim.t if restart else None  # outputs after the checkpoint are dropped
    if rank == 0:
        probes_w = ProbeWriter(os.path.join(out, "probes.h5"), sim.probes.pressure_names,
                               sim.probes.gauge_names, sim.probes.front, meta, resume_at=resume_at,
                               force=sim.probes.wall_force is not None,
                               overtopping=sim.probes.basin_start is not None)
        snaps = SnapshotWriter(os.path.join(out, "particles.h5"), os.path.join(out, "particles.xdmf"),
                               {"case": case, "l0": sim.l0}, resume_at=resume_at)
    interval = case["output"]["interval"]
    next_snap = loop.get("next_snap", 0.0)

    names = [(n, "Pa") for n in sim.probes.pressure_names] + [(n, "m") for n in sim.probes.gauge_names]
    peaks = np.array(loop.get("peaks", [-np.inf] * len(names)), float)
    peak_t = np.array(loop.get("peak_t", [0.0] * len(names)), float)

    def flush_outputs():
        if rank == 0:
            probes_w.flush(sync=True)
            snaps.sync()

    # steps that do not land on the sample times: the record interpolated between them (rank 0)
    resampler = Resampler(sim.sample_interval, probes_w.n_samples, loop.get("last_reading")) \
        if rank == 0 and not sim.lands else None
    keeper = Keeper(out, sim, loop, case["output"]["checkpoint_interval"], opts.get("checkpoint_wall"),
                    flush_outputs, lambda: {"next_snap": next_snap, "peaks": peaks.tolist(),
                                            "peak_t": peak_t.tolist(),
                                            "probe_samples": probes_w.n_samples if rank == 0 else None,
                                            "last_reading": resampler.state() if resampler else None})
    if restart:
        keeper.note_restart(header, loop, end)

    def sample():
        reading = sim.probes.sample(sim.parts)
        if reading is None:
            return
        for t, s in resampler.add(sim.t, reading) if resampler else [(sim.t, reading)]:
            probes_w.append(t, *s)
            values = np.concatenate([s[0], s[1]])
            up = values > peaks
            peaks[up], peak_t[up] = values[up], t

    def snapshot():
        fields = sim.gather_particles()
        if fields is not None:
            snaps.write(sim.t, sim.step_no, fields)

    if not restart:
        sample()
        snapshot()
        next_snap += interval
    elif not sim.lands and loop.get("last_reading") is None:
        sample()   # a checkpoint of steps that landed: the reading its next samples start from
    startup = time.perf_counter() - t_start
    comm.Barrier()
    t_loop = time.perf_counter()
    progress = Progress(end, rank == 0, sim.t, opts.get("progress_every", 30.0))
    failure, stopped, first_step, t_first = None, 0, sim.step_no, sim.t
    keeper.start(startup)
    try:
        while not sim.done(end):
            sim.step(end)
            with sim.phase("probes"):
                if sim.due_sample():
                    sample()
            due = sim.t >= next_snap - 1e-9 * sim.dt
            if due or sim.done(end):
                snapshot()
                if due:  # the run's closing snapshot is extra: a continued run keeps the schedule
                    next_snap += interval * max(1, math.floor((sim.t - next_snap) / interval + 1e-9) + 1)
                if rank == 0:
                    probes_w.flush()
            stopped = keeper.after_step(final=sim.done(end))
            if rank == 0:
                progress.update(sim, sim.ksp_its[-1])
            if stopped:
                break
    except RunError as e:
        failure = str(e)
    finally:
        keeper.finish()
    wall = time.perf_counter() - t_loop
    phases = sim.phase_seconds()
    counts_at_end = sim.rank_counts()
    if rank == 0:
        progress.update(sim, sim.ksp_its[-1] if sim.ksp_its else 0, final=True)
    its = np.array(sim.ksp_its or [0])
    impulse = sim.collision_impulse()  # collective
    wall_returns = sim.wall_returns()  # collective
    close_pairs = sim.close_pairs()  # collective
    spilled = sim.spilled()  # collective
    whole = keeper.whole_run(wall, phases)  # after restarts the summary covers the whole run
    summary = {
        "case": case["case"]["name"], "status": "failed" if failure else "interrupted" if stopped else "ok",
        "error": failure, "stopped_by": signal.Signals(stopped).name if stopped else None,
        "particles": sim.n_global, "particles_by_kind": sim.kind_counts, "ranks": comm.Get_size(),
        "threads_per_rank": sim.threads,
        "steps": sim.step_no, "end_time": sim.t, "dt": sim.dt_max, "adaptive_dt": sim.adaptive,
        "dt_min": sim.dt_min, "dt_mean": sim.t / max(sim.step_no, 1), "wall_time_s": whole["wall_time_s"],
        "step_s": whole["wall_time_s"] / max(sim.step_no, 1), "startup_s": whole["startup_s"],
        "ksp_iterations": {"mean": float(its.mean()), "max": int(its.max())},
        "phase_seconds": whole["phase_seconds"], "solver": sim.solver.describe(),
        "restarts": whole["restarts"], "checkpoints": keeper.describe(),  # this segment's
        "probes": {n: {"max": float(peaks[k]), "t_max": float(peak_t[k]), "unit": u}
                   for k, (n, u) in enumerate(names)} if rank == 0 else {},
        "owned_per_rank": {"start": sim.counts_at_start, "end": counts_at_end},
        "imbalance": sim.max_imbalance, "imbalance_last": sim.imbalance, "rebalances": sim.rebalances,
        "halo_builds": sim.halo_builds,  # this segment's (migration, cell order and new ghosts)
        # ru_maxrss is in KiB on Linux: the largest resident set of any rank, over the whole run
        "peak_rss_bytes": comm.allreduce(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024, op=MPI.MAX),
        "memory_estimate_bytes": budget.memory(case, comm.Get_size())["rank0"],
        "max_courant": sim.max_courant, "max_speed": sim.max_speed,
        "pc_setups": sim.solver.setups, "n0": sim.n0, "lambda_laplacian": sim.lam_l,
        # momentum the collision model took from the water over the whole run (N s per metre of width)
        "collision_wall_impulse_Ns_per_m": impulse["wall"], "collision_fluid_impulse_Ns_per_m": impulse["fluid"],
        "collision_fluid_impulse_abs_Ns_per_m": impulse["fluid_abs"],
        # fluid particles that got into a wall and were put back on the water's side, over the run
        "wall_returns": wall_returns,
        # overlapping fluid particles opened to collision.min_separation before the PPE, over the run
        "close_pairs": close_pairs,
        # fluid particles thrown over the walls and taken out of the run (simulation/spill.py)
        "spilled": spilled,
    }
    if rank == 0:
        probes_w.close(steps=sim.step_no, end_time=sim.t, wall_time_s=summary["wall_time_s"], status=summary["status"])
        snaps.close()
        if case["scene"]["kind"] == "flume":
            flume = analyze(os.path.join(out, "probes.h5"), sim.scene, case,
                            sim.probes.pressure_info, sim.probes.gauge_info)
            summary["flume"] = flume
            summary["impact_time"] = flume["impact_time"]
            for name, split in flume["probes"].items():
                summary["probes"].setdefault(name, {}).update(split)
        if sim.probes.wall_force is not None:
            summary["wall_force"] = analyze_force(os.path.join(out, "probes.h5"), case, *sim.scene.far_wall(),
                                                  summary.get("impact_time"), summary.get("flume"))
        if sim.probes.basin_start is not None:
            summary["overtopping"] = analyze_overtopping(os.path.join(out, "probes.h5"), sim.l0,
                                                         sim.scene.basin_end - sim.scene.basin_start)
        write_json_atomic(os.path.join(out, "summary.json"), summary)
        if failure:
            print(f"error: {failure} (outputs up to this step are in {out})", file=sys.stderr)
        elif stopped:
            print(f"{case['case']['name']}: stopped by {summary['stopped_by']} at step {sim.step_no}, "
                  f"t = {sim.t:.5f} s; checkpoint in {os.path.join(out, checkpoint.NAME)} (continue with the "
                  "same command line and --restart)", file=sys.stderr)
        else:
            solve_share = phases["solve"] / wall if wall > 0 else 0.0
            steps = sim.step_no - first_step
            print(f"{case['case']['name']}: {sim.n_global} particles on {comm.Get_size()} rank(s), "
                  f"{steps} steps to t = {sim.t:.4f} s{f' from t = {t_first:.4f} s' if restart else ''} "
                  f"in {wall:.1f} s ({1e3 * wall / max(steps, 1):.2f} ms/step, PPE solve {100 * solve_share:.0f}%), "
                  f"KSP {sim.solver.describe()} {its.mean():.1f} it/step (max {its.max()}), "
                  f"max Courant {sim.max_courant:.3f}; start-up {startup:.1f} s; results in {out}")
            if spilled["count"]:
                print(f"{case['case']['name']}: {spilled['count']} fluid particles ({100 * spilled['share']:.2g} % "
                      f"of the water) went over the walls from t = {spilled['first_t']:.4f} s and were taken "
                      "out (summary.json: spilled)")
    return 3 if failure else 128 + stopped if stopped else 0
