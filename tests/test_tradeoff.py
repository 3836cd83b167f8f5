"""The tradeoff sweep (Pareto logic, outputs, one real mini sweep), presets' merge order, and the
observed-order arithmetic of run/convergence."""
import csv
import math
import os

import pytest

from conftest import CASES, mps_flume
from figures import check_png
from mps_petsc.case import presets
from mps_petsc.tools import tradeoff
from mps_petsc.case.load import load_case
from mps_petsc.tools.convergence import observed_order
from mps_petsc.scene.build import make_scene

DAM = os.path.join(CASES, "dam_break.toml")
FLUME = os.path.join(CASES, "flume_s30_T10.toml")


def test_pareto_front_of_a_hand_example():
    pts = {"F": (0.5, 0.9), "A": (1, 0.5), "B": (2, 0.3), "C": (3, 0.4), "D": (4, 0.1), "E": (5, 0.1),
           "G": (2, 0.3)}
    names = list(pts)
    front = {names[i] for i in tradeoff.pareto([pts[n] for n in names])}
    # C is beaten by B (faster and better), E by D (as good, faster); B and G tie, neither beats the other
    assert front == {"F", "A", "B", "G", "D"}
    # with a tie tolerance, a faster row whose error is the same to 1 % beats the slower one
    assert tradeoff.pareto([(1.0, 0.01005), (2.0, 0.01)], tie=0.01) == [0]
    assert tradeoff.pareto([(1.0, 0.0102), (2.0, 0.01)], tie=0.01) == [0, 1]
    assert tradeoff.pareto([(1.0, 0.01), (1.0, 0.01)], tie=0.01) == [0, 1]


def _row(scenario, label, wall, **kw):
    base = {"scenario": scenario, "label": label, "l0": 0.1, "courant": 0.16, "dt": 0.005, **tradeoff.BASE,
            "ranks": 2, "end_time": 1.0, "status": "ok", "wall_s": wall, "particles": 100, "steps": 10,
            "ms_per_step": 100 * wall, "ksp_mean": 5.0, "ksp_max": 6}
    return {**base, **kw}


def test_outputs_of_synthetic_rows(tmp_path):
    rows = [
        _row("hydrostatic", "base", 10.0, hydro_err=0.004),
        _row("hydrostatic", "fast", 5.0, hydro_err=-0.006),
        _row("hydrostatic", "slow and worse", 20.0, hydro_err=0.01),
        _row("hydrostatic", "blew up", 1.0, status="failed", note="step 40, t = 0.08 s: NaN"),
        _row("flume", "coarse", 50.0, impulsive_pa=4000.0, standing_pa=4500.0),
        _row("flume", "fine", 400.0, l0=0.05, impulsive_pa=5000.0, standing_pa=6000.0),
        _row("flume", "coarse loose", 40.0, impulsive_pa=3000.0, standing_pa=4400.0),
    ]
    out = tradeoff.write_outputs(rows, str(tmp_path))
    by = {r["label"]: r for r in out}
    assert by["fine"]["reference"] == "yes" and by["fine"]["error"] is None
    assert by["coarse"]["impulsive_vs_finest"] == pytest.approx(-0.2)
    assert by["coarse"]["standing_vs_finest"] == pytest.approx(-0.25)
    assert by["coarse"]["error"] == pytest.approx(0.25)
    assert by["coarse loose"]["error"] == pytest.approx(0.4)
    assert [r["label"] for r in out if r.get("pareto") == "yes"] == ["base", "fast", "coarse", "coarse loose"]
    assert by["blew up"]["error"] is None and not by["blew up"].get("pareto")

    with open(tmp_path / "tradeoff.csv") as f:
        back = list(csv.DictReader(f))
    assert tuple(back[0]) == tradeoff.COLUMNS and len(back) == len(rows)
    assert back[3]["status"] == "failed" and "NaN" in back[3]["note"] and back[3]["error"] == ""
    assert float(back[1]["hydro_err"]) == pytest.approx(-0.006)
    again = tradeoff.read_csv(str(tmp_path / "tradeoff.csv"))
    assert again[0]["warm_start"] is True and again[0]["ranks"] == 2

    md = (tmp_path / "tradeoff.md").read_text()
    assert "| fast |" in md and "failed: step 40, t = 0.08 s: NaN" in md
    assert "fine (reference)" in md
    assert "Pareto front, fastest first: fast (5.0 s, 0.60 %); base (10.0 s, 0.40 %)" in md
    check_png(tmp_path / "pareto.png")


