"""tools/radius: the PPE's non-zeros per row that its table quotes for a Laplacian radius are the
assembled matrix's (the fullest row of the unperturbed lattice). Lattice points at exactly re
(4 of them at re = 4 l0) have w = 0 only up to the positions' rounding, so a row may hold them too."""
import os

import numpy as np
import pytest

from conftest import CASES
from mps_petsc.case.load import load_case
from mps_petsc.mps.neighbors import neighbor_list
from mps_petsc.simulation.step import Simulation
from mps_petsc.tools.radius import nonzeros


@pytest.mark.parametrize("re", [2.1, 3.1, 4.0])
def test_nonzeros_per_row_match_the_matrix(re):
    case = load_case(os.path.join(CASES, "dam_break.toml"),
                     ["particles.l0=0.0146", f"mps.re_density={re}", f"mps.re_laplacian={re}"])
    sim = Simulation(case)
    sim.rebuild_halo()
    P = sim.parts
    ptr, idx = neighbor_list(P.x, P.y, P.n_owned, sim.re_max)
    solved = sim.pressure_rows(P, ptr, idx)
    A, _, _ = sim.pressure_system(P, ptr, idx, solved)
    indptr = A.getValuesCSR()[0]
    A.destroy()
    on_circle = 4 if re == 4.0 else 0
    assert nonzeros(re) <= np.diff(indptr).max() <= nonzeros(re) + on_circle
