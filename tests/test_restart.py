"""Never lose a run: checkpoints, --restart at the same and another rank count, SIGTERM/SIGINT,
kill -9, and a restart folder of another case refused. Coarse cases, a few seconds per run."""
import json
import os
import shutil
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from conftest import CASES, MPS, ROOT, mps_flume
from mps_petsc.output.probes import ProbeWriter, read_probes
from mps_petsc.output.snapshots import SnapshotWriter

# the dam break with a probe at the foot of the back wall, under the collapsing column: its
# pressure changes from the first step (the far wall is reached only near t = 0.22 s)
END, HALF, LONG = 0.1, 0.05, 1.0
# Another rank count sums in another order and hypre builds another preconditioner: the runs then
# differ by what CG at rtol 1e-12 leaves, grown over the steps after the restart (measured: 2e-11,
# the same as between uninterrupted runs on 1 and 2 ranks). A restart that lost or duplicated a
# particle, or a step, or the probe state, differs by 1e-3 and more; 1e-8 leaves room for other
# PETSc/hypre builds. (Through the impact, t > 0.22 s, the difference grows to ~2e-6.)
OTHER_RANKS_TOL = 1e-8


@pytest.fixture(scope="module")
def DAM(tmp_path_factory):
    case = tmp_path_factory.mktemp("case") / "dam_break.toml"
    with open(os.path.join(CASES, "dam_break.toml")) as f:
        case.write_text(f.read() + '\n[[probes.pressure]]\nname = "base"\nx = 0.0\ny = 0.02\n')
    # the fluid pairs' collision at 0.7 l0 (the default 0.5 l0 finds no pair that close before 0.1 s):
    # its impulse is part of what a checkpoint carries
    return [case, "--set", "particles.l0=0.0146", "--set", "output.interval=0.025", "--set", "collision.distance=0.7",
            "-ksp_rtol", "1e-12"]


def run(dam, d, *args, ranks=None):
    return mps_flume("run", *dam, "--out", d, *args, ranks=ranks, timeout=180)


def ok(r):
    assert r.returncode == 0, r.stdout + r.stderr
    return r


def series(d):
    p = read_probes(os.path.join(d, "probes.h5"))
    out = {f"p:{k}": v for k, v in p["pressure"].items()} | {f"e:{k}": v for k, v in p["eta"].items()}
    if p["front"] is not None:
        out["front"] = p["front"]
    out |= {f"f:{k}": v for k, v in (p["force"] or {}).items()}  # dam_break.toml records the wall force
    return p["time"], out


def largest_difference(a, b, upto=None):
    """Largest relative difference over the probe series (scale: each series' largest value);
    upto: b ran to that time only, compared with the same samples of a (runs are deterministic)."""
    (ta, sa), (tb, sb) = series(a), series(b)
    if upto is not None:
        n = int(np.sum(ta <= upto + 1e-12))
        ta, sa = ta[:n], {k: v[:n] for k, v in sa.items()}
    assert ta.size == tb.size and np.array_equal(ta, tb), (ta.size, tb.size)
    assert sa.keys() == sb.keys()
    return max(np.abs(sa[k] - sb[k]).max() / max(np.abs(sa[k]).max(), 1e-300) for k in sa)


def last_snapshot(d):
    with h5py.File(os.path.join(d, "particles.h5")) as f:
        g = f["snapshots"][sorted(f["snapshots"])[-1]]
        return g.attrs["time"], {k: g[k][:] for k in ("gid", "x", "y", "u", "v", "p")}


def summary(d):
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


def checkpoint_t(d):
    with h5py.File(os.path.join(d, "checkpoint.h5")) as f:
        return float(f.attrs["t"])


def runs_to(case, end, tag, tmp_path_factory):
    """{ranks: folder} of the case run to `end` on 1 and 2 ranks."""
    out = {}
    for ranks in (1, 2):
        out[ranks] = tmp_path_factory.mktemp(f"{tag}{ranks}")
        ok(run(case, out[ranks], "--end-time", end, ranks=ranks))
    return out


@pytest.fixture(scope="module")
def ref(DAM, tmp_path_factory):
    """Uninterrupted runs to END on 1 and 2 ranks."""
    out = runs_to(DAM, END, "ref", tmp_path_factory)
    t, p = series(out[1])[0], series(out[1])[1]["p:base"]
    # Pa: the pressure under the column moves a lot after the restarts' HALF (measured 1.2 to 2.5 kPa)
    late = p[t > HALF]
    assert late.max() - late.min() > 0.3 * late.max() > 300.0
    print(f"\nuninterrupted 1 vs 2 ranks: largest relative probe difference {largest_difference(out[1], out[2]):.3g}")
    return out


