"""Stability at the extremes (coarse and fast; the slower figures are in run/stability): time steps at
and past the Courant and viscous limits, the adaptive step, the coarsest and a fine lattice, the
kernel radius and beta near their bounds, loose and failing solvers, a minute of still water, a
violent impact, and NaN/Inf caught in the step they appear. A failure must be exit 3 with the step,
time and particle, and readable outputs; never a NaN written silently, a traceback or a hang."""
import json
import math
import os

import h5py
import numpy as np
import pytest

from conftest import CASES, mps_flume
from dam_break_reference import impact_mean_pressure, martin_moyce_arrival, surge_stagnation_pressure
from mps_petsc.output.probes import read_probes

RHO, G = 1000.0, 9.81
TANK = os.path.join(CASES, "hydrostatic.toml")
DAM = os.path.join(CASES, "dam_break.toml")
DEPTH = 0.5
P_BOTTOM = RHO * G * DEPTH                    # 4905 Pa under the 0.5 m of still water
FREE_FALL = math.sqrt(2 * G * DEPTH)          # 3.13 m/s, the speed scale of the tank
A = 0.146                                     # dam-break column width
DAM_COARSE = ["--set", f"particles.l0={A / 8}"]
DAM_SPEED = math.sqrt(2 * G * 2 * A)          # the scene's expected speed, sqrt(2 g 2a) = 2.39 m/s
TANK_COARSE = ["--set", "particles.l0=0.05", "--set", "time.dt=0.005"]


def run(out, case, *args, ranks=None):
    r = mps_flume("run", case, "--out", out, *args, ranks=ranks)
    assert "Traceback" not in r.stderr, r.stderr
    return r


def summary(out):
    return json.loads((out / "summary.json").read_text())


def wall_error(out, after=0.5):
    """Mean force per metre on the tank's right wall over rho g h^2 / 2, minus 1: the hydrostatic load a
    wall designer reads (the floor probe averages over 4 l0 above the floor and reads low)."""
    d = read_probes(out / "probes.h5")
    return float(d["force"]["Fx"][d["time"] >= after].mean() / (P_BOTTOM * DEPTH / 2) - 1)


def one_line_exit_2(r, out, *fragments):
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    assert not out.exists()


def clean_failure(r, out, *fragments):
    """Exit 3, one `error: step N, t = ... s` line naming the cause, and readable, finite outputs."""
    assert r.returncode == 3, (r.returncode, r.stderr)
    line = [s for s in r.stderr.splitlines() if s.startswith("error: ")]
    assert len(line) == 1, r.stderr
    assert line[0].startswith("error: step ") and ", t = " in line[0], line[0]
    for f in fragments:
        assert f in line[0], (f, line[0])
    s = summary(out)
    assert s["status"] == "failed" and s["error"] in line[0]
    d = read_probes(out / "probes.h5")
    assert d["time"].size >= 1
    for series in list(d["pressure"].values()) + list(d["eta"].values()):
        assert np.isfinite(series).all()           # nothing non-finite reached the records
    with h5py.File(out / "particles.h5") as f:
        assert len(f["snapshots"]) >= 1
    return line[0], s


# --- time steps at and past the limits ---------------------------------------------------------

def test_fixed_dt_past_the_courant_limit_is_refused(tmp_path):
    # dt = 0.01 s at l0 = a/8: Courant 2.39 * 0.01 / 0.01825 = 1.31 at the expected speed
    out = tmp_path / "o"
    r = run(out, DAM, *DAM_COARSE, "--set", "time.dt=0.01", "--end-time", "0.1")
    one_line_exit_2(r, out, "dam_break.toml: time.dt:", "Courant number 1.31 > 1", "time.adaptive")


def test_fixed_dt_just_under_the_courant_limit_never_writes_nan(tmp_path):
    """Courant 0.99 at the expected speed is accepted; the collapsing column's foot then goes faster
    than the scene's estimate (measured: Courant 1.72 at step 11), and the run stops on the step a
    particle first crosses l0, with finite records, before anything turns non-finite."""
    dt = 0.99 * (A / 8) / DAM_SPEED
    r = run(tmp_path, DAM, *DAM_COARSE, "--set", f"time.dt={dt}", "--end-time", "0.5")
    line, s = clean_failure(r, tmp_path, "particle moved more than l0 in one step", "> 1", "particle ")
    assert 1 < s["max_courant"] < 2 and "nan" not in line.lower()


