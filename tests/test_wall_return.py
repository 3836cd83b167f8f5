"""Water back out of the walls (mps/wall/penetration.py): a fluid particle found more than 0.25 l0
inside a wall, a floor or behind the moving piston goes back to the water's side, 0.1 l0 past the
face, without the velocity that took it in; every other particle is left exactly as it was."""
import os

import numpy as np
import pytest

from conftest import CASES
from mps_petsc.case.load import load_case
from mps_petsc.particles import FLUID
from mps_petsc.simulation.step import Simulation


def _sim(case, *sets):
    sim = Simulation(load_case(os.path.join(CASES, case), list(sets)))
    sim.rebuild_halo()
    return sim


def _put(sim, x, y, u, v):
    """The first owned fluid particle moved to (x, y) with velocity (u, v); the others' state."""
    P = sim.parts
    i = int(np.flatnonzero(P.kind[:P.n_owned] == FLUID)[0])
    P.x[i], P.y[i], P.u[i], P.v[i] = x, y, u, v
    rest = np.ones(P.n_owned, bool)
    rest[i] = False
    return i, {k: P.a[k][:P.n_owned][rest].copy() for k in ("x", "y", "u", "v")}, rest


@pytest.mark.parametrize("where", ["far wall", "floor", "back wall corner"])
def test_particle_inside_a_tank_wall_goes_back_to_the_water(where):
    sim = _sim("hydrostatic.toml", "particles.l0=0.05")
    l0, width = sim.l0, sim.scene.width
    start, face, out = {"far wall": ((width + 0.38 * l0, 0.2), (width, 0.2), (-1, 0)),
                        "floor": ((0.5, -0.3 * l0), (0.5, 0.0), (0, 1)),
                        "back wall corner": ((-0.2 * l0, -0.2 * l0), (0.0, 0.0), (np.sqrt(0.5), np.sqrt(0.5)))}[where]
    i, before, rest = _put(sim, *start, u=-0.4 * out[0] + 0.3 * out[1], v=-0.4 * out[1] - 0.3 * out[0])
    sim._return_to_fluid(sim.parts, 0.0)
    P = sim.parts
    assert P.x[i] == pytest.approx(face[0] + 0.1 * l0 * out[0], abs=1e-12)
    assert P.y[i] == pytest.approx(face[1] + 0.1 * l0 * out[1], abs=1e-12)
    # the velocity into the wall is gone; along the face it is kept
    assert P.u[i] * out[0] + P.v[i] * out[1] == pytest.approx(0.0, abs=1e-12)
    assert -P.u[i] * out[1] + P.v[i] * out[0] == pytest.approx(-0.3, abs=1e-12)
    assert sim.wall_returns()["count"] == 1
    # the momentum the wall took: the particle's mass times the velocity it lost into the wall
    lost = 0.4 * sim.rho * sim.l0**2
    assert sim.wall_returns()["impulse_Ns_per_m"] == pytest.approx([-lost * out[0], -lost * out[1]], abs=1e-12)
    for k, a in before.items():
        assert np.array_equal(P.a[k][:P.n_owned][rest], a)


def test_particle_moving_out_of_a_wall_keeps_its_velocity():
    sim = _sim("hydrostatic.toml", "particles.l0=0.05")
    i, _, _ = _put(sim, sim.scene.width + 0.3 * sim.l0, 0.2, -0.5, 0.1)
    sim._return_to_fluid(sim.parts, 0.0)
    assert (sim.parts.u[i], sim.parts.v[i]) == (-0.5, 0.1)
    assert sim.parts.x[i] == pytest.approx(sim.scene.width - 0.1 * sim.l0, abs=1e-12)


def test_particle_behind_the_moving_piston_goes_in_front_of_it():
    """The water is at its start positions and the piston at t = 2.5 s, X(t) > 0.5 m out: every fluid
    particle more than 0.25 l0 behind the face goes 0.1 l0 in front of it at the piston's speed; the
    rest, just ahead of the face included, stays as it was."""
    sim = _sim("flume_s30_T10.toml", "particles.l0=0.2")
    t = 2.5   # the piston halfway out, at its fastest
    X, up = sim.wavemaker.displacement(t), sim.wavemaker.velocity(t)
    assert X > 0.5 and up > 0.5
    i, before, rest = _put(sim, X + 0.3 * sim.l0, 0.5, 0.1, 0.0)
    P, n = sim.parts, sim.parts.n_owned
    behind = (P.kind[:n] == FLUID) & (P.x[:n] < X - 0.25 * sim.l0)
    assert behind.sum() > 10
    sim._return_to_fluid(P, t)
    assert np.allclose(P.x[:n][behind], X + 0.1 * sim.l0, atol=1e-12) and np.allclose(P.u[:n][behind], up)
    assert sim.wall_returns()["count"] == behind.sum()
    assert (P.x[i], P.u[i]) == (X + 0.3 * sim.l0, 0.1)
    stay = rest & ~behind
    assert np.array_equal(P.x[:n][stay], before["x"][stay[rest]])


def test_contact_at_the_face_is_left_to_the_guard():
    """Within 0.25 l0 past a face a particle is touching the wall (its wall particles are 0.5 l0
    behind the face): that is the pressure's and the collision guard's."""
    sim = _sim("hydrostatic.toml", "particles.l0=0.05")
    i, _, _ = _put(sim, sim.scene.width + 0.2 * sim.l0, 0.2, 0.5, 0.1)
    sim._return_to_fluid(sim.parts, 0.0)
    assert (sim.parts.x[i], sim.parts.u[i]) == (sim.scene.width + 0.2 * sim.l0, 0.5)
    assert sim.wall_returns()["count"] == 0


def test_still_water_is_never_moved():
    sim = _sim("hydrostatic.toml", "particles.l0=0.05")
    P = sim.parts
    x, y = P.x.copy(), P.y.copy()
    sim._return_to_fluid(P, 0.0)
    assert sim.wall_returns()["count"] == 0 and np.array_equal(P.x, x) and np.array_equal(P.y, y)
