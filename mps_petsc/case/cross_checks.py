"""The rules that relate several keys of a case, run on the filled-in case after every key passed on
its own: the water fits its tank, enough particles across it, probes inside the domain, a piston
that fits, a surface rule inside the neighbour search."""
from ..scene.wavemaker import solitary_stroke
from .errors import fail
from .schema import DOMAIN_WIDTH, MAX_STEPS, MIN_PARTICLES_ACROSS, WATER, domain_box, wall_foot

MIN_BASIN = 4   # l0: the shortest basin behind a flume's wall
MIN_PC_RADIUS = 1.5   # l0: solver.pc_radius's smallest


# (scene kind, key, comparison, other key): the water must fit in its tank
FITS = [
    ("tank",      "wall_height", ">=", "depth"),
    ("dam_break", "tank_width",  ">",  "column_width"),
    ("dam_break", "wall_height", ">=", "column_height"),
    ("flume",     "length",      ">=", "flat_length"),   # equal: a flat bed to the wall, no beach
    ("flume",     "piston_height", ">", "depth"),
]


def _scene_fits(case):
    scene = case["scene"]
    for kind, key, op, other in FITS:
        a, b = scene.get(key), scene.get(other)
        if scene["kind"] == kind and not (a > b if op == ">" else a >= b):
            fail(f"scene.{key}", f"must be {op} scene.{other} ({b!r}), got {a!r}")


def _enough_particles(case):
    scene, l0 = case["scene"], case["particles"]["l0"]
    for key in WATER[scene["kind"]]:
        n = scene[key] / l0
        if n < MIN_PARTICLES_ACROSS - 1e-9:          # 0.08 / 0.02 must pass
            fail("particles.l0", f"gives only {n:.3g} particles across scene.{key} "
                                  f"({scene[key]!r}); need at least {MIN_PARTICLES_ACROSS}")


def _flume_wall_above_water(case):
    scene = case["scene"]
    if scene["kind"] == "flume" and wall_foot(scene) + scene["wall_height"] <= scene["depth"]:
        fail("scene.wall_height", f"the wall's top ({wall_foot(scene):.4g} m foot + {scene['wall_height']!r} m) "
                                   f"must be above the still water (scene.depth {scene['depth']!r} m)")


def _basin_holds_water(case):
    """A basin narrower than a few particles is no basin: its water would sit among its walls."""
    scene, l0 = case["scene"], case["particles"]["l0"]
    b = scene.get("basin_length", 0.0)
    if scene["kind"] == "flume" and 0 < b < MIN_BASIN * l0 - 1e-9:
        fail("scene.basin_length", f"must be 0 (no basin) or at least {MIN_BASIN} l0 "
                                    f"({MIN_BASIN * l0:.4g} m at particles.l0 = {l0!r}), got {b!r}")


def _end_after_dt(case):
    t = case["time"]
    if t["end"] < t["dt"]:
        fail("time.end", f"must be >= time.dt ({t['dt']!r}), got {t['end']!r}")
    if t["end"] / t["dt"] > MAX_STEPS:
        fail("time.end", f"{t['end'] / t['dt']:.3g} steps of time.dt ({t['dt']!r}); at most {MAX_STEPS:.0e}")


def _probe_names_unique(case):
    seen = set()
    for group in ("pressure", "gauge"):
        for i, probe in enumerate(case["probes"][group]):
            if probe["name"] in seen:
                fail(f"probes.{group}[{i}].name", f"duplicate probe name {probe['name']!r}")
            seen.add(probe["name"])


def _probes_inside(case):
    xmin, xmax, ymin, ymax = domain_box(case)
    scene = case["scene"]
    for group in ("pressure", "gauge"):
        for i, probe in enumerate(case["probes"][group]):
            for axis, lo, hi in (("x", xmin, xmax), ("y", ymin, ymax)):
                if axis in probe and not lo <= probe[axis] <= hi:
                    fail(f"probes.{group}[{i}].{axis}",
                          f"outside the domain [{lo:g}, {hi:g}], got {probe[axis]!r}")
            if scene["kind"] == "flume" and "y" in probe:
                bed = min(max((probe["x"] - scene["flat_length"]) / scene["slope"], 0.0), wall_foot(scene))
                if probe["y"] < bed - 1e-9:
                    fail(f"probes.{group}[{i}].y", f"inside the beach: the bed is at {bed:.4g} m at "
                                                    f"x = {probe['x']!r}, got {probe['y']!r}")


