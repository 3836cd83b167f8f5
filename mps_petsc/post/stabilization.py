"""The seed paper's two-stage stabilization of an MPS wall-pressure record, and the split of the result
into an impulsive and a standing-wave pressure.

MPS wall pressure carries step-to-step oscillation far larger than the load. On a probe's record p(t)
(uniform step dt):

1. stage 1: centred time average over [t - 0.05 s, t + 0.05 s] (51 samples at dt = 0.002 s), with the
   band (min and max of p in the same window) to show how much was averaged away;
2. stage 2: running median of the stage-1 average over MEDIAN_WINDOW.

Both stages use truncated windows near the ends of the record (only the samples that exist), so every
output has the length of the input. The impulsive pressure is the stage-2 peak in a short window after
impact; the standing-wave pressure is the stage-2 peak after that window; the design pressure is the
larger of the two.
"""
import math
import os
import tempfile

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

AVERAGE_HALF_WIDTH = 0.05  # s: stage-1 window [t - 0.05, t + 0.05] (seed paper)

MEDIAN_WINDOW = 0.1  # s, full width of the stage-2 window (51 samples at dt = 0.002 s)
"""Default stage-2 window: 0.1 s, the same width as the stage-1 average. Why:

- What the average leaves. A 0.1 s box average nulls periods of exactly 0.1/k s but passes the periods
  in between at up to 22% of their amplitude (its side lobes, first near 14 Hz). Every such leftover has
  a period under 0.1 s, so each of its excursions lasts under 0.05 s = half the median window, which is
  what a running median removes. On synthetic band-limited noise above 10 Hz the median cuts the rms
  left by stage 1 by 4.5x at 0.1 s; shorter windows do less (2.8x at 0.05 s), longer ones gain
  slowly (6x at 0.15 s, 8x at 0.2 s) while eroding peaks much faster.
- What must survive. At the crest of a single peak a median of width W returns the stage-1 value
  W/4 = 0.025 s off the crest. Whole-chain retention of a Gaussian peak of full width at half maximum
  0.1 / 0.15 / 0.2 / 0.3 s is 0.72 / 0.84 / 0.91 / 0.96 (stage 1 alone: 0.80 / 0.90 / 0.94 / 0.97);
  with W = 0.2 s it would be 0.52 / 0.70 / 0.81 / 0.91. A load held for at least 0.1 s at its top
  comes through at full height.
- What it does not do: an isolated spike of a few samples becomes a 0.1 s box after stage 1 (height cut
  by 51/k); removing that box would take W > 0.2 s, which would halve a 0.1 s impulsive peak. The
  average has already divided such a spike by the window's sample count; that is accepted.
"""

INITIAL_DURATION = 0.2  # s: the record's initial level is the median of its first 0.2 s
UNIFORM_RTOL = 1e-6  # relative to dt: larger step deviations mean a non-uniform record


class StabilizeError(Exception):
    """Bad input or output for stabilize_csv; the message is one line naming the file and the problem."""


def _time_problem(t):
    """(index, why) of the first sample that breaks a strictly increasing, uniform record, else None."""
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0)) + 1
        return i, f"time is not increasing ({t[i - 1]:.9g} then {t[i]:.9g})"
    dt = (t[-1] - t[0]) / (t.size - 1)
    dev = np.abs(steps - dt)
    if dev.max() > UNIFORM_RTOL * dt:
        i = int(np.argmax(dev)) + 1
        return i, (f"time is not uniform (step {steps[i - 1]:.9g} s against the mean step {dt:.9g} s, "
                   f"more than {UNIFORM_RTOL:g} relative)")
    return None


def time_step(time):
    """dt of a uniform, strictly increasing record; ValueError naming the problem otherwise."""
    t = np.asarray(time, float)
    if t.ndim != 1 or t.size < 3:
        raise ValueError(f"time must be a 1-D record of at least 3 samples (got shape {t.shape})")
    if not np.all(np.isfinite(t)):
        raise ValueError(f"time has a non-finite value at index {int(np.argmin(np.isfinite(t)))}")
    problem = _time_problem(t)
    if problem:
        raise ValueError(f"{problem[1]} at index {problem[0]}")
    return float((t[-1] - t[0]) / (t.size - 1))


def _centred(x, half, reduce):
    """reduce() over the window [i - half, i + half] at every i, truncated at the record ends.

    The interior is one vectorised call on a sliding view; only the 2*half end samples loop."""
    n = x.size
    out = np.empty(n)
    w = 2 * half + 1
    if n >= w:
        out[half:n - half] = reduce(sliding_window_view(x, w), axis=-1)
        ends = list(range(half)) + list(range(n - half, n))
    else:
        ends = range(n)
    for i in ends:
        out[i] = reduce(x[max(0, i - half):i + half + 1])
    return out


def _centred_mean(x, half):
    """Window mean by cumulative sums (O(n)); the record mean is taken off first to keep the sums small."""
    n = x.size
    ref = x.mean()
    c = np.concatenate(([0.0], np.cumsum(x - ref)))
    i = np.arange(n)
    lo, hi = np.maximum(i - half, 0), np.minimum(i + half + 1, n)
    return (c[hi] - c[lo]) / (hi - lo) + ref


