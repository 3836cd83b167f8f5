"""report.md's buffered-wall section: the run's raw wall force through the default rubber pads of
2, 5 and 10 mm (post/buffer.py; `mps-flume buffer DIR` for other pads)."""
from .. import buffer, stabilization

PADS_M = (0.002, 0.005, 0.010)


def buffer_md(run):
    """Lines of the section, or [] when the run has no wall force record long enough."""
    d = run["probes"]
    if not d or d.get("force") is None or d["time"].size < 3:
        return []
    case = d["attrs"].get("case") if isinstance(d["attrs"].get("case"), dict) else {}
    st = case.get("stabilization", {})
    impact = run["summary"].get("impact_time")
    rows = buffer.buffer_table(d["time"], d["force"]["Fx"], PADS_M, impact, st.get("impulsive_window", 0.5),
                               st.get("half_width", stabilization.AVERAGE_HALF_WIDTH),
                               st.get("median_window", stabilization.MEDIAN_WINDOW))
    return ["## Buffered wall", "",
            "The raw wall force through rubber pads between the wall face and its frame (a face on a "
            "spring-dashpot; the defaults are assumptions, README). A pad cuts a pulse short against its "
            "natural period T_n and amplifies one near it; the standing load passes whole.", "",
            buffer.markdown_table(rows, buffer.DEFAULTS), ""]
