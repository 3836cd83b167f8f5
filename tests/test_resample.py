"""The probe record of steps that do not land on the sample times (time.land_on_samples = false):
samples interpolated between the steps around them, and the same record after a checkpoint."""
import json

import numpy as np
import pytest

from mps_petsc.measure.resample import Resampler, samples_passed


def reading(t):
    """A reading linear in time, as Probes.sample gives it: pressures, gauges, front, force, basin."""
    return (np.array([1e3 + 2e4 * t, -5.0 * t]), np.array([0.1 - t]), 3.0 + 1.5 * t,
            np.array([7.0 * t, 2.0]), None)


def test_a_linear_signal_is_sampled_exactly_at_every_mark():
    interval = 0.002
    steps = np.cumsum(np.r_[0.0, np.random.default_rng(1).uniform(0.0003, 0.0019, 400)])  # irregular, < interval
    r, rows = Resampler(interval, 0), []
    for t in steps:
        rows += r.add(t, reading(t))
    times = np.array([t for t, _ in rows])
    np.testing.assert_allclose(times, interval * np.arange(times.size), rtol=0, atol=1e-15)
    assert times[-1] <= steps[-1] < times[-1] + interval   # every mark up to the last step, none past it
    for t, s in rows:
        want = reading(t)
        for got, exp in zip(s, want):
            if exp is None:
                assert got is None
            else:
                np.testing.assert_allclose(got, exp, rtol=1e-12, atol=1e-12)


def test_a_step_on_a_mark_is_recorded_as_it_is():
    r = Resampler(0.5, 0)
    assert [t for t, _ in r.add(0.0, reading(0.0))] == [0.0]
    assert r.add(0.3, reading(0.3)) == []
    (t, s), = r.add(0.5, reading(0.5))
    assert t == 0.5 and s is not None and s[2] == reading(0.5)[2]
    (t, s), = r.add(1.2, reading(1.2))   # the mark at 1.0 between the steps at 0.5 and 1.2
    assert t == 1.0 and s[2] == pytest.approx(reading(1.0)[2], rel=1e-14)


def test_the_record_continues_from_a_checkpoint_bit_for_bit():
    steps = np.cumsum(np.r_[0.0, np.random.default_rng(2).uniform(0.0005, 0.0015, 60)])
    whole, rows_whole = Resampler(0.002, 0), []
    for t in steps:
        rows_whole += whole.add(t, reading(t))
    first, rows = Resampler(0.002, 0), []
    for t in steps[:31]:
        rows += first.add(t, reading(t))
    state = json.loads(json.dumps(first.state()))   # as the checkpoint keeps it
    second = Resampler(0.002, first.recorded, state)
    for t in steps[31:]:
        rows += second.add(t, reading(t))
    assert len(rows) == len(rows_whole)
    for (ta, a), (tb, b) in zip(rows_whole, rows):
        assert ta == tb
        for x, y in zip(a, b):
            assert (x is None and y is None) or np.array_equal(x, y)


def test_no_sample_is_stamped_after_the_step():
    """175 x 0.002 is 0.35000000000000003: a run that ends at 0.35 s records no sample past its end,
    which a restart from its checkpoint (samples up to t) would find missing."""
    r = Resampler(0.002, 175, {"t": 0.349, "reading": [[1.0], [0.0], None, None, None]})
    assert r.add(0.35, (np.array([2.0]), np.array([0.0]), None, None, None)) == []
    assert samples_passed(0.35, 0.002) == 174 and samples_passed(0.35000000000000003, 0.002) == 175
    assert samples_passed(0.0039999999, 0.002) == 1 and samples_passed(0.0, 0.002) == 0
