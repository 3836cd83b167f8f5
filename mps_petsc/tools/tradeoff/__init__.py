"""`mps-flume tradeoff`: what each cost-saving setting does to the answer.

Its usage and method: cli.py's docstring (the command's help).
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
