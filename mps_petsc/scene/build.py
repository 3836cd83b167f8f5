"""Scenes as square lattices of particles: a rectangular tank with walls and a block of water.

A scene classifies every lattice point (ix, iy), at ((ix + 1/2) l0, (iy + 1/2) l0), as fluid,
wall, dummy or empty. Global ids number the non-empty points column by column, so any rank can
build just its own slab of columns and the ids agree with every other rank count.
"""
import math

import numpy as np

from .wavemaker import make_wavemaker
from ..particles import DUMMY, FLUID, PISTON, STATIC, WALL


class LatticeScene:
    """What every scene shares: the lattice, column histograms and building a slab of columns.
    A subclass sets l0, layers, col_range, row_range and defines classify and bed_height."""

    piston = False

    def _layers(self, case):
        # enough layers that wall particles and the fluid next to them see a full lattice
        re_n, re_max = case["mps"]["re_density"], max(case["mps"]["re_density"], case["mps"]["re_laplacian"])
        self.wall_layers = case["particles"]["wall_layers"]
        return math.ceil(max(self.wall_layers + re_n, re_max) - 1e-9)

    def kinds(self, cols):
        """Kind of every lattice point of the columns `cols` (rows: row_range), -1 where empty.

        A solid point's wall layer is its lattice (Chebyshev) distance to the interior, minus one:
        layer 0 touches the water side also on a staircase riser, so no dummy particle (which has
        no pressure) is ever exposed to the fluid. Layers < wall_layers are WALL, the rest up to
        `layers` DUMMY. Computed on the columns plus a margin, so a slab needs no neighbour.
        """
        L = self.layers
        ext = np.arange(cols[0] - L, cols[-1] + L + 1) if cols.size else cols
        ix, iy = np.meshgrid(ext, self._rows(), indexing="ij")
        solid, interior, fluid = self.regions(ix, iy)
        layer = np.full(ix.shape, -1, np.int64)
        reach = interior
        for k in range(L):
            grown = reach.copy()
            grown[1:] |= reach[:-1]
            grown[:-1] |= reach[1:]
            grown[:, 1:] |= grown[:, :-1].copy()
            grown[:, :-1] |= grown[:, 1:].copy()
            layer[grown & ~reach & solid & (layer < 0)] = k
            reach = grown
        kind = np.full(ix.shape, -1, np.int8)
        kind[(layer >= 0) & (layer < self.wall_layers)] = WALL
        kind[layer >= self.wall_layers] = DUMMY
        kind[fluid] = FLUID
        return kind[L:L + cols.size] if cols.size else kind

    def classify(self, ix, iy):
        """Kinds of a meshgrid of whole columns (ix constant along axis 1)."""
        return self.kinds(ix[:, 0])

    def column_ix(self):
        return np.arange(*self.col_range)

    def _rows(self):
        return np.arange(*self.row_range)

    def column_counts(self):
        """Particles per lattice column (all kinds) and per column in the PPE (fluid + wall)."""
        ix, iy = np.meshgrid(self.column_ix(), self._rows(), indexing="ij")
        k = self.classify(ix, iy)
        return (k >= 0).sum(axis=1), ((k == FLUID) | (k == WALL)).sum(axis=1)

    def column_x(self):
        return (self.column_ix() + 0.5) * self.l0

    def body(self, ix, iy):
        """Moving body of each lattice point: the piston is the left wall above the bed."""
        b = np.full(ix.shape, STATIC, np.int8)
        if self.piston:
            b[(ix < 0) & (iy >= 0)] = PISTON
        return b

    def build(self, x_lo=-np.inf, x_hi=np.inf):
        """Particle arrays of the columns with x_lo <= x < x_hi."""
        cols = self.column_ix()
        counts, _ = self.column_counts()
        first_gid = np.concatenate([[0], np.cumsum(counts)[:-1]])
        cx = (cols + 0.5) * self.l0
        mine = (cx >= x_lo) & (cx < x_hi)
        ix, iy = np.meshgrid(cols[mine], self._rows(), indexing="ij")
        kind = self.classify(ix, iy)
        rank_in_col = np.cumsum(kind >= 0, axis=1) - 1
        gid = first_gid[mine][:, None] + rank_in_col
        keep = kind >= 0
        n = int(keep.sum())
        return {
            "x": (ix[keep] + 0.5) * self.l0, "y": (iy[keep] + 0.5) * self.l0,
            "u": np.zeros(n), "v": np.zeros(n), "p": np.zeros(n), "n": np.zeros(n),
            "kind": kind[keep], "body": self.body(ix, iy)[keep], "gid": gid[keep].astype(np.int64),
        }

    def default_probes(self):
        """Probes the scene itself defines (pressure list, gauge list), beside the case's own."""
        return [], []

    @property
    def extent(self):
        """(xmin, xmax, ymin, ymax) of every region water may occupy: the box, and a basin if any."""
        return self.box

    basin_start = None   # x of the basin's inner face behind the wall (FlumeScene with a basin)

    @property
    def side_tops(self):
        """The tops of the walls on the left and right sides: water past a side above its top went
        over that wall (simulation/spill.py)."""
        return self.box[3], self.box[3]


