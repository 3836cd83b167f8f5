"""Force and overturning moment per metre of width on the far (right-hand) vertical wall.

The wall is read off its own particles: the WALL particles of the first layer behind the face
x = face (the lattice puts them at face + l0/2, one every l0 up the wall), from the wall foot up. Each
stands for l0 of wall height, so with p_i its pressure

    F = sum_i p_i l0                (N/m, pushing the wall in +x)
    M = sum_i p_i l0 (y_i - y_foot) (N m/m, about the wall foot)

over the layer's particles with y_i >= y_foot: the midpoint rule of the integrals of p and p (y - y_foot)
over the wetted wall. The foot is y = 0 in the tank and the dam break, and where the beach meets the
wall in the flume. Each rank sums its owned particles; the two numbers are summed on rank 0.
"""
import numpy as np
from numba import njit

from ..parallel.comm import reduce_sum_to_root
from ..particles import WALL


@njit(cache=True)
def wall_force_sums(x, y, p, kind, n, face, l0, y_foot, out):
    """out[0] = sum p_i l0 and out[1] = sum p_i l0 (y_i - y_foot) over the rows i < n that are WALL
    particles of the layer behind the face (|x_i - (face + l0/2)| < l0/2) at y_i >= y_foot."""
    centre = face + 0.5 * l0
    f = 0.0
    m = 0.0
    for i in range(n):
        if kind[i] != WALL or abs(x[i] - centre) >= 0.5 * l0 or y[i] < y_foot:
            continue
        s = p[i] * l0
        f += s
        m += s * (y[i] - y_foot)
    out[0] = f
    out[1] = m


class WallForce:
    """The far wall's force and moment per metre at each probe sample (collective)."""

    def __init__(self, scene, comm):
        self.comm = comm
        self.l0 = scene.l0
        self.face, self.foot = scene.far_wall()

    def sample(self, parts):
        """[F, M] on rank 0, None elsewhere."""
        n = parts.n_owned
        local = np.zeros(2)
        wall_force_sums(parts.x, parts.y, parts.p, parts.kind, n, self.face, self.l0, self.foot, local)
        return reduce_sum_to_root(self.comm, local)
