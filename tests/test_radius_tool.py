"""tools/radius: the PPE's non-zeros per row that its table quotes for a Laplacian radius are the
assembled matrix's (the fullest row of the unperturbed lattice). Lattice points at exactly re
(4 of them at re = 4 l0) have w = 0 only up to the positions' rounding, so a row may hold them too:
at most lattice_count(re) + 1 entries."""
import os

import numpy as np
import pytest

from conftest import CASES
from mps_petsc.case.load import load_case
from mps_petsc.mps.neighbors import neighbor_list
from mps_petsc.simulation.step import Simulation
from mps_petsc.mps.weights import lattice_count
from mps_petsc.tools.radius import nonzeros


def test_nonzeros_are_the_neighbours_with_weight():
    """13 / 29 / 45 at re = 2.1 / 3.1 / 4 l0; at 4 l0 the four lattice points at r = 4 l0 do not count."""
    assert [nonzeros(re) for re in (2.1, 3.1, 4.0)] == [13, 29, 45]
    assert lattice_count(4.0) + 1 == 49


@pytest.mark.parametrize("re", [2.1, 3.1, 4.0])
def test_nonzeros_per_row_match_the_matrix(re):
    case = load_case(os.path.join(CASES, "dam_break.toml"),
                     ["particles.l0=0.0146", f"mps.re_density={re}", f"mps.re_laplacian={re}"])
    sim = Simulation(case)
    sim.rebuild_halo()
    P = sim.parts
    ptr, idx = neighbor_list(P.x, P.y, P.n_owned, sim.re_max)
    solved = sim.pressure_rows(P, ptr, idx)
    A, _, _, _ = sim.pressure_system(P, ptr, idx, solved)
    indptr = A.getValuesCSR()[0]
    A.destroy()
    assert nonzeros(re) <= np.diff(indptr).max() <= lattice_count(re) + 1