class TankScene(LatticeScene):
    """Tank [0, width] x [0, wall_height] (inner faces), walls left, right and below, open top;
    water fills [0, fluid_width] x [0, fluid_height]. The hydrostatic tank and the dam break."""

    def __init__(self, case):
        s, l0 = case["scene"], case["particles"]["l0"]
        self.l0 = l0
        if s["kind"] == "tank":
            width, fw, fh = s["width"], s["width"], s["depth"]
            self.still_water = s["depth"]
        else:
            width, fw, fh = s["tank_width"], s["column_width"], s["column_height"]
            self.still_water = 0.0  # dry bed: gauges read the depth above the bed
        self.nx = round(width / l0)
        self.nfx, self.nfy = round(fw / l0), round(fh / l0)
        self.nwall = math.ceil(s["wall_height"] / l0 - 1e-9)
        self.layers = self._layers(case)
        self.col_range = (-self.layers, self.nx + self.layers)
        self.row_range = (-self.layers, self.nwall)
        self.width, self.fluid_width, self.fluid_height = self.nx * l0, self.nfx * l0, self.nfy * l0
        self.box = (0.0, self.width, 0.0, self.nwall * l0)
        self.piston = case["wavemaker"]["kind"] != "none"
        self.piston_top = self.nwall * l0   # a piston is the whole left wall
        self.expected_speed = math.sqrt(2.0 * case["physics"]["g"] * self.fluid_height)
        if s["kind"] == "tank":  # still water: the start-up transient, a fall of about one l0
            self.expected_speed = math.sqrt(case["physics"]["g"] * l0)
        if self.piston:
            self.expected_speed = max(self.expected_speed, make_wavemaker(case).peak_speed)

    def bed_height(self, x):
        return np.zeros_like(np.asarray(x, float))

    def regions(self, ix, iy):
        """(solid, interior, fluid) masks: walls left, right and below up to the wall height."""
        interior = (ix >= 0) & (ix < self.nx) & (iy >= 0)
        solid = ~interior & (iy < self.nwall)
        fluid = interior & (ix < self.nfx) & (iy < self.nfy)
        return solid, interior, fluid

    def far_wall(self):
        """(x of the right-hand wall's face, height of its foot): the wall the wall force is read on."""
        return self.width, 0.0

    def describe(self):
        return f"tank {self.width:g} m, water {self.fluid_width:g} x {self.fluid_height:g} m"


