"""Two-stage pressure stabilization on synthetic records (dt = 0.002 s over 10 s, as in the brief from the
reference notes) and the CSV front end."""
import math
import os
import time as clock

import numpy as np
import pytest

from mps_petsc.post.stabilization import (AVERAGE_HALF_WIDTH, MEDIAN_WINDOW, StabilizeError, impact_time,
                                     initial_level, peak_width, retention, split, stabilize, stabilize_csv)

DT = 0.002
T = np.arange(5001) * DT  # 0 .. 10 s


def half_sine(t, centre, duration):
    return np.where(np.abs(t - centre) < duration / 2, np.cos(np.pi * (t - centre) / duration), 0.0)


def held(t, centre, width, ramp):
    """1 over `width` centred on `centre`, with cosine ramps of `ramp` either side."""
    x = np.abs(t - centre) - width / 2
    return np.where(x <= 0, 1.0, np.where(x < ramp, 0.5 * (1 + np.cos(np.pi * x / ramp)), 0.0))


def window(i, half, n):
    return slice(max(0, i - half), min(n, i + half + 1))


# --- stage 1 and stage 2 against brute force ---

def test_windows_match_brute_force():
    p = 5000 + np.random.default_rng(3).normal(0, 1500, T.size)
    r = stabilize(T, p)
    assert all(r[k].shape == T.shape for k in ("mean", "band_min", "band_max", "median"))
    assert np.all(r["band_min"] <= r["mean"]) and np.all(r["mean"] <= r["band_max"])
    h1 = round(AVERAGE_HALF_WIDTH / DT)     # 25: 51 samples
    h2 = round(MEDIAN_WINDOW / (2 * DT))
    for i in (0, 1, 24, 25, 26, 1234, 2500, T.size - 26, T.size - 25, T.size - 2, T.size - 1):
        w = p[window(i, h1, T.size)]
        assert r["mean"][i] == pytest.approx(w.mean(), rel=1e-12)
        assert r["band_min"][i] == w.min() and r["band_max"][i] == w.max()
        assert r["median"][i] == np.median(r["mean"][window(i, h2, T.size)])
    assert p[window(2500, h1, T.size)].size == 51


def test_level_recovered_and_spike_kept_in_place():
    # 8000 Pa from t = 4 s, white noise of 30% of the level, a 0.2 s half-sine spike of 24 kPa at t = 2 s
    level, rng = 8000.0, np.random.default_rng(11)
    clean = np.where(T >= 4, level, 0.0) + 3 * level * half_sine(T, 2.0, 0.2)
    p = clean + rng.normal(0, 0.3 * level, T.size)
    r = stabilize(T, p)
    plateau = (T >= 4.5) & (T <= 9.5)
    # The level within 2%: a median does not shift a level. Pointwise 2% is not reachable at this noise:
    # stage 1 leaves 30%/sqrt(51) = 4.2% rms, correlated over 0.1 s, which a 0.1 s median cannot average.
    assert abs(r["median"][plateau].mean() / level - 1) < 0.02
    assert abs(np.median(r["median"][plateau]) / level - 1) < 0.02
    assert np.std(r["median"][plateau]) < np.std(r["mean"][plateau])      # stage 2 removes some more
    assert np.percentile(np.abs(r["median"][plateau] / level - 1), 95) < 0.12
    near = (T > 1.6) & (T < 2.4)
    assert abs(T[near][np.argmax(r["median"][near])] - 2.0) <= 0.05
    # without noise the plateau comes back exactly and the step stays at 4 s
    q = stabilize(T, clean)["median"]
    assert np.allclose(q[plateau], level, rtol=1e-12)
    after = T > 3
    assert abs(T[after][np.argmax(q[after] > level / 2)] - 4.0) <= DT


def test_stage2_removes_what_the_average_leaves():
    # band-limited noise above 10 Hz: the 0.1 s box passes it through its side lobes, the median takes most out
    rng = np.random.default_rng(5)
    x = np.fft.rfft(rng.normal(0, 1000, T.size))
    x[np.fft.rfftfreq(T.size, DT) < 10] = 0
    p = 8000 + np.fft.irfft(x, T.size)
    r = stabilize(T, p)
    inner = slice(100, -100)
    left1, left2 = np.std(r["mean"][inner]), np.std(r["median"][inner])
    assert left1 > 0.02 * np.std(p)          # stage 1 does leave something
    assert left2 < 0.35 * left1              # ~4.5x less after stage 2


def gauss_box_mean(offset, fwhm, width):
    """Mean over [offset - width/2, offset + width/2] of a unit Gaussian of the given full width at half
    maximum centred on 0: sqrt(pi/2) sigma / width * [erf((offset + width/2) / (sqrt 2 sigma)) - erf(...)]."""
    sigma = fwhm / (2 * np.sqrt(2 * np.log(2)))
    e = [math.erf((offset + s * width / 2) / (np.sqrt(2) * sigma)) for s in (1, -1)]
    return np.sqrt(np.pi / 2) * sigma / width * (e[0] - e[1])


