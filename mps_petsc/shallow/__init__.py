"""The shallow-water estimate: the flume by the 1D nonlinear shallow-water equations, in seconds.

solver.py: the finite-volume scheme (HLL, hydrostatic reconstruction, moving mesh, walls);
flume.py: a flume case's bathymetry, piston, gauges and wall, run and summarised.
No MPI, no PETSc: it runs on one process.
"""