def test_collision_impulse_on_two_ranks_is_the_serial_one(ref):
    """Each rank sums its own particles' collision velocity changes; the ranks' total repeats the
    serial run's to what the solver leaves (the runs agree to ~1e-11 through END)."""
    a, b = summary(ref[1]), summary(ref[2])
    for key in ("collision_wall_impulse_Ns_per_m", "collision_fluid_impulse_abs_Ns_per_m"):
        assert np.all(np.abs(np.subtract(a[key], b[key])) <= 1e-8 * np.abs(a[key]).max()), key
    # the default's walls push: the guard (0.5 l0) takes nothing there, only between fluid (at 0.7 l0)
    assert a["collision_fluid_impulse_abs_Ns_per_m"] > 0.0
    # each pair's two changes are equal and opposite: the net is round-off
    assert np.abs(a["collision_fluid_impulse_Ns_per_m"]).max() < 1e-12 * a["collision_fluid_impulse_abs_Ns_per_m"]


@pytest.fixture(scope="module")
def halves(DAM, tmp_path_factory):
    """Runs stopped by --end-time HALF on 1 and 2 ranks (copied before each use)."""
    return runs_to(DAM, HALF, "half", tmp_path_factory)


def copy(src, tmp_path, name="run"):
    dst = tmp_path / name
    shutil.copytree(src, dst)
    return dst


@pytest.mark.parametrize("ranks", [1, 2])
def test_restart_same_ranks_repeats_the_run(DAM, ref, halves, tmp_path, ranks):
    d = copy(halves[ranks], tmp_path)
    ok(run(DAM, d, "--end-time", END, "--restart", ranks=ranks))
    diff = largest_difference(ref[ranks], d)
    print(f"\nrestart at {ranks} rank(s): largest relative probe difference {diff:.3g}")
    assert diff <= 1e-12
    (ta, a), (tb, b) = last_snapshot(ref[ranks]), last_snapshot(d)
    assert ta == tb == pytest.approx(END)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    s = summary(d)
    assert s["status"] == "ok" and s["steps"] == summary(ref[ranks])["steps"] == 200
    assert {"f:Fx", "f:moment"} <= set(series(d)[1])
    # the collision's impulse over the whole run: the checkpoint's total plus the second half's
    for key in ("collision_wall_impulse_Ns_per_m", "collision_fluid_impulse_abs_Ns_per_m"):
        assert s[key] == pytest.approx(summary(ref[ranks])[key], rel=1e-12, abs=1e-15), key
    assert s["wall_returns"] == summary(ref[ranks])["wall_returns"]
    assert s["close_pairs"] == summary(ref[ranks])["close_pairs"]   # (both 0 on this short run: the
    # checkpoint's carry of these counters is test_checkpoint_carries_the_guards_counters's)
    assert s["collision_fluid_impulse_abs_Ns_per_m"] > 0.0  # the collapsing column's particles meet
    assert [(r["step"], r["ranks_before"], r["ranks"], r["checkpoint"]) for r in s["restarts"]] == \
        [(100, ranks, ranks, "end")]
    # the uninterrupted run's snapshot schedule (HALF is on the output.interval grid)
    assert snapshot_times(d) == snapshot_times(ref[ranks])


@pytest.mark.parametrize("before, after", [(2, 1), (1, 2)])
def test_restart_other_rank_count(DAM, ref, halves, tmp_path, before, after):
    d = copy(halves[before], tmp_path)
    ok(run(DAM, d, "--end-time", END, "--restart", ranks=after))
    diff = largest_difference(ref[after], d)
    print(f"\nrestart {before} -> {after} ranks: largest relative probe difference {diff:.3g}")
    assert diff < OTHER_RANKS_TOL
    t, snap = last_snapshot(d)
    assert np.array_equal(snap["gid"], np.arange(snap["gid"].size))  # every particle once
    s = summary(d)
    assert s["ranks"] == after and s["restarts"][0]["ranks_before"] == before
    assert sum(s["owned_per_rank"]["end"]["fluid"]) == s["particles_by_kind"]["fluid"]


