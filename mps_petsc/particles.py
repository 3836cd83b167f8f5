"""Particle kinds and the structure-of-arrays particle store (owned first, ghosts after)."""
import numpy as np

FLUID, WALL, DUMMY = 0, 1, 2  # WALL: pressure solved there; DUMMY: fills number density only
STATIC, PISTON = 0, 1          # body: walls with body PISTON move as the wavemaker prescribes
KIND_NAMES = {FLUID: "fluid", WALL: "wall", DUMMY: "dummy"}

# name -> dtype of every per-particle field; all fields travel with a particle (migration, halo)
FIELDS = {
    "x": np.float64, "y": np.float64, "u": np.float64, "v": np.float64,
    "p": np.float64, "n": np.float64, "kind": np.int8, "body": np.int8, "gid": np.int64,
    "ax": np.float64, "ay": np.float64,   # viscous acceleration, computed at the end of a step
    "bx": np.float64, "by": np.float64,   # position at the last halo build (the ghosts were chosen there)
    "gx": np.float64, "gy": np.float64,   # pressure gradient of the last correction
}


class Particles:
    """Flat arrays of equal length; rows 0..n_owned-1 are owned, the rest are ghosts."""

    def __init__(self, arrays, n_owned=None):
        size = len(arrays["x"])
        self.a = {k: np.ascontiguousarray(arrays[k] if k in arrays else np.zeros(size), dtype=t)
                  for k, t in FIELDS.items()}
        self.n_owned = len(self.a["x"]) if n_owned is None else n_owned

    def __getattr__(self, name):
        try:
            return self.__dict__["a"][name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def size(self):
        return len(self.a["x"])

    def owned_in_order(self, order):
        """The owned particles rearranged by `order` (ghosts dropped)."""
        return Particles({k: v[:self.n_owned][order] for k, v in self.a.items()})