@pytest.mark.parametrize("fwhm", [0.1, 0.15, 0.2, 0.3])
def test_peak_attenuation_against_the_closed_form(fwhm):
    """A Gaussian peak through both stages, against the closed form (not against a run of the code):
    stage 1 at the crest is the Gaussian's mean over the 51-sample window (51 dt = 0.102 s); a running
    median of a symmetric single peak over a centred window of width W returns the stage-1 value W/4
    from the crest (half the window lies closer to the crest, where the curve is higher). The docstring
    of MEDIAN_WINDOW quotes 0.72 / 0.84 / 0.91 / 0.96 for both stages at these widths."""
    g = np.exp(-4 * np.log(2) * ((T - 3) / fwhm) ** 2)
    r = stabilize(T, g)
    w = (2 * round(AVERAGE_HALF_WIDTH / DT) + 1) * DT
    assert r["mean"].max() == pytest.approx(gauss_box_mean(0.0, fwhm, w), abs=0.002)
    assert r["median"].max() == pytest.approx(gauss_box_mean(MEDIAN_WINDOW / 4, fwhm, w), abs=0.008)
    assert r["median"].max() == pytest.approx({0.1: 0.72, 0.15: 0.84, 0.2: 0.91, 0.3: 0.96}[fwhm], abs=0.01)


@pytest.mark.parametrize("width", [0.01, 0.03, 0.1, 0.3, 1.0])
def test_retention_of_a_half_sine_pulse_against_the_closed_form(width):
    """The share of a half-sine pulse of the given duration the two stages keep, against the same
    closed form as above: stage 1 is the box mean over W1 = 51 dt, stage 2 returns the stage-1 value
    W2 / 4 from the crest (W2 = 51 dt). A 10 ms pulse keeps 6 %, a 1 s one 99 %."""
    w1 = w2 = 51 * DT
    a = width / 2 + w2 / 4 - w1 / 2
    lo, hi = np.clip([a, a + w1], 0.0, width)
    closed = width / (math.pi * w1) * (math.cos(math.pi * lo / width) - math.cos(math.pi * hi / width))
    assert retention(width, DT) == pytest.approx(closed, abs=0.01)
    assert 0.0 < retention(width, DT) <= 1.0


def test_peak_width_is_the_full_width_at_half_maximum():
    tri = np.clip(1.0 - np.abs(T - 3.0) / 0.2, 0.0, None)        # base 0.4 s: half its height over 0.2 s
    peak, width = peak_width(T, 5.0 * tri, 2.5, 3.5)
    assert peak == pytest.approx(5.0) and width == pytest.approx(0.2, abs=1.5 * DT)   # to the sample
    assert peak_width(T, tri, 20.0, 21.0) == (None, None)                # no samples
    # no pulse in the window (a dry probe's excess: zero, or rounding above it): no width, where half
    # the peak would take in the whole record (the seed flume's probe at 0.56 m: 3e-12 Pa, "10.8 s")
    assert peak_width(T, tri, 8.0, 9.0) == (0.0, None) and peak_width(T, tri - 1.0, 1.0, 2.0) == (-1.0, None)
    assert peak_width(T, tri + 3e-12, 8.0, 9.0) == (pytest.approx(3e-12), None)


# --- impact and split ---

def impulsive_then_standing(seed=7, noise=1000.0):
    # 20 kPa held for 0.15 s around t = 3 s (0.02 s ramps), then a standing hump of 8 kPa peaking at 4.2 s
    hump = np.where(T < 4.2, np.exp(-0.5 * ((T - 4.2) / 0.3) ** 2), np.exp(-0.5 * ((T - 4.2) / 0.5) ** 2))
    clean = 20000 * held(T, 3.0, 0.15, 0.02) + 8000 * hump
    return clean + np.random.default_rng(seed).normal(0, noise, T.size)


def test_split_impulsive_then_standing():
    med = stabilize(T, impulsive_then_standing())["median"]
    thr = 0.05 * (med.max() - initial_level(T, med))
    imp = impact_time(T, med, thr)
    # the load starts rising at 2.905 s; stage 1 announces it up to 0.05 s earlier
    assert 2.85 <= imp <= 2.925 and abs(imp - 3.0) <= 0.15
    d = split(T, med, imp)
    assert d["impulsive_pa"] == pytest.approx(20000, rel=0.10) and abs(d["impulsive_t"] - 3.0) <= 0.1
    assert d["standing_pa"] == pytest.approx(8000, rel=0.10) and abs(d["standing_t"] - 4.2) <= 0.1
    assert d["design_pa"] == d["impulsive_pa"]


