"""The assembled pressure Poisson matrix: symmetric, positive definite, and solved to tolerance."""
import os

import numpy as np
import pytest
from petsc4py import PETSc

from conftest import CASES
from mps_petsc.case.load import load_case
from mps_petsc.mps.neighbors import neighbor_list
from mps_petsc.particles import FLUID
from mps_petsc.simulation.step import Simulation


@pytest.fixture(scope="module")
def system():
    case = load_case(os.path.join(CASES, "dam_break.toml"), ["particles.l0=0.0146"])
    sim = Simulation(case)
    sim.rebuild_halo()
    P = sim.parts
    rng = np.random.default_rng(7)
    fluid = P.kind == FLUID
    # squeeze the column a little and jitter it, so the source term is not zero
    P.x[fluid] = P.x[fluid] * 0.99 + rng.normal(0, 0.03 * sim.l0, fluid.sum())
    P.y[fluid] = P.y[fluid] * 0.99 + rng.normal(0, 0.03 * sim.l0, fluid.sum())
    ptr, idx = neighbor_list(P.x, P.y, P.n_owned, sim.re_max)
    solved = sim.pressure_rows(P, ptr, idx)
    A, rhs, _, _ = sim.pressure_system(P, ptr, idx, solved)
    yield sim, A, rhs, solved[:P.n_owned].astype(bool)
    A.destroy()


def test_free_surface_is_dirichlet(system):
    sim, A, rhs, solved = system
    P = sim.parts
    n = P.n_owned
    fluid = P.kind[:n] == FLUID
    # the column's top row and the dry walls are p = 0, its interior is solved: the rule's number
    # density (at its own radius, every particle kind counted), summed here by brute force
    assert 0 < solved[fluid].sum() < fluid.sum()
    r = np.hypot(P.x[:n, None] - P.x[None, :], P.y[:n, None] - P.y[None, :])
    np.fill_diagonal(r, np.inf)
    re_s = sim.re_s
    n_s = np.where(r < re_s, re_s / np.maximum(r, 1e-300) - 1.0, 0.0).sum(axis=1)
    surface = fluid & (n_s < sim.beta * sim.n0_s)
    assert surface.any() and not solved[surface].any()
    # and no more than the rule's radius deep: every fluid particle further than that under the
    # column's top and inside its free side is solved (one row with the default's 2.1 l0)
    top, side = P.y[:n][fluid].max(), P.x[:n][fluid].max()
    inner = fluid & (P.y[:n] < top - re_s) & (P.x[:n] < side - re_s)
    assert inner.any() and solved[inner].all()
    # a Dirichlet row is the diagonal alone, with a zero right-hand side
    indptr, cols, vals = A.getValuesCSR()
    dirichlet = ~solved[P.kind[:n] != 2]
    assert np.all(np.diff(indptr)[dirichlet] == 1) and np.all(rhs[dirichlet] == 0)
    assert np.all(np.diff(indptr)[~dirichlet] > 1)


def test_matrix_is_symmetric_positive_definite(system):
    sim, A, rhs, solved = system
    At = A.copy()
    At.transpose()
    At.axpy(-1.0, A)
    assert At.norm(PETSc.NormType.FROBENIUS) <= 1e-12 * A.norm(PETSc.NormType.FROBENIUS)
    x = A.createVecRight()
    rng = np.random.default_rng(3)
    y = A.createVecLeft()
    for _ in range(5):
        x.setArray(rng.normal(size=x.getLocalSize()))
        A.mult(x, y)
        assert x.dot(y) > 0
    # diagonally dominant, with strict dominance on rows next to the free surface
    indptr, cols, vals = A.getValuesCSR()
    diag = A.getDiagonal().getArray()
    off = np.add.reduceat(np.abs(vals), indptr[:-1]) - np.abs(diag)
    assert np.all(diag >= off * (1 - 1e-12))
    assert np.any(diag > off * 1.01)


@pytest.mark.parametrize("pc", ["hypre", "gamg"])
def test_ksp_residual_below_tolerance(system, pc):
    sim, A, rhs, solved = system
    opts = PETSc.Options()
    opts["pc_type"] = pc
    try:
        from mps_petsc.solver.ppe import PressureSolver
        solver = PressureSolver(sim.comm)
    finally:
        del opts["pc_type"]
    assert solver.ksp.getPC().getType() == pc
    p, its = solver.solve(A, rhs, np.zeros(rhs.size))
    b, x, r = A.createVecRight(), A.createVecRight(), A.createVecLeft()
    b.setArray(rhs)
    x.setArray(p)
    A.mult(x, r)
    r.aypx(-1.0, b)
    assert 0 < its < 100
    assert r.norm() <= 1e-6 * b.norm()
    # a warm start from the answer needs (almost) no iterations
    p2, its2 = solver.solve(A, rhs, p)
    assert its2 <= 1