def _half_samples(width, dt, what, fraction=1.0):
    """Whole samples in fraction * width (s); ValueError unless width is a finite number >= 0."""
    try:
        w = float(width)
    except (TypeError, ValueError):
        w = math.nan
    if not (math.isfinite(w) and w >= 0):
        raise ValueError(f"{what} must be a finite number >= 0 s (got {width!r})")
    return int(round(fraction * w / dt))


def stabilize(time, pressure, half_width=AVERAGE_HALF_WIDTH, median_window=MEDIAN_WINDOW):
    """Both stages on one record. half_width: stage-1 half window (s); median_window: stage-2 full
    window (s). Window lengths are rounded to whole samples (2*round(half_width/dt) + 1 and
    2*round(median_window/(2 dt)) + 1). Returns {"mean", "band_min", "band_max", "median"}, arrays the
    length of the record."""
    dt = time_step(time)
    p = np.asarray(pressure, float)
    if p.shape != np.shape(time):
        raise ValueError(f"pressure has shape {p.shape} but time has shape {np.shape(time)}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"pressure has a non-finite value at index {int(np.argmin(np.isfinite(p)))}")
    h1 = _half_samples(half_width, dt, "half_width")
    h2 = _half_samples(median_window, dt, "median_window", 0.5)
    mean = _centred_mean(p, h1)
    return {
        "mean": mean,
        "band_min": _centred(p, h1, np.min),
        "band_max": _centred(p, h1, np.max),
        "median": _centred(mean, h2, np.median),
    }


def retention(width, dt, half_width=AVERAGE_HALF_WIDTH, median_window=MEDIAN_WINDOW):
    """The stage-2 peak of a unit half-sine pulse `width` s long, sampled every dt: the share of an
    impulsive peak of that duration the two stages keep (1 for a pulse much longer than both windows)."""
    w = _half_samples(width, dt, "width") * dt
    pad = half_width + median_window + dt
    t = np.arange(-pad, w + pad + 0.5 * dt, dt)
    p = np.sin(np.pi * np.clip(t / w, 0.0, 1.0)) if w > 0 else np.zeros_like(t)
    return float(stabilize(t, p, half_width, median_window)["median"].max())


def peak_width(time, series, start, end):
    """(peak, width): the largest value of `series` in [start, end] and how long (s) it stays above
    half of it around there: the full width at half maximum, measured from 0. A peak that is not
    above a billionth of the record's largest magnitude is no pulse but rounding (a dry probe's
    zeros less their median): its width is None, as half of it would hold all of the record."""
    t = np.asarray(time, float)
    x = np.asarray(series, float)
    idx = np.flatnonzero((t >= start) & (t <= end))
    if idx.size == 0:
        return None, None
    k = int(idx[np.argmax(x[idx])])
    if not x[k] > 1e-9 * np.abs(x).max():
        return float(x[k]), None
    half = 0.5 * x[k]
    lo = hi = k
    while lo > 0 and x[lo - 1] > half:
        lo -= 1
    while hi + 1 < x.size and x[hi + 1] > half:
        hi += 1
    return float(x[k]), float(t[hi] - t[lo] + time_step(t))


def initial_level(time, series):
    """Median of the series over its first INITIAL_DURATION seconds (at least the first sample)."""
    t = np.asarray(time, float)
    s = np.asarray(series, float)
    return float(np.median(s[t <= t[0] + INITIAL_DURATION]))


def impact_time(time, series, threshold):
    """First time the series exceeds its initial level (median of the first 0.2 s) by more than
    `threshold` (> 0); None if it never does."""
    if not (math.isfinite(threshold) and threshold > 0):
        raise ValueError(f"threshold must be a finite number > 0 (got {threshold!r})")
    t = np.asarray(time, float)
    s = np.asarray(series, float)
    above = s > initial_level(t, s) + threshold
    return float(t[np.argmax(above)]) if above.any() else None


def split(time, median, impact, impulsive_window=0.5):
    """Impulsive pressure = peak of `median` in [impact, impact + impulsive_window]; standing-wave
    pressure = peak after that window (0.0 Pa at time None if the record ends inside it); design = the
    larger. A peak's time is the middle of the run of samples that hold the peak value. Returns {"impulsive_pa", "impulsive_t", "standing_pa", "standing_t", "design_pa"}.

    impact None (no impact found): no impulsive part (0.0 Pa, time None) and the standing pressure is
    the peak of the whole record, i.e. the record is taken as quasi-static."""
    t = np.asarray(time, float)
    m = np.asarray(median, float)
    if t.shape != m.shape or t.ndim != 1 or t.size == 0:
        raise ValueError(f"time and median must be 1-D of the same length (got {t.shape} and {m.shape})")
    if not (math.isfinite(impulsive_window) and impulsive_window >= 0):
        raise ValueError(f"impulsive_window must be a finite number >= 0 s (got {impulsive_window!r})")

    def peak(sel):
        if not sel.any():
            return 0.0, None
        idx = np.flatnonzero(sel)
        k = int(np.argmax(m[idx]))
        # a running median holds its crest value over a run of samples; argmax alone would give the
        # run's first sample (up to median_window/4 early), so report the run's middle
        j = k
        while j + 1 < idx.size and idx[j + 1] == idx[j] + 1 and m[idx[j + 1]] == m[idx[k]]:
            j += 1
        return float(m[idx[k]]), float(t[idx[(k + j) // 2]])

    if impact is None:
        imp_pa, imp_t = 0.0, None
        std_pa, std_t = peak(np.ones(t.size, bool))
    else:
        end = impact + impulsive_window
        imp_pa, imp_t = peak((t >= impact) & (t <= end))
        std_pa, std_t = peak(t > end)
    return {"impulsive_pa": imp_pa, "impulsive_t": imp_t, "standing_pa": std_pa, "standing_t": std_t,
            "design_pa": max(imp_pa, std_pa)}


def _read_record(path):
    """(time, pressure) from a CSV with a header naming 'time' and 'pressure' (any order, other columns
    ignored); blank and '#' lines skipped. StabilizeError with the file and the line on any problem."""
    try:
        f = open(path, newline="", encoding="utf-8-sig")
    except OSError as e:
        raise StabilizeError(f"{path}: cannot read: {e.strerror or e}") from None
    header = None
    rows, lines = [], []
    with f:
        for lineno, line in enumerate(f, 1):
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            cells = [c.strip() for c in s.split(",")]
            if header is None:
                header = [c.strip('"\'').lower() for c in cells]
                missing = [c for c in ("time", "pressure") if c not in header]
                if missing:
                    raise StabilizeError(f"{path}: line {lineno}: header has no {' or '.join(repr(c) for c in missing)} "
                                         f"column (found {', '.join(cells)})")
                it, ip = header.index("time"), header.index("pressure")
                continue
            if len(cells) <= max(it, ip):
                raise StabilizeError(f"{path}: line {lineno}: {len(cells)} values, header has {len(header)}")
            vals = []
            for name, k in (("time", it), ("pressure", ip)):
                try:
                    v = float(cells[k])
                except ValueError:
                    raise StabilizeError(f"{path}: line {lineno}: non-numeric {name} value {cells[k]!r}") from None
                if not math.isfinite(v):
                    raise StabilizeError(f"{path}: line {lineno}: non-finite {name} value {cells[k]!r}")
                vals.append(v)
            rows.append(vals)
            lines.append(lineno)
    if header is None:
        raise StabilizeError(f"{path}: empty file (no header line with 'time' and 'pressure')")
    if len(rows) < 3:
        raise StabilizeError(f"{path}: {len(rows)} data rows, need at least 3")
    data = np.array(rows)
    t = data[:, 0]
    problem = _time_problem(t)
    if problem:
        raise StabilizeError(f"{path}: line {lines[problem[0]]}: {problem[1]}")
    return t, data[:, 1]


def stabilize_csv(in_path, out_path, half_width=AVERAGE_HALF_WIDTH, median_window=MEDIAN_WINDOW,
                  impulsive_window=0.5, threshold=None):
    """Stabilize the record in CSV `in_path` and write `out_path` with columns
    time,pressure,mean,band_min,band_max,median. The impact is found on the stage-2 series; threshold
    defaults to 5% of (max(median) - initial level), at least 1 Pa. Returns the split() dict plus
    "impact_time" (None if no impact) and "threshold_pa" (the threshold used).

    The output is written to a temporary file in the target folder and moved into place only when
    complete, so a failure leaves no partial file and an earlier output untouched."""
    t, p = _read_record(in_path)
    try:
        r = stabilize(t, p, half_width, median_window)
    except ValueError as e:
        raise StabilizeError(f"{in_path}: {e}") from None
    med = r["median"]
    if threshold is None:
        threshold = max(0.05 * (float(med.max()) - initial_level(t, med)), 1.0)
    try:
        impact = impact_time(t, med, threshold)
        result = split(t, med, impact, impulsive_window)
    except ValueError as e:
        raise StabilizeError(f"{in_path}: {e}") from None
    result["impact_time"] = impact
    result["threshold_pa"] = float(threshold)

    table = np.column_stack([t, p, r["mean"], r["band_min"], r["band_max"], med])
    folder = os.path.dirname(os.path.abspath(out_path))
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=".stabilize-", suffix=".tmp", dir=folder)
        with os.fdopen(fd, "w") as f:
            # time keeps 10 digits so that a long record stays uniform within UNIFORM_RTOL when read back
            np.savetxt(f, table, delimiter=",", fmt=["%.10g"] + ["%.6g"] * 5,
                       header="time,pressure,mean,band_min,band_max,median", comments="")
        umask = os.umask(0)  # mkstemp makes the file 0600; give it the mode a plain open() would
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, out_path)
        tmp = None
    except OSError as e:
        raise StabilizeError(f"{out_path}: cannot write: {e.strerror or e}") from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
    return result