def test_split_edge_cases():
    m = np.zeros(T.size)
    m[4851:] = 1000.0                  # from t = 9.702 s
    d = split(T, m, 9.7)
    assert d["standing_pa"] == 0.0 and d["standing_t"] is None and d["design_pa"] == 1000.0
    d = split(T, m, None)          # no impact: the record is quasi-static, its peak is the standing pressure
    assert d["impulsive_pa"] == 0.0 and d["impulsive_t"] is None and d["standing_pa"] == 1000.0
    assert d["impulsive_t"] is None and abs(d["standing_t"] - (9.702 + T[-1]) / 2) <= DT  # middle of the run
    assert impact_time(T, m, 500.0) == pytest.approx(9.702)
    assert impact_time(T, m, 2000.0) is None
    with pytest.raises(ValueError, match="threshold"):
        impact_time(T, m, 0.0)


def test_bad_records_raise():
    p = np.zeros(T.size)
    bad = T.copy()
    bad[100] += 0.0005
    with pytest.raises(ValueError, match="not uniform"):
        stabilize(bad, p)
    with pytest.raises(ValueError, match="not increasing"):
        stabilize(T[::-1], p)
    with pytest.raises(ValueError, match="shape"):
        stabilize(T, p[:-1])
    short = stabilize(T[:3], [1.0, 2.0, 9.0])     # windows wider than the record: truncated everywhere
    assert short["mean"].tolist() == pytest.approx([4.0] * 3)


def test_long_record_is_fast():
    t = np.arange(50000) * DT
    p = np.random.default_rng(0).normal(0, 1, t.size)
    start = clock.perf_counter()
    stabilize(t, p)
    assert clock.perf_counter() - start < 0.5


# --- CSV front end ---

def write(path, text):
    path.write_text(text)
    return str(path)


def test_csv_round_trip(tmp_path):
    p = impulsive_then_standing()
    lines = ["# probe wall_1 (synthetic)", "pressure,probe,time"]
    lines += [f"{v!r},1,{t!r}" for t, v in zip(T, p)]
    src = write(tmp_path / "in.csv", "\n".join(lines) + "\n")
    out = str(tmp_path / "out.csv")
    res = stabilize_csv(src, out)
    with open(out) as f:
        assert f.readline().strip() == "time,pressure,mean,band_min,band_max,median"
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    r = stabilize(T, p)
    assert np.allclose(table[:, 0], T, rtol=0, atol=1e-9)
    for col, key in ((1, None), (2, "mean"), (3, "band_min"), (4, "band_max"), (5, "median")):
        ref = p if key is None else r[key]
        assert np.allclose(table[:, col], ref, rtol=1e-5, atol=1e-2)
    d = split(T, r["median"], res["impact_time"])
    assert {k: res[k] for k in d} == d
    assert 2.85 <= res["impact_time"] <= 2.925 and res["design_pa"] == pytest.approx(20000, rel=0.1)
    assert sorted(os.listdir(tmp_path)) == ["in.csv", "out.csv"]      # no temporary left behind
    assert stabilize_csv(out, str(tmp_path / "again.csv"))["impact_time"] is not None  # output reads back


@pytest.mark.parametrize("text,message", [
    (None, "cannot read"),
    ("t,pressure\n0,1\n0.002,1\n0.004,1\n", "no 'time' column"),
    ("time,p\n0,1\n0.002,1\n0.004,1\n", "no 'pressure' column"),
    ("time,pressure\n0,1\n# note\n0.002,abc\n0.004,1\n", "line 4: non-numeric pressure value 'abc'"),
    ("time,pressure\n0,1\n0.002,1\n", "2 data rows, need at least 3"),
    ("time,pressure\n0,1\n0.002,1\n0.002,1\n0.006,1\n", "line 4: time is not increasing"),
    ("time,pressure\n0,1\n0.002,1\n0.0041,1\n0.006,1\n", "line 4: time is not uniform"),
])
def test_csv_errors(tmp_path, text, message):
    src = str(tmp_path / "in.csv") if text is None else write(tmp_path / "in.csv", text)
    out = tmp_path / "out.csv"
    out.write_text("earlier output\n")
    with pytest.raises(StabilizeError) as e:
        stabilize_csv(src, str(out))
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(src + ":") and message in msg
    assert out.read_text() == "earlier output\n"                          # untouched on failure
    assert sorted(os.listdir(tmp_path)) == sorted({"out.csv", os.path.basename(src)} if text else {"out.csv"})


def test_csv_unwritable_output(tmp_path):
    src = write(tmp_path / "in.csv", "time,pressure\n0,1\n0.002,1\n0.004,1\n")
    target = str(tmp_path / "missing" / "out.csv")
    with pytest.raises(StabilizeError, match="cannot write"):
        stabilize_csv(src, target)