def test_rows_vary_one_setting_at_a_time():
    sc = tradeoff.quick_plan()[1]
    rows = tradeoff.rows_of(sc, [1, 2])
    base = rows[0]
    assert base["label"] == "base" and base["ranks"] == 2
    for r in rows[1:]:
        changed = {k for k in tradeoff.SETTINGS if k in base and r[k] != base[k]}
        assert changed, r["label"]
        if not r["label"].startswith(("re ", "2C", "C/2")):   # the corners change two or three
            assert len(changed) == 1, (r["label"], changed)
    assert len({tuple(r[k] for k in tradeoff.SETTINGS if k in r) for r in rows}) == len(rows)
    dt = tradeoff.with_dt(base, DAM)["dt"]
    assert dt == pytest.approx(0.16 * sc.l0 / math.sqrt(2 * 9.81 * 0.292), rel=1e-3)


def test_mini_sweep_measures_both_references(tmp_path):
    """Tiny real runs through mpirun: finite errors that agree with the references, and a run that
    blows up (re_density = 1.1 l0: within 0.06 s) is a row with its message, not the end of the sweep."""
    scenarios = [tradeoff.Scenario("hydrostatic", "hydrostatic.toml", 0.7, 0.05, 0.1, factors={"re_density": (1.1,)}),
                 tradeoff.Scenario("dam_break", "dam_break.toml", 0.3, tradeoff._a(10), 0.32)]
    rows = tradeoff.sweep(scenarios, [2], str(tmp_path), log=lambda s: None)
    assert [r["status"] for r in rows] == ["ok", "failed", "ok"], [r.get("note") for r in rows]
    back = tradeoff.read_csv(str(tmp_path / "tradeoff.csv"))
    hydro, blown, dam = back
    assert abs(hydro["hydro_err"]) < 0.02          # wall force on a 10-particle-deep tank, measured +0.7 %
    assert 0 < dam["front_z_err"] < 0.15           # Martin & Moyce front, measured 6 % at a/10
    assert abs(dam["front_speed_err"]) < 0.2
    for r in (hydro, dam):
        assert r["wall_s"] > 0 and r["pstep_per_s_rank"] > 0 and r["ksp_mean"] >= 1
    assert "step" in blown["note"] and blown["hydro_err"] is None and blown["error"] is None
    assert "failed: step" in (tmp_path / "tradeoff.md").read_text()
    check_png(tmp_path / "pareto.png")


def test_tradeoff_bad_flags_are_one_line_errors(tmp_path, capsys):
    (tmp_path / "x").write_text("keep")
    for argv, frag in ([["--out", str(tmp_path), "--quick"], "not empty"],
                       [["--quick"], "--out is needed"],
                       [["--out", "o", "--ranks", "0"], "--ranks"],
                       [["--out", "o", "--scenarios", "sea"], "unknown scenario 'sea'"],
                       [["--out", "o", "--resume", "--overwrite"], "choose one"]):
        assert tradeoff.main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: ") and frag in err[0], (argv, err)
    assert os.listdir(tmp_path) == ["x"]


# ---------------------------------------------------------------- presets

@pytest.fixture
def with_key_preset(monkeypatch):
    """A preset that also sets a mps key, to see the order on keys (the shipped ones set only solver.pc_reuse)."""
    monkeypatch.setitem(presets.PRESETS, "fast", {**presets.PRESETS["fast"], "set": {"mps.re_laplacian": 3.1}})


def _case_with(tmp_path, extra):
    text = open(DAM).read() + extra
    path = tmp_path / "c.toml"
    path.write_text(text)
    return str(path)


