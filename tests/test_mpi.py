"""Parallel runs equal the serial run: probes and every particle (by global id), on 1, 2, 3 ranks."""
import json
import os

import h5py
import numpy as np
import pytest

from conftest import CASES, mps_flume
from mps_petsc.output.probes import read_probes

RUNS = {
    "dam_break": ["dam_break.toml", "--set", "particles.l0=0.0146", "--end-time", "0.05"],
    "hydrostatic": ["hydrostatic.toml", "--set", "particles.l0=0.025", "--end-time", "0.2"],
    # slab edges re-placed at every check (every 10 steps), particles handed to new owners
    "rebalancing": ["dam_break.toml", "--set", "particles.l0=0.0146", "--end-time", "0.05",
                    "--set", "parallel.rebalance_threshold=1.0"],
    # a small column in a long tank: the walls' work puts all the water in the first slab
    "fluid_in_one_slab": ["dam_break.toml", "--set", "particles.l0=0.01", "--end-time", "0.05",
                          "--set", "scene.column_width=0.04", "--set", "scene.column_height=0.08",
                          "--set", "scene.wall_height=0.3", "--set", "scene.tank_width=1.0"],
    # the scan-region surface, air over the near-surface rows, their deficit left out and the mixed
    # source with the renormalised divergence: every one reads the ghosts' surface flags
    "near_surface": ["dam_break.toml", "--set", "particles.l0=0.0146", "--end-time", "0.05",
                     "--set", "mps.surface_scan=1.33", "--set", "mps.surface_air=true",
                     "--set", "mps.surface_deficit=false", "--set", "mps.source=mixed",
                     "--set", "mps.divergence=corrected"],
    # BoomerAMG on the whole matrix (by default it works on the couplings within 2.1 l0,
    # solver/sparse_pc.py, whose off-rank block is taken before PETSc renumbers the matrix's)
    "whole_matrix_preconditioner": ["dam_break.toml", "--set", "particles.l0=0.0146", "--end-time", "0.05",
                                    "--set", "solver.pc_radius=0"],
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = {}
    for name, (case, *args) in RUNS.items():
        for ranks in (1, 2, 3):
            d = tmp_path_factory.mktemp(f"{name}{ranks}")
            r = mps_flume("run", os.path.join(CASES, case), "--out", d, "--overwrite", *args,
                          "--set", "output.interval=0.05", "-ksp_rtol", "1e-12", ranks=ranks)
            assert r.returncode == 0, r.stderr
            out[name, ranks] = d
    return out


def last_snapshot(d):
    with h5py.File(d / "particles.h5") as f:
        g = f["snapshots"][sorted(f["snapshots"])[-1]]
        return {k: g[k][:] for k in ("gid", "x", "y", "u", "v", "p", "kind")}


def rel_diff(a, b):
    scale = max(np.abs(a).max(), 1e-300)
    return np.abs(a - b).max() / scale


@pytest.mark.parametrize("name", RUNS)
@pytest.mark.parametrize("ranks", [2, 3])
def test_parallel_equals_serial(runs, name, ranks):
    serial, par = read_probes(runs[name, 1] / "probes.h5"), read_probes(runs[name, ranks] / "probes.h5")
    assert len(serial["time"]) == len(par["time"]) == 101
    for group in ("pressure", "eta"):
        for probe, series in serial[group].items():
            assert rel_diff(series, par[group][probe]) < 1e-6, (group, probe)
    if serial["front"] is not None:
        assert rel_diff(serial["front"], par["front"]) < 1e-6
    a, b = last_snapshot(runs[name, 1]), last_snapshot(runs[name, ranks])
    # every particle exactly once: ids 0..N-1, nobody lost or owned twice
    assert np.array_equal(a["gid"], np.arange(a["gid"].size))
    assert np.array_equal(b["gid"], a["gid"]) and np.array_equal(b["kind"], a["kind"])
    for k in ("x", "y", "u", "v", "p"):
        assert rel_diff(a[k], b[k]) < 1e-6, k
    # the serial run really moved: the comparison is not between two copies of the initial state
    assert np.abs(a["v"]).max() > 0.05


def test_sparse_preconditioner_gives_the_same_answer(runs):
    """CG solves the whole matrix to the same tolerance whatever the preconditioner is built on."""
    a, b = last_snapshot(runs["whole_matrix_preconditioner", 1]), last_snapshot(runs["dam_break", 1])
    for k in ("x", "y", "u", "v", "p"):
        assert rel_diff(a[k], b[k]) < 1e-6, k
    assert summary(runs["dam_break", 1])["ksp_iterations"]["mean"] > \
        summary(runs["whole_matrix_preconditioner", 1])["ksp_iterations"]["mean"]   # another preconditioner


def summary(d):
    return json.loads((d / "summary.json").read_text())


@pytest.mark.parametrize("ranks", [2, 3])
def test_rebalancing_happened(runs, ranks):
    s = summary(runs["rebalancing", ranks])
    assert s["rebalances"] >= 5
    assert sum(s["owned_per_rank"]["end"]["fluid"]) == s["particles_by_kind"]["fluid"]


def test_all_fluid_starts_in_one_slab(runs):
    s = summary(runs["fluid_in_one_slab", 3])
    fluid = s["owned_per_rank"]["start"]["fluid"]
    assert sorted(fluid)[:2] == [0, 0] and max(fluid) == s["particles_by_kind"]["fluid"]
    assert s["imbalance"] < 1.3  # balanced by work, not by water


def test_ranks_compiling_into_an_empty_numba_cache_together(tmp_path):
    """Two ranks start with an empty shared cache: both compile and write it, neither trips."""
    cache = tmp_path / "numba-cache"
    for attempt in range(2):  # cold cache, then warm cache
        r = mps_flume("run", os.path.join(CASES, "dam_break.toml"), "--out", tmp_path / f"o{attempt}",
                      "--set", "particles.l0=0.0146", "--end-time", "0.005", ranks=2,
                      env={"NUMBA_CACHE_DIR": str(cache)})
        assert r.returncode == 0, r.stderr
        assert list(cache.rglob("*.nbi")), "numba wrote no cache index"


def test_threads_give_the_same_run(runs, tmp_path):
    """NUMBA_NUM_THREADS=2 on one rank (not under mpirun, which binds a rank to one core): the rows
    are split among the threads in chunks that close up, and every row is summed by one thread, so
    the run is the same bit for bit as with one thread."""
    name, (case, *args) = "dam_break", RUNS["dam_break"]
    two = tmp_path / "two"
    r = mps_flume("run", os.path.join(CASES, case), "--out", two, *args, "--set", "output.interval=0.05",
                  "-ksp_rtol", "1e-12", env={"NUMBA_NUM_THREADS": "2"})
    assert r.returncode == 0, r.stderr
    assert summary(two)["threads_per_rank"] == min(2, len(os.sched_getaffinity(0)))
    assert summary(runs[name, 1])["threads_per_rank"] == 1
    a, b = last_snapshot(runs[name, 1]), last_snapshot(two)
    for k in ("x", "y", "u", "v", "p"):
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
