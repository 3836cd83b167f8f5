"""Files a run writes: probe series, particle snapshots (+XDMF), JSON, checkpoints.

probes.py: probes.h5 (ProbeWriter, read_probes); snapshots.py: particles.h5 + particles.xdmf for
ParaView (SnapshotWriter); atomic.py: files written whole or not at all (text, JSON, small HDF5 files;
read_h5); json_attrs.py: HDF5 attributes that hold JSON; writer_base.py: what the two writers share;
checkpoint.py: checkpoint.h5; keeper.py: when the run loop writes one; stopper.py: the stop on a signal.

Plain serial h5py code, used on MPI rank 0 only (the caller gathers the data).
Crash safety: HDF5 without SWMR gives no guarantee for a file whose writer dies in the
middle of a write, so every writer calls ``File.flush()`` after each batch it writes;
a process killed between batches leaves a complete file. Readers truncate all probe
series to the shortest one in case a kill landed between two dataset resizes.
"""
