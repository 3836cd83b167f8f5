"""The grid of settings: the scenarios (full and quick plans), the rows each one runs (one setting
changed at a time around a base, plus corners), each row's dt and its run folder."""
import os
import re
from dataclasses import dataclass, field

from ... import data
from ...case.load import load_case
from ...scene.build import make_scene

CASES = data.path("cases")
A = 0.146          # dam-break column width (m), cases/dam_break.toml
BASE = {"re_density": 4.0, "re_laplacian": 4.0, "rtol": 1e-8, "pc": "hypre", "pc_reuse": 1, "pc_radius": 2.1,
        "warm_start": True}
SETTINGS = ("l0", "courant", "dt", "re_density", "re_laplacian", "rtol", "pc", "pc_reuse", "pc_radius", "warm_start",
            "ranks", "end_time")


@dataclass
class Scenario:
    name: str
    case: str                     # file in cases/
    end: float                    # s simulated
    l0: float                     # base spacing
    courant: float                # base Courant number
    l0s: tuple = ()               # the spacing sweep (base included or not)
    courants: tuple = ()
    timeout: float = 900.0        # s of wall time before a row is stopped
    factors: dict = field(default_factory=dict)   # setting -> values around the base
    corners: list = field(default_factory=list)   # dicts of settings; courant_x scales the base C

    def l0_text(self, l0):
        return f"a/{A / l0:.0f}" if self.name == "dam_break" else f"{l0:g}"


SOLVER_FACTORS = {"re_laplacian": (2.1, 3.1), "re_density": (2.1, 3.1), "rtol": (1e-4, 1e-6, 1e-10),
                  "pc": ("gamg", "jacobi", "bjacobi"), "pc_reuse": (5, 20), "pc_radius": (0.0, 3.1),
                  "warm_start": (False,)}
CORNERS = [{"label": "re 3.1/3.1", "re_density": 3.1, "re_laplacian": 3.1},
           {"label": "2C rtol 1e-5", "courant_x": 2.0, "rtol": 1e-5},
           {"label": "2C rtol 1e-5 re 3.1/3.1", "courant_x": 2.0, "rtol": 1e-5, "re_density": 3.1,
            "re_laplacian": 3.1},
           {"label": "C/2 rtol 1e-10", "courant_x": 0.5, "rtol": 1e-10}]


def _a(cells):
    """The dam-break spacing a / cells, rounded so the command line stays readable."""
    return float(f"{A / cells:.6g}")


def full_plan():
    return [
        Scenario("hydrostatic", "hydrostatic.toml", 2.0, 0.02, 0.05, (0.05, 0.025, 0.02, 0.0125),
                 (0.025, 0.05, 0.1, 0.2), 900, SOLVER_FACTORS, CORNERS),
        Scenario("dam_break", "dam_break.toml", 0.35, _a(20), 0.16, (_a(10), _a(20), _a(40)),
                 (0.08, 0.16, 0.32), 900, SOLVER_FACTORS, CORNERS),
        Scenario("flume", "flume_s30_T10.toml", 16.0, 0.1, 0.16, (0.1, 0.0625, 0.05), (0.1, 0.16, 0.25),
                 3600, SOLVER_FACTORS, CORNERS[:3]),
    ]


def quick_plan():
    """A few minutes on 2 cores: coarse lattices, the settings that matter most."""
    return [
        Scenario("hydrostatic", "hydrostatic.toml", 1.5, 0.05, 0.05, (), (0.1,), 300,
                 {"rtol": (1e-4, 1e-6), "pc": ("jacobi",), "re_density": (2.1,), "pc_reuse": (5,),
                  "pc_radius": (0.0,)},
                 [CORNERS[0], CORNERS[1], CORNERS[3]]),
        Scenario("dam_break", "dam_break.toml", 0.35, _a(10), 0.16, (_a(20),), (0.32,), 300,
                 {"rtol": (1e-4, 1e-6), "pc": ("gamg",), "warm_start": (False,)},
                 [CORNERS[0], CORNERS[1], CORNERS[3]]),
    ]


def _fmt_value(v):
    if isinstance(v, float) and 0 < v < 1e-3:
        return f"{v:.0e}"
    return ("on" if v else "off") if isinstance(v, bool) else f"{v:g}" if isinstance(v, float) else str(v)


def rows_of(sc, ranks):
    """The rows of one scenario: base first, then one factor at a time, then the corners."""
    base = {"scenario": sc.name, "l0": sc.l0, "courant": sc.courant, **BASE, "ranks": ranks[-1],
            "end_time": sc.end}
    rows, seen = [], set()

    def add(label, **change):
        row = {**base, **change, "label": label}
        key = tuple(row[k] for k in SETTINGS if k in row)
        if key not in seen:
            seen.add(key)
            rows.append(row)

    add("base")
    for l0 in sc.l0s:
        add(f"l0={sc.l0_text(l0)}", l0=l0)
    for c in sc.courants:
        add(f"C={c:g}", courant=c)
    for name, values in sc.factors.items():
        for v in values:
            add(f"{name}={_fmt_value(v)}", **{name: v})
    for r in ranks[:-1]:
        add(f"ranks={r}", ranks=r)
    for corner in sc.corners:
        c = dict(corner)
        label = c.pop("label")
        add(label, courant=sc.courant * c.pop("courant_x", 1.0), **c)
    return rows


def expected_speed(case_path, l0):
    """The scene's speed scale at this spacing (the tank's depends on l0)."""
    return make_scene(load_case(case_path, [f"particles.l0={l0!r}"])).expected_speed


def with_dt(row, case_path):
    row = dict(row)
    row["dt"] = float(f"{row['courant'] * row['l0'] / expected_speed(case_path, row['l0']):.4g}")
    return row


def _slug(text):
    return re.sub(r"[^A-Za-z0-9.]+", "_", text).strip("_")


def plan(scenarios, ranks):
    """[(scenario, row with dt, run-folder name)] in run order."""
    out = []
    for sc in scenarios:
        case_path = os.path.join(CASES, sc.case)
        for k, row in enumerate(rows_of(sc, ranks)):
            out.append((sc, with_dt(row, case_path), f"{sc.name}-{k:02d}-{_slug(row['label'])}"))
    return out
