"""`mps-flume tradeoff`: what each cost-saving setting does to the answer.

    mps-flume tradeoff [--quick] --out DIR [--ranks 1 2] [--scenarios hydrostatic dam_break flume]
                       [--repeat N] [--resume | --overwrite] [--dry-run]

One run per row, each `mpirun -n R mps-flume run ...` in a subprocess, varying one setting at a time
around a base point (particle spacing, Courant number, the two MPS radii, -ksp_rtol, preconditioner,
preconditioner reuse, warm start, rank count) plus a few corners, on three scenarios with a reference:
- hydrostatic: bottom pressure averaged over t >= 0.5 s against rho g h (h the lattice water depth);
- dam_break: the surge front against Martin & Moyce (1952), mean |dZ|/Z for T <= 3, and its speed;
- flume (1/30, T = 10 s): bottom impulsive and standing pressures against the sweep's finest run,
  and the design pressure against Tanimoto p1.
dt = C l0 / expected speed, the scene's own speed scale (`mps-flume check` prints it).
The last --ranks value runs every row; the others give the rank-count rows.
Writes DIR/tradeoff.csv (after every row), DIR/pareto.png and DIR/tradeoff.md; a run that fails is a
row with its status and message. --resume keeps the rows already measured in DIR/runs; --repeat N
runs each row N times and keeps the fastest (a shared machine only ever adds time).
"""
# One concept a file: scenarios.py (the grid of settings: the scenarios, their rows, each row's dt and
# run folder), run.py (running a row, its repeats, the sweep), accuracy.py (the errors against the
# references), pareto_front.py (the Pareto front), outputs.py (tradeoff.csv, tradeoff.md, pareto.png),
# cli.py (the command line; __main__.py: `python -m mps_petsc.tools.tradeoff`). The names below are
# those app/cli.py, tools/convergence.py, run/presets and the tests take from the package.
from .accuracy import MARTIN_MOYCE, MM_SPEED, _finite, measure
from .cli import main
from .outputs import COLUMNS, read_csv, write_outputs
from .pareto_front import pareto
from .run import run_row, sweep
from .scenarios import A, BASE, CASES, SETTINGS, Scenario, _a, full_plan, quick_plan, rows_of, with_dt

__all__ = ["A", "BASE", "CASES", "COLUMNS", "MARTIN_MOYCE", "MM_SPEED", "SETTINGS", "Scenario", "full_plan",
           "main", "measure", "pareto", "quick_plan", "read_csv", "rows_of", "run_row", "sweep", "with_dt",
           "write_outputs"]
