"""Data the package ships (importlib.resources, so a non-editable install finds it too): the reference
records the validation tools compare with, and the cases (the repository's `cases/` links here).

- `martin_moyce_1952.csv`: Martin, J.C. & Moyce, W.J. (1952), "An experimental study of the collapse
  of liquid columns on a rigid horizontal plane", Phil. Trans. R. Soc. A 244, 312-324: surge-front
  position of a water column of width a and height 2a on a dry bed. T = t sqrt(2g/a), Z = z/a (front
  distance from the back wall over a); digitized points of the series a = 2.25 in and a = 1.125 in.
  Z starts at 1.
- `zhou_1999/`: Zhou, Z.Q., De Kat, J.O. & Buchner, B. (1999), "A nonlinear 3-D approach to simulate
  green water dynamics on deck", Proc. 7th Int. Conf. Numerical Ship Hydrodynamics, Nantes (the MARIN
  dam-break experiment): a water column 1.2 m long and H = 0.6 m high against the back wall of a
  3.22 m tank, dry bed. Digitized records as distributed with the OpenMPS benchmark set: p2.csv,
  pressure (Pa) on the far wall 0.16 m above the floor (sensor diameter 90 mm); h1.csv, h2.csv, water
  heights (m) at 2.725 m and 2.228 m from the back wall. Time in s from the record's start (about the
  release); tau = t sqrt(g/H) with g = 9.8 as in the records. A small spurious hump (<= 0.16 rho g H)
  before tau = 2 is digitization noise.
- `cases/`: the case files (TOML).
"""
from importlib.resources import as_file, files


def path(*parts):
    """A file or folder of the package's data as a filesystem path (str)."""
    target = files(__name__).joinpath(*parts)
    with as_file(target) as p:   # a real path for a normal or editable install (no temporary copy)
        return str(p)
