"""The Pareto front: the rows no other row of their scenario beats on wall time and primary error."""
from .accuracy import _finite


def pareto(points, tie=0.0):
    """Indices of the points (time, error) that no other point beats: no slower and no worse, and
    faster or better. Errors within `tie` (relative) of each other count as equal."""
    def same(a, b):
        return abs(a - b) <= tie * max(abs(a), abs(b))

    def beats(j, i):
        (tj, ej), (ti, ei) = points[j], points[i]
        no_worse = ej <= ei or same(ej, ei)
        return tj <= ti and no_worse and (tj < ti or (ej < ei and not same(ej, ei)))

    return [i for i in range(len(points)) if not any(beats(j, i) for j in range(len(points)) if j != i)]


ERROR_TIE = 0.005   # errors that agree to 0.5 % are the same answer: the faster row wins


def mark_pareto(rows):
    for name in dict.fromkeys(r["scenario"] for r in rows):
        idx = [k for k, r in enumerate(rows) if r["scenario"] == name and _finite(r.get("error"))
               and _finite(r.get("wall_s")) and not (name == "flume" and r.get("reference"))]
        for k in idx:
            rows[k]["pareto"] = ""
        for j in pareto([(rows[k]["wall_s"], rows[k]["error"]) for k in idx], ERROR_TIE):
            rows[idx[j]]["pareto"] = "yes"
    return rows
