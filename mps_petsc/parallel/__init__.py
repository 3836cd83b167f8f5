"""MPI slab decomposition: slabs, migration, halos, balance."""
