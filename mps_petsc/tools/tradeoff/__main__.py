"""`python -m mps_petsc.tools.tradeoff ...`: the same as `mps-flume tradeoff ...`."""
import sys

from .cli import main

sys.exit(main(sys.argv[1:]))
