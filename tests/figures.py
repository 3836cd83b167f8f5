"""Reading a written figure back (tests of post/report.py): a figure is a drawing, not a blank or a
solid block, and holds the colours its data are drawn in (a long data line has far more pixels of its
colour than its legend sample, about 40)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402

# matplotlib's default cycle and the report's greys
TAB_BLUE, TAB_ORANGE, TAB_GREEN, TAB_RED = (0.122, 0.467, 0.706), (1.0, 0.498, 0.055), (0.173, 0.627, 0.173), \
    (0.839, 0.153, 0.157)
RAW_GREY, WALL_GREY = (0.65, 0.65, 0.65), (0.45, 0.45, 0.45)


def rgb(path):
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 300, img.shape
    return img[..., :3]


def check_png(path):
    """A readable PNG of a drawing: between 1 % and 60 % of its pixels inked (darker than light grey)."""
    ink = float(np.any(rgb(path) < 0.85, axis=-1).mean())
    assert 0.01 < ink < 0.6, (path.name, ink)


def colour_pixels(path, colour, tol=0.04):
    """Pixels within tol of colour in every channel."""
    return int(np.all(np.abs(rgb(path) - np.asarray(colour)) < tol, axis=-1).sum())


def colourful_pixels(path, spread=0.25):
    """Pixels whose channels differ by more than `spread` (a colour map, not grey or black)."""
    im = rgb(path)
    return int((im.max(axis=-1) - im.min(axis=-1) > spread).sum())
