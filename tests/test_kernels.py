"""MPS operators on a square lattice: constants, and exactness on the fields they must reproduce."""
import csv
import os

import numpy as np
import pytest

from conftest import DATA
from mps_petsc.mps import kernels, weights
from mps_petsc.mps.collision import collision
from mps_petsc.mps.gradient import pressure as gradient
from mps_petsc.mps.neighbors import NeighborSearch, neighbor_list
from mps_petsc.particles import FLUID

L0 = 0.02


def lattice(m=13):
    k = np.arange(m) * L0
    x, y = [a.ravel().copy() for a in np.meshgrid(k, k)]
    return x, y


def interior(x, y, re):
    """Indices whose full neighbourhood of radius re lies inside the lattice."""
    lo, hi = x.min() + re + 1e-12, x.max() - re - 1e-12
    return np.flatnonzero((x > lo) & (x < hi) & (y > lo) & (y < hi))


def rows():
    with open(os.path.join(DATA, "mps_lattice_constants.csv")) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


@pytest.mark.parametrize("row", rows(), ids=lambda r: f"re={r['re_over_l0']}")
def test_lattice_constants_match_reference(row):
    n0, lam = weights.lattice_constants(row["re_over_l0"], L0)
    assert n0 == pytest.approx(row["n0"], rel=2e-5)
    assert lam / L0**2 == pytest.approx(row["lambda_over_l0_sq"], rel=2e-5)


@pytest.mark.parametrize("re_l0", [2.1, 3.1, 4.0])
def test_number_density_of_interior_is_n0(re_l0):
    x, y = lattice()
    re = re_l0 * L0
    ptr, idx = neighbor_list(x, y, x.size, re)
    n, wet = np.empty(x.size), np.empty(x.size, np.int8)
    kernels.number_density(x, y, np.zeros(x.size, np.int8), x.size, ptr, idx, re, n, wet, np.empty(idx.size))
    assert wet.all()  # every particle here is fluid with fluid neighbours
    n0, _ = weights.lattice_constants(re_l0, L0)
    inner = interior(x, y, re)
    assert inner.size > 0
    np.testing.assert_allclose(n[inner], n0, rtol=1e-12)
    # a particle on the edge sees fewer neighbours
    assert n[0] < 0.5 * n0


@pytest.mark.parametrize("re_l0", [2.1, 4.0])
def test_laplacian_of_quadratic_is_exact(re_l0):
    x, y = lattice()
    re = re_l0 * L0
    n0, lam = weights.lattice_constants(re_l0, L0)
    f = 3.0 * x**2 - 1.5 * x * y + 2.0 * y**2 + 0.7 * x - 4.0 * y + 1.0  # lap f = 6 + 4 = 10
    ptr, idx = neighbor_list(x, y, x.size, re)
    ax, ay = np.empty(x.size), np.empty(x.size)
    kind = np.zeros(x.size, np.int8)  # fluid: the viscous term is computed there
    kernels.viscous_acceleration(x, y, f, -2 * f, kind, x.size, ptr, idx, re, 2 * weights.DIM / (lam * n0),
                                 0.5, ax, ay)
    np.testing.assert_allclose(ax[interior(x, y, re)], 0.5 * 10.0, rtol=1e-9)    # nu lap f
    np.testing.assert_allclose(ay[interior(x, y, re)], -2 * 0.5 * 10.0, rtol=1e-9)


@pytest.mark.parametrize("pmin", [False, True], ids=["seed", "pmin"])
@pytest.mark.parametrize("re_l0", [2.1, 4.0])
def test_gradient_of_linear_is_exact(pmin, re_l0):
    x, y = lattice()
    re = re_l0 * L0
    n0, _ = weights.lattice_constants(re_l0, L0)
    p = 5000.0 - 1200.0 * x + 9810.0 * y
    kind = np.full(x.size, FLUID, np.int8)
    ptr, idx = neighbor_list(x, y, x.size, re)
    gx, gy = np.empty(x.size), np.empty(x.size)
    w_pair = np.empty(idx.size)   # the density pass keeps the pair weights the gradient uses
    kernels.number_density(x, y, kind, x.size, ptr, idx, re, np.empty(x.size), np.empty(x.size, np.int8), w_pair)
    gradient.pressure_gradient(x, y, p, kind, x.size, ptr, idx, re, n0, int(pmin), False, gx, gy, w_pair)
    inner = interior(x, y, re)
    np.testing.assert_allclose(gx[inner], -1200.0, rtol=1e-9)
    np.testing.assert_allclose(gy[inner], 9810.0, rtol=1e-9)