def test_viscous_limit(tmp_path):
    l0, nu = A / 8, 1.0
    limit = 0.125 * l0**2 / nu                      # 4.2e-5 s, below the default dt 5e-4 s
    out = tmp_path / "fixed"
    one_line_exit_2(run(out, DAM, *DAM_COARSE, "--set", f"physics.nu={nu}", "--end-time", "0.01"), out,
                    "time.dt:", "viscous limit 0.125 l0^2/nu = 4.16e-05 s")
    # adaptive: the same case runs, every step under the viscous limit
    out = tmp_path / "adaptive"
    r = run(out, DAM, *DAM_COARSE, "--set", f"physics.nu={nu}", "--set", "time.adaptive=true", "--end-time", "0.005")
    assert r.returncode == 0, r.stderr
    s = summary(out)
    assert s["end_time"] == pytest.approx(0.005) and s["dt_mean"] <= limit * (1 + 1e-9)
    assert s["steps"] <= math.ceil(0.005 / limit) + 10    # and not much smaller than it
    # a viscous limit 1000 times below time.dt: a clean stop at the first step, saying why
    out = tmp_path / "floor"
    r = run(out, DAM, *DAM_COARSE, "--set", "physics.nu=1000", "--set", "time.adaptive=true", "--end-time", "0.01")
    clean_failure(r, out, "step 1, t = 0.00000 s", "below 0.001 of time.dt", "viscous limit", "physics.nu")


@pytest.fixture(scope="module")
def adaptive_dam(tmp_path_factory):
    """The dam break with adaptive steps and time.dt = 0.01 s (probe rows every 0.01 s): a time.dt the
    fixed scheme refuses (Courant 1.31); and time.dt = 0.5 s, ~500 times the step the run-up allows
    (its fastest particle, 3.7 m/s at 0.29 s, asks for 0.98 ms: under the 1 ms floor of time.dt = 1 s)."""
    out = {}
    for dt in ("0.01", "0.5"):
        d = tmp_path_factory.mktemp(f"adaptive{dt}")
        r = run(d, DAM, *DAM_COARSE, "--set", "time.adaptive=true", "--set", f"time.dt={dt}", "--end-time", "1.0")
        assert r.returncode == 0, r.stderr
        out[dt] = d
    return out


# courant_max bounds the Courant number at the fastest speed of the last step plus g dt; the dam's
# foot accelerates at about 2 g in the first steps of the collapse (measured v_end / (v + g dt) up
# to 1.36), so the Courant number at the end of a step overshoots: by 1.11 (time.dt 0.01 s), 1.24
# (0.1 s), 1.31 (1 s) at a/8 and 1.40 at a/16; impacts later add up to 1.19. 1.5 covers them.
COURANT_MARGIN = 1.5


@pytest.mark.parametrize("dt", ["0.01", "0.5"])
def test_adaptive_dt_keeps_the_courant_number(adaptive_dam, dt):
    s = summary(adaptive_dam[dt])
    assert 0.18 <= s["max_courant"] <= 0.2 * COURANT_MARGIN     # it follows the target, not time.dt
    assert s["end_time"] == pytest.approx(1.0, abs=1e-12)
    # C = 0.2 at the run-up's 3.7 m/s is a 1.0 ms step (split to land on the probe rows: down to 0.86 ms);
    # on average the surge is slower. The floor (1e-3 time.dt, 0.5 ms at time.dt = 0.5 s) bounds the step
    # the Courant number asks for, before that split (a run whose step falls under it stops), so the
    # split step is what dt_min is held to here
    assert 0.5 * 0.2 * (A / 8) / 3.6 < s["dt_min"] and s["dt_mean"] < 0.2 * (A / 8) / 1.0


def test_adaptive_dt_probe_rows_are_uniform(adaptive_dam):
    t = read_probes(adaptive_dam["0.01"] / "probes.h5")["time"]
    assert t.size == 101
    assert np.abs(t - 0.01 * np.arange(101)).max() < 1e-12
    assert read_probes(adaptive_dam["0.5"] / "probes.h5")["time"].tolist() == [0.0, 0.5, 1.0]


def test_dt_floor_is_a_clean_error_not_a_hang(tmp_path):
    # g = 1e8 m/s^2: the column falls at km/s within a few steps, dt must collapse below 1e-3 time.dt
    r = run(tmp_path, DAM, *DAM_COARSE, "--set", "physics.g=1e8", "--set", "time.adaptive=true", "--end-time", "0.1")
    line, s = clean_failure(r, tmp_path, "the adaptive time step would fall to", "below 0.001 of time.dt",
                            "fastest particle")
    assert s["steps"] < 100 and s["wall_time_s"] < 10


