"""Running the rows: one `mpirun ... mps-flume run` in a subprocess (run_row), its repeats (run_best),
and the whole sweep, resumable, its files rewritten after every row (sweep)."""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np

from .accuracy import _finite, measure
from .outputs import write_outputs
from .scenarios import CASES, plan

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


def command(row, case_path, out):
    exe = os.path.join(os.path.dirname(sys.executable), "mps-flume")
    cli = [exe] if os.path.exists(exe) else [sys.executable, "-m", "mps_petsc.app.cli"]
    cmd = ["mpirun", "--oversubscribe", "-n", str(row["ranks"]), *cli, "run", case_path, "--out", out,
           "--overwrite", "--end-time", repr(row["end_time"]),
           "--set", f"particles.l0={row['l0']!r}", "--set", f"time.dt={row['dt']!r}",
           "--set", f"mps.re_density={row['re_density']!r}", "--set", f"mps.re_laplacian={row['re_laplacian']!r}",
           "--set", f"output.interval={10 * row['end_time']!r}"]
    cmd += ["--set", f"solver.pc_reuse={row['pc_reuse']}", "--set", f"solver.pc_radius={row['pc_radius']!r}"]
    cmd += ["-ksp_rtol", f"{row['rtol']:g}", "-pc_type", row["pc"]]
    if not row["warm_start"]:
        cmd += ["-ksp_initial_guess_nonzero", "0"]
    return cmd


def _env():
    return dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")


def _last_error(text):
    lines = [ln.strip() for ln in text.strip().splitlines() if ln.strip()]
    errs = [ln for ln in lines if ln.startswith("error:")]
    return (errs or lines or ["(no message)"])[-1][:300]


def run_row(row, case_path, out, timeout):
    """Run one row in `out`; the row with status, timings and the run's own figures (no errors yet)."""
    row = dict(row)
    os.makedirs(out, exist_ok=True)
    cmd = command(row, case_path, out)
    for name in ("summary.json", "probes.h5"):     # a rejected run writes none: no stale figures
        if os.path.exists(os.path.join(out, name)):
            os.remove(os.path.join(out, name))
    t0 = time.perf_counter()
    try:
        # own session: on a timeout the whole mpirun group (and only it) is stopped
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(),
                             cwd=ROOT, start_new_session=True)
    except OSError as e:
        return dict(row, status="crashed", note=f"cannot start {cmd[0]}: {e.strerror or e}"), {}
    try:
        stdout, stderr = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGTERM)
        stdout, stderr = p.communicate()
        row.update(status="timeout", note=f"stopped after {timeout:g} s")
    row["total_s"] = time.perf_counter() - t0
    with open(os.path.join(out, "run.log"), "w") as f:
        f.write(" ".join(cmd) + "\n\n" + stdout + stderr)
    summary = {}
    if os.path.exists(os.path.join(out, "summary.json")):
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
    if "status" not in row:
        status = {0: "ok", 2: "rejected", 3: "failed"}.get(p.returncode, "crashed")
        row["status"] = status
        if status != "ok":
            row["note"] = ((summary.get("error") or _last_error(stderr)) if status == "failed"
                           else f"exit {p.returncode}: {_last_error(stderr)}")
    if summary:
        steps, wall = summary["steps"], summary["wall_time_s"]
        row.update(particles=summary["particles"], steps=steps, wall_s=wall, ms_per_step=1e3 * summary["step_s"],
                   pstep_per_s_rank=summary["particles"] * steps / wall / row["ranks"] if wall > 0 else None,
                   ksp_mean=summary["ksp_iterations"]["mean"], ksp_max=summary["ksp_iterations"]["max"],
                   max_courant=summary["max_courant"])
    return row, summary


def run_best(row, case_path, out, timeout, repeat):
    """run_row `repeat` times; the fastest repeat's timings stand for the row (load only adds time).
    The run is deterministic for a given rank count, so the last repeat's outputs serve for the errors."""
    best = None
    for _ in range(repeat):
        done, summary = run_row(row, case_path, out, timeout)
        if done["status"] != "ok":
            return done, summary
        if best is None or done["wall_s"] < best[0]["wall_s"]:
            best = (done, summary)
    return best[0], summary


def sweep(scenarios, ranks, out, resume=False, repeat=1, log=print):
    """Run every row (or reuse it from out/runs with resume), writing the outputs after each row."""
    rows = []
    todo = plan(scenarios, ranks)
    for n, (sc, row, folder) in enumerate(todo, 1):
        run_dir = os.path.join(out, "runs", folder)
        case_path = os.path.join(CASES, sc.case)
        saved = os.path.join(run_dir, "row.json")
        measured = None
        if resume and os.path.exists(saved):
            with open(saved) as f:
                measured = json.load(f)
            if measured.get("command") != command(row, case_path, run_dir)[1:]:
                measured = None            # the plan changed since: run it again
        if measured is None:
            done, summary = run_best(row, case_path, run_dir, sc.timeout, repeat)
            if done["status"] == "ok":
                done = measure(done, run_dir, summary, case_path)
            measured = dict(done, command=command(row, case_path, run_dir)[1:])
            if "_front" in measured:
                measured["_front"] = [np.asarray(a).tolist() for a in measured["_front"]]
            with open(saved, "w") as f:
                json.dump(measured, f)
        measured.pop("command", None)
        if measured.get("_front"):
            measured["_front"] = tuple(np.asarray(a) for a in measured["_front"])
        rows.append(measured)
        log(f"[{n}/{len(todo)}] {sc.name} {row['label']}: {measured['status']}"
            + (f", {measured['wall_s']:.1f} s" if _finite(measured.get("wall_s")) else "")
            + (f" ({measured['note']})" if measured.get("note") else ""))
        write_outputs(rows, out)
    return write_outputs(rows, out)