def test_restart_with_pc_reuse_repeats_the_run_from_an_interval_checkpoint(DAM, tmp_path):
    """With solver.pc_reuse a preconditioner serves several solves; a run restarted from a
    checkpoint builds a new one at its first solve, and so does the run that wrote it, so a
    restart from an interval checkpoint repeats the uninterrupted run bit for bit. The half run
    stops at HALF by --end-time and its final checkpoint is where the whole run wrote one. Only
    halo builds and checkpoints rebuild here (a reuse cycle of a few solves could end at the
    checkpoint by chance); without the rebuild the runs differ by 6e-13."""
    reuse = ["--set", "solver.pc_reuse=1000", "--set", "solver.pc_rebuild_growth=100",
             "--set", f"output.checkpoint_interval={HALF}"]
    whole, d = tmp_path / "whole", tmp_path / "halves"
    ok(run(DAM, whole, "--end-time", END, *reuse, ranks=1))
    ok(run(DAM, d, "--end-time", HALF, *reuse, ranks=1))
    ok(run(DAM, d, "--end-time", END, "--restart", *reuse, ranks=1))
    s = summary(whole)
    assert s["pc_setups"] < 0.5 * s["steps"]   # the reuse is real: fewer setups than solves
    assert largest_difference(whole, d) == 0.0
    (ta, a), (tb, b) = last_snapshot(whole), last_snapshot(d)
    assert ta == tb == pytest.approx(END)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def snapshot_times(d):
    with h5py.File(os.path.join(d, "particles.h5")) as f:
        return [round(float(g.attrs["time"]), 9) for _, g in sorted(f["snapshots"].items())]


def popen(dam, d, *args, ranks=None):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    cmd = MPS + ["run", *map(str, dam), "--out", str(d), *map(str, args)]
    if ranks:
        cmd = ["mpirun", "--oversubscribe", "-n", str(ranks)] + cmd
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)