# --- resolution, kernel radius, beta -----------------------------------------------------------

def test_coarsest_lattice_holds_hydrostatic_pressure(tmp_path):
    # 4 particles over the depth (the schema's minimum): l0 = 0.125 m
    r = run(tmp_path, TANK, "--set", "particles.l0=0.125", "--set", "time.dt=0.01", "--end-time", "5")
    assert r.returncode == 0, r.stderr
    assert abs(wall_error(tmp_path)) < 0.10        # measured +5.5 % (stabilized +19 %, pmin +46 %)
    s = summary(tmp_path)
    assert s["max_speed"] < 0.2 * FREE_FALL        # measured 0.36 m/s = 0.12 sqrt(2 g h) (stabilized 0.73)


def test_fine_lattice_short_run(tmp_path):
    # 50 particles over the depth, 6150 particles on 2 ranks, 0.2 s
    r = run(tmp_path, TANK, "--set", "particles.l0=0.01", "--end-time", "0.2", "--set", "output.interval=0.1", ranks=2)
    assert r.returncode == 0, r.stderr
    d = read_probes(tmp_path / "probes.h5")
    settled = d["time"] >= 0.1                     # after the start-up fall of about one l0
    f = d["force"]["Fx"][settled] / (P_BOTTOM * DEPTH / 2)
    assert abs(f.mean() - 1) < 0.02                # wall force, measured -1.2 %
    assert np.abs(f - 1).max() < 0.03              # every sample: measured -1.8 .. -0.9 %
    assert summary(tmp_path)["max_speed"] < 0.15 * FREE_FALL     # measured 0.30 m/s


def test_re_of_one_l0_is_refused(tmp_path):
    # the nearest neighbours sit at l0, where w = re/r - 1 = 0: n0 = 0 and lambda = 0/0 (was NaN at step 1)
    out = tmp_path / "o"
    one_line_exit_2(run(out, TANK, "--set", "mps.re_laplacian=1.0"), out, "mps.re_laplacian:", "(1.0, 10.0]", "n0 = 0")


def test_re_density_2_1_blows_up_in_still_water_cleanly(tmp_path):
    """The known instability (README): with re_density = 2.1 l0 at l0 = 0.02 m the pressure
    oscillation grows until particles are thrown faster than l0 per step, within 0.15 s."""
    # the pmin scheme's blow-up (the stabilized scheme holds here: wall force +6 % over 0.5 s)
    r = run(tmp_path, TANK, "--set", "mps.re_density=2.1", "--set", "mps.scheme=pmin", "--end-time", "0.5", ranks=2)
    line, s = clean_failure(r, tmp_path, "after the correction", "particle moved more than l0 in one step",
                            "Courant number", "particle ")
    assert s["end_time"] < 0.15 and s["ranks"] == 2


def test_re_density_1_5_fails_cleanly(tmp_path):
    # 8 neighbours within 1.5 l0: the number density cannot hold the lattice, it collapses in a few steps
    # the pmin scheme's blow-up row (the stabilized scheme holds here: wall force +2.5 % over 0.5 s)
    r = run(tmp_path, TANK, *TANK_COARSE, "--set", "mps.re_density=1.5", "--set", "mps.scheme=pmin", "--end-time", "0.5")
    line, s = clean_failure(r, tmp_path, "particle ")
    assert s["end_time"] < 0.1


@pytest.mark.parametrize("re, lo, hi", [
    # the wall force over 10 particles of depth: measured +3.8-3.9 % (2.1 l0), +2.8 % (6 l0), +5.0 % (8 l0)
    (2.1, 0.01, 0.07),
    (6.0, 0.0, 0.06),
    (8.0, 0.02, 0.09),
])
def test_wide_and_narrow_radii_hydrostatic(tmp_path, re, lo, hi):
    r = run(tmp_path, TANK, *TANK_COARSE, "--set", f"mps.re_density={re}", "--set", f"mps.re_laplacian={re}",
            "--end-time", "2")
    assert r.returncode == 0, r.stderr
    assert lo < wall_error(tmp_path) < hi
    assert summary(tmp_path)["max_speed"] < 0.3 * FREE_FALL


@pytest.mark.parametrize("beta, tol", [(0.9, 0.02), (0.99, 0.04), (0.999, 0.04)])   # measured -1.1, +2.0, +1.2 %
def test_beta_near_its_upper_bound_holds_hydrostatic(tmp_path, beta, tol):
    r = run(tmp_path, TANK, *TANK_COARSE, "--set", f"mps.beta={beta}", "--end-time", "2")
    assert r.returncode == 0, r.stderr
    assert abs(wall_error(tmp_path)) < tol


