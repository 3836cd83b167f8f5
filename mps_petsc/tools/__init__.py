"""Studies outside the run path: speed/accuracy tradeoff, convergence, benchmarks."""
