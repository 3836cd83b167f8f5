"""The collision guard, mps/collision.py (Koshizuka's model), on hand-made particle pairs whose
answers follow from the impulse along the line of centres:

- two fluid particles (equal masses) closer than `dist` and approaching each lose (1+e)/2 of the
  approaching relative normal velocity: afterwards they recede at e times the approach speed, the
  tangential velocities and the total momentum are unchanged;
- a fluid particle closer than `wall_dist` to a wall (or dummy) particle and approaching it loses (1+e)
  of it: it leaves at e times its approach speed relative to the wall, which does not move;
- receding pairs, and pairs farther apart than the distances, are untouched;
- the velocities before the correction are read (Jacobi form): the answer does not depend on the
  particle order.
Every expected number below is worked out by hand from those rules, not taken from a run."""
import numpy as np
import pytest

from mps_petsc.mps.collision import close_pair_shifts, collision
from mps_petsc.mps.neighbors import neighbor_list
from mps_petsc.particles import DUMMY, FLUID, WALL

L0 = 0.02
E = 0.2          # restitution
DT = 1e-3
DIST, WALL_DIST = 0.5 * L0, 0.8 * L0   # collision.distance and the pmin scheme's collision.wall_distance


def collide(x, y, u, v, kind, dist=DIST, wall_dist=WALL_DIST, e=E, dt=DT):
    x, y, u, v = (np.array(a, float) for a in (x, y, u, v))
    kind = np.array(kind, np.int8)
    ptr, idx = neighbor_list(x, y, x.size, L0)   # every pair within l0: more than either distance
    collision(x, y, u, v, kind, x.size, ptr, idx, dist, wall_dist, e, dt, np.zeros((4, x.size)))
    return x, y, u, v


def test_oblique_fluid_pair():
    """A at the origin, B at 0.4 l0 along n = (0.6, 0.8) (a 3-4-5 triangle); u_A = (1, 0.5),
    u_B = (-0.5, 0) m/s. Approach speed (u_A - u_B).n = (1.5, 0.5).(0.6, 0.8) = 1.3 m/s. Each loses
    (1+e)/2 * 1.3 = 0.78 m/s along n: u_A = (1 - 0.468, 0.5 - 0.624) = (0.532, -0.124),
    u_B = (-0.5 + 0.468, 0.624) = (-0.032, 0.624)."""
    x, y = [0.0, 0.24 * L0], [0.0, 0.32 * L0]
    x1, y1, u, v = collide(x, y, [1.0, -0.5], [0.5, 0.0], [FLUID, FLUID])
    np.testing.assert_allclose(u, [0.532, -0.032], rtol=0, atol=1e-12)
    np.testing.assert_allclose(v, [-0.124, 0.624], rtol=0, atol=1e-12)
    n, t = np.array([0.6, 0.8]), np.array([-0.8, 0.6])
    rel = np.array([u[0] - u[1], v[0] - v[1]])
    assert rel @ n == pytest.approx(-E * 1.3, abs=1e-12)        # recede at e times the approach
    assert rel @ t == pytest.approx(-0.9, abs=1e-12)            # (1.5, 0.5).(-0.8, 0.6): untouched
    assert u.sum() == pytest.approx(0.5, abs=1e-12) and v.sum() == pytest.approx(0.5, abs=1e-12)  # momentum
    # kinetic energy lost: (1 - e^2) of the normal part, (1 - 0.04) * (1/2)(1/2) 1.3^2 per unit mass
    ke0 = 0.5 * (1.0 + 0.25 + 0.25)
    ke1 = 0.5 * float(u @ u + v @ v)
    assert ke0 - ke1 == pytest.approx((1 - E * E) * 0.25 * 1.3 ** 2, rel=1e-12)
    # the positions move by dt times the velocity change
    np.testing.assert_allclose(x1 - np.array(x), DT * (u - np.array([1.0, -0.5])), rtol=0, atol=1e-15)
    np.testing.assert_allclose(y1 - np.array(y), DT * (v - np.array([0.5, 0.0])), rtol=0, atol=1e-15)


@pytest.mark.parametrize("wall", [WALL, DUMMY])
def test_fluid_falling_on_a_wall_bounces_with_e(wall):
    """A fluid particle 0.3 l0 above a wall particle at rest, falling at 2 m/s and sliding at 1 m/s:
    it loses (1+e) * 2 = 2.4 m/s of its normal velocity and leaves upwards at e * 2 = 0.4 m/s; its
    sliding velocity and the wall particle are untouched."""
    x, y, u, v = collide([0.0, 0.0], [0.3 * L0, 0.0], [1.0, 0.0], [-2.0, 0.0], [FLUID, wall])
    assert v[0] == pytest.approx(E * 2.0, abs=1e-12) and u[0] == 1.0
    assert (x[1], y[1], u[1], v[1]) == (0.0, 0.0, 0.0, 0.0)
    assert y[0] == pytest.approx(0.3 * L0 + DT * 2.4, abs=1e-15)


