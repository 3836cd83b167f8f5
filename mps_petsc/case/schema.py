"""Case files: TOML, checked against SCHEMA when loaded.

A typo or an impossible value should stop a run before any particle exists,
and the message should name the file and the dotted key at fault, e.g.
``cases/dam_break.toml: mps.beta: must be in (0, 1), got 1.2``.

The per-key rules live in the one table SCHEMA below; the few rules that
relate several keys are the CROSS_CHECKS functions after it.
"""

import difflib
import math
import re
import tomllib
from typing import NamedTuple

from . import presets, schemes
from ..scene.wavemaker import solitary_stroke

__all__ = ["CaseError", "load_case", "parse_override", "domain_box", "SCHEMA"]


class CaseError(Exception):
    """A problem with a case file or a --set override; str(e) is one line."""

    def __init__(self, path, key, why):
        # keep args == (path, key, why) so the error survives pickling (MPI ranks)
        super().__init__(path, key, why)
        self.path = str(path)
        self.key = key
        # one line whatever the OS or tomllib said, so logs stay greppable
        self.why = re.sub(r"\s*\n\s*", " ", str(why)).strip()

    def __str__(self):
        return f"{self.path}: {self.key}: {self.why}"


# ---------------------------------------------------------------- schema parts

REQUIRED = type("Required", (), {"__repr__": lambda self: "REQUIRED"})()


class Key(NamedTuple):
    type: object              # float, int, str, bool, or Tables(...)
    default: object = REQUIRED
    check: object = None      # callable(value) -> None, or why it is wrong


class Tables(NamedTuple):
    """An array of tables ([[probes.pressure]]), each checked against `item`."""
    item: dict


class Variant(NamedTuple):
    """A section whose keys depend on the value of one of its keys (scene.kind)."""
    on: str
    kinds: dict               # value of `on` -> {key: Key}


class Range:
    """An interval written the way the messages print it:
    '> 0', '>= 1', '(0, 1)', '[1.0, 10.0]', '(0, 1]'."""

    def __init__(self, spec, below=""):
        self.spec, self.below = spec, below      # `below`: hint when under the low end
        if m := re.fullmatch(r"(>=?)\s*(\S+)", spec):
            self.lo, self.lo_open = float(m[2]), m[1] == ">"
            self.hi, self.hi_open = math.inf, False
        elif m := re.fullmatch(r"([\[(])\s*([^,]+?)\s*,\s*([^\])]+?)\s*([\])])", spec):
            self.lo, self.lo_open = float(m[2]), m[1] == "("
            self.hi, self.hi_open = float(m[3]), m[4] == ")"
        else:
            raise ValueError(f"bad range {spec!r}")

    def __call__(self, v):
        low = v < self.lo or (self.lo_open and v == self.lo)
        high = v > self.hi or (self.hi_open and v == self.hi)
        if not (low or high):
            return None
        how = self.spec if self.spec[0] == ">" else "in " + self.spec
        hint = f" ({self.below})" if low and self.below else ""
        return f"must be {how}, got {v!r}{hint}"


class OneOf:
    def __init__(self, *choices):
        self.choices = choices

    def __call__(self, v):
        if v not in self.choices:
            return f"must be one of {', '.join(map(repr, self.choices))}, got {v!r}"
        return None


class Matches:
    def __init__(self, pattern, why):
        self.pattern, self.why = pattern, why

    def __call__(self, v):
        if not re.fullmatch(self.pattern, v):
            return f"must match {self.pattern} ({self.why}), got {v!r}"
        return None


POSITIVE = Range("> 0")
RE_HINT = "in units of l0; re < l0 reaches no neighbour and re = l0 gives the nearest ones zero weight (n0 = 0)"
PROBE_NAME = Matches(r"[A-Za-z0-9_]+", "it names an output column")

# ---------------------------------------------------------------- the schema
# section -> key -> Key(type, default, check); a Key without a default is required.
# A section may be left out of the file when none of its keys is required.

