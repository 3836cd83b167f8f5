"""The command line: clear one-line errors with exit 2 and nothing written; failed runs exit 3."""
import json
import os

import pytest

from conftest import CASES, mps_flume
from mps_petsc.output.probes import read_probes

DAM = os.path.join(CASES, "dam_break.toml")
COARSE = ["--set", f"particles.l0={0.146 / 8}"]


def one_line_error(r, *fragments):
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("error: ")
    assert "Traceback" not in r.stderr
    for f in fragments:
        assert f in lines[0], (f, lines[0])


@pytest.mark.parametrize("args, fragments", [
    (["--set", "mps.beta=1.5"], ["dam_break.toml: mps.beta:", "(0, 1)"]),
    (["--set", "particles.l0=-1"], ["particles.l0:", "> 0"]),
    (["--set", "mps.re_density=0.5"], ["mps.re_density:", "re < l0"]),
    (["--set", "time.dt=0"], ["time.dt:"]),
    (["--set", "time.dtt=1"], ["--set time.dtt", "unknown key"]),
    (["--set", "nonsense"], ["--set nonsense"]),
    (["--set", "mps.gradient=best"], ["mps.gradient:", "'pmin'"]),
    (["--end-time", "soon"], ["--end-time"]),
    (["--bogus"], ["--bogus"]),
])
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, args, fragments):
    out = tmp_path / "out"
    r = mps_flume("run", DAM, "--out", out, *args)
    one_line_error(r, *fragments)
    assert not out.exists()


def test_bad_case_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(open(DAM).read().replace("[time]", "[time]\nspeed = 3"))
    r = mps_flume("check", bad)
    one_line_error(r, f"{bad}: time.speed: unknown key")
    bad.write_text("[case\nname=1")
    one_line_error(mps_flume("check", bad), f"{bad}: -:")
    one_line_error(mps_flume("check", tmp_path / "missing.toml"), "missing.toml")


def test_probe_outside_domain(tmp_path):
    bad = tmp_path / "probe.toml"
    bad.write_text(open(DAM).read().replace("x = 0.584", "x = 0.7"))
    one_line_error(mps_flume("run", bad, "--out", tmp_path / "o"), "probes.pressure[0].x", "outside the domain")
    assert not (tmp_path / "o").exists()


def test_non_empty_out_is_refused(tmp_path):
    (tmp_path / "keep.txt").write_text("mine")
    one_line_error(mps_flume("run", DAM, "--out", tmp_path, *COARSE, "--end-time", "0.001"), "not empty", "--overwrite")
    assert sorted(os.listdir(tmp_path)) == ["keep.txt"]


def test_check_reports_counts_and_constants():
    r = mps_flume("check", DAM, "--set", "mps.re_density=2.1")
    assert r.returncode == 0, r.stderr
    assert "n0 = 6.5397" in r.stdout and "lambda = 3.7071 l0^2" in r.stdout
    assert "2000 steps" in r.stdout and "courant" in r.stdout
    assert "fluid 800" in r.stdout  # 20 x 40 particles at l0 = a/20


def test_run_writes_outputs_and_petsc_flags_reach_petsc(tmp_path):
    r = mps_flume("run", DAM, "--out", tmp_path, *COARSE, "--end-time", "0.01",
                  "-pc_type", "gamg", "-ksp_monitor")
    assert r.returncode == 0, r.stderr
    assert "KSP Residual norm" in r.stdout  # -ksp_monitor was honoured
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["solver"].startswith("cg+gamg") and s["steps"] == 20 and s["ranks"] == 1
    assert set(s["phase_seconds"]) == {"neighbors", "assembly", "solve", "halo", "probes", "other"}
    assert s["ksp_iterations"]["max"] >= 1
    for name in ("probes.h5", "particles.h5", "particles.xdmf"):
        assert (tmp_path / name).exists()
    d = read_probes(tmp_path / "probes.h5")
    assert len(d["time"]) == 21 and set(d["pressure"]) == {"wall"} and d["front"] is not None


def test_solver_failure_exits_3_with_readable_outputs(tmp_path):
    r = mps_flume("run", DAM, "--out", tmp_path, *COARSE, "--end-time", "0.01",
                  "-ksp_max_it", "1", "-ksp_rtol", "1e-14")
    assert r.returncode == 3, r.stderr
    assert "step 1, t = 0.00050 s" in r.stderr and "DIVERGED_MAX_IT" in r.stderr
    assert "Traceback" not in r.stderr
    assert len(read_probes(tmp_path / "probes.h5")["time"]) == 1
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "failed"


def test_time_step_past_the_courant_limit_is_refused_before_the_run(tmp_path):
    # g = 1e300 m/s^2 gives an expected speed that crosses l0 in far less than one step
    r = mps_flume("run", DAM, "--out", tmp_path / "o", *COARSE, "--end-time", "0.01", "--set", "physics.g=1e300")
    one_line_error(r, "dam_break.toml: time.dt:", "Courant number", "time.adaptive")
    assert not (tmp_path / "o").exists()
