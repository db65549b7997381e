"""The rate and latency watch (runtime/rate_watch.py) on synthetic streams of arrival stamps,
and the timer-interval statistics. No ROS: the component alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ghv_ros.runtime.rate_watch import IntervalStats, RateWatch, WatchConfig

MS = 1_000_000
P = 10 * MS  # a 100 Hz producer


def feed(w: RateWatch, topic: str, stamps, latency_ns=0, check_every=P):
    """Deliver samples of ``stamps`` (ns) each ``latency_ns`` after its stamp (a scalar or one per
    stamp); check the watch at every multiple of ``check_every``; return the events in order."""
    lat = np.broadcast_to(np.asarray(latency_ns, dtype=np.int64), (len(stamps),))
    arrivals = sorted(zip((int(s + l) for s, l in zip(stamps, lat)), (int(s) for s in stamps)))
    events = []
    i = 0
    end = arrivals[-1][0] if arrivals else 0
    for now in range(0, end + check_every, check_every):
        while i < len(arrivals) and arrivals[i][0] <= now:
            w.arrived(topic, arrivals[i][1], now)
            i += 1
        events += w.check(now)
    return events


def test_a_clean_100_hz_stream_reads_100_hz_and_raises_nothing():
    w = RateWatch()
    w.add_stream("a", P)
    events = feed(w, "a", range(0, 10_000 * MS, P))
    assert events == []
    now = 10_000 * MS - P
    assert w.rate_hz("a", now) == pytest.approx(100.0, abs=0.5)
    assert w.mean_latency_s("a", now) == 0.0
    assert w.rate_episodes == 0 and w.latency_episodes == 0 and w.slow_inputs == [] and w.late_inputs == []


def test_no_verdict_before_a_full_window():
    w = RateWatch(WatchConfig(window_ns=2000 * MS))
    w.add_stream("a", P)
    # only every 4th sample: far too slow, but less than one window since the first sample
    events = feed(w, "a", range(0, 1900 * MS, 4 * P))
    assert events == [] and math.isnan(w.rate_hz("a", 1900 * MS))
    assert not w.judged("a", 1900 * MS) and w.judged("a", 2000 * MS)


def test_half_the_samples_lost_is_one_slow_episode_then_recovery():
    w = RateWatch()
    w.add_stream("a", P)
    # 0-4 s all samples, 4-8 s every second one, 8-14 s all again
    stamps = [s for s in range(0, 14_000 * MS, P) if not (4000 * MS <= s < 8000 * MS and (s // P) % 2)]
    events = feed(w, "a", stamps)
    kinds = [(e.kind, e.topic) for e in events]
    assert kinds == [("slow", "a"), ("rate ok", "a")], kinds
    slow, ok = events
    # below 90 % of 100 Hz once more than a fifth of the 2 s window is at half rate (4.4 s);
    # hysteresis: rate ok again at 95 %, once less than a tenth of the window is (8 + 1.8 s)
    assert 4380 * MS <= slow.t_ns <= 4420 * MS and slow.rate_hz < 90.0
    assert 9780 * MS <= ok.t_ns <= 9820 * MS and ok.rate_hz >= 95.0
    assert w.rate_episodes == 1 and min(r for _, r in w.streams["a"].rate_onsets) < 90
    assert w.streams["a"].min_rate_hz == pytest.approx(50.0, abs=1.0)
    assert "SLOW" in slow.describe(w.config) and "100 Hz" in slow.describe(w.config)


def test_a_stream_that_stops_goes_slow():
    w = RateWatch()
    w.add_stream("a", P)
    feed(w, "a", range(0, 3000 * MS, P))
    events = [e for now in range(3000 * MS, 4000 * MS, P) for e in w.check(now)]
    assert [e.kind for e in events] == ["slow"] and w.slow_inputs == ["a"]


def test_a_rate_hovering_at_the_threshold_is_one_episode():
    w = RateWatch()
    w.add_stream("a", P)
    rng = np.random.default_rng(3)
    keep = rng.random(2000) < 0.9  # ~90 % of the samples: the achieved rate crosses 90 Hz often
    keep[:300] = True
    stamps = [k * P for k in range(2000) if keep[k]]
    events = feed(w, "a", stamps)
    assert [e.kind for e in events].count("slow") == 1


def test_late_samples_make_a_latency_episode_and_single_spikes_do_not():
    w = RateWatch(WatchConfig(max_latency_ns=50 * MS))
    w.add_stream("a", P)
    stamps = np.arange(0, 12_000 * MS, P)
    lat = np.zeros(len(stamps), dtype=np.int64)
    lat[::50] = 200 * MS                                   # a spike every 0.5 s: 2 % of samples
    lat[(stamps >= 5000 * MS) & (stamps < 7000 * MS)] = 80 * MS   # 2 s of every sample 80 ms late
    events = feed(w, "a", stamps, lat)
    assert [e.kind for e in events] == ["late", "latency ok"], [(e.kind, e.t_ns) for e in events]
    late, ok = events
    assert 5000 * MS < late.t_ns < 5600 * MS and ok.t_ns > 7000 * MS
    assert late.late_fraction > 0.1 and "LATE" in late.describe(w.config)
    assert w.latency_episodes == 1 and w.rate_episodes == 0
    assert w.streams["a"].max_latency_ns == 200 * MS


def test_latency_is_the_node_clock_at_arrival_minus_the_stamp_and_never_negative():
    w = RateWatch()
    w.add_stream("a", P)
    for k in range(300):
        w.arrived("a", k * P, k * P + 20 * MS)
    assert w.mean_latency_s("a", 299 * P + 20 * MS) == pytest.approx(0.020)
    w2 = RateWatch()
    w2.add_stream("a", P)
    for k in range(300):
        w2.arrived("a", k * P, k * P - P)  # arrived before the /clock of its own instant
    assert w2.mean_latency_s("a", 299 * P) == 0.0


def test_several_streams_are_judged_each_against_its_own_set_rate():
    w = RateWatch()
    w.add_stream("fast", P)
    w.add_stream("slow_producer", 100 * MS)   # a 10 Hz producer delivering at 10 Hz is fine
    for now in range(0, 5000 * MS, P):
        w.arrived("fast", now, now)
        if now % (100 * MS) == 0:
            w.arrived("slow_producer", now, now)
        assert w.check(now) == []
    assert w.rate_hz("slow_producer", 4990 * MS) == pytest.approx(10.0, abs=0.5)
    assert "slow_producer: rate episodes 0" in w.summary()


@pytest.mark.parametrize("kwargs", [dict(window_ns=0), dict(min_rate_fraction=0.0), dict(min_rate_fraction=1.5),
                                    dict(max_latency_ns=0), dict(max_late_fraction=1.0)])
def test_bad_thresholds_are_refused_naming_the_parameter(kwargs):
    with pytest.raises(ValueError, match="watch."):
        WatchConfig(**kwargs)


def test_interval_stats_quantiles_of_the_jitter():
    s = IntervalStats()
    rng = np.random.default_rng(1)
    # 10 ms intervals with 0.2 ms of uniform jitter, and 1 % of them 5 ms late
    d = 10 * MS + rng.integers(-200_000, 200_001, 10_000)
    d[::100] += 5 * MS
    t = np.concatenate([[0], np.cumsum(d)])
    for x in t:
        s.tick(int(x))
    st = s.stats()
    assert st["intervals"] == 10_000
    assert st["interval_p50_ms"] == pytest.approx(10.0, abs=0.02)
    # |U(-0.2, 0.2)| has median 0.1 ms; the 1 % of 5 ms spikes sit at the 99th percentile
    assert st["jitter_p50_ms"] == pytest.approx(0.1, abs=0.02)
    assert 0.19 <= st["jitter_p99_ms"] <= 5.2
    assert st["jitter_max_ms"] == pytest.approx(5.2, abs=0.02)
    assert "jitter p50" in s.summary()
    assert IntervalStats().stats() == {"intervals": 0}
