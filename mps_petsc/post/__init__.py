"""Post-processing: stabilization, formulas, flume analysis, report, validation."""