SCHEMA = {
    "case": {
        "name":        Key(str),
        "description": Key(str, ""),
        "preset":      Key(str, presets.NONE, OneOf(*presets.names())),   # presets.py; --preset
    },
    "scene": Variant("kind", {
        "tank": {
            "width":         Key(float, check=POSITIVE),
            "depth":         Key(float, check=POSITIVE),
            "wall_height":   Key(float, check=POSITIVE),
        },
        "dam_break": {
            "column_width":  Key(float, check=POSITIVE),
            "column_height": Key(float, check=POSITIVE),
            "tank_width":    Key(float, check=POSITIVE),
            "wall_height":   Key(float, check=POSITIVE),
        },
        "flume": {
            # Takanashi et al.: 10 m flat bed from the piston, then a 1/slope beach up to the vertical wall
            "length":        Key(float, 40.0, POSITIVE),          # m, piston face (at rest) to the wall
            "depth":         Key(float, 1.0, POSITIVE),           # m, still water over the flat bed
            "flat_length":   Key(float, 10.0, Range(">= 0")),     # m
            "slope":         Key(float, 30.0, Range(">= 1")),     # the beach rises 1 m per `slope` m
            "wall_height":   Key(float, 3.0, POSITIVE),           # m above the wall foot
            "piston_height": Key(float, 2.5, POSITIVE),           # m above the flat bed
            "probe_spacing": Key(float, 0.0, Range(">= 0")),      # m between wall probes; 0: 2 l0
        },
    }),
    "particles": {
        "l0":          Key(float, check=POSITIVE),
        "wall_layers": Key(int, 1, Range("[1, 3]")),
    },
    "physics": {
        "rho":       Key(float, 1000.0, POSITIVE),
        "g":         Key(float, 9.81, Range(">= 0")),
        "viscosity": Key(bool, True),
        "nu":        Key(float, 1e-6, Range(">= 0")),
    },
    "mps": {
        # a named set of the strategy keys below (case/schemes.py); keys given here win over it
        "scheme":         Key(str, schemes.DEFAULT, OneOf(*schemes.SCHEMES)),
        "re_density":     Key(float, 4.0, Range("(1.0, 10.0]", below=RE_HINT)),
        "re_laplacian":   Key(float, 4.0, Range("(1.0, 10.0]", below=RE_HINT)),
        "beta":           Key(float, 0.97, Range("(0, 1)")),
        # Koshizuka's p_min form (stable), the seed's p_i, or the symmetric (p_i + p_j) form
        "gradient":       Key(str, schemes.default("mps.gradient"), OneOf("pmin", "seed", "symmetric")),
        # the p_min form's repulsion, k in p^_i = p_i - k (p_i - local minimum): 1 Koshizuka's, 0 the seed's
        "pmin_scale":     Key(float, 1.0, Range("[0, 4]")),
        "clamp_negative": Key(bool, True),
        # dummies carry their nearest wall's pressure (continued hydrostatically) in the gradient
        "dummy_pressure": Key(bool, schemes.default("mps.dummy_pressure")),
        # free-surface rule: number density at surface_radius (l0; 0: re_density) under beta n0, and
        # (count_ratio > 0) fewer neighbours than count_ratio times the lattice's at that radius
        "surface_radius": Key(float, 0.0, Range(">= 0")),
        "count_ratio":    Key(float, 0.0, Range("[0, 1)")),
        # (surface_asymmetry > 0) and its neighbours' asymmetry over that of a flat surface above
        # surface_asymmetry, or n < 0.8 n0 (spray); mps/surface/asymmetry.py
        "surface_asymmetry": Key(float, 0.0, Range("[0, 2)")),
        # Fickian particle shifting's coefficient A (D = A l0 |u| dt; 0: off); mps/shifting/fickian.py
        "shifting":       Key(float, 0.0, Range("[0, 10]")),
        # PPE source: the seed's density deviation, Tanaka & Masunaga's mixed source, Khayyer & Gotoh's HS(+ECS)
        "source":         Key(str, schemes.default("mps.source"), OneOf("density", "mixed", "hs", "hs_ecs")),
        "source_gamma":   Key(float, 0.01, Range("(0, 1]")),
        # the density source's relaxation coefficient (MPS-Basic uses 0.2); 1: the seed's
        "relaxation":     Key(float, schemes.default("mps.relaxation"), Range("(0, 1]")),
        # a wall row's source: as an interior row's ("full"), or scaled to the share of its
        # neighbourhood the PPE sees ("support": the dummies are outside it; mps/wall/support.py)
        "wall_source":    Key(str, schemes.default("mps.wall_source"), OneOf("full", "support")),
    },
    "collision": {
        "enabled":     Key(bool, True),
        "distance":    Key(float, 0.5, Range("(0, 1]")),      # units of l0
        # against wall and dummy particles, units of l0: a guard once the dummies carry pressure (the
        # pmin and seed schemes, whose dummies do not push, need 0.8 so water cannot slip between walls)
        "wall_distance": Key(float, schemes.default("collision.wall_distance"), Range("(0, 1]")),
        "restitution": Key(float, 0.2, Range("[0, 1]")),
    },
    "time": {
        "dt":          Key(float, check=POSITIVE),        # s; with adaptive, the largest step
        "end":         Key(float, check=POSITIVE),
        # fixed dt: a warning above it; adaptive: the Courant number each step keeps
        "courant_max": Key(float, 0.2, Range("(0, 1]")),
        # choose each step's dt from the fastest particle (Courant) and the viscous limit, landing on
        # every probe sample time so the records stay uniform
        "adaptive":    Key(bool, False),
    },
    "solver": {
        "options": Key(str, ""),           # PETSc options; the command line wins
        # one preconditioner serves at most N solves (1: a new one every step), and is rebuilt
        # sooner once a solve takes more than pc_rebuild_growth times the iterations of the first
        # solve with it; a halo build (new row numbering) always rebuilds it
        "pc_reuse": Key(int, 1, Range(">= 1")),
        "pc_rebuild_growth": Key(float, 1.5, Range(">= 1")),
    },
    "wavemaker": {
        # the left wall as a piston (scene/wavemaker.py): "piston" X(t) = (S/2)(1 - cos 2 pi t / T) for
        # 0 <= t <= T, then at rest; "regular" the same motion repeated, ramped over `ramp` periods;
        # "solitary" Goring's (1978) motion for a solitary wave of height H = `height`
        "kind":   Key(str, "none", OneOf("none", "piston", "regular", "solitary")),
        "stroke": Key(float, 0.0, Range(">= 0")),     # S, m (peak excursion)
        "period": Key(float, 10.0, POSITIVE),         # T, s
        "ramp":   Key(float, 2.0, Range(">= 0")),     # regular: periods over which the motion grows
        "height": Key(float, 0.0, Range(">= 0")),     # solitary: H, m
    },
    "stabilization": {
        # the seed's two stages on each wall probe (flume runs): centred average +-half_width, then a
        # running median; the impulsive peak is sought in [impact, impact + impulsive_window]
        "half_width":       Key(float, 0.05, POSITIVE),   # s
        "median_window":    Key(float, 0.1, POSITIVE),    # s
        "impulsive_window": Key(float, 0.5, POSITIVE),    # s
    },
    "parallel": {
        # re-place the slab edges when the busiest rank has this much more work than the mean
        "rebalance_threshold": Key(float, 1.1, Range(">= 1")),
        "rebalance_check_every": Key(int, 10, Range(">= 1")),   # steps
    },
    "output": {
        "interval":    Key(float, 0.05, POSITIVE),    # s between particle snapshots
        "probe_every": Key(int, 1, Range(">= 1")),    # steps between probe rows
        "checkpoint_interval": Key(float, 0.0, Range(">= 0")),  # s between checkpoints; 0: at the end, on signals
    },
    "probes": {
        "front":    Key(bool, False),
        # force and overturning moment per metre on the far (right-hand) wall, from its wall particles
        "wall_force": Key(bool, False),
        # diameter > 0: a wall sensor reading the mean pressure of the wall particles over its face
        "pressure": Key(Tables({"name": Key(str, check=PROBE_NAME),
                                "x": Key(float), "y": Key(float),
                                "diameter": Key(float, 0.0, Range(">= 0"))}), []),
        "gauge":    Key(Tables({"name": Key(str, check=PROBE_NAME),
                                "x": Key(float)}), []),
    },
}