class FlumeScene(LatticeScene):
    """The wave flume of Takanashi et al.: a piston at x = 0 (at rest), a flat bed to flat_length, a
    1/slope beach up to the vertical wall at x = length; still water `depth` over the flat bed.
    The bed is the staircase of lattice points below the bed line; the wall foot is where the beach
    meets the wall, and the bed runs on flat behind the wall and under the piston."""

    GAUGES = (("front", 0.02), ("x10", 10.0), ("x20", 20.0), ("offshore", 30.0))  # m from the wall

    def __init__(self, case):
        s, l0 = case["scene"], case["particles"]["l0"]
        self.l0 = l0
        self.length, self.depth, self.flat, self.slope = s["length"], s["depth"], s["flat_length"], s["slope"]
        self.nx = round(self.length / l0)
        self.length = self.nx * l0
        # flat_length = length: a flat bed to the wall (length rounded to the lattice may fall short of it)
        self.wall_foot = max((self.length - self.flat) / self.slope, 0.0)
        self.still_water = self.depth
        self.layers = L = self._layers(case)
        top = max(s["piston_height"], self.wall_foot + s["wall_height"])
        self.col_range = (-L, self.nx + L)
        self.row_range = (-L, math.ceil(top / l0 - 1e-9))
        self.box = (0.0, self.length, 0.0, top)
        self.n_piston = math.ceil(s["piston_height"] / l0 - 1e-9)
        self.piston_top = self.n_piston * l0
        self.n_wall_top = math.ceil((self.wall_foot + s["wall_height"]) / l0 - 1e-9)
        self.piston = case["wavemaker"]["kind"] != "none"
        self.expected_speed = math.sqrt(case["physics"]["g"] * self.depth)  # long-wave celerity
        self.spacing = s["probe_spacing"] or 2 * l0
        self.wall_height = s["wall_height"]
        # the basin behind the wall: `layers` columns of wall between (so no water on either side sees
        # the other), then the basin's columns, then its back wall
        self.n_basin = round(s.get("basin_length", 0.0) / l0)   # a case stored before the key: none
        if self.n_basin:
            self.col_range = (-L, self.nx + 2 * L + self.n_basin)
            # a row above the wall's top, so that the crest's top rows are layered as wall
            self.row_range = (-L, max(self.row_range[1], self.n_wall_top + 1))
            self.basin_start = (self.nx + L) * l0
            self.basin_end = self.basin_start + self.n_basin * l0

    def bed_height(self, x):
        x = np.asarray(x, float)
        return np.clip((x - self.flat) / self.slope, 0.0, self.wall_foot)

    def regions(self, ix, iy):
        """(solid, interior, fluid): the bed below its line (flat behind the wall and under the
        piston), the piston above the bed at x < 0 up to its height, the wall at x >= length."""
        x, y = (ix + 0.5) * self.l0, (iy + 0.5) * self.l0
        bed = self.bed_height(x)
        flume = (ix >= 0) & (ix < self.nx) & (y >= bed)
        interior = flume
        if self.n_basin:
            first = self.nx + self.layers
            interior = flume | ((ix >= first) & (ix < first + self.n_basin) & (y >= self.wall_foot))
            # the water runs over the crest into the basin: its top rows are wall, not dummy
            interior = interior | ((ix >= self.nx) & (ix < first) & (iy >= self.n_wall_top))
        solid = ~interior & np.where(ix < 0, (iy < 0) | (iy < self.n_piston), iy < self.n_wall_top)
        fluid = flume & (y < self.depth)
        return solid, interior, fluid

    @property
    def extent(self):
        return (0.0, self.basin_end, 0.0, self.box[3]) if self.n_basin else self.box

    @property
    def side_tops(self):
        """The piston's top on the left; on the right the wall's (or the basin's back wall's, as high)."""
        return self.piston_top, self.n_wall_top * self.l0

    def default_probes(self):
        """`bottom` at the wall foot and a line up the wall every `probe_spacing`; the four gauges."""
        pressure = [{"name": "bottom", "x": self.length, "y": self.wall_foot, "z": 0.0}]
        n = int(np.floor(self.wall_height / self.spacing + 1e-9))
        pressure += [{"name": f"w{k:03d}", "x": self.length, "y": self.wall_foot + k * self.spacing,
                      "z": k * self.spacing} for k in range(1, n + 1)]
        gauges = [{"name": name, "x": self.length - d, "distance_from_wall": d} for name, d in self.GAUGES
                  if d < self.length]
        return pressure, gauges

    def far_wall(self):
        """(x of the wall's face, height of its foot, where the beach meets it)."""
        return self.length, self.wall_foot

    def describe(self):
        bed = (f"flat {self.flat:g} m then 1/{self.slope:g} to the wall foot at {self.wall_foot:.4g} m"
               if self.wall_foot > 0 else "the bed flat to the wall")
        basin = f", a {self.n_basin * self.l0:g} m basin behind the wall" if self.n_basin else ""
        return (f"flume {self.length:g} m, depth {self.depth:g} m, {bed} "
                f"({'dry' if self.wall_foot >= self.depth else 'wet'} "
                f"wall, {max(self.depth - self.wall_foot, 0):.3g} m of still water at it){basin}")


def make_scene(case):
    kind = case["scene"]["kind"]
    if kind in ("tank", "dam_break"):
        return TankScene(case)
    if kind == "flume":
        return FlumeScene(case)
    raise ValueError(f"scene kind {kind!r} has no builder")