def wait_for_checkpoint(proc, d, after=0.0, timeout=120):
    """Until checkpoint.h5 holds a time > after (it is replaced atomically: always readable)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if proc.poll() is not None:
            raise AssertionError("the run ended before it was interrupted: " + proc.stderr.read())
        if os.path.exists(d / "checkpoint.h5") and checkpoint_t(d) > after:
            return
        time.sleep(0.01)
    proc.kill()
    raise AssertionError("no checkpoint appeared")


# interrupted runs aim at LONG (they must not finish), are continued to END and compared
INTERRUPTED = ["--end-time", LONG, "--set", "output.checkpoint_interval=0.01"]


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_signal_checkpoints_and_resume_completes(DAM, ref, tmp_path, sig, code):
    d = tmp_path / "run"
    p = popen(DAM, d, *INTERRUPTED)
    wait_for_checkpoint(p, d)
    p.send_signal(sig)
    _, err = p.communicate(timeout=120)
    assert p.returncode == code, err
    t = checkpoint_t(d)
    assert 0.01 <= t < HALF
    s = summary(d)
    assert s["status"] == "interrupted" and s["stopped_by"] == sig.name and s["end_time"] == t
    assert read_probes(d / "probes.h5")["time"][-1] == t
    ok(run(DAM, d, "--end-time", HALF, "--restart"))
    assert largest_difference(ref[1], d, upto=HALF) <= 1e-12
    assert summary(d)["restarts"][0]["checkpoint"] == f"signal {sig.name}"


def test_sigterm_to_one_rank_stops_both(DAM, ref, tmp_path):
    """Only one rank is signalled: the per-step allreduce stops both at the same step, the
    checkpoint is written, nobody hangs."""
    d = tmp_path / "run"
    p = popen(DAM, d, *INTERRUPTED, ranks=2)
    wait_for_checkpoint(p, d)
    with open(f"/proc/{p.pid}/task/{p.pid}/children") as f:
        ranks = [int(c) for c in f.read().split()]
    assert len(ranks) == 2, ranks
    os.kill(ranks[1], signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 143, err  # mpirun passes the ranks' exit code on
    assert checkpoint_t(d) < HALF and summary(d)["status"] == "interrupted"
    ok(run(DAM, d, "--end-time", HALF, "--restart", ranks=2))
    assert largest_difference(ref[2], d, upto=HALF) <= 1e-12


def test_kill_9_keeps_probes_and_resumes(DAM, ref, tmp_path):
    """Checkpoints at 0.04, 0.08; snapshots (which flush the probes) every 0.025: killed just after
    the 0.05 snapshot, the folder holds probes and a snapshot past the checkpoint, to be dropped."""
    d = tmp_path / "run"
    p = popen(DAM, d, "--end-time", LONG, "--set", "output.checkpoint_interval=0.04")
    wait_for_checkpoint(p, d, after=0.03)
    t0 = time.monotonic()
    while 'Time Value="0.05' not in (d / "particles.xdmf").read_text() and time.monotonic() - t0 < 60:
        time.sleep(0.005)
    time.sleep(0.03)  # the probes are flushed just after the XDMF; the next flush is 50 steps on
    p.kill()
    p.communicate(timeout=60)
    assert p.returncode == -signal.SIGKILL
    assert not os.path.exists(d / "summary.json")  # it really died mid-run
    t = checkpoint_t(d)
    assert t == pytest.approx(0.04)
    probes = read_probes(d / "probes.h5")
    assert probes["time"][-1] > t  # readable, past the checkpoint: restart must cut it back
    assert 0.05 in snapshot_times(d)
    ok(run(DAM, d, "--end-time", END, "--restart"))
    assert largest_difference(ref[1], d) <= 1e-12
    assert snapshot_times(d) == snapshot_times(ref[1])  # 0, 0.025, ..., 0.1: 0.05 once


def test_checkpoints_leave_the_run_unchanged(DAM, ref, tmp_path):
    """Checkpoints by simulated time and by wall clock all the way: the same probes bit for bit."""
    d = tmp_path / "run"
    ok(run(DAM, d, "--end-time", END, "--set", "output.checkpoint_interval=0.01", "--checkpoint-wall", "0.05"))
    assert largest_difference(ref[1], d) <= 1e-12
    c = summary(d)["checkpoints"]
    assert c["written"] >= 10 and c["bytes"] > 850 * 58  # 850 particles of 58 bytes, plus the state
    print(f"\ncoarse dam break: {c['written']} checkpoints of {c['bytes']} bytes, slowest {c['write_s_max']:.3f} s")


def test_flags():
    from mps_petsc.app.errors import UsageError
    from mps_petsc.app.parser import parse
    o = parse(["run", "c.toml", "--out", "d", "--restart", "--checkpoint-wall", "600"])
    assert o["restart"] and o["checkpoint_wall"] == 600.0
    for bad, why in ((["--checkpoint-wall", "0"], "must be > 0"), (["--checkpoint-wall", "x"], "expected a number"),
                     (["--restart", "--overwrite"], "--overwrite would delete")):
        with pytest.raises(UsageError, match=why):
            parse(["run", "c.toml", "--out", "d", *bad])
    with pytest.raises(UsageError, match="unknown flag"):
        parse(["check", "c.toml", "--restart"])


def folder_state(d):
    return {name: (os.path.getsize(d / name), os.path.getmtime(d / name)) for name in os.listdir(d)}


@pytest.mark.parametrize("args, message", [
    (["--set", "particles.l0=0.02", "--end-time", END], "checkpoint belongs to another case (particles.l0"),
    (["--end-time", HALF], "--end-time: the checkpoint is at t = 0.05 s, not before the end time 0.05 s"),
    (["--overwrite"], "--restart: continues the run in --out, which --overwrite would delete"),
])
def test_restart_refusals(DAM, halves, tmp_path, args, message):
    d = copy(halves[1], tmp_path)
    before = folder_state(d)
    r = run(DAM, d, "--restart", *args)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], r.stderr
    assert folder_state(d) == before  # nothing written


def _as_written_before(d, section, key):
    """Make d's checkpoint look written by a version whose schema had no section.key (its case lacks it)."""
    with h5py.File(os.path.join(d, "checkpoint.h5"), "r+") as f:
        case = json.loads(f.attrs["case"])
        del case[section][key]
        f.attrs["case"] = json.dumps(case)
        f.attrs["case_hash"] = "written-before-the-key"


def test_a_checkpoint_from_before_a_new_key_continues_when_the_key_is_at_its_default(DAM, ref, halves, tmp_path):
    """The key's default is the behaviour the checkpoint was computed with: the restart repeats the
    uninterrupted run bit for bit. Set to another value, the key is what the refusal names."""
    d = copy(halves[1], tmp_path)
    _as_written_before(d, "collision", "min_separation")
    r = ok(run(DAM, d, "--end-time", END, "--restart"))
    assert largest_difference(ref[1], d) <= 1e-12 and summary(d)["status"] == "ok"
    assert "the checkpoint predates collision.min_separation: the run goes on with their defaults from t = 0.05 s" \
        in r.stderr                                      # the default is not always what older code did
    d2 = copy(halves[1], tmp_path, "other")
    _as_written_before(d2, "collision", "min_separation")
    r = run(DAM, d2, "--end-time", END, "--restart", "--set", "collision.min_separation=0.3")
    # the checkpoint was computed with the key's default, which the refusal names
    assert r.returncode == 2 and "(collision.min_separation = 0.5 there, 0.3 here)" in r.stderr, r.stderr