def _front_needs_dam_break(case):
    kind = case["scene"]["kind"]
    if case["probes"]["front"] and kind != "dam_break":
        fail("probes.front", f"only for scene kind 'dam_break' (the surge front from "
                              f"the back wall), not {kind!r}")


def _piston_fits(case):
    w = case["wavemaker"]
    if w["kind"] == "none":
        return
    scene = case["scene"]
    if w["kind"] == "solitary":
        if scene["kind"] != "flume":
            fail("wavemaker.kind", f"'solitary' needs scene kind 'flume' (its depth), not {scene['kind']!r}")
        if not 0 < w["height"] <= 0.6 * scene["depth"]:
            fail("wavemaker.height", f"a solitary wave needs 0 < H <= 0.6 scene.depth "
                                      f"({0.6 * scene['depth']:.4g} m; higher ones break), got {w['height']!r}")
        w = {**w, "stroke": solitary_stroke(w["height"], scene["depth"])}
    elif w["stroke"] <= 0:
        fail("wavemaker.stroke", f"must be > 0 for a piston, got {w['stroke']!r}")
    if scene["kind"] == "flume" and w["stroke"] > scene["flat_length"]:
        fail("wavemaker.stroke", f"the piston would cut into the beach: stroke {w['stroke']!r} m "
                                  f"beyond the {scene['flat_length']!r} m flat bed (scene.flat_length)")
    width = scene[DOMAIN_WIDTH[scene["kind"]]]
    room = width - 4 * case["particles"]["l0"]
    if w["stroke"] >= room:
        fail("wavemaker.stroke", f"the piston would reach the far wall: stroke {w['stroke']!r} m "
                                  f"in a {width!r} m tank (keep it below {room:.4g} m)")


def _surface_rule_fits(case):
    """The surface rule's radius must lie inside the neighbour search (the larger of the two radii:
    farther neighbours are never listed), and one second criterion at a time."""
    m = case["mps"]
    reach = max(m["re_density"], m["re_laplacian"])
    if m["surface_radius"] > reach:
        fail("mps.surface_radius", f"must be <= the larger of mps.re_density and mps.re_laplacian "
                                    f"({reach:g} l0: the neighbour search's radius), got {m['surface_radius']!r}")
    if m["surface_asymmetry"] > 0 and m["count_ratio"] > 0:
        fail("mps.surface_asymmetry", "set either it or mps.count_ratio (the surface's second criterion), "
                                       "not both")
    if m["surface_scan"] > 0:
        if m["surface_asymmetry"] > 0 or m["count_ratio"] > 0 or m["surface_radius"] > 0:
            fail("mps.surface_scan", "is a surface rule of its own (at mps.re_density): leave "
                                     "mps.surface_asymmetry, mps.count_ratio and mps.surface_radius unset")
        if 2 * m["surface_scan"] > reach:
            fail("mps.surface_scan", f"must be <= half the neighbour search's radius ({reach / 2:g} l0: the "
                                     f"scan region reaches 2 h), got {m['surface_scan']!r}")
    if not m["surface_deficit"] and m["source"] not in ("density", "mixed"):
        fail("mps.surface_deficit", f"false needs a density part in the source (mps.source = \"density\" "
                                    f"or \"mixed\"), not {m['source']!r}")


def _pc_radius_keeps_neighbours(case):
    """A preconditioner on couplings nearer than 1.5 l0 would keep hardly any: rows of a settled
    lattice have their four nearest neighbours at 1 l0 and the next at 1.41 l0."""
    r = case["solver"]["pc_radius"]
    if 0 < r < MIN_PC_RADIUS:
        fail("solver.pc_radius", f"must be 0 (the whole matrix) or at least {MIN_PC_RADIUS:g} l0, got {r!r}")


CROSS_CHECKS = (_scene_fits, _flume_wall_above_water, _basin_holds_water, _enough_particles, _end_after_dt,
                _probe_names_unique, _probes_inside, _front_needs_dam_break, _piston_fits, _surface_rule_fits,
                _pc_radius_keeps_neighbours)