def test_low_beta_fails_cleanly(tmp_path):
    """beta = 0.8: the surface row (n / n0 about 0.8 at re = 4 l0) is solved as interior water
    with a large deficit, pulls the water apart, and the run stops within 0.1 s (the pmin scheme; the
    stabilized scheme's relaxed source takes 0.105 s to the same end, a diverged solve)."""
    r = run(tmp_path, TANK, *TANK_COARSE, "--set", "mps.beta=0.8", "--set", "mps.scheme=pmin", "--end-time", "0.5")
    line, s = clean_failure(r, tmp_path)
    assert s["end_time"] < 0.1


# --- the pressure solver ----------------------------------------------------------------------

def test_loose_ksp_tolerance_keeps_hydrostatic_pressure(tmp_path):
    r = run(tmp_path, TANK, *TANK_COARSE, "--end-time", "2", "-ksp_rtol", "1e-3")
    assert r.returncode == 0, r.stderr
    s = summary(tmp_path)
    assert s["solver"].endswith("rtol=0.001")
    # warm-started from the last pressure, 3.1 iterations a step instead of 9.9 at rtol 1e-8 (one
    # free-surface row leaves CG more to do than three did: 1.7 against 4.6 with the stabilized scheme)
    assert s["ksp_iterations"]["mean"] < 5
    assert abs(wall_error(tmp_path)) < 0.04        # wall force, measured +2.2 %


def test_failed_preconditioner_stops_cleanly(tmp_path):
    # LU without shifts, every pivot below 1e10 counted as zero: the factorization fails at step 1
    r = run(tmp_path, TANK, *TANK_COARSE, "--end-time", "0.1",
            "-pc_type", "lu", "-pc_factor_shift_type", "none", "-pc_factor_zeropivot", "1e10")
    line, s = clean_failure(r, tmp_path, "step 1, t = 0.00500 s", "cg+lu", "DIVERGED_PC")
    assert read_probes(tmp_path / "probes.h5")["time"].tolist() == [0.0]


def test_petsc_error_inside_the_solve_stops_cleanly(tmp_path):
    # PETSc has no parallel ICC: KSPSolve raises at the first step of a 2-rank run
    r = run(tmp_path, TANK, *TANK_COARSE, "--end-time", "0.1", "-pc_type", "icc", ranks=2)
    clean_failure(r, tmp_path, "step 1, t = 0.00500 s", "cg+icc", "PETSc error")


def test_unknown_solver_type_is_bad_input(tmp_path):
    out = tmp_path / "o"
    one_line_exit_2(run(out, TANK, *TANK_COARSE, "-pc_type", "bogus"), out, "-pc_type bogus: Unable to find requested PC type bogus")


# --- long still water, violent impact -----------------------------------------------------------

def test_a_minute_of_still_water(tmp_path):
    """60 s of the tank at l0 = 0.05 m (10 particles over the depth), dt = 0.01 s: the lattice keeps
    rearranging (speeds of order sqrt(g l0) = 0.7 m/s at most) but nothing grows and nothing leaves."""
    r = run(tmp_path, TANK, "--set", "particles.l0=0.05", "--set", "time.dt=0.01", "--end-time", "60",
            "--set", "output.interval=5")
    assert r.returncode == 0, r.stderr
    s = summary(tmp_path)
    assert s["steps"] == 6000
    assert s["max_speed"] < 0.25 * FREE_FALL       # measured 0.60 m/s = 0.19 sqrt(2 g h)
    # wall force, measured -2.6 % (the stabilized scheme +0.5 %, of which +1-2 % was the dry wall rows
    # above the water pushing: docs/validation.md, "The wall above the water")
    assert abs(wall_error(tmp_path, after=10)) < 0.035
    with h5py.File(tmp_path / "particles.h5") as f:
        snaps = [f["snapshots"][k] for k in sorted(f["snapshots"])]
        assert len(snaps) == 13
        for g in snaps:
            fluid = g["kind"][:] == 0
            x, y, u, v = (g[k][:][fluid] for k in "xyuv")
            assert fluid.sum() == s["particles_by_kind"]["fluid"]
            assert x.min() > 0 and x.max() < 1.0 and y.min() > 0 and y.max() < DEPTH + 0.05
        # still moving at the end, but no faster than at the start: rms 0.09 m/s at 5 s, 0.07 at 60 s
        assert np.sqrt(np.mean(u * u + v * v)) < 0.05 * FREE_FALL


