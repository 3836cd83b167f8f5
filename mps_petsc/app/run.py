"""`mps-flume run`: the refusals that need no PETSc (time step, ranks, memory), PETSc's start-up with
the run's PETSc flags, then the time loop (app/loop.py). Every refusal (exit 2) comes before the output
folder exists."""
from ..case import budget
from ..scene.build import make_scene
from .errors import error


def time_step_problem(case, path):
    """A fixed dt past the stability limits fails before anything is written (never a silent blow-up)."""
    t, l0 = case["time"], case["particles"]["l0"]
    if t["adaptive"]:
        return None
    c = make_scene(case).expected_speed * t["dt"] / l0
    if c > 1:
        return (f"{path}: time.dt: Courant number {c:.3g} > 1 at the scene's expected speed: particles "
                f"would cross l0 in a step; use dt <= {t['dt'] / c * t['courant_max']:.3g} or time.adaptive = true")
    nu = case["physics"]["nu"] if case["physics"]["viscosity"] else 0.0
    if nu > 0 and t["dt"] > 0.125 * l0**2 / nu:
        return (f"{path}: time.dt: above the explicit viscous limit 0.125 l0^2/nu = {0.125 * l0**2 / nu:.3g} s")
    return None


def run(case, opts):
    # PETSc's init order, the one place importing inside a function: MPI starts (not at the CLI's
    # import: `check` and `--help` start neither MPI nor PETSc); then PETSc with the run's flags
    # (solver/petsc.py), before the time loop's modules import PETSc
    from ..parallel import comm as mpi

    from ..solver import petsc
    comm = mpi.world()
    why = budget.refusal(case, opts["case"], comm, mpi.node_sums) or time_step_problem(case, opts["case"])
    if why:
        return error(why)
    petsc.start(opts["petsc"], comm)
    from . import loop
    return loop.run(case, opts, comm)