def test_preset_order_explicit_beats_preset_beats_default(tmp_path, with_key_preset):
    assert load_case(DAM)["mps"]["re_laplacian"] == 4.0                                   # default
    assert load_case(DAM, ["case.preset=fast"])["mps"]["re_laplacian"] == 3.1             # preset
    own = _case_with(tmp_path, "\n[mps]\nre_laplacian = 3.5\n")
    assert load_case(own, ["case.preset=fast"])["mps"]["re_laplacian"] == 3.5             # file key
    assert load_case(own, ["case.preset=fast", "mps.re_laplacian=2.5"])["mps"]["re_laplacian"] == 2.5  # --set
    text = open(DAM).read().replace('name = "dam_break"', 'name = "dam_break"\npreset = "fast"')
    (tmp_path / "p.toml").write_text(text)
    assert load_case(str(tmp_path / "p.toml"))["mps"]["re_laplacian"] == 3.1              # case.preset
    assert load_case(str(tmp_path / "p.toml"), ["case.preset=none"])["mps"]["re_laplacian"] == 4.0


def test_preset_solver_flags_merge_per_flag(tmp_path):
    assert load_case(DAM, ["case.preset=accurate"])["solver"]["options"] == "-ksp_rtol 1e-10"
    own = _case_with(tmp_path, '\n[solver]\noptions = "-ksp_rtol 1e-3 -ksp_monitor"\n')
    assert load_case(own, ["case.preset=accurate"])["solver"]["options"] == "-ksp_rtol 1e-3 -ksp_monitor"
    own = _case_with(tmp_path, '\n[solver]\noptions = "-pc_type gamg"\n')
    assert load_case(own, ["case.preset=accurate"])["solver"]["options"] == "-ksp_rtol 1e-10 -pc_type gamg"


def test_preset_time_step():
    dt = load_case(DAM)["time"]["dt"]
    assert load_case(DAM, ["case.preset=accurate"])["time"]["dt"] == pytest.approx(dt / 2)
    assert load_case(DAM, ["case.preset=balanced"])["time"]["dt"] == dt
    assert load_case(DAM, ["case.preset=fast", "time.dt=0.0001"])["time"]["dt"] == 0.0001   # --set wins
    fast = load_case(DAM, ["case.preset=fast"])
    c = make_scene(fast).expected_speed * fast["time"]["dt"] / fast["particles"]["l0"]
    assert dt < fast["time"]["dt"] < 2 * dt and c == pytest.approx(0.2, rel=1e-5) and c <= 0.2   # the cap
    hydro = os.path.join(CASES, "hydrostatic.toml")
    assert load_case(hydro, ["case.preset=fast"])["time"]["dt"] == pytest.approx(2 * load_case(hydro)["time"]["dt"])
    # the seed flume steps adaptively under courant_max 0.5: fast doubles its largest step up to that
    # cap at the expected speed (3.19 ms for 2 x 2 ms); under a case's courant_max already passed, fast
    # keeps the case's dt rather than shrinking it
    flume = load_case(FLUME, ["case.preset=fast"])
    c = make_scene(flume).expected_speed * flume["time"]["dt"] / flume["particles"]["l0"]
    assert load_case(FLUME)["time"]["dt"] < flume["time"]["dt"] and c == pytest.approx(0.5, rel=1e-5)
    low = load_case(FLUME, ["case.preset=fast", "time.courant_max=0.2"])
    assert low["time"]["dt"] == load_case(FLUME)["time"]["dt"]


def test_preset_flag_on_the_command_line(tmp_path):
    r = mps_flume("check", DAM, "--preset", "accurate")
    assert r.returncode == 0, r.stderr
    assert "preset     accurate: dt x 0.5" in r.stdout and "dt = 0.00025 s" in r.stdout
    r = mps_flume("check", DAM, "--preset", "quick")
    assert r.returncode == 2 and r.stderr.strip() == \
        "error: --preset: must be one of none, fast, balanced, accurate, got 'quick'"


# ---------------------------------------------------------------- convergence arithmetic

def test_observed_order_and_richardson():
    h = (0.4, 0.2, 0.1)
    p, rich, note = observed_order(h, [1 + 3 * x ** 2 for x in h])
    assert p == pytest.approx(2.0) and rich == pytest.approx(1.0) and note == ""
    p, rich, note = observed_order(h, [1.0, 1.2, 1.1])
    assert p is None and "oscillatory" in note
    p, rich, note = observed_order((0.3, 0.2, 0.1), [1, 2, 3])
    assert p is None and "ratios differ" in note
