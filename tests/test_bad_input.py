"""Every class of bad input: one line `error: <file>: <key or flag>: why`, exit 2, no traceback and
nothing written (no output folder). `check` runs in-process; `run` (PETSc start-up, MPI) as a user
would, in subprocesses. The memory estimate is checked against the built scene."""
import os

import numpy as np
import pytest

from conftest import CASES, mps_flume
from mps_petsc.app import cli
from mps_petsc.case import budget
from mps_petsc.case.errors import CaseError
from mps_petsc.case.keys import Tables, Variant
from mps_petsc.case.load import load_case
from mps_petsc.case.schema import SCHEMA
from mps_petsc.particles import DUMMY, FLUID, WALL
from mps_petsc.scene.build import make_scene

DAM = os.path.join(CASES, "dam_break.toml")
FLUME = os.path.join(CASES, "flume_s30_T10.toml")
TANK = os.path.join(CASES, "hydrostatic.toml")
COARSE = ["--set", f"particles.l0={0.146 / 8}"]          # dam break at a/8: 658 particles


def one_line_error(rc, err, *fragments, mpirun=False):
    assert rc == 2, (rc, err)
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    ours = [s for s in lines if s.startswith("error: ")]
    assert len(ours) == 1, err
    if not mpirun:            # under mpirun, mpirun itself adds its notice of a non-zero exit
        assert len(lines) == 1, err
    for f in fragments:
        assert f in ours[0], (f, ours[0])
    return ours[0]


def check_in_process(capsys, *args):
    rc = cli.main(["check", *map(str, args)])
    out, err = capsys.readouterr()
    return rc, out, err


def edited(tmp_path, base, *edits):
    text = open(base).read()
    for old, new in edits:
        assert old in text, old           # a stale edit should fail loudly, not pass
        text = text.replace(old, new, 1)
    path = tmp_path / os.path.basename(base)
    path.write_text(text)
    return path


# (base case, text edits, --set overrides, fragments of the one line); all via `check`, in-process
CHECK = {
    "malformed toml": (DAM, [("[time]", "[time")], [], ["dam_break.toml: -:", "line"]),
    "missing file": (os.path.join(CASES, "missing.toml"), None, [], ["missing.toml: -:", "No such file"]),
    "unknown key": (DAM, [("dt = 0.0005", "dt = 0.0005\ndtt = 1")], [], ["time.dtt", "did you mean 'dt'?"]),
    "unknown section": (DAM, [("[output]", "[outptu]")], [], ["outptu: unknown section", "'output'"]),
    "unknown key --set": (DAM, None, ["mps.bta=0.9"], ["--set mps.bta", "did you mean 'beta'?"]),
    "wrong type, string": (DAM, [("dt = 0.0005", 'dt = "fast"')], [], ["time.dt", "expected a number, got string"]),
    "wrong type, bool": (DAM, None, ["probes.front=3"], ["probes.front", "expected a boolean, got integer 3"]),
    "wrong type, int": (DAM, None, ["output.probe_every=1.5"], ["output.probe_every", "expected an integer"]),
    "wrong type, table": (DAM, None, ["probes.gauge=3"], ["probes.gauge", "expected an array of tables"]),
    "nan in the file": (DAM, [("dt = 0.0005", "dt = nan")], [], ["time.dt", "must be finite, got nan"]),
    "inf by --set": (DAM, None, ["scene.tank_width=inf"], ["scene.tank_width", "must be finite, got inf"]),
    "-inf in a probe": (DAM, None, ['probes.pressure=[{name = "p", x = -inf, y = 0.1}]'],
                        ["probes.pressure[0].x", "must be finite"]),
    "negative": (DAM, None, ["physics.rho=-1000"], ["physics.rho", "must be > 0"]),
    "zero": (DAM, None, ["time.dt=0"], ["time.dt", "must be > 0"]),
    "column wider than the tank": (DAM, None, ["scene.column_width=0.6"],
                                   ["scene.tank_width", "must be > scene.column_width"]),
    "column above the walls": (DAM, None, ["scene.column_height=0.7"],
                               ["scene.wall_height", "must be >= scene.column_height"]),
    "flume water above the wall": (FLUME, None, ["scene.depth=2.4", "scene.wall_height=1.2"],
                                   ["scene.wall_height", "above the still water"]),
    "flume water above the piston": (FLUME, None, ["scene.depth=2.6"],
                                     ["scene.piston_height", "must be > scene.depth"]),
    "no water: too coarse": (DAM, None, ["particles.l0=0.05"], ["particles.l0", "gives only 2.92 particles"]),
    "piston into the beach": (FLUME, None, ["wavemaker.stroke=12"], ["wavemaker.stroke", "cut into the beach"]),
    "piston reaching the wall": (DAM, None, ["wavemaker.kind=piston", "wavemaker.stroke=0.6"],
                                 ["wavemaker.stroke", "reach the far wall"]),
    "piston with no stroke": (DAM, None, ["wavemaker.kind=piston"], ["wavemaker.stroke", "> 0 for a piston"]),
    "probe outside the tank": (DAM, [("x = 0.584", "x = 0.7")], [], ["probes.pressure[0].x", "outside the domain"]),
    "gauge outside the tank": (DAM, None, ['probes.gauge=[{name = "g", x = -0.1}]'],
                               ["probes.gauge[0].x", "outside the domain"]),
    "probe inside the beach": (FLUME, None, ['probes.pressure=[{name = "p", x = 30.0, y = 0.1}]'],
                               ["probes.pressure[0].y", "inside the beach", "0.6667 m"]),
    "front probe on a flume": (FLUME, None, ["probes.front=true"], ["probes.front", "only for scene kind"]),
    "too many steps": (DAM, None, ["time.dt=1e-12"], ["time.end", "1e+12 steps", "at most 1e+09"]),
    "more memory than any machine": (FLUME, None, ["particles.l0=1e-6"],
                                     ["particles.l0", "about 2.5e+13 particles need an estimated", "available"]),
    "uncountable particles": (FLUME, None, ["particles.l0=1e-300"], ["particles.l0", "too many particles"]),
}


