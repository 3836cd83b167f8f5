"""The step's checks as one numba pass: non-finite values, a particle too fast or out of the domain,
one thrown over the walls, the largest displacement since the last halo build (simulation/checks.py
reads it)."""
import numpy as np
from numba import njit

from ..particles import FLUID


@njit(cache=True)
def health(x, y, u, v, p, kind, n_rows, xb, yb, x0, x1, y0, y1, top_left, top_right, dt, l0, out, where):
    """The step's checks in one pass over the owned rows: out = [any non-finite value, any particle
    moving more than l0 in a step, any fluid particle outside [x0, x1] x [y0, y1] but a spilled one,
    the fastest finite speed, the largest squared displacement from (xb, yb), any spilled fluid
    particle (is_spilled)]; where = the particle of each check (the first non-finite, the fastest,
    the first outside), -1 for none."""
    bad = 0.0
    fast = 0.0
    gone = 0.0
    spilled = 0.0
    top = -1.0
    moved = 0.0
    where[:] = -1
    for i in range(n_rows):
        if not (np.isfinite(x[i]) and np.isfinite(y[i]) and np.isfinite(u[i]) and np.isfinite(v[i])
                and np.isfinite(p[i])):
            if bad == 0.0:
                where[0] = i
            bad = 1.0
            continue
        s = np.hypot(u[i], v[i])
        if s > top:
            top = s
            where[1] = i
        if kind[i] == FLUID and (x[i] < x0 or x[i] > x1 or y[i] < y0 or y[i] > y1):
            if is_spilled(x[i], y[i], x0, x1, y1, top_left, top_right):
                spilled = 1.0
            elif gone == 0.0:
                gone = 1.0
                where[2] = i
        moved = max(moved, (x[i] - xb[i]) ** 2 + (y[i] - yb[i]) ** 2)
    if top * dt > l0:
        fast = 1.0
    else:
        where[1] = -1
    out[0] = bad
    out[1] = fast
    out[2] = gone
    out[3] = max(top, 0.0)
    out[4] = moved
    out[5] = spilled


@njit(cache=True, inline="always")
def is_spilled(x, y, x0, x1, y1, top_left, top_right):
    """A fluid particle past the domain's left side (x0) at or above the left wall's top, or past its
    right side (x1) at or above the right wall's, and under y1, went over that wall (a splash, a
    run-up jet): it left the water, where one below the top went through the wall."""
    return y <= y1 and ((x < x0 and y >= top_left) or (x > x1 and y >= top_right))


@njit(cache=True)
def spilled_rows(x, y, kind, n_rows, x0, x1, y1, top_left, top_right, out):
    """out[i] = 1 for the rows i < n_rows that are spilled fluid particles (is_spilled), else 0."""
    for i in range(n_rows):
        out[i] = kind[i] == FLUID and is_spilled(x[i], y[i], x0, x1, y1, top_left, top_right)