def test_preconditioner_reuse_rebuilds_every_n_solves(system):
    """solver.pc_reuse = 3: the preconditioner is built at solves 1, 4, 7 (PCSetUp counted by the
    solver), and a reused one still solves to tolerance, on a matrix whose values change."""
    sim, A, rhs, solved = system
    from mps_petsc.solver.ppe import PressureSolver
    solver = PressureSolver(sim.comm, pc_reuse=3)
    b = A.createVecRight()
    PETSc.Log.begin()
    setup = PETSc.Log.Event("PCSetUp")   # PETSc's own count of preconditioner builds
    for k in range(7):
        before = setup.getPerfInfo()["count"]
        B = A.copy()
        B.scale(1.0 + 0.05 * k)   # a new matrix each step, as in a run
        p, its = solver.solve(B, rhs, np.zeros(rhs.size))
        assert solver.setups == 1 + k // 3, (k, solver.setups)
        assert (setup.getPerfInfo()["count"] > before) == (k % 3 == 0), k
        x, r = B.createVecRight(), B.createVecLeft()
        b.setArray(rhs)
        x.setArray(p)
        B.mult(x, r)
        r.aypx(-1.0, b)
        assert r.norm() <= 1e-6 * b.norm()
        B.destroy()


def test_preconditioner_rebuilt_afresh_and_when_stale(system):
    """A new row numbering or a checkpoint (build_afresh, called at every halo build and
    checkpoint) rebuilds the preconditioner at the next solve; so does a solve whose iterations
    grew past pc_rebuild_growth times those of the first solve with it: here a matrix whose
    diagonal moves away from the one the AMG hierarchy was built for."""
    sim, A, rhs, solved = system
    from mps_petsc.solver.ppe import PressureSolver
    solver = PressureSolver(sim.comm, pc_reuse=100, rebuild_growth=1.5)
    solver.solve(A, rhs, np.zeros(rhs.size))
    solver.solve(A, rhs, np.zeros(rhs.size))
    assert solver.setups == 1
    solver.build_afresh()
    solver.solve(A, rhs, np.zeros(rhs.size))
    assert solver.setups == 2
    first = solver._first_its
    # the same hierarchy for a matrix far from its own: iterations grow, and the next solve rebuilds
    B = A.copy()
    d = B.getDiagonal()
    d.setArray(d.getArray() * np.linspace(1.0, 30.0, d.getLocalSize()))
    B.setDiagonal(d)
    _, its = solver.solve(B, rhs, np.zeros(rhs.size))
    assert solver.setups == 2 and its > 1.5 * first, (its, first)
    solver.solve(B, rhs, np.zeros(rhs.size))
    assert solver.setups == 3
    B.destroy()


def test_blocks_do_not_depend_on_chunks(system):
    """The PPE rows written in chunks (one per numba thread) close up into the blocks one chunk
    writes: both MPIAIJ blocks, with the rank's columns split off as on a middle rank."""
    from mps_petsc.solver.ppe import assemble
    sim, A, rhs, solved = system
    P = sim.parts
    ptr, idx = neighbor_list(P.x, P.y, P.n_owned, sim.re_max)
    mask = sim.pressure_rows(P, ptr, idx)
    m = sim.rows.size
    lo, hi = m // 3, 2 * m // 3   # a diagonal block in the middle: both blocks have entries
    out = [assemble(P.x, P.y, P.kind, sim.rows, ptr, idx, sim.re_l, sim.lap_coef, sim.col, mask,
                    sim.lap_coef * sim.n0_l, lo, hi, parts=parts) for parts in (1, 4)]
    for one, four in zip(*out):
        for a, b in zip(one, four):
            np.testing.assert_array_equal(a, b)
    (dptr, dcols, _), (optr, ocols, _) = out[0]
    assert dcols.size > m and ocols.size > 0 and dptr[-1] + optr[-1] == A.getInfo()["nz_used"]


