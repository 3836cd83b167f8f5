"""The estimate's files in a folder: estimate.json (the summary) and estimate.h5 (/time, /piston,
/eta/<gauge>, /wall/depth, /wall/pressure_foot, /wall/force; attributes case and summary), each written
atomically (output/atomic.py), an earlier estimate's replaced. `mps-flume estimate --out DIR` writes them;
the report writes them into a run folder and reads them back there instead of solving again."""
import os

from ..output.atomic import read_h5, write_h5_atomic, write_json_atomic

JSON, H5 = "estimate.json", "estimate.h5"


def write(out, case, summary, series, flume):
    rho, g = flume.rho, flume.g
    hw = series["wall_depth"]
    data = {"/time": series["t"], "/piston": series["X"]}
    for k, q in enumerate(flume.gauges):
        data[f"/eta/{q['name']}"] = series["eta"][:, k]
    data.update({"/wall/depth": hw, "/wall/pressure_foot": rho * g * hw, "/wall/force": 0.5 * rho * g * hw ** 2})
    units = {"/time": "s", "/piston": "m", "/wall/depth": "m", "/wall/pressure_foot": "Pa", "/wall/force": "N/m",
             **{f"/eta/{q['name']}": "m" for q in flume.gauges}}
    write_h5_atomic(os.path.join(out, H5), data, attrs={"case": case, "summary": summary}, units=units)
    write_json_atomic(os.path.join(out, JSON), summary)


def read(folder):
    """(case, summary, {"t", "eta": {gauge: array}, "wall_depth"}) of the estimate in folder, or None
    when there is none or it cannot be read (then the caller solves again)."""
    try:
        data, attrs = read_h5(os.path.join(folder, H5))
        series = {"t": data["/time"], "wall_depth": data["/wall/depth"],
                  "eta": {k[len("/eta/"):]: v for k, v in data.items() if k.startswith("/eta/")}}
        case, summary = attrs["case"], attrs["summary"]
    except (OSError, KeyError, ValueError):
        return None
    return (case, summary, series) if isinstance(case, dict) and isinstance(summary, dict) else None
