"""report.md's buffered-wall section: the run's raw wall force through the default rubber pads of
2, 5 and 10 mm (post/buffer.py; `mps-flume buffer DIR` for other pads)."""
from .. import buffer



def buffer_md(run):
    """Lines of the section, or [] when the run has no wall force record long enough."""
    d = run["probes"]
    if not d or d.get("force") is None or d["time"].size < 3:
        return []
    try:
        rows = buffer.run_table(d, run["summary"].get("impact_time"))
    except ValueError as e:
        run["missing"].append(f"buffered wall ({e})")
        return []
    return ["## Buffered wall", "",
            "The raw wall force through rubber pads between the wall face and its frame (a face on a "
            "spring-dashpot; the defaults are assumptions, README). A pad cuts a pulse short against its "
            "natural period T_n and amplifies one near it; the standing load passes whole.", "",
            buffer.markdown_table(rows, buffer.DEFAULTS), ""]