def test_rows_in_any_neighbour_order_give_the_same_blocks(system):
    """Neighbours in column order (particles in cell order) skip the row sort; in any other order
    (here every row reversed) the rows are sorted and come out the same."""
    from mps_petsc.solver.ppe import assemble
    sim, A, rhs, solved = system
    P = sim.parts
    ptr, idx = neighbor_list(P.x, P.y, P.n_owned, sim.re_max)
    mask = sim.pressure_rows(P, ptr, idx)
    m = sim.rows.size
    rev = np.concatenate([idx[ptr[i]:ptr[i + 1]][::-1] for i in range(P.n_owned)])
    out = [assemble(P.x, P.y, P.kind, sim.rows, ptr, order, sim.re_l, sim.lap_coef, sim.col, mask,
                    sim.lap_coef * sim.n0_l, m // 3, 2 * m // 3) for order in (idx, rev)]
    for (p1, c1, v1), (p2, c2, v2) in zip(*out):
        np.testing.assert_array_equal(p1, p2)
        np.testing.assert_array_equal(c1, c2)
        np.testing.assert_allclose(v1, v2, rtol=1e-13)
        starts = p1[:-1]
        assert np.all((np.diff(c1) > 0) | np.isin(np.arange(1, c1.size), starts[1:]))  # sorted rows


def test_laplacian_radius_under_the_list_s_gives_the_same_blocks(system):
    """At a Laplacian radius under the neighbour list's (3.1 l0 in a 4 l0 list) the pairs within it
    are kept per row (by the density pass, kernels.number_density) with their weights; the blocks
    are those computed pair by pair from the whole list, and no row keeps a pair past the radius."""
    from mps_petsc.mps.kernels import number_density
    from mps_petsc.solver.ppe import assemble
    sim, A, rhs, solved = system
    P = sim.parts
    n = P.n_owned
    ptr, idx = neighbor_list(P.x, P.y, n, sim.re_max)
    mask = sim.pressure_rows(P, ptr, idx)
    m = sim.rows.size
    re = 3.1 * sim.l0
    lap_idx, w_lap, stop = np.empty_like(idx), np.empty(idx.size), np.empty(n, ptr.dtype)
    nd, w_pair = np.empty(n), np.empty(idx.size)
    number_density(P.x, P.y, P.kind, n, ptr, idx, sim.re_n, nd, np.empty(n, np.int8), w_pair, re, lap_idx, w_lap, stop)
    np.testing.assert_array_equal(nd, P.n[:n])   # the density itself as without the pairs
    kept = np.concatenate([lap_idx[ptr[i]:stop[i]] for i in range(n)])
    rows_of = np.repeat(np.arange(n), stop - ptr[:-1])
    r = np.hypot(P.x[kept] - P.x[rows_of], P.y[kept] - P.y[rows_of])
    assert 0.3 * idx.size < kept.size < 0.8 * idx.size and r.max() <= re
    whole = np.repeat(np.arange(n), np.diff(ptr))
    assert kept.size == np.sum(np.hypot(P.x[idx] - P.x[whole], P.y[idx] - P.y[whole]) < re)
    out = [assemble(P.x, P.y, P.kind, sim.rows, ptr, lap_idx, re, sim.lap_coef, sim.col, mask,
                    sim.lap_coef * sim.n0_l, m // 3, 2 * m // 3, None, w_lap, stop=stop),
           assemble(P.x, P.y, P.kind, sim.rows, ptr, idx, re, sim.lap_coef, sim.col, mask,
                    sim.lap_coef * sim.n0_l, m // 3, 2 * m // 3)]
    for one, other in zip(*out):
        for a, b in zip(one, other):
            np.testing.assert_array_equal(a, b)


def _pc_view(solver, A, rhs, path):
    """The preconditioner's settings as PETSc prints them, after a solve has set it up."""
    solver.solve(A, rhs, np.zeros(rhs.size))
    viewer = PETSc.Viewer().createASCII(str(path), comm=PETSc.COMM_WORLD)
    solver.ksp.getPC().view(viewer)
    viewer.destroy()
    return " ".join(open(path).read().split())


def test_boomeramg_defaults_reach_hypre_and_the_users_flags_win(system, tmp_path):
    """solver/ppe.py's BoomerAMG settings are what hypre runs with (coarsening, threshold, the hybrid
    Gauss-Seidel sweeps forward down and backward up); a -pc_hypre_boomeramg_* flag of the user's wins
    over its key, and -pc_hypre_boomeramg_relax_type_all over both sweeps."""
    from mps_petsc.solver.ppe import BOOMERAMG, RELAX_ALL, PressureSolver
    sim, A, rhs, _ = system
    opts = PETSc.Options()
    keys = [*BOOMERAMG, RELAX_ALL]
    saved = {k: opts.getString(k) for k in keys if opts.hasName(k)}

    def clear():
        for k in keys:
            if opts.hasName(k):
                del opts[k]
    try:
        clear()
        text = _pc_view(PressureSolver(sim.comm), A, rhs, tmp_path / "defaults.txt")
        assert "Relax down SOR/Jacobi Relax up backward-SOR/Jacobi" in text
        assert "Threshold for strong coupling 0.5" in text and "Coarsen type HMIS" in text
        clear()
        opts[RELAX_ALL] = "Jacobi"
        opts["pc_hypre_boomeramg_strong_threshold"] = "0.25"
        text = _pc_view(PressureSolver(sim.comm), A, rhs, tmp_path / "user.txt")
        assert "Relax down Jacobi Relax up Jacobi" in text
        assert "Threshold for strong coupling 0.25" in text and "Coarsen type HMIS" in text
    finally:
        clear()
        for k, v in saved.items():
            opts[k] = v


def test_sparsified_preconditioner_keeps_short_couplings_and_row_sums(system):
    """solver.pc_radius: the preconditioner's matrix keeps A's couplings within the radius exactly,
    drops the others and lumps them onto the diagonal (row sums as A's), stays symmetric; CG on A
    preconditioned with it reaches A's tolerance and A's own solution."""
    from mps_petsc.mps.weights import weight
    from mps_petsc.solver.ppe import PressureSolver, assemble
    from mps_petsc.solver.sparse_pc import sparsified
    sim, A, rhs, solved = system
    P = sim.parts
    ptr, idx = neighbor_list(P.x, P.y, P.n_owned, sim.re_max)
    mask = sim.pressure_rows(P, ptr, idx)
    m = sim.rows.size
    cut = sim.lap_coef * weight(2.1 * sim.l0, sim.re_l)
    for lo, hi in ((m // 3, 2 * m // 3), (0, m)):   # a middle rank's rows (both blocks), one rank's
        blocks = assemble(P.x, P.y, P.kind, sim.rows[lo:hi], ptr, idx, sim.re_l, sim.lap_coef, sim.col, mask,
                          sim.lap_coef * sim.n0_l, lo, hi)
        pc = sparsified(blocks, cut)
        assert pc[0][0][-1] + pc[1][0][-1] < 0.5 * (blocks[0][0][-1] + blocks[1][0][-1])  # 2.1 of 4 l0
        Ad, Pd = (dense(bl[0], lo, m) + dense(bl[1], 0, m) for bl in (blocks, pc))
        off = np.ones_like(Ad, dtype=bool)
        off[np.arange(hi - lo), lo + np.arange(hi - lo)] = False
        strong = off & (-Ad >= cut)
        assert strong.any() and (off & (Ad < 0) & ~strong).any()
        np.testing.assert_array_equal(Pd[strong], Ad[strong])
        assert np.all(Pd[off & ~strong] == 0)
        np.testing.assert_allclose(Pd.sum(axis=1), Ad.sum(axis=1), rtol=0, atol=1e-12 * np.abs(Ad).max() * 50)
    np.testing.assert_array_equal(Pd, Pd.T)
    solver = PressureSolver(sim.comm)
    A_pc = solver.matrix(pc, sim.m_global)
    p_ref, its_ref = PressureSolver(sim.comm).solve(A, rhs, np.zeros(rhs.size))
    p, its = solver.solve(A, rhs, np.zeros(rhs.size), A_pc)
    A_pc.destroy()
    b, x, r = A.createVecRight(), A.createVecRight(), A.createVecLeft()
    b.setArray(rhs)
    x.setArray(p)
    A.mult(x, r)
    r.aypx(-1.0, b)
    assert r.norm() <= 1e-7 * b.norm() and its < 3 * its_ref
    np.testing.assert_allclose(p, p_ref, rtol=0, atol=1e-5 * np.abs(p_ref).max())


def dense(block, offset, m):
    """One of assemble()'s CSR blocks as a dense array of m columns, its columns shifted by offset
    (the diagonal block's are local)."""
    indptr, cols, vals = block
    out = np.zeros((indptr.size - 1, m))
    out[np.repeat(np.arange(indptr.size - 1), np.diff(indptr)), cols + offset] = vals
    return out