def test_a_checkpoint_without_a_particle_field_is_refused_on_every_rank(DAM, halves, tmp_path):
    """A checkpoint of a version with fewer particle fields (here one deleted): a one-line refusal
    naming the field and the file, exit 2, the folder untouched, on 2 ranks: rank 0 used to raise
    inside restore while rank 1 waited in its Scatterv for good."""
    d = copy(halves[2], tmp_path)
    with h5py.File(d / "checkpoint.h5", "r+") as f:
        del f["particles"]["bx"]
    before = folder_state(d)
    r = run(DAM, d, "--end-time", END, "--restart", ranks=2)
    ours = [line for line in r.stderr.splitlines() if line.startswith("error: ")]  # (mpirun adds its own)
    assert r.returncode == 2 and len(ours) == 1, r.stderr
    assert "checkpoint.h5: --restart: the checkpoint has no particle field bx" in ours[0]
    assert folder_state(d) == before


def test_restart_needs_a_checkpoint(DAM, tmp_path):
    r = run(DAM, tmp_path / "empty", "--restart")
    assert r.returncode == 2 and "no checkpoint.h5" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not os.path.exists(tmp_path / "empty")


def test_probe_writer_resumes_after_a_torn_kill(tmp_path):
    """Series of unequal length (a kill between resizes) are cut to the common part, then to t."""
    path = tmp_path / "probes.h5"
    w = ProbeWriter(path, ["a"], ["g"], front=True, attrs={"x": 1}, buffer=4)
    for i in range(10):
        w.append(0.1 * i, [i], [-i], i)
    w.close(status="ok")
    with h5py.File(path, "r+") as f:
        f["pressure/a"].resize((9,))
    w = ProbeWriter(path, ["a"], ["g"], front=True, attrs={"x": 2}, buffer=4, resume_at=0.5 + 1e-12)
    assert w.n_samples == 6
    w.append(0.6, [60], [-60], 60)
    w.close()
    r = read_probes(path)
    np.testing.assert_array_equal(r["pressure"]["a"], [0, 1, 2, 3, 4, 5, 60])
    np.testing.assert_array_equal(r["front"], [0, 1, 2, 3, 4, 5, 60])
    assert r["attrs"] == {"x": 2}  # the old closing attributes are gone
    with pytest.raises(ValueError, match="holds probes"):
        ProbeWriter(path, ["b"], ["g"], front=True, attrs={}, resume_at=0.0)


def test_snapshot_writer_resumes(tmp_path):
    h5, xdmf = tmp_path / "p.h5", tmp_path / "p.xdmf"
    w = SnapshotWriter(h5, xdmf, {})
    for k in range(4):
        w.write(0.1 * k, k, {"x": np.arange(3.0), "y": np.zeros(3), "p": np.full(3, k)})
    w.close()
    with h5py.File(h5, "r+") as f:  # as a kill in the middle of a snapshot might leave it
        g = f["snapshots"].create_group("000004")
        g["x"] = np.zeros(3)
    w = SnapshotWriter(h5, xdmf, {}, resume_at=0.15)
    assert w.n_snapshots == 2
    w.write(0.2, 2, {"x": np.arange(3.0), "y": np.zeros(3), "p": np.full(3, 7)})
    w.close()
    with h5py.File(h5) as f:
        assert sorted(f["snapshots"]) == ["000000", "000001", "000002"]
        assert f["snapshots/000002/p"][0] == 7 and f["snapshots/000001/p"][0] == 1
    text = xdmf.read_text()
    assert text.count("<Grid Name=\"0000") == 3 and "000003" not in text


def test_restart_may_change_the_preconditioner_schedule_but_not_the_physics():
    """solver.pc_reuse and pc_rebuild_growth are free between segments (they change no result already
    computed; run/bench --at compares them from one start); a physics key is not."""
    from mps_petsc.case.load import load_case
    from mps_petsc.output.checkpoint import case_hash
    path = os.path.join(CASES, "dam_break.toml")
    base = case_hash(load_case(path))
    assert case_hash(load_case(path, ["solver.pc_reuse=10", "solver.pc_rebuild_growth=2"])) == base
    assert case_hash(load_case(path, ["mps.pmin_scale=0.75"])) != base
    assert case_hash(load_case(path, ["solver.options=-ksp_rtol 1e-6"])) != base


