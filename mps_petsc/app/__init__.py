"""The mps-flume command: cli (argparse subcommands), errors (one-line bad input), check, run (refusals,
PETSc start-up), loop (the time loop and its outputs), progress (terminal bar, batch-log lines)."""
