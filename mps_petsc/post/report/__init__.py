"""Design-report figures and markdown for one flume run, and for a sweep of runs.

    write_report(run_dir, out_dir)        -> file names written (fig04/09/10/11, snapshot_impact, fig12
                                             when the run has a wall-force record, fig13 for a flume
                                             the shallow-water estimate could solve, report.md)
    write_sweep_report(runs_dir, out_dir) -> file names written (fig06, fig07, sweep.md)

Inputs are the run folder's summary.json, probes.h5 (plus its /stabilized group) and particles.h5; a
flume run's shallow-water estimate is kept beside them (estimate.json, estimate.h5: estimate.py).
A short or failed run leaves nulls and gaps: every figure is drawn only when its data exist, and
report.md says what was missing instead of raising, so a report is always produced.
"""
from .markdown import write_report
from .sweep import write_sweep_report

__all__ = ["write_report", "write_sweep_report"]
