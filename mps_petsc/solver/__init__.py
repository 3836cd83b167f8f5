"""The pressure Poisson equation with PETSc: assembly, KSP, PETSc option checks."""
