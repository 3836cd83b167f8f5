"""Wall pressure sensors with a face: the mean pressure of the wall particles over the sensor's
diameter, as a transducer reads it (Zhou et al. 1999 used a 90 mm one; OpenMPS averages the wall
particles within that band), instead of a circle of fluid and wall particles around a point."""
from numba import njit

from ..particles import WALL


@njit(cache=True)
def sensor_sums(x, y, p, kind, n, px, py, half, vertical, reach, out):
    """Sum and count of the wall particles' pressure over each sensor's face: within half[k] of the
    sensor along its wall and within reach of it across (the wall layer sits l0/2 behind the face)."""
    out[:] = 0.0
    for i in range(n):
        if kind[i] != WALL:
            continue
        for k in range(px.size):
            along, across = (y[i] - py[k], x[i] - px[k]) if vertical[k] else (x[i] - px[k], y[i] - py[k])
            if abs(along) <= half[k] and abs(across) <= reach:
                out[0, k] += p[i]
                out[1, k] += 1.0
