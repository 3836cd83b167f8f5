"""Named MPS schemes: `[mps] scheme = "..."` fills the strategy keys a case file does not set
(a key the case or --set gives wins over the scheme's).

- "consistent" (the default since session 17): "stabilized" with the renormalised pressure gradient
  (exact for a linear field however the particles lie, plus the p_min form's repulsion), a
  free-surface particle's Dirichlet value taken half a spacing down its last pressure gradient,
  walls wet only alongside and under the water (mps.wall_wet_radius 1.2 l0; the wall particles up
  to re above the water carried 1-1.5 rho g l0, a load above the waterline that the exact gradient
  turned into a push off the wall at the surface's corners), and one free-surface row: the density
  test at 2.1 l0 under 0.95 n0 (the lattice's top rows read 0.68 and 0.99 there; at 4 l0 the three
  rows under 0.97 n0 were Dirichlet, held each other up by half a spacing's head only, and still
  water settled 0.2-0.4 l0 low), the rows next to it counting only compression in their source
  (their deficit is the air's side). Chosen from docs/validation.md ("The default"): waves keep
  their height (a long wave within 5 % over 30 m, where the plain gradient's error on disordered
  particles took a fifth of it a wavelength), still water keeps its level, force and moment within
  1 % at 25 rows without load above the water, the Martin & Moyce front within 2 %, the Zhou et al.
  (1999) plateau at -18 / -24 % at H/20 / H/40 (medians of five runs; stabilized -38 / -41 %). Its
  costs: the still tank's floor pressure scatters 2.2 % a step (stabilized 0.4 %), the Zhou second
  peak reads +30 / +50 % (stabilized +12 / -1 %), and in shallow still water CG takes twice the
  iterations (9.9 against 4.6 at 10 rows; on the paper's flume 11.5 against 10.7).
- "stabilized" (the default until session 17): the density source relaxed to 0.2 of its strength
  (as MPS-Basic runs it), dummies that carry their wall particle's pressure continued
  hydrostatically (the wall, not the collision guard, stops the water), the wall rows' source scaled
  to the part of their neighbourhood the PPE sees (mps/wall/support.py) and the guard at 0.5 l0.
  Its pressure record is the steadiest (0.1-0.4 % a step in still water); its still-water wall force
  within 1 % at 25 rows is a level 0.2-0.4 l0 low cancelled by load on the dry wall above.
- "pmin": Koshizuka's p_min gradient with the full density source, dummies without pressure and the
  guard at 0.8 l0 (the default before the wall-pressure work): its walls read 8-46 % high.
- "seed": the scheme of Takanashi et al. (*Study of tsunami force by the stabilized MPS method*) as
  written: the pmin scheme with the p_i gradient.
"""
_STABILIZED = {"mps.gradient": "pmin", "mps.surface_pressure": "zero", "mps.source": "density",
               "mps.relaxation": 0.2, "mps.dummy_pressure": True, "mps.wall_source": "support",
               "collision.wall_distance": 0.5, "mps.wall_wet_radius": 0.0}
SCHEMES = {
    "consistent": {**_STABILIZED, "mps.gradient": "corrected", "mps.surface_pressure": "gradient",
                   "mps.wall_wet_radius": 1.2, "mps.surface_radius": 2.1, "mps.beta": 0.95,
                   "mps.surface_deficit": False},
    "stabilized": _STABILIZED,
    "seed": {"mps.gradient": "seed", "mps.surface_pressure": "zero", "mps.source": "density", "mps.relaxation": 1.0,
             "mps.dummy_pressure": False, "mps.wall_source": "full", "collision.wall_distance": 0.8,
             "mps.wall_wet_radius": 0.0},
    "pmin": {"mps.gradient": "pmin", "mps.surface_pressure": "zero", "mps.source": "density", "mps.relaxation": 1.0,
             "mps.dummy_pressure": False, "mps.wall_source": "full", "collision.wall_distance": 0.8,
             "mps.wall_wet_radius": 0.0},
}
DEFAULT = "consistent"


def default(dotted):
    """The default scheme's value of a key: the schema's default, so the two cannot drift apart."""
    return SCHEMES[DEFAULT][dotted]


# the keys that choose a free-surface rule: a case that sets any of them picks its own rule, and the
# scheme's rule keys and its beta (tuned for its own rule) do not join it (consistent's 2.1 l0 radius
# would clash with a scan rule); a case that sets beta alone tunes the scheme's rule
SURFACE_RULE = ("mps.surface_radius", "mps.surface_asymmetry", "mps.surface_scan", "mps.count_ratio")


def fill(raw, radius_defaults):
    """Before validation: the scheme's keys where the raw case (file + --set) has none, its surface
    rule only when the case picks none of its own, and its surface radius no wider than the case's
    neighbour search (the larger of its two radii; radius_defaults: the schema's for those unset).
    An unknown scheme is left to the schema's message."""
    mps = raw.get("mps")
    name = mps.get("scheme", DEFAULT) if isinstance(mps, dict) else DEFAULT
    own_rule = isinstance(mps, dict) and any(k.split(".")[1] in mps for k in SURFACE_RULE)
    for dotted, value in (SCHEMES.get(name, {}) if isinstance(name, str) else {}).items():
        if own_rule and (dotted in SURFACE_RULE or dotted == "mps.beta"):
            continue
        if dotted == "mps.surface_radius" and isinstance(mps, dict):
            radii = [mps.get(k, d) for k, d in radius_defaults.items()]
            if all(isinstance(r, (int, float)) for r in radii):
                value = min(value, max(radii))
        section, key = dotted.split(".")
        target = raw.setdefault(section, {})
        if isinstance(target, dict):
            target.setdefault(key, value)