@pytest.mark.parametrize("base, edits, sets, fragments", CHECK.values(), ids=CHECK.keys())
def test_check_refuses(tmp_path, capsys, base, edits, sets, fragments):
    path = edited(tmp_path, base, *edits) if edits else base
    args = [a for s in sets for a in ("--set", s)]
    rc, out, err = check_in_process(capsys, path, *args)
    line = one_line_error(rc, err, *fragments)
    assert line.startswith(f"error: {path}: ")
    assert out == ""


def _float_keys():
    """(scene kind, dotted key, --set text with {} for the value) for every float key of every
    section and scene kind, probe coordinates included."""
    out = []
    for section, spec in SCHEMA.items():
        for kind, keys in (spec.kinds.items() if isinstance(spec, Variant) else [(None, spec)]):
            for key, k in keys.items():
                if k.type is float:
                    out.append((kind, f"{section}.{key}", f"{section}.{key}={{}}"))
                elif isinstance(k.type, Tables):        # [[probes.pressure]] x, y; [[probes.gauge]] x
                    axes = [n for n, item in k.type.item.items() if item.type is float]
                    for axis in axes:
                        fields = ", ".join(f"{n} = {'{}' if n == axis else '0.1'}" for n in axes)
                        out.append((None, f"{section}.{key}[0].{axis}",
                                    f'{section}.{key}=[{{{{name = "p", {fields}}}}}]'))
    return out


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
@pytest.mark.parametrize("kind, key, text", _float_keys(), ids=[k for _, k, _ in _float_keys()])
def test_every_float_key_refuses_nan_and_inf(kind, key, text, value):
    base = {"tank": TANK, "dam_break": DAM, "flume": FLUME, None: DAM}[kind]
    with pytest.raises(CaseError) as e:
        load_case(base, [text.format(value)])
    assert e.value.key == key and e.value.why == f"must be finite, got {float(value)!r}"


def test_float_keys_are_all_covered():
    keys = {k for _, k, _ in _float_keys()}
    assert {"time.dt", "scene.slope", "mps.beta", "probes.pressure[0].y", "probes.gauge[0].x"} <= keys
    assert len(keys) >= 30


# ---------------------------------------------------------------- `run`: subprocesses

def test_run_bad_case_writes_nothing(tmp_path):
    out = tmp_path / "out"
    r = mps_flume("run", DAM, "--out", out, "--set", "scene.column_width=0.6")
    one_line_error(r.returncode, r.stderr, "scene.tank_width")
    assert not out.exists() and r.stdout == ""


