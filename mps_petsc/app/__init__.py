"""The mps-flume command: CLI, run, check."""
