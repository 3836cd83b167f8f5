"""The stop on a signal: SIGTERM and SIGINT seen by every rank at the same step."""
import signal
import time

import numpy as np

from ..parallel.comm import allreduce_max


class Stopper:
    """SIGTERM and SIGINT only set a flag; poll() (collective, once a step) tells every rank at
    the same step whether to stop, and whether the wall-clock checkpoint interval has passed
    (rank 0's clock decides)."""

    SIGNALS = (signal.SIGTERM, signal.SIGINT)

    def __init__(self, comm, wall_every=None):
        self.comm, self.wall_every = comm, wall_every
        self.signum = 0
        self.last = time.monotonic()
        self._old = {}

    def _handler(self, signum, frame):
        self.signum = self.signum or signum

    def install(self):
        self.last = time.monotonic()
        for s in self.SIGNALS:
            self._old[s] = signal.signal(s, self._handler)

    def uninstall(self):
        for s, h in self._old.items():
            signal.signal(s, h)
        self._old = {}

    def poll(self):
        """(signal number or 0, wall-clock checkpoint due), the same on every rank."""
        due = self.comm.Get_rank() == 0 and self.wall_every is not None and \
            time.monotonic() - self.last >= self.wall_every
        flags = np.array([self.signum, int(due)], np.int64)
        glob = allreduce_max(self.comm, flags)
        return int(glob[0]), bool(glob[1])

    def reset_wall(self):
        self.last = time.monotonic()