@pytest.mark.parametrize("flags, fragments", [
    (["-ksp_rtol", "abc"], ["-ksp_rtol abc:", "Input string abc has no numeric value"]),
    (["-ksp_type", "nosuch"], ["-ksp_type nosuch:", "KSP type nosuch"]),
    (["-pc_type", "nosuch"], ["-pc_type nosuch:", "PC type nosuch"]),
    (["-pc_hypre_boomeramg_coarsen_type", "nosuch"], ["-pc_hypre_boomeramg_coarsen_type nosuch:", "falgout"]),
    (["-ksp_rtl", "1e-3"], ["-ksp_rtl 1e-3: unknown PETSc option", "did you mean -ksp_rtol?"]),
    (["-ksp_monitr", "-foo", "2"], ["-foo 2, -ksp_monitr: unknown PETSc options", "-ksp_monitor for -ksp_monitr"]),
    (["-pc_type", "gamg", "-mg_levels_ksp_typ", "cg"], ["-mg_levels_ksp_typ cg: unknown PETSc option"]),
    (["--set", "solver.options=-ksp_rtol 1e-6 -pc_type nosuch"], ["solver.options -pc_type nosuch:", "PC type"]),
], ids=["bad number", "bad ksp", "bad pc", "bad hypre choice", "unknown, close", "two unknown",
        "unknown gamg level option", "bad in solver.options"])
def test_bad_petsc_flag_refused_before_output(tmp_path, flags, fragments):
    out = tmp_path / "out"
    r = mps_flume("run", DAM, "--out", out, *COARSE, "--end-time", "0.001", *flags)
    line = one_line_error(r.returncode, r.stderr, *fragments)
    assert line.startswith(f"error: {DAM}: ")
    assert not out.exists() and r.stdout == ""


def test_legitimate_petsc_flags_pass(tmp_path):
    """Monitors, viewers, logging and -options_left are read later than setFromOptions, or by PETSc
    itself; PETSc's own -options_left report agrees that nothing went unused."""
    r = mps_flume("run", DAM, "--out", tmp_path / "o", *COARSE, "--end-time", "0.001",
                  "-pc_type", "gamg", "-mg_levels_ksp_type", "chebyshev", "-ksp_monitor", "-ksp_view",
                  "-ksp_converged_reason", "-log_view", f":{tmp_path / 'log.txt'}", "-options_left",
                  "-ksp_max_it", "200", "-ksp_error_if_not_converged")
    assert r.returncode == 0, r.stderr
    assert "There are no unused options" in r.stdout
    # monitor and reason of the run's 2 solves only: the dry solve's output is swallowed
    assert r.stdout.count("  0 KSP Residual norm") == 2 and r.stdout.count("Linear solve converged") == 2
    assert (tmp_path / "log.txt").exists()


def _out_path(tmp_path, how):
    (tmp_path / "file.txt").write_text("x")
    if how == "/proc":
        return "/proc/mps-flume-test/out"
    return tmp_path / "file.txt" / "out" if how == "under a file" else tmp_path / "file.txt"


@pytest.mark.parametrize("how, fragment", [("under a file", "cannot write there"),
                                           ("a file", "exists and is not a folder"),
                                           ("/proc", "cannot write there")])
def test_output_folder_that_cannot_be_written(tmp_path, how, fragment):
    out = _out_path(tmp_path, how)
    before = sorted(os.listdir(tmp_path))
    r = mps_flume("run", DAM, "--out", out, *COARSE, "--end-time", "0.001")
    one_line_error(r.returncode, r.stderr, f"--out {out}", fragment)
    assert sorted(os.listdir(tmp_path)) == before and (tmp_path / "file.txt").read_text() == "x"
    assert not os.path.exists("/proc/mps-flume-test")


def test_not_utf8(tmp_path, capsys):
    path = tmp_path / "bin.toml"
    path.write_bytes(open(DAM, "rb").read().replace(b"a = 0.146 m", b"a = 0.146 \xff m"))
    rc, _, err = check_in_process(capsys, path)
    one_line_error(rc, err, f"{path}: -:", "not UTF-8")


def test_run_refuses_more_memory_than_available(tmp_path):
    r = mps_flume("run", FLUME, "--out", tmp_path / "o", "--set", "particles.l0=1e-6")
    one_line_error(r.returncode, r.stderr, "particles.l0", "available")
    assert not (tmp_path / "o").exists()