def test_checkpoint_carries_the_guards_counters(tmp_path):
    """The collision's velocity changes, the wall returns and the opened pairs counted before a
    checkpoint come back on restore, so a restarted run's summary covers the whole run (the short
    dam break above has no wall return and no opening before its half)."""
    from mps_petsc.case.load import load_case
    from mps_petsc.output import checkpoint
    from mps_petsc.simulation.step import Simulation
    case = load_case(os.path.join(CASES, "hydrostatic.toml"), ["particles.l0=0.1"])
    sim = Simulation(case)
    sim.collision_dv[:] = [1.5, -2.0, 0.25, 0.5, 3.0]
    sim.wall_return_sums[:] = [2.0, 0.1, -0.3]
    sim.close_pair_sums[:] = [7.0, 0.0125]
    checkpoint.write(str(tmp_path), sim, {"probe_samples": 0})
    fresh = Simulation(case)
    checkpoint.restore(str(tmp_path), fresh, checkpoint.read_header(str(tmp_path)))
    assert fresh.collision_dv.tolist() == [1.5, -2.0, 0.25, 0.5, 3.0]
    assert fresh.wall_return_sums.tolist() == [2.0, 0.1, -0.3]
    assert fresh.close_pair_sums.tolist() == [7.0, 0.0125]
    assert fresh.wall_returns()["count"] == 2 and fresh.close_pairs() == {"count": 7, "mean_shift_l0": 0.0125 / 7 / 0.1}


# adaptive steps at their Courant limit, not landing on the 2 ms sample times (measure/resample.py)
FREE = ["--set", "time.adaptive=true", "--set", "time.dt=0.002", "--set", "time.courant_max=0.2",
        "--set", "time.land_on_samples=false"]


def test_steps_off_the_sample_times_resume_bit_for_bit(DAM, tmp_path):
    """A checkpoint between two samples carries the last step's probe reading: the run resumed after
    SIGTERM interpolates its first samples from it and repeats the uninterrupted run bit for bit.
    Measured: 51 steps to END against 58 for steps landing on every sample."""
    whole, landed, d = tmp_path / "whole", tmp_path / "landed", tmp_path / "run"
    ok(run(DAM, whole, "--end-time", END, *FREE, ranks=1))
    ok(run(DAM, landed, "--end-time", END, *FREE[:-2], ranks=1))
    assert summary(whole)["steps"] < 0.95 * summary(landed)["steps"]
    # the same surge, sampled at the same times: the front within 0.1 l0 (measured 0.73 mm, 0.05 l0;
    # the base pressure is not compared: the landed steps' lengths alternate, 2 then 1 ms, and their
    # pressure jumps with them, 1.7 to 4.9 to 0.4 kPa in three samples, where the free steps' is smooth)
    fa, fb = read_probes(landed / "probes.h5"), read_probes(whole / "probes.h5")
    assert np.array_equal(fa["time"], fb["time"])
    assert np.abs(fa["front"] - fb["front"]).max() < 0.1 * 0.0146
    p = popen(DAM, d, *FREE, *INTERRUPTED)
    wait_for_checkpoint(p, d, after=0.02)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 143, err
    t = checkpoint_t(d)
    samples = read_probes(d / "probes.h5")["time"]
    assert t < HALF and samples[-1] <= t
    ok(run(DAM, d, "--end-time", END, "--restart", *FREE))
    assert largest_difference(whole, d) == 0.0


@pytest.mark.parametrize("first, then", [(FREE[:-2], FREE), (FREE, FREE[:-2])])
def test_a_run_may_switch_landing_at_a_restart(DAM, tmp_path, first, then):
    """time.land_on_samples is one of the keys a restart may change: a landed checkpoint goes on with
    free steps from a reading taken at the checkpoint, a free one lands on the sample times after
    it; either way the record stays uniform and follows the uninterrupted landed run."""
    landed, d = tmp_path / "landed", tmp_path / "run"
    ok(run(DAM, landed, "--end-time", END, *FREE[:-2], ranks=1))
    ok(run(DAM, d, "--end-time", HALF, *first, ranks=1))
    ok(run(DAM, d, "--end-time", END, "--restart", *then, ranks=1))
    fa, fb = read_probes(landed / "probes.h5"), read_probes(d / "probes.h5")
    assert np.array_equal(fa["time"], fb["time"])
    assert np.abs(fa["front"] - fb["front"]).max() < 0.1 * 0.0146