def test_a_moving_wall_pushes_the_water_ahead_of_it():
    """A piston particle moving at 0.5 m/s catches a fluid particle 0.6 l0 ahead of it moving at 0.2 m/s:
    relative to the wall the water approaches at 0.3 m/s and leaves at e * 0.3 = 0.06 m/s, so
    u = 0.5 + 0.06 = 0.56 m/s (the wall's velocity is prescribed and stays 0.5)."""
    _, _, u, _ = collide([0.0, 0.6 * L0], [0.0, 0.0], [0.5, 0.2], [0.0, 0.0], [WALL, FLUID])
    assert u[1] == pytest.approx(0.56, abs=1e-12) and u[0] == 0.5


def test_receding_or_distant_pairs_are_untouched():
    # (separation in l0, kind of B, u_A, u_B): A at x = 0, B at x = sep, velocities along x
    cases = [(0.3, FLUID, -1.0, 1.0),     # close but receding
             (0.3, FLUID, 1.0, 1.0),      # close, same velocity: not approaching
             (0.55, FLUID, 1.0, -1.0),    # approaching, farther than dist = 0.5 l0
             (0.3, WALL, -1.0, 0.0),      # leaving a wall
             (0.85, WALL, 1.0, 0.0)]      # approaching a wall from beyond wall_dist = 0.8 l0
    for sep, kb, ua, ub in cases:
        x, y, u, v = collide([0.0, sep * L0], [0.0, 0.0], [ua, ub], [0.3, -0.3], [FLUID, kb])
        assert (u.tolist(), v.tolist(), x.tolist()) == ([ua, ub], [0.3, -0.3], [0.0, sep * L0]), (sep, kb)