def test_too_many_ranks_every_rank_exits_2_one_line(tmp_path):
    # the dam break at a/8: 32 + 2 x 5 lattice columns, halo 6 columns: at most 3 ranks
    r = mps_flume("run", DAM, "--out", tmp_path / "o", *COARSE, "--end-time", "0.001", ranks=5)
    one_line_error(r.returncode, r.stderr, "mpi ranks", "5 ranks for 42 lattice columns", "use at most 3",
                   mpirun=True)
    assert not (tmp_path / "o").exists() and r.stdout == ""


def test_rank_limit_rule():
    case = load_case(DAM, ["particles.l0=0.01825"])
    # halo: re = 4 l0, and 1 l0 for owner and ghost each between halo builds
    assert budget.counts(case)["columns"] == 42 and budget.halo_columns(case) == 6
    assert budget.max_ranks(case) == 3
    with pytest.raises(CaseError) as e:
        budget.refuse_ranks(case, DAM, 4)
    assert e.value.key == "mpi ranks"
    budget.refuse_ranks(case, DAM, 3)
    # the seed flume at l0 = 0.02 m: 2010 columns, 167 ranks
    assert budget.max_ranks(load_case(FLUME)) == 167


# ---------------------------------------------------------------- the estimate itself

def built_counts(case):
    s = make_scene(case)
    ix, iy = np.meshgrid(s.column_ix(), s._rows(), indexing="ij")
    k = s.classify(ix, iy)
    return {"fluid": int((k == FLUID).sum()), "wall": int((k == WALL).sum()),
            "dummy": int((k == DUMMY).sum()), "lattice": k.size, "columns": ix.shape[0]}


@pytest.mark.parametrize("path, sets", [
    (DAM, ["particles.l0=0.00365"]), (TANK, ["particles.l0=0.0125", "particles.wall_layers=3"]),
    (FLUME, ["particles.l0=0.05"]), (os.path.join(CASES, "flume_s50_T10.toml"), ["particles.l0=0.1"]),
    (FLUME, ["particles.l0=0.1", "scene.flat_length=0", "scene.slope=5", "wavemaker.kind=none", "mps.re_laplacian=2.1"]),
    (FLUME, ["particles.l0=0.1", "scene.basin_length=2.0"]),
    (FLUME, ["particles.l0=0.05", "scene.basin_length=0.6", "particles.wall_layers=3", "scene.wall_height=1.2"]),
    (FLUME, ["particles.l0=0.1", "scene.basin_length=1.0", "scene.flat_length=40", "mps.re_density=2.1",
             "mps.re_laplacian=2.1"]),
    (FLUME, ["particles.l0=0.1", "scene.basin_length=0.8", "particles.wall_layers=3", "mps.re_density=2.0",
             "mps.re_laplacian=2.0", "scene.flat_length=25"]),   # the two walls' bands overlap: 2 w > L
])
def test_particle_estimate_matches_the_built_scene(path, sets):
    case = load_case(path, sets)
    est, got = budget.counts(case), built_counts(case)
    # the fluid over a beach is its area; the staircase's rounding may shift half a particle per wet
    # beach column (5 of 255 on the steep 1/5 beach at l0 = 0.1), everything else is exact
    slack = 0.5 * case["scene"].get("depth", 0) * case["scene"].get("slope", 0) / case["particles"]["l0"]
    for k, v in got.items():
        assert est[k] == pytest.approx(v, abs=(slack if k == "fluid" else 0) + 1e-6), k


def test_memory_estimate_at_a_point_it_was_not_fitted_at():
    """The solver's bytes per nonzero (HYPRE_NNZ) were fitted by least squares on two 1-rank runs (the
    dam break at 21,660 particles and this flume at 74,175); the flume's rank 0 on 2 ranks is not one
    of them: measured peak RSS 305 MB (docs/performance.md, Memory; the model was -3.1 %). Within 5 %:
    the solver's share there is 38 MB, and doubling or halving it would read +9 % or -9 %."""
    case = load_case(FLUME)
    one, two = budget.memory(case), budget.memory(case, 2)
    assert one["particles"] == 74175
    assert budget.neighbours_within(4.0) == 48 and budget.neighbours_within(2.1) == 12   # lattice counts
    assert two["rank0"] == pytest.approx(305e6, rel=0.05)
    assert two["rank0"] < one["rank0"] and two["total"] > one["total"]   # each rank has its own baseline
