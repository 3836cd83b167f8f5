"""Initial particle lattices (tank, dam break, flume) and wavemakers."""