def test_pmin_scale_spans_the_seed_and_pmin_forms():
    """mps.pmin_scale k sets p^_i = p_i - k (p_i - min): on a jittered cloud with a random pressure,
    k = 1 is Koshizuka's p_min form bit for bit, k = 0 the seed's p_i form, and the gradient is linear
    in k between (so k = 0.5 is their mean)."""
    rng = np.random.default_rng(7)
    x, y = lattice()
    x, y = x + rng.uniform(-0.2, 0.2, x.size) * L0, y + rng.uniform(-0.2, 0.2, y.size) * L0
    re = 4.0 * L0
    n0, _ = weights.lattice_constants(4.0, L0)
    p = rng.uniform(0.0, 4000.0, x.size)
    kind = np.full(x.size, FLUID, np.int8)
    ptr, idx = neighbor_list(x, y, x.size, re)
    w_pair = np.empty(idx.size)
    kernels.number_density(x, y, kind, x.size, ptr, idx, re, np.empty(x.size), np.empty(x.size, np.int8), w_pair)

    def grad(pmin, k):
        gx, gy = np.empty(x.size), np.empty(x.size)
        gradient.pressure_gradient(x, y, p, kind, x.size, ptr, idx, re, n0, int(pmin), False, gx, gy, w_pair, k)
        return np.concatenate([gx, gy])

    koshizuka, seed = grad(True, 1.0), grad(False, 1.0)
    assert np.abs(koshizuka - seed).max() > 0.1 * np.abs(seed).max()   # the two forms differ here
    np.testing.assert_allclose(grad(True, 0.0), seed, rtol=1e-9, atol=1e-9 * np.abs(seed).max())
    np.testing.assert_allclose(grad(True, 0.5), 0.5 * (seed + koshizuka), rtol=1e-9,
                               atol=1e-9 * np.abs(seed).max())


def test_neighbor_list_matches_brute_force():
    rng = np.random.default_rng(1)
    x, y = rng.uniform(0, 0.3, 400), rng.uniform(0, 0.2, 400)
    re = 0.035
    ptr, idx = neighbor_list(x, y, 250, re)  # rows: the first 250, columns: all 400
    d = np.hypot(x[:250, None] - x[None, :], y[:250, None] - y[None, :])
    for i in range(250):
        expect = set(np.flatnonzero((d[i] <= re) & (np.arange(400) != i)))
        assert set(idx[ptr[i]:ptr[i + 1]]) == expect


def test_neighbor_list_does_not_depend_on_chunks():
    """Rows written in chunks (one per thread) close up into the list one chunk writes, also when
    the row capacity is too small at first and the search grows it."""
    rng = np.random.default_rng(2)
    x, y = rng.uniform(0, 0.3, 900), rng.uniform(0, 0.2, 900)
    active = rng.uniform(size=700) > 0.2
    lists = []
    for parts in (1, 3):
        search = NeighborSearch(0.03)
        search.cap, search.chunks = 4, parts
        ptr, idx = search(x, y, 700, active)
        lists.append((ptr.copy(), idx.copy()))
        assert search.cap > 4 and np.diff(ptr).max() > 4 and np.all(np.diff(ptr)[~active] == 0)
    np.testing.assert_array_equal(lists[0][0], lists[1][0])
    np.testing.assert_array_equal(lists[0][1], lists[1][1])


def test_collision_removes_approach_and_keeps_momentum():
    # two fluid particles 0.3 l0 apart, closing at 2 m/s: with e = 0.2 they leave at 0.4 m/s
    x, y = np.array([0.0, 0.3 * L0]), np.zeros(2)
    u, v = np.array([1.0, -1.0]), np.zeros(2)
    kind = np.full(2, FLUID, np.int8)
    ptr, idx = neighbor_list(x, y, 2, L0)
    collision(x, y, u, v, kind, 2, ptr, idx, 0.5 * L0, 0.5 * L0, 0.2, 1e-3, np.zeros((4, 2)))
    assert u[0] + u[1] == pytest.approx(0.0, abs=1e-14)
    assert u[1] - u[0] == pytest.approx(0.2 * 2.0)
