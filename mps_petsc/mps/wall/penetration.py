"""Water back out of the walls. A fluid particle can slip between two wall particles l0 apart: the
collision guard at 0.5 l0 leaves the gap's midpoint, 0.5 l0 from both, open, and the guard only
removes velocity along the line between two particles, which is across the gap at the midpoint.
Behind the face the particle sits among wall and dummy particles that carry the same pressure, so no
force pushes it out, and the PPE gives it and the wall rows around it a pressure many times the
water's (seen on the Zhou et al. 1999 dam break at H/40: one particle, 7-13 rho g H for the rest of
the run, and the wall sensor beside it reading 1.8 rho g H for 0.9 tau).

The solid is the scene's lattice cells (scene.regions): a fluid particle more than DEPTH past a face
(into a solid cell; nearer the face is contact, left to the pressure and the collision guard) goes back
to the nearest point of the nearest interior cell, then `INSET` further out, and loses the velocity component that
took it into the wall. A moving piston's face is X(t): a particle behind it goes back in front of
it and moves at least at the piston's speed. The returns and the momentum they took are counted
(summary.json `wall_returns`): a load on the wall that no probe reads, as the collision guard's."""
import numpy as np
from numba import njit, prange

from ...particles import FLUID

INSET = 0.1   # l0 past the interior cell's face: 0.6 l0 from the wall particles' centres
DEPTH = 0.25  # l0 past the face before a particle counts as inside: contact at the face is the guard's
SEARCH = 2    # cells around a solid cell searched for the interior


def solid_cells(scene):
    """(solid, ix0, iy0): the scene's solid lattice cells as an int8 grid over its columns and rows,
    and the lattice index of grid cell [0, 0]. Cell (ix, iy) is [ix l0, (ix+1) l0) x [iy l0, (iy+1) l0)."""
    ix, iy = np.meshgrid(np.arange(*scene.col_range), np.arange(*scene.row_range), indexing="ij")
    solid, _, _ = scene.regions(ix, iy)
    return solid.astype(np.int8), scene.col_range[0], scene.row_range[0]


@njit(cache=True, inline="always")
def _solid(solid, ix0, iy0, cx, cy):
    i, j = cx - ix0, cy - iy0
    if i < 0 or j < 0 or i >= solid.shape[0] or j >= solid.shape[1]:
        return False   # beyond the scene's walls (above them, or past the domain): not solid
    return solid[i, j] == 1


@njit(cache=True, parallel=True)
def return_to_fluid(x, y, u, v, kind, n_rows, solid, ix0, iy0, l0, piston, piston_x, piston_u, piston_top,
                    out):
    """Move every owned fluid particle found inside the solid back to the interior (see the module's
    docstring). out (3, >= n_rows): 1 where a particle was moved, and its velocity change (du, dv).
    piston: the scene's left wall is a piston whose face
    is at piston_x (moving at piston_u) up to piston_top; the lattice columns behind its rest face
    are then the bed only."""
    for i in prange(n_rows):
        out[0, i] = 0.0
        out[1, i] = 0.0
        out[2, i] = 0.0
        if kind[i] != FLUID:
            continue
        if piston and x[i] < piston_x - DEPTH * l0 and 0.0 <= y[i] < piston_top:
            x[i] = piston_x + INSET * l0
            out[0, i] = 1.0
            out[1, i] = max(piston_u - u[i], 0.0)
            u[i] += out[1, i]
            continue
        cx = int(np.floor(x[i] / l0))
        cy = int(np.floor(y[i] / l0))
        if piston and cx < 0:
            cx = 0   # behind the piston's rest face the piston handles the wall; only the bed is solid
        if not _solid(solid, ix0, iy0, cx, cy):
            continue
        best = np.inf
        bx = x[i]
        by = y[i]
        for di in range(-SEARCH, SEARCH + 1):
            for dj in range(-SEARCH, SEARCH + 1):
                ax, ay = cx + di, cy + dj
                if (piston and ax < 0) or _solid(solid, ix0, iy0, ax, ay):
                    continue
                px = min(max(x[i], ax * l0), (ax + 1) * l0)   # the cell's nearest point
                py = min(max(y[i], ay * l0), (ay + 1) * l0)
                d2 = (px - x[i]) ** 2 + (py - y[i]) ** 2
                if d2 < best:
                    best, bx, by = d2, px, py
        if best == np.inf or best <= (DEPTH * l0) ** 2:
            continue   # deeper than SEARCH cells (left to the run's checks), or only touching the face
        d = np.sqrt(best)
        ex, ey = (bx - x[i]) / d, (by - y[i]) / d   # out of the wall
        vn = u[i] * ex + v[i] * ey
        if vn < 0.0:   # moving further in: that component goes
            out[1, i] = -vn * ex
            out[2, i] = -vn * ey
            u[i] += out[1, i]
            v[i] += out[2, i]
        x[i] = bx + INSET * l0 * ex
        y[i] = by + INSET * l0 * ey
        out[0, i] = 1.0