@pytest.fixture(scope="module")
def impact(tmp_path_factory):
    out = tmp_path_factory.mktemp("impact")
    r = run(out, DAM, *DAM_COARSE, "--end-time", "1.0", "--set", "output.interval=0.25")
    assert r.returncode == 0, r.stderr
    return out


def test_violent_impact_wall_pressure(impact):
    """The surge hits the far wall at 0.28 s; the wall probe (0.02 m up) is finite throughout, reads the
    surge's stagnation pressure over the impact and, once wet, its 0.1 s mean stays above half the
    pressure under the settled depth a/2."""
    d = read_probes(impact / "probes.h5")
    t, p, front = d["time"], d["pressure"]["wall"], d["front"]
    assert t.size == 2001 and np.isfinite(p).all() and np.isfinite(front).all()
    hit = t[np.argmax(front >= 4 * A - 1e-9)]
    assert abs(hit - martin_moyce_arrival()) < 0.025       # 0.272 s from Martin & Moyce's front record
    # dry until the surge is within 2 re of it (the wall particles it reads are wet within re of water)
    assert np.all(p[front < 4 * A - 2 * 4 * A / 8] == 0.0)
    # the impact itself, not its spikes (one sample reached 68 kPa): the mean over the first 0.1 s is
    # the front's stagnation pressure rho U^2 / 2 = 2.77 kPa (Martin & Moyce's speed) within -40 %/+50 %;
    # measured 2.89 kPa at a/8 (2.27 kPa at a/10, tests/test_physics.py)
    arrival, impact_mean = impact_mean_pressure(d)
    assert arrival == hit
    assert 0.6 < impact_mean / surge_stagnation_pressure() < 1.5, impact_mean
    k = 200                                        # 0.1 s of rows
    mean = np.convolve(p, np.ones(k) / k, mode="valid")
    after = t[:mean.size] >= hit
    settled = RHO * G * (A / 2 - 0.02)             # 520 Pa; measured minimum of the 0.1 s mean 546 Pa
    assert mean[after].min() > 0.5 * settled
    s = summary(impact)
    assert s["max_courant"] < 0.2 and s["status"] == "ok"


# --- NaN/Inf caught in the step they appear -----------------------------------------------------

def _simulation(viscosity):
    from mps_petsc.case.load import load_case
    from mps_petsc.simulation.step import Simulation
    case = load_case(TANK, ["particles.l0=0.05", "time.dt=0.005", f"physics.viscosity={str(viscosity).lower()}"])
    sim = Simulation(case)
    for _ in range(3):
        sim.step()
    return sim


@pytest.mark.parametrize("field, value", [("u", np.nan), ("v", np.inf), ("y", np.nan)])
def test_non_finite_value_named_in_its_step(field, value):
    from mps_petsc.particles import FLUID
    from mps_petsc.simulation.errors import RunError
    sim = _simulation(viscosity=False)
    P = sim.parts
    n = P.n_owned
    i = np.flatnonzero(P.kind[:n] == FLUID)[57]
    gid = int(P.gid[i])
    P.a[field][i] = value
    with pytest.raises(RunError) as e:
        sim.step()
    assert str(e.value).startswith(f"step 4, t = 0.02000 s, after the explicit step: non-finite value: "
                                   f"particle {gid} at ")
    assert sim.step_no == 3


def test_non_finite_velocity_with_viscosity_is_caught_within_one_radius():
    """With viscosity the NaN reaches the neighbours within re_laplacian in the same step (through
    the viscous term); the particle named is the injected one or one of those."""
    from mps_petsc.particles import FLUID
    from mps_petsc.simulation.errors import RunError
    sim = _simulation(viscosity=True)
    P = sim.parts
    n = P.n_owned
    i = np.flatnonzero(P.kind[:n] == FLUID)[57]
    x0, y0 = P.x[i], P.y[i]
    P.u[i] = np.nan
    gids, x, y = P.gid[:n].copy(), P.x[:n].copy(), P.y[:n].copy()
    with pytest.raises(RunError) as e:
        sim.step()
    msg = str(e.value)
    assert msg.startswith("step 4, t = 0.02000 s, after the explicit step: non-finite value: particle ")
    named = int(msg.split("particle ")[1].split()[0])
    j = np.flatnonzero(gids == named)[0]
    assert np.hypot(x[j] - x0, y[j] - y0) <= sim.re_l