# per scene kind: the water's dimensions, and the key giving the domain's width
WATER = {"tank": ("width", "depth"), "dam_break": ("column_width", "column_height"), "flume": ("depth",)}
DOMAIN_WIDTH = {"tank": "width", "dam_break": "tank_width", "flume": "length"}
MIN_PARTICLES_ACROSS = 4
MAX_STEPS = 1e9        # time.end / time.dt: beyond, a run would never end (and counts overflow)


# ---------------------------------------------------------------- checking

class _Invalid(Exception):
    """Raised deep in the checks; load_case adds the path and makes a CaseError."""

    def __init__(self, key, why):
        super().__init__(key, why)
        self.key, self.why = key, why


def _fail(key, why):
    raise _Invalid(key, why)


TYPE_NAMES = {bool: "boolean", int: "integer", float: "float", str: "string",
              list: "array", dict: "table"}
EXPECTED = {float: "a number", int: "an integer", str: "a string", bool: "a boolean"}


def _show(v):
    """A value as TOML would write it, cut short so the message stays one line."""
    text = ("true" if v else "false") if isinstance(v, bool) else repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _expected(what, v):
    name = TYPE_NAMES.get(type(v), type(v).__name__)   # TOML dates fall through
    return f"expected {what}, got {name} {_show(v)}"


