"""The MPS time loop: the Simulation object and its step."""
