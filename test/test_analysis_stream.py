"""The streaming analysis (issue 8, bounded memory): its metrics equal the full-array metrics of
the same file (==), they do not depend on how the samples are cut into chunks or interleaved,
the pieces (exact sum, streaming interpolation, trapezoid, timing) equal their whole-array
forms, and the figures' min/max envelope keeps every extreme in a fixed number of points.

The recorded file is a real MCAP (``RunWriter``, messages serialised to CDR by rclpy) of a
synthetic run with every metric non-trivial: tracking errors, an estimate at other stamps than
the truth's, two unstarts (one restarted), surfaces at their limits. The graph run's file is
compared in ``test_analysis_vs_sim.py``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ghv_ros.analysis import metrics, stream
from ghv_ros.analysis.envelope import Envelope
from ghv_ros.analysis.exact_sum import ExactSum
from ghv_ros.analysis.load import Run, TopicData, load_run
from ghv_ros.analysis.metrics import DEG, RunMetrics, run_metrics
from ghv_ros.analysis.report import timing_table
from ghv_ros.analysis.stream_interp import StreamInterp
from ghv_ros.analysis.traces import traces_of
from ghv_ros.recording.mcap_writer import RunWriter

RNG = np.random.default_rng(8)


def _cuts(n: int, rng) -> list[int]:
    """Random chunk boundaries of n samples (about n/50 chunks of random sizes)."""
    return sorted(set(rng.integers(0, n + 1, size=max(1, n // 50)).tolist()) | {0, n})


# ------------------------------------------------------------------------ pieces


def test_exact_sum_is_fsum_of_everything_whatever_the_chunks():
    hard = [1e16, 1.0, -1e16, 3.3e-300, 1e300, 2.0 ** -1074, -1e300, 0.1] * 50
    for values in (RNG.normal(size=5000) * 10.0 ** RNG.integers(-20, 20, size=5000), np.array(hard)):
        want = math.fsum(values.tolist())
        for _ in range(5):
            acc = ExactSum()
            cuts = _cuts(values.size, RNG)
            for a, b in zip(cuts[:-1], cuts[1:]):
                acc.add(values[a:b])
            assert acc.value() == want
        assert ExactSum().value() == 0.0
    acc = ExactSum()
    acc.add([1.0, math.inf])
    acc.add([2.0])
    assert acc.value() == math.inf
    acc.add([-math.inf])
    assert math.isnan(acc.value())


def test_trapezoid_time_true_and_events_do_not_depend_on_the_chunks():
    n = 3000
    t = np.cumsum(RNG.uniform(0.005, 0.015, size=n))
    y = RNG.normal(size=n) ** 2
    flag = (np.sin(t) + 0.3 * RNG.normal(size=n)) > 0.5
    whole = metrics.ise(t, np.sqrt(y)), metrics.time_true(t, flag), metrics.events(t, flag)
    assert whole[0] == pytest.approx(float(np.trapezoid(y, t)), rel=1e-13)
    assert whole[1] == pytest.approx(float(np.sum(np.diff(t)[flag[:-1]])), rel=1e-13)
    for _ in range(5):
        trap, tt, ev = metrics.Trapezoid(), metrics.TimeTrue(), metrics.Events()
        cuts = _cuts(n, RNG)
        for a, b in zip(cuts[:-1], cuts[1:]):
            trap.add(t[a:b], y[a:b])
            tt.add(t[a:b], flag[a:b])
            ev.add(t[a:b], flag[a:b])
        done = [d - s for s, d in whole[2] if d is not None]
        assert (trap.value(), tt.value()) == whole[:2]
        assert ev.count == len(whole[2]) and ev.longest == max(done)


def test_timing_equals_the_whole_array_definition_and_does_not_depend_on_the_chunks():
    ns = np.delete(np.arange(6001) * 10_000_000, [10, 500, 501, 4000])
    t = (ns // 1_000_000_000) + 1e-9 * (ns % 1_000_000_000)   # stamps as the loader forms them
    log_t = t + RNG.uniform(0.0, 2e-3, size=t.size)
    whole = metrics.Timing(0.01)
    whole.add(t, log_t)
    row = whole.timing() | whole.latency()
    assert row["samples"] == t.size and row["expected_samples"] == 6001 and row["missing_samples"] == 4
    assert row["rate_hz"] == (t.size - 1) / (t[-1] - t[0])
    assert row["period_jitter_s"] == pytest.approx(float(np.std(np.diff(t))), rel=1e-6)
    assert row["latency_mean_s"] == pytest.approx(float(np.mean(log_t - t)), rel=1e-12)
    assert row["latency_max_s"] == float(np.max(log_t - t))
    for _ in range(3):
        acc = metrics.Timing(0.01)
        cuts = _cuts(t.size, RNG)
        for a, b in zip(cuts[:-1], cuts[1:]):
            acc.add(t[a:b], log_t[a:b])
        assert acc.timing() | acc.latency() == row


def test_streaming_interpolation_equals_np_interp():
    # Source stamps with repeats and gaps; queries before, between, on and after them.
    ts = np.sort(np.concatenate([RNG.uniform(1.0, 50.0, size=2000), [10.0, 10.0, 10.0, 20.0, 20.0]]))
    fs = np.column_stack([np.sin(ts), RNG.normal(size=ts.size)])
    xq = np.sort(np.concatenate([RNG.uniform(0.0, 51.0, size=1500), ts[::97], [0.5, 10.0, 20.0, 50.0, 60.0]]))
    pq = RNG.normal(size=(xq.size, 1))
    want = np.column_stack([np.interp(xq, ts, fs[:, j]) for j in range(2)])
    for trial in range(6):
        got_x, got_y, got_p = [], [], []
        si = StreamInterp("test", 2, 1, lambda x, y, p: (got_x.append(x), got_y.append(y), got_p.append(p)))
        cs, cq = _cuts(ts.size, RNG), _cuts(xq.size, RNG)
        feeds = [("s", a, b) for a, b in zip(cs[:-1], cs[1:])] + [("q", a, b) for a, b in zip(cq[:-1], cq[1:])]
        if trial % 3 == 1:  # interleaved by stamp, as a file read in log-time order
            feeds.sort(key=lambda f: (ts if f[0] == "s" else xq)[min(f[1], (ts if f[0] == "s" else xq).size - 1)])
        elif trial % 3 == 2:  # every query before the source
            feeds.reverse()
            feeds.sort(key=lambda f: f[0] == "s")
            feeds = [f for f in feeds if f[0] == "q"][::-1] + [f for f in feeds if f[0] == "s"][::-1]
        for kind, a, b in feeds:
            if kind == "s":
                si.add_source(ts[a:b], fs[a:b])
            else:
                si.add_query(xq[a:b], pq[a:b])
        si.finish()
        assert np.array_equal(np.concatenate(got_x), xq)
        assert np.array_equal(np.concatenate(got_y), want)          # bit for bit
        assert np.array_equal(np.concatenate(got_p), pq)
    si = StreamInterp("test", 1, 1, lambda *a: None)
    with pytest.raises(ValueError, match="source stamps decrease"):
        si.add_source([1.0, 0.5], [[0.0], [1.0]])


def test_envelope_keeps_every_extreme_in_a_fixed_number_of_points():
    n = 360_000                                        # an hour at 100 Hz
    t = np.arange(n) * 0.01
    y = np.column_stack([np.sin(2 * np.pi * t / 600.0), RNG.normal(size=n) * 0.01])
    y[123_457, 0] = 5.0                                # one-sample spikes
    y[300_001, 1] = -7.0
    y[5000:5100, 1] = np.nan                           # a gap
    whole = Envelope(2)
    whole.add(t, y)
    for c in (0, 1):
        ts, ys = whole.series(c)
        assert ts.size <= 2 * whole.buckets and np.all(np.diff(ts) >= 0)
        assert np.nanmax(y[:, c]) in ys and np.nanmin(y[:, c]) in ys
        # every bucket's minimum and maximum are there, at their own stamps
        b = np.floor(t / whole.width0_s).astype(np.int64) >> whole.shift
        for k in RNG.integers(0, b.max() + 1, size=50):
            sel = (b == k) & ~np.isnan(y[:, c])
            if sel.any():
                i_min = np.flatnonzero(sel)[np.argmin(y[sel, c])]
                assert y[i_min, c] in ys[ts == t[i_min]]
    assert whole.width_s == 2.0                        # 2^-7 s doubled 8 times: 1800 buckets
    px, py = whole.pairs(0, 1)                         # the spikes' rows, for a plane of the two
    assert 5.0 in px and -7.0 in py and px.size <= 4 * whole.buckets
    for _ in range(3):
        env = Envelope(2)
        cuts = _cuts(n, RNG)
        for a, b in zip(cuts[:-1], cuts[1:]):
            env.add(t[a:b], y[a:b])
        for c in (0, 1):
            assert all(np.array_equal(u, v, equal_nan=True) for u, v in zip(env.series(c), whole.series(c)))
        assert all(np.array_equal(u, v, equal_nan=True) for u, v in zip(env.pairs(0, 1), whole.pairs(0, 1)))
    short = Envelope(1)                                # a short run keeps every sample
    short.add(t[:2400], y[:2400, :1])
    assert np.array_equal(short.series(0)[0], t[:2400])


# ------------------------------------------------------------------------ a recorded run

N = 3001          # 30 s at 100 Hz
SURFACES = ("left_elevon", "right_elevon", "rudder", "canard")


def _stamp_ns(k: int, offset_ns: int = 0) -> int:
    return k * 10_000_000 + offset_ns


def _t(ns) -> np.ndarray:
    ns = np.asarray(ns, dtype=np.int64)
    return (ns // 1_000_000_000) + 1e-9 * (ns % 1_000_000_000)


def _synthetic_arrays():
    """Arrays of a 30 s run: truth, reference (α, β commanded, the rest NaN), an estimate at
    50 Hz offset by 3 ms, inlet status with two unstarts, actuators at their limits."""
    k = np.arange(N)
    tt = k * 0.01
    truth = {"alpha": 0.03 + 0.05 * np.sin(tt / 3.0) + 1e-3 * RNG.normal(size=N),
             "beta": 0.02 * np.sin(tt / 2.0), "phi": 0.1 * np.sin(tt), "theta": 0.03 + 0.01 * np.cos(tt),
             "psi": 0.001 * tt, "p": 0.01 * np.cos(tt), "q": 0.02 * np.sin(3 * tt), "r": 1e-3 * np.cos(tt),
             "airspeed": 5900.0 + tt}
    ref = {"alpha": np.where(tt > 5.0, 0.07, 0.03), "beta": np.where((tt > 10) & (tt < 20), 0.03, 0.0)}
    ke = np.arange(0, N - 2, 2)
    te = ke * 0.01 + 0.003
    est = {"alpha": np.interp(te, tt, truth["alpha"]) + 2e-3 * RNG.normal(size=ke.size),
           "beta": np.interp(te, tt, truth["beta"]) - 1e-3}
    unstarted = ((tt > 12.0) & (tt < 13.37)) | (tt > 28.5)
    pos = np.column_stack([0.5 * np.sin(tt / (i + 1)) for i in range(4)])
    pos_lim = np.abs(pos) > 0.45
    rate_lim = np.abs(np.column_stack([np.cos(tt / (i + 1)) for i in range(4)])) > 0.97
    return dict(truth=truth, ref=ref, ke=ke, est=est, unstarted=unstarted, pos=pos, pos_lim=pos_lim,
                rate_lim=rate_lim)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """(MCAP path, the arrays written): every message serialised by rclpy, small chunks."""
    from ghv_msgs.msg import ActuatorState, BodyRateCommand, InletStatus, ReferenceCommand, StateEstimate, VehicleState
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock

    a = _synthetic_arrays()
    path = tmp_path_factory.mktemp("stream") / "synthetic.mcap"
    w = RunWriter(str(path), chunk_size=16 * 1024)
    types = {"/truth/state": "ghv_msgs/msg/VehicleState", "/reference/command": "ghv_msgs/msg/ReferenceCommand",
             "/estimate/state": "ghv_msgs/msg/StateEstimate", "/inlet/status": "ghv_msgs/msg/InletStatus",
             "/truth/actuators": "ghv_msgs/msg/ActuatorState", "/control/body_rate_command":
             "ghv_msgs/msg/BodyRateCommand", "/clock": "rosgraph_msgs/msg/Clock"}
    for topic, msg_type in types.items():
        w.add_channel(topic, msg_type)

    def stamp(m, ns):
        m.header.stamp.sec, m.header.stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
        return m

    est_at = {int(k): j for j, k in enumerate(a["ke"])}
    for k in range(N):
        ns = _stamp_ns(k)
        tr = a["truth"]
        msgs = [("/clock", Clock(clock=stamp(VehicleState(), ns).header.stamp), ns),
                ("/truth/state", stamp(VehicleState(vehicle="ghv6dof", **{f: float(v[k]) for f, v in tr.items()}), ns), ns),
                ("/reference/command", stamp(ReferenceCommand(
                    alpha=float(a["ref"]["alpha"][k]), beta=float(a["ref"]["beta"][k]), phi=math.nan,
                    theta=math.nan, psi=math.nan, p=math.nan, q=math.nan, r=math.nan), ns), ns),
                ("/inlet/status", stamp(InletStatus(unstarted=bool(a["unstarted"][k])), ns), ns),
                ("/truth/actuators", stamp(ActuatorState(
                    names=list(SURFACES), position=a["pos"][k].tolist(), rate=[0.0] * 4, commanded=[0.0] * 4,
                    position_limited=a["pos_lim"][k].tolist(), rate_limited=a["rate_lim"][k].tolist()), ns), ns),
                ("/control/body_rate_command", stamp(BodyRateCommand(p=0.01, q=float(tr["q"][k]), r=0.0), ns), ns)]
        if k in est_at:
            j = est_at[k]
            ens = _stamp_ns(k, 3_000_000)
            msgs.append(("/estimate/state", stamp(StateEstimate(
                estimator="test", alpha=float(a["est"]["alpha"][j]), beta=float(a["est"]["beta"][j])), ens), ens))
        for topic, m, log_ns in msgs:
            w.write(topic, serialize_message(m), log_ns, log_ns + 1_500_000)
    w.add_metadata("ghv_ros", {"version": "test", "seed": "8"})
    w.finish()
    return path, a


def _former_metrics(run) -> dict[str, float]:
    """The former run_metrics (numpy: np.trapezoid, np.sum), an independent statement."""
    m = {}
    s, r, e, i, act = (run[x] for x in ("truth/state", "reference/command", "estimate/state", "inlet/status",
                                         "truth/actuators"))
    m["duration_s"] = float(s.t[-1] - s.t[0])
    m["alpha_max_deg"] = float(np.max(s["alpha"]) * DEG)
    m["alpha_min_deg"] = float(np.min(s["alpha"]) * DEG)
    m["beta_max_abs_deg"] = float(np.max(np.abs(s["beta"])) * DEG)
    m["alpha_exceedance_deg"] = metrics.exceedance(s["alpha"] * DEG, -4.5, 13.5)
    m["beta_exceedance_deg"] = metrics.exceedance(s["beta"] * DEG, -4.5, 4.5)
    for f in ("alpha", "beta"):
        err = (np.interp(r.t, s.t, s[f]) - r[f]) * DEG
        m[f"ise_{f}_deg2s"] = float(np.trapezoid(err * err, r.t))
    for f in ("alpha", "beta"):
        err = (e[f] - np.interp(e.t, s.t, s[f])) * DEG
        m[f"ise_{f}_estimate_deg2s"] = float(np.trapezoid(err * err, e.t))
        m[f"{f}_estimate_error_max_deg"] = float(np.max(np.abs(err)))
    ev = metrics.events(i.t, i["unstarted"])
    m["unstart_events"] = float(len(ev))
    m["time_to_restart_s"] = float(max(b - a for a, b in ev if b is not None))
    for name, key in (("position_limited", "time_position_saturated_s"), ("rate_limited", "time_rate_saturated_s")):
        f = np.asarray(act[name], dtype=bool).any(axis=1)
        m[key] = float(np.sum(np.diff(act.t)[f[:-1]]))
    return m


def test_streaming_metrics_of_a_file_equal_the_full_array_metrics(recorded):
    path, _ = recorded
    full = run_metrics(load_run(str(path)))
    former = _former_metrics(load_run(str(path)))
    assert set(full) == set(former)
    for k in former:                                   # the former numpy formulas, to rounding
        assert full[k] == pytest.approx(former[k], rel=1e-12, abs=1e-15), k
    assert full["unstart_events"] == 2 and full["time_to_restart_s"] == pytest.approx(1.36)  # 12.01 s to 13.37 s
    assert full["time_position_saturated_s"] > 1 and full["time_rate_saturated_s"] > 1
    assert full["ise_alpha_estimate_deg2s"] > 0 and full["ise_beta_deg2s"] > 0
    loaded = load_run(str(path))
    whole = traces_of(loaded)
    for chunk in (13, 1000, stream.CHUNK_MESSAGES):   # messages between two hand-overs
        s = stream.summarize_file(str(path), chunk_messages=chunk)
        assert s.metrics == full, chunk                # exactly, key for key
        assert s.timing == timing_table(loaded), chunk
        for topic, field, cols in (("truth/state", "alpha", [None]), ("truth/actuators", "position", [0, 1, 2, 3]),
                                   ("reference/command", "beta", [None])):
            assert s.traces.columns(topic, field) == cols
            for c in cols:
                assert all(np.array_equal(u, v) for u, v in zip(s.traces.series(topic, field, c),
                                                                 whole.series(topic, field, c))), (topic, c)
        assert s.traces.labels("truth/actuators") == list(SURFACES)
    timing = dict(s.timing)
    assert timing["/truth/state"]["samples"] == N and timing["/truth/state"]["missing_samples"] == 0
    assert timing["/truth/state"]["latency_mean_s"] == pytest.approx(1.5e-3)
    assert s.metadata["ghv_ros"]["seed"] == "8"


def _chunked_feeds(run: Run, rng, interleave: bool):
    feeds = []
    for topic, d in run.topics.items():
        cuts = _cuts(len(d.t), rng)
        for a, b in zip(cuts[:-1], cuts[1:]):
            chunk = TopicData(topic, d.schema, d.t[a:b], d.log_t[a:b],
                              {f: (v[a:b] if isinstance(v, np.ndarray) else v[a:b]) for f, v in d.fields.items()})
            feeds.append((d.t[min(a, len(d.t) - 1)], topic, chunk))
    if interleave:  # by stamp, as a file read in log-time order
        feeds.sort(key=lambda f: f[0])
    else:  # one topic after another (in a random order), each topic's chunks in order
        rank = {t: i for i, t in enumerate(rng.permutation(list(run.topics)))}
        feeds.sort(key=lambda f: rank[f[1]])
    return [(topic, chunk) for _, topic, chunk in feeds]


def test_metrics_do_not_depend_on_the_chunking_of_the_arrays(recorded):
    path, _ = recorded
    run = load_run(str(path))
    want = run_metrics(run)
    for trial in range(6):
        # the topics that will come, or their sample counts (the truth's end is then known)
        acc = RunMetrics({t: len(d) for t, d in run.topics.items()} if trial % 3 else list(run.topics))
        for topic, chunk in _chunked_feeds(run, RNG, interleave=trial % 2 == 0):
            acc.feed(topic, chunk)
        assert acc.result() == want, trial


def test_analyze_and_compare_write_the_streamed_report(recorded, tmp_path):
    import json

    from ghv_ros.analysis.report import analyze, compare

    path, _ = recorded
    report = analyze(str(path), str(tmp_path / "rep")).read_text()
    m = json.loads((tmp_path / "rep" / "metrics.json").read_text())
    assert m == run_metrics(load_run(str(path)))
    assert "| /truth/state | 3001 | 100.00 |" in report and "| /estimate/state | 1500 | 50.00 |" in report
    for png in ("aero_angles_surfaces_speed.png", "euler_and_rates.png", "alpha_beta_plane.png"):
        assert (tmp_path / "rep" / png).stat().st_size > 10_000
    cmp = compare([str(path), str(path)], str(tmp_path / "cmp"), ["a", "b"]).read_text()
    assert f"| ise_alpha_deg2s | {m['ise_alpha_deg2s']:.6g} | {m['ise_alpha_deg2s']:.6g} |" in cmp


def test_summary_records_and_a_file_out_of_order(recorded, tmp_path):
    """The counts and metadata come from the summary offsets (no chunk indexes); a file whose
    topic is out of log-time order is read in log-time order, with the same result as load_run."""
    from mcap.reader import make_reader

    from ghv_ros.analysis.file_order import OutOfOrder, messages_in_file_order, summary_records

    path, _ = recorded
    with open(path, "rb") as f:
        metadata, counts = summary_records(f)
        f.seek(0)
        summary = make_reader(f).get_summary()
        f.seek(0)
        assert metadata == {r.name: dict(r.metadata) for r in make_reader(f).iter_metadata()}
        assert counts == {summary.channels[c].topic: n for c, n in summary.statistics.channel_message_counts.items()}
        assert sum(1 for _ in messages_in_file_order(f)) == summary.statistics.message_count
    # The same messages, two truth samples written the other way round.
    swapped = tmp_path / "swapped.mcap"
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        msgs = [(c.topic, m.log_time, m.publish_time, m.data) for _, c, m in reader.iter_messages()]
    truth = [i for i, m in enumerate(msgs) if m[0] == "/truth/state"]
    i, j = truth[100], truth[101]
    msgs[i], msgs[j] = msgs[j], msgs[i]
    w = RunWriter(str(swapped), chunk_size=16 * 1024)
    for ch in summary.channels.values():
        w.add_channel(ch.topic, summary.schemas[ch.schema_id].name)
    for topic, lt, pt, data in msgs:
        w.write(topic, data, lt, pt)
    w.finish()
    with open(swapped, "rb") as f, pytest.raises(OutOfOrder, match="truth/state"):
        for _ in messages_in_file_order(f):
            pass
    assert stream.summarize_file(str(swapped)).metrics == run_metrics(load_run(str(swapped))) == \
        run_metrics(load_run(str(path)))