def _unknown(name, known, what="key"):
    close = difflib.get_close_matches(name, list(known), n=1)
    return f"unknown {what}" + (f" (did you mean {close[0]!r}?)" if close else "")


def _value(spec, v, key):
    """Check one value's type, finiteness and range; return it normalised."""
    t = spec.type
    if isinstance(t, Tables):
        if not isinstance(v, list):
            _fail(key, _expected("an array of tables", v))
        out = []
        for i, entry in enumerate(v):
            if not isinstance(entry, dict):
                _fail(f"{key}[{i}]", _expected("a table", entry))
            out.append(_table(t.item, entry, f"{key}[{i}]"))
        return out
    if t is float:
        # bool is an int in Python but not a number in TOML; an int is fine
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            _fail(key, _expected("a number", v))
        try:
            v = float(v)
        except OverflowError:                    # an int beyond any float
            v = math.inf
        if not math.isfinite(v):
            _fail(key, f"must be finite, got {v!r}")
    elif t is int:
        if isinstance(v, bool) or not isinstance(v, int):
            _fail(key, _expected("an integer", v))
    elif not isinstance(v, t):
        _fail(key, _expected(EXPECTED[t], v))
    if spec.check is not None and (why := spec.check(v)):
        _fail(key, why)
    return v


def _table(keys, raw, where):
    """Check a table against {key: Key}: no strangers, required keys present,
    defaults filled in."""
    for k in raw:
        if k not in keys:
            _fail(f"{where}.{k}", _unknown(k, keys))
    out = {}
    for k, spec in keys.items():
        if k in raw:
            out[k] = _value(spec, raw[k], f"{where}.{k}")
        elif spec.default is REQUIRED:
            _fail(f"{where}.{k}", "required")
        else:
            out[k] = _value(spec, spec.default, f"{where}.{k}")   # fresh copy, floats
    return out


def _variant_key(spec):
    return Key(str, REQUIRED, OneOf(*spec.kinds))


def _variant(spec, raw, where):
    """The kind first, since it decides which other keys belong."""
    on = spec.on
    kind = _table({on: _variant_key(spec)}, {on: raw[on]} if on in raw else {}, where)[on]
    keys = {on: _variant_key(spec), **spec.kinds[kind]}
    for k in raw:
        if k not in keys and any(k in other for other in spec.kinds.values()):
            _fail(f"{where}.{k}", f"not a key of {where} {on} {kind!r}")
    return _table(keys, raw, where)


def _section_keys(spec):
    """Every key a section can hold (for a Variant: of any kind)."""
    if isinstance(spec, Variant):
        return {spec.on: _variant_key(spec)} | {k: v for keys in spec.kinds.values()
                                                for k, v in keys.items()}
    return spec


# ---------------------------------------------------------------- cross-checks
# Run on the filled-in case, after every key passed on its own.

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
            _fail(f"scene.{key}", f"must be {op} scene.{other} ({b!r}), got {a!r}")


def _enough_particles(case):
    scene, l0 = case["scene"], case["particles"]["l0"]
    for key in WATER[scene["kind"]]:
        n = scene[key] / l0
        if n < MIN_PARTICLES_ACROSS - 1e-9:          # 0.08 / 0.02 must pass
            _fail("particles.l0", f"gives only {n:.3g} particles across scene.{key} "
                                  f"({scene[key]!r}); need at least {MIN_PARTICLES_ACROSS}")