def test_a_wall_farther_than_dist_but_within_wall_dist_is_felt():
    """0.6 l0 from a wall: beyond the fluid-fluid distance (0.5 l0), inside the wall distance (0.8 l0)."""
    _, _, u, _ = collide([0.0, 0.6 * L0], [0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [FLUID, WALL])
    assert u[0] == pytest.approx(-E * 1.0, abs=1e-12)


def test_three_in_a_row_jacobi():
    """A, B, C 0.4 l0 apart on a line at 1, 0, -1 m/s. With the velocities before the correction read
    (Jacobi), A-B and B-C each carry an approach of 1 m/s: A loses 0.6, C gains 0.6, B gains and loses
    0.6. Result (0.4, 0, -0.4) m/s, momentum 0, whatever the order. (A sequential update would let
    the second pair see B's corrected velocity and give an order-dependent answer.)"""
    for order in ([0, 1, 2], [2, 1, 0], [1, 0, 2], [1, 2, 0]):
        xs, us = np.array([0.0, 0.4 * L0, 0.8 * L0]), np.array([1.0, 0.0, -1.0])
        _, _, u, _ = collide(xs[order], np.zeros(3), us[order], np.zeros(3), [FLUID] * 3)
        back = np.empty(3)
        back[order] = u
        np.testing.assert_allclose(back, [0.4, 0.0, -0.4], rtol=0, atol=1e-12)


def test_cloud_result_does_not_depend_on_particle_order_and_keeps_momentum():
    """A squeezed, jittered block of fluid over a wall row, random velocities: many pairs collide at
    once. A permutation of the particles gives the permuted answer; among fluid particles alone the
    total momentum is kept (each pair's impulses are equal and opposite)."""
    rng = np.random.default_rng(11)
    gx, gy = np.meshgrid(np.arange(8) * 0.45 * L0, np.arange(6) * 0.45 * L0)
    xf = gx.ravel() + rng.normal(0, 0.05 * L0, gx.size)
    yf = gy.ravel() + 0.6 * L0 + rng.normal(0, 0.05 * L0, gx.size)
    xw = np.arange(-1, 9) * 0.45 * L0
    x = np.concatenate([xf, xw])
    y = np.concatenate([yf, np.zeros(xw.size)])
    kind = np.concatenate([np.full(xf.size, FLUID), np.full(xw.size, WALL)])
    u = np.concatenate([rng.normal(0, 1, xf.size), np.zeros(xw.size)])
    v = np.concatenate([rng.normal(-1, 1, xf.size), np.zeros(xw.size)])
    ref = collide(x, y, u, v, kind)
    changed = np.hypot(ref[2] - u, ref[3] - v) > 1e-9
    assert changed.sum() > 20                      # the guard really acted on many particles
    perm = rng.permutation(x.size)
    out = collide(x[perm], y[perm], u[perm], v[perm], kind[perm])
    for a, b in zip(ref, out):
        np.testing.assert_allclose(b, a[perm], rtol=1e-12, atol=1e-14)

    # fluid only (no walls): momentum kept to rounding
    f = slice(0, xf.size)
    _, _, u2, v2 = collide(x[f], y[f], u[f], v[f], kind[f])
    assert np.hypot(u2 - u[f], v2 - v[f]).max() > 0.1
    assert u2.sum() == pytest.approx(u[f].sum(), abs=1e-12)
    assert v2.sum() == pytest.approx(v[f].sum(), abs=1e-12)


# ---------------------------------------------------------------- overlapping pairs opened (min_separation)
GAP = 0.3 * L0


def opened(x, y, kind, gid=None, wall_gap=0.0):
    x, y = np.array(x, float), np.array(y, float)
    kind = np.array(kind, np.int8)
    gid = np.arange(x.size) if gid is None else np.array(gid, np.int64)
    ptr, idx = neighbor_list(x, y, x.size, L0)
    shift = np.zeros((3, x.size))
    close_pair_shifts(x, y, kind, x.size, ptr, idx, GAP, gid, shift, wall_gap)
    return x + shift[0], y + shift[1], shift[2]


def test_overlapping_fluid_pair_opens_to_the_gap_about_its_centre():
    """Two fluid particles 0.1 l0 apart along (0.6, 0.8): each moves (0.3 - 0.1)/2 l0 = 0.1 l0 away
    from the other, so they end 0.3 l0 apart with their midpoint where it was."""
    x, y = [0.0, 0.06 * L0], [0.0, 0.08 * L0]
    x1, y1, moved = opened(x, y, [FLUID, FLUID])
    assert np.hypot(x1[1] - x1[0], y1[1] - y1[0]) == pytest.approx(GAP, rel=1e-12)
    assert x1.mean() == pytest.approx(np.mean(x), abs=1e-15) and y1.mean() == pytest.approx(np.mean(y), abs=1e-15)
    np.testing.assert_allclose([x1[0], y1[0]], [-0.06 * L0, -0.08 * L0], rtol=0, atol=1e-15)
    assert moved.tolist() == [1.0, 1.0]


def test_pairs_at_the_gap_are_left_alone_and_a_wall_pair_only_with_a_wall_gap():
    """Fluid particles 0.31 l0 apart do not move. A fluid particle 0.1 l0 from a wall particle moves
    only with a wall gap (collision.wall_separation), and then all of the shortfall itself, along the
    pair's line: to 0.4 l0 from it with a gap of 0.4 l0; the wall particle stays."""
    x1, y1, moved = opened([0.0, 0.31 * L0], [0.0, 0.0], [FLUID, FLUID])
    np.testing.assert_array_equal(x1, [0.0, 0.31 * L0])
    x2, y2, moved2 = opened([0.0, 0.1 * L0], [0.0, 0.0], [FLUID, WALL])
    np.testing.assert_array_equal(x2, [0.0, 0.1 * L0])
    assert moved.sum() == 0 and moved2.sum() == 0
    x3, y3, moved3 = opened([0.0, 0.06 * L0], [0.0, 0.08 * L0], [FLUID, WALL], wall_gap=0.4 * L0)
    np.testing.assert_allclose([x3[0], y3[0]], [-0.18 * L0, -0.24 * L0], rtol=0, atol=1e-15)
    assert (x3[1], y3[1]) == (0.06 * L0, 0.08 * L0) and moved3.tolist() == [1.0, 0.0]
    x4, _, moved4 = opened([0.0, 0.45 * L0], [0.0, 0.0], [FLUID, WALL], wall_gap=0.4 * L0)
    assert x4[0] == 0.0 and moved4.sum() == 0


def test_coincident_particles_part_along_x_by_gid():
    """Two fluid particles at one point part along x, the lower global number to the left, gap apart."""
    x1, y1, _ = opened([0.5 * L0, 0.5 * L0], [0.0, 0.0], [FLUID, FLUID], gid=[7, 3])
    np.testing.assert_allclose(x1, [0.65 * L0, 0.35 * L0], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(y1, [0.0, 0.0])


def test_opening_does_not_depend_on_the_particle_order():
    """Three fluid particles, two of them overlapping the middle one: the moves are computed from the
    positions as given (Jacobi form), so reversing the order gives the same positions."""
    x, y, kind = [0.0, 0.15 * L0, 0.3 * L0], [0.0, 0.02 * L0, 0.0], [FLUID] * 3
    a = opened(x, y, kind, gid=[0, 1, 2])
    b = opened(x[::-1], y[::-1], kind, gid=[2, 1, 0])
    np.testing.assert_allclose(a[0], b[0][::-1], rtol=0, atol=1e-18)
    np.testing.assert_allclose(a[1], b[1][::-1], rtol=0, atol=1e-18)
    # the middle one is pushed by both: the x parts cancel by symmetry, the y parts add upwards
    assert a[0][1] == pytest.approx(0.15 * L0, abs=1e-15) and a[1][1] > 0.02 * L0
