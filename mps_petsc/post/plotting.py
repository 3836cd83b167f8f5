"""matplotlib for every figure the package draws: headless, saved at one resolution."""
DPI = 150


def pyplot():
    """matplotlib.pyplot on the Agg backend (reports are made on cluster nodes without a display).
    Imported here, not at the top: every mps-flume command imports the report, and most never draw."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save(fig, path):
    plt = pyplot()
    try:
        fig.savefig(path, dpi=DPI, bbox_inches="tight")
    finally:
        plt.close(fig)  # pyplot keeps every open figure alive otherwise