def _flume_wall_above_water(case):
    scene = case["scene"]
    if scene["kind"] == "flume" and wall_foot(scene) + scene["wall_height"] <= scene["depth"]:
        _fail("scene.wall_height", f"the wall's top ({wall_foot(scene):.4g} m foot + {scene['wall_height']!r} m) "
                                   f"must be above the still water (scene.depth {scene['depth']!r} m)")


def _end_after_dt(case):
    t = case["time"]
    if t["end"] < t["dt"]:
        _fail("time.end", f"must be >= time.dt ({t['dt']!r}), got {t['end']!r}")
    if t["end"] / t["dt"] > MAX_STEPS:
        _fail("time.end", f"{t['end'] / t['dt']:.3g} steps of time.dt ({t['dt']!r}); at most {MAX_STEPS:.0e}")


def _probe_names_unique(case):
    seen = set()
    for group in ("pressure", "gauge"):
        for i, probe in enumerate(case["probes"][group]):
            if probe["name"] in seen:
                _fail(f"probes.{group}[{i}].name", f"duplicate probe name {probe['name']!r}")
            seen.add(probe["name"])


def _probes_inside(case):
    xmin, xmax, ymin, ymax = domain_box(case)
    scene = case["scene"]
    for group in ("pressure", "gauge"):
        for i, probe in enumerate(case["probes"][group]):
            for axis, lo, hi in (("x", xmin, xmax), ("y", ymin, ymax)):
                if axis in probe and not lo <= probe[axis] <= hi:
                    _fail(f"probes.{group}[{i}].{axis}",
                          f"outside the domain [{lo:g}, {hi:g}], got {probe[axis]!r}")
            if scene["kind"] == "flume" and "y" in probe:
                bed = min(max((probe["x"] - scene["flat_length"]) / scene["slope"], 0.0), wall_foot(scene))
                if probe["y"] < bed - 1e-9:
                    _fail(f"probes.{group}[{i}].y", f"inside the beach: the bed is at {bed:.4g} m at "
                                                    f"x = {probe['x']!r}, got {probe['y']!r}")


def _front_needs_dam_break(case):
    kind = case["scene"]["kind"]
    if case["probes"]["front"] and kind != "dam_break":
        _fail("probes.front", f"only for scene kind 'dam_break' (the surge front from "
                              f"the back wall), not {kind!r}")


def _piston_fits(case):
    w = case["wavemaker"]
    if w["kind"] == "none":
        return
    scene = case["scene"]
    if w["kind"] == "solitary":
        if scene["kind"] != "flume":
            _fail("wavemaker.kind", f"'solitary' needs scene kind 'flume' (its depth), not {scene['kind']!r}")
        if not 0 < w["height"] <= 0.6 * scene["depth"]:
            _fail("wavemaker.height", f"a solitary wave needs 0 < H <= 0.6 scene.depth "
                                      f"({0.6 * scene['depth']:.4g} m; higher ones break), got {w['height']!r}")
        w = {**w, "stroke": solitary_stroke(w["height"], scene["depth"])}
    elif w["stroke"] <= 0:
        _fail("wavemaker.stroke", f"must be > 0 for a piston, got {w['stroke']!r}")
    if scene["kind"] == "flume" and w["stroke"] > scene["flat_length"]:
        _fail("wavemaker.stroke", f"the piston would cut into the beach: stroke {w['stroke']!r} m "
                                  f"beyond the {scene['flat_length']!r} m flat bed (scene.flat_length)")
    width = scene[DOMAIN_WIDTH[scene["kind"]]]
    room = width - 4 * case["particles"]["l0"]
    if w["stroke"] >= room:
        _fail("wavemaker.stroke", f"the piston would reach the far wall: stroke {w['stroke']!r} m "
                                  f"in a {width!r} m tank (keep it below {room:.4g} m)")


