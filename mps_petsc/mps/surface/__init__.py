"""Free-surface rules: which fluid particles get the Dirichlet row p = 0."""
