"""Files a run writes: probe series, particle snapshots (+XDMF), JSON, checkpoints."""