def _surface_rule_fits(case):
    """The surface rule's radius must lie inside the neighbour search (the larger of the two radii:
    farther neighbours are never listed), and one second criterion at a time."""
    m = case["mps"]
    reach = max(m["re_density"], m["re_laplacian"])
    if m["surface_radius"] > reach:
        _fail("mps.surface_radius", f"must be <= the larger of mps.re_density and mps.re_laplacian "
                                    f"({reach:g} l0: the neighbour search's radius), got {m['surface_radius']!r}")
    if m["surface_asymmetry"] > 0 and m["count_ratio"] > 0:
        _fail("mps.surface_asymmetry", "set either it or mps.count_ratio (the surface's second criterion), "
                                       "not both")


CROSS_CHECKS = (_scene_fits, _flume_wall_above_water, _enough_particles, _end_after_dt,
                _probe_names_unique, _probes_inside, _front_needs_dam_break, _piston_fits, _surface_rule_fits)


def _validate(raw):
    for name in raw:
        if name not in SCHEMA:
            _fail(name, _unknown(name, SCHEMA, "section"))
    case = {}
    for name, spec in SCHEMA.items():
        section = raw.get(name)
        if section is None:
            needed = isinstance(spec, Variant) or any(k.default is REQUIRED for k in spec.values())
            if needed:
                _fail(name, f"required (the [{name}] section is missing)")
            section = {}
        elif not isinstance(section, dict):
            _fail(name, _expected("a table", section))
        case[name] = (_variant if isinstance(spec, Variant) else _table)(spec, section, name)
    for check in CROSS_CHECKS:
        check(case)
    return case


# ---------------------------------------------------------------- public API

def parse_override(text):
    """'time.dt=0.001' -> ('time', 'dt', 0.001). The value is read as TOML,
    else kept as a plain string (so gradient=seed needs no quotes)."""
    name, eq, value = text.partition("=")
    section, dot, key = name.strip().partition(".")
    section, key, value = section.strip(), key.strip(), value.strip()
    if not (eq and dot and section and key):
        raise CaseError("<command line>", f"--set {text}",
                        "expected section.key=value, e.g. time.dt=0.001")
    try:
        parsed = tomllib.loads("v = " + value)
        # anything beyond one value (e.g. an embedded newline) is not a TOML value
        if parsed.keys() == {"v"}:
            value = parsed["v"]
    except tomllib.TOMLDecodeError:
        pass
    return section, key, value


def _apply_override(raw, section, key, value):
    where = f"--set {section}.{key}"
    if section not in SCHEMA:
        _fail(where, _unknown(section, SCHEMA, "section"))
    known = _section_keys(SCHEMA[section])
    if key not in known:
        _fail(where, _unknown(key, known))
    target = raw.setdefault(section, {})
    if isinstance(target, dict):   # else the file's own error is reported by _validate
        target[key] = value


def load_case(path, overrides=()):
    """Read, override and check a case file; return a nested dict with every
    default filled in. Raises CaseError for any problem."""
    if isinstance(overrides, str):     # a lone "--set" string, not its characters
        overrides = (overrides,)
    try:
        with open(path, "rb") as f:
            raw = tomllib.load(f)
    except OSError as e:
        raise CaseError(path, "-", f"cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise CaseError(path, "-", f"not UTF-8 text ({e.reason} at byte {e.start})") from None
    except tomllib.TOMLDecodeError as e:
        raise CaseError(path, "-", str(e)) from None
    try:
        explicit = set()
        for text in overrides:
            try:
                section, key, value = parse_override(text)
            except CaseError as e:
                _fail(e.key, e.why)
            _apply_override(raw, section, key, value)
            explicit.add((section, key))
        presets.fill(raw)          # under the file's keys and --set
        schemes.fill(raw)
        case = _validate(raw)
        presets.scale_dt(case, explicit)
        return case
    except _Invalid as e:
        raise CaseError(path, e.key, e.why) from None


def domain_box(case):
    """(xmin, xmax, ymin, ymax) of the fluid domain, i.e. the inner wall faces."""
    scene = case["scene"]
    top = float(scene["wall_height"])
    if scene["kind"] == "flume":
        top = max(wall_foot(scene) + top, float(scene["piston_height"]))
    return (0.0, float(scene[DOMAIN_WIDTH[scene["kind"]]]), 0.0, top)


def wall_foot(scene):
    """Bed height at the wall of a flume: the beach rises from the end of the flat bed."""
    return max((scene["length"] - scene["flat_length"]) / scene["slope"], 0.0)
