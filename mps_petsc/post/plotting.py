"""matplotlib for every figure the package draws: headless, saved at one resolution."""
import os

DPI = 150


def pyplot():
    """matplotlib.pyplot on the Agg backend (reports are made on cluster nodes without a display).
    Imported here, not at the top: every mps-flume command imports the report, and most never draw;
    at the top it would add 25 MB and 0.3 s to every rank of a run (measured), beyond budget.BASELINE."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save(fig, path):
    """The figure to `path` through a temporary file and a rename: an interrupted save leaves the old
    file or none, never half a PNG."""
    plt = pyplot()
    stem, ext = os.path.splitext(os.fspath(path))
    tmp = f"{stem}.tmp{os.getpid()}{ext}"   # the extension last: matplotlib takes the format from it
    try:
        fig.savefig(tmp, dpi=DPI, bbox_inches="tight")
        os.replace(tmp, path)
    finally:
        plt.close(fig)  # pyplot keeps every open figure alive otherwise
        if os.path.exists(tmp):
            os.unlink(tmp)
