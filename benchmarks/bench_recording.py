"""Recorder throughput and analysis cost of long runs (issue 8), measured in one run.

    .venv/bin/python benchmarks/bench_recording.py [--step-s 3] [--rates 1000,2000,5000,10000,20000,max]
                                                   [--minutes 1,10,60] [--old-max-minutes 10]
                                                   [--skip-throughput] [--skip-analysis]

1. Recorder throughput. A real ``recorder`` process (topics:=[truth/state]) and a publisher
   process (rclpy, this file with ``--publisher``) that publishes pre-serialised VehicleState
   messages on truth/state (CDR bytes, stamps on the 10 ms grid, each rate step in its own
   window of stamps) at each rate of ``--rates`` for ``--step-s`` wall seconds ("max": as fast
   as the publisher can), then pauses so the recorder drains. Once per clock mode: lockstep QoS
   (reliable, transient local, keep last 100; recorder reader depth 1000) and realtime (truth/state
   best effort). After the last step the recorder is stopped (SIGINT) and its MCAP counted per
   step window: received (unique stamps recorded) against published. Prints the highest step
   without loss, the recorder's resident memory (psutil) after start-up and after every step,
   and the headroom over the graph's own rate (12 topics x 100 Hz of simulated time = 1,200 msg/s;
   lockstep at 2x real time ~ 2,400 msg/s, realtime 1,200 msg/s). Loss of a best-effort stream
   (realtime) depends on how much CPU the recorder gets: repeat on a quiet machine.
   ``--rates 2400,2400,2400,2400,2400,2400 --step-s 10`` records a minute at the graph's rate
   with the recorder's RSS after every 10 s (no growth with run length).

   ``--mix graph`` (default: both mixes) repeats the measurement with the graph's own traffic:
   one publisher process per publishing node of ``ghv_ros.topics`` (plant, sensors, estimator,
   reference, position_ndi, velocity_ndi, unstart_monitor: 7 processes, 11 topics, /clock
   included), each publishing the real CDR bytes of its topics' first messages from a recorded E1
   graph run (only the stamps rewritten), with the graph's QoS per topic, one message per topic
   per instant at each per-topic rate of ``--mix-rates``; the recorder (every topic) counts them.
   The graph needs 100 instants per simulated second, i.e. 200 per wall second in lockstep at
   ~2x real time.

2. Analysis per minute of flight. Records one real graph run (E1, 24 s, lockstep, ``ghv
   launch``), then writes SYNTHETIC longer files by tiling it in time (``RunWriter``: log and
   publish times and the CDR header stamp, bytes 4-12 of each message, shifted by the tile offset
   so the 10 ms grid continues; /ghv/publish_counts only from the first tile; metadata copied plus a
   ``ghv_ros.synthetic_tiling`` record), cut at exactly N minutes. Runs ``ghv analyze`` (the
   streaming analysis, ``analysis/stream.py``: one pass, accumulators and fixed-size figure
   envelopes) on each in a subprocess and prints minutes of flight, file size, messages, analysis
   wall time, s per minute of flight and the peak resident memory (``os.wait4`` rusage of that
   child, ru_maxrss). For comparison it measures, each in its own subprocess, the wall time and
   peak memory of loading the whole run into arrays: ``load_run`` with the fields ``ghv analyze``
   decodes (what the former ``ghv analyze`` held before computing; its metrics are compared with
   the streamed metrics.json, which must be equal), and for files up to ``--old-max-minutes``
   also with all fields and with the former loader (a copy kept in this file: every decoded
   message kept until the columns are built).

Figures depend on the machine's load (printed); ratios mean something within one run only.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: The graph's own recorder load: 11 topics at 100 Hz of simulated time (/clock and the ten data
#: topics of the E1-E4 graph, the --mix graph set); lockstep flies at ~2x real time (README:
#: 1.9-2.0x), realtime at its rate_factor (1 by default).
GRAPH_MSGS_PER_SIM_S = 1100.0
GRAPH_REALTIME_FACTOR = {"lockstep": 2.0, "realtime": 1.0}
#: Stamps of rate step i start at i * STEP_WINDOW_S (s), so the MCAP tells the steps apart.
STEP_WINDOW_S = 100_000


def _env(domain: int) -> dict:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               PYTHONUNBUFFERED="1", RCUTILS_LOGGING_BUFFERED_STREAM="0")
    env.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")  # node executables
    return env


def _wait4(proc: subprocess.Popen, timeout: float) -> tuple[int, float]:
    """Wait for ``proc`` (polling, at most ``timeout`` s); (exit status, peak RSS MB of that child
    alone, from its rusage)."""
    deadline = time.monotonic() + timeout
    while True:
        pid, status, ru = os.wait4(proc.pid, os.WNOHANG)
        if pid == proc.pid:
            proc.returncode = os.waitstatus_to_exitcode(status)
            return proc.returncode, ru.ru_maxrss / 1024.0  # KiB on Linux
        if time.monotonic() > deadline:
            proc.kill()
            raise RuntimeError(f"{proc.args} did not finish within {timeout} s")
        time.sleep(0.05)


# ----------------------------------------------------------------------------------- publisher


def _wait_for_recorder(publishers, what) -> bool:
    """Wait (60 s at most) until every publisher has matched the recorder's subscription, then
    1 s more for the reliable handshake; print the JSON line the parent waits for (or an error)."""
    deadline = time.monotonic() + 60.0
    while any(p.get_subscription_count() < 1 for p in publishers):
        if time.monotonic() > deadline:
            print(json.dumps({"error": f"no recorder subscription matched {what} in 60 s"}), flush=True)
            return False
        time.sleep(0.05)
    time.sleep(1.0)  # reliable: let the reader's handshake settle
    print(json.dumps({"matched": True}), flush=True)
    return True


def _run_steps(rates: list[str], step_s: float, drain_s: float, fast_cap: int, publish, key: str) -> None:
    """For each rate step i: call ``publish(k, ns)`` for instants k = 0, 1, ... (stamp ``ns`` on the
    10 ms grid inside the step's own window) paced at the step's rate ("max": as fast as possible,
    at most ``fast_cap`` per wall second), for ``step_s`` wall seconds; print one JSON line
    (``key``: the number published) and pause ``drain_s`` so the recorder drains."""
    for i, rate in enumerate(rates, start=1):
        fastest = rate == "max"
        hz = float("inf") if fastest else float(rate)
        n = int(fast_cap * step_s) if fastest else int(round(hz * step_s))
        base_ns = i * STEP_WINDOW_S * 1_000_000_000
        published = 0
        t0 = time.perf_counter()
        for k in range(n):
            now = time.perf_counter()
            if fastest:
                if now - t0 >= step_s:
                    break
            else:
                ahead = t0 + k / hz - now
                if ahead > 0.0005:
                    time.sleep(ahead)
            publish(base_ns + k * 10_000_000)
            published += 1
        wall = time.perf_counter() - t0
        print(json.dumps({"step": i, "rate": rate, key: published, "wall_s": wall}), flush=True)
        time.sleep(drain_s)
    print(json.dumps({"done": True}), flush=True)


def _pack_stamp(buf: bytearray, ns: int) -> bytes:
    """The CDR message ``buf`` with its leading header stamp (bytes 4-12) set to ``ns``."""
    struct.pack_into("<iI", buf, 4, ns // 1_000_000_000, ns % 1_000_000_000)
    return bytes(buf)


def publisher_main(mode: str, rates: list[str], step_s: float, drain_s: float) -> int:
    """The publisher process: one line of JSON per rate step on stdout, then waits for stdin EOF
    (the parent closes it after the recorder is stopped: a reliable writer must outlive its
    reader's catch-up)."""
    import rclpy
    from ghv_msgs.msg import VehicleState
    from rclpy.serialization import serialize_message

    from ghv_ros.nodes.executable import qos_for

    rclpy.init()
    node = rclpy.create_node("bench_recording_publisher")
    pub = node.create_publisher(VehicleState, "truth/state", qos_for("truth/state", mode))
    template = bytearray(serialize_message(VehicleState(
        vehicle="ghv6dof", airspeed=5971.0, alpha=0.0314, beta=0.0, theta=0.0314, altitude=80000.0,
        mach=6.0, dynamic_pressure=1500.0, engine_power=float("nan"), throttle=0.2)))
    assert template[1] == 1, "expected little-endian CDR"
    if not _wait_for_recorder([pub], "truth/state"):
        return 1
    _run_steps(rates, step_s, drain_s, 60_000, lambda ns: pub.publish(_pack_stamp(template, ns)), "published")
    sys.stdin.read()
    node.destroy_node()
    rclpy.shutdown()
    return 0


# ----------------------------------------------------------------------------------- throughput


def throughput(mode: str, rates: list[str], step_s: float, drain_s: float, workdir: Path, domain: int) -> dict:
    import psutil
    from mcap.reader import make_reader

    env = _env(domain)
    out = workdir / f"throughput_{mode}.mcap"
    rec_log = open(workdir / f"recorder_{mode}.log", "w")
    recorder = str(Path(sys.executable).parent / "recorder")  # the console script of this venv
    rec = subprocess.Popen([recorder, "--ros-args", "-p", f"output:={out}",
                            "-p", "overwrite:=true", "-p", "topics:=[truth/state]",
                            "-p", f"graph.clock_mode:={mode}"],
                           env=env, stdout=rec_log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    pub = subprocess.Popen([sys.executable, __file__, "--publisher", mode, "--rates", ",".join(rates),
                            "--step-s", str(step_s), "--drain-s", str(drain_s)],
                           env=env, stdout=subprocess.PIPE, stdin=subprocess.PIPE, text=True)
    rproc = psutil.Process(rec.pid)
    rss = []   # (label, MB)
    steps = []
    try:
        for line in pub.stdout:
            info = json.loads(line)
            if "error" in info:
                raise RuntimeError(info["error"])
            if info.get("matched"):
                rss.append(("after start-up", rproc.memory_info().rss / 2**20))
            elif "step" in info:
                time.sleep(0.7 * drain_s)
                info["rss_mb"] = rproc.memory_info().rss / 2**20
                rss.append((f"after {info['rate']}", info["rss_mb"]))
                steps.append(info)
            elif info.get("done"):
                break
        rec.send_signal(signal.SIGINT)
        rec.wait(timeout=60)
    finally:
        pub.stdin.close()
        pub.wait(timeout=30)
        if rec.poll() is None:
            rec.kill()
        rec_log.close()
    received: dict[int, set[int]] = {}
    total = 0
    with open(out, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(topics=["/truth/state"]):
            total += 1
            received.setdefault(message.log_time // (STEP_WINDOW_S * 1_000_000_000), set()).add(message.log_time)
    for s in steps:
        s["received"] = len(received.get(s["step"], ()))
        s["lost"] = s["published"] - s["received"]
        s["achieved_hz"] = s["published"] / s["wall_s"]
    return {"mode": mode, "steps": steps, "rss": rss, "total_recorded": total}


def highest_lossless(steps: list[dict]) -> dict | None:
    """The fastest step (by achieved rate) below which no step lost a message; None if the
    slowest step lost messages already."""
    best = None
    for s in sorted(steps, key=lambda s: s["achieved_hz"]):
        if s["lost"]:
            break
        best = s
    return best


def print_throughput(res: dict) -> None:
    factor = GRAPH_REALTIME_FACTOR[res["mode"]]
    graph_rate = GRAPH_MSGS_PER_SIM_S * factor
    print(f"\n[throughput] recorder, {res['mode']} QoS, one topic (truth/state, VehicleState "
          f"{res.get('msg_bytes', '?')} B CDR)")
    print("  step     target/s  published  achieved/s   received   lost  recorder RSS MB")
    for s in res["steps"]:
        print(f"  {s['step']:>4} {str(s['rate']):>12} {s['published']:>10} {s['achieved_hz']:>11.0f} "
              f"{s['received']:>10} {s['lost']:>6} {s['rss_mb']:>16.1f}")
    best = highest_lossless(res["steps"])
    if best is None:
        print("  every step lost messages")
    else:
        print(f"  highest rate without loss (every slower step lossless too): {best['achieved_hz']:.0f} msg/s (step {best['rate']}, "
              f"{best['published']} messages); headroom over the graph's ~{graph_rate:.0f} msg/s "
              f"(11 topics x 100 Hz at {factor:g}x real time): {best['achieved_hz'] / graph_rate:.1f}x")
    print("  recorder RSS: " + ", ".join(f"{label} {mb:.1f} MB" for label, mb in res["rss"])
          + f"; recorded {res['total_recorded']} messages in all")


# ----------------------------------------------------------------------------------- graph mix


def graph_publishers() -> dict[str, list[str]]:
    """Publishing node -> its recorded topics (ghv_ros.topics), the graph's own publishers."""
    from ghv_ros.topics import TOPICS

    out: dict[str, list[str]] = {}
    for t in TOPICS:
        if t.qos != "report" and t.publisher not in ("external", "*"):
            out.setdefault(t.publisher, []).append(t.name)
    return out


def write_templates(source: Path, out: Path) -> Path:
    """The first recorded message (CDR bytes) and type of every graph topic in ``source``."""
    import pickle

    from mcap.reader import make_reader

    wanted = {("/" + t if not t.startswith("/") else t): t
              for topics in graph_publishers().values() for t in topics}
    found: dict[str, tuple[str, bytes]] = {}
    with open(source, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            name = wanted.get(channel.topic)
            if name is not None and name not in found:
                found[name] = (schema.name, bytes(message.data))
            if len(found) == len(wanted):
                break
    missing = sorted(set(wanted.values()) - set(found))
    if missing:
        raise RuntimeError(f"{source} has no message on {missing}")
    out.write_bytes(pickle.dumps(found))
    return out


def _msg_class(type_name: str):
    import importlib

    pkg, _, cls = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), cls)


def mix_publisher_main(mode: str, topics: list[str], templates: Path, rates: list[str], step_s: float,
                       drain_s: float) -> int:
    """A publisher process of the graph mix: at each instant one message on each of ``topics``
    (the template bytes with the instant's stamp); one JSON line per rate step."""
    import pickle

    import rclpy

    from ghv_ros.nodes.executable import qos_for

    tmpl = pickle.loads(templates.read_bytes())
    rclpy.init()
    node = rclpy.create_node(f"bench_mix_{os.getpid()}")
    pubs = []
    for name in topics:
        type_name, data = tmpl[name]
        buf = bytearray(data)
        assert buf[1] == 1, "expected little-endian CDR"
        pubs.append((node.create_publisher(_msg_class(type_name), name, qos_for(name, mode)), buf))
    if not _wait_for_recorder([p for p, _ in pubs], topics):
        return 1
    sys.stdin.readline()  # every publisher starts its steps together

    def publish(ns: int) -> None:
        for pub, buf in pubs:
            pub.publish(_pack_stamp(buf, ns))

    _run_steps(rates, step_s, drain_s, 20_000, publish, "instants")
    sys.stdin.read()
    node.destroy_node()
    rclpy.shutdown()
    return 0


def mix_throughput(mode: str, rates: list[str], step_s: float, drain_s: float, workdir: Path, domain: int,
                   templates: Path) -> dict:
    import psutil
    from mcap.reader import make_reader

    env = _env(domain)
    groups = graph_publishers()
    topics = [t for ts in groups.values() for t in ts]
    out = workdir / f"mix_{mode}.mcap"
    rec_log = open(workdir / f"recorder_mix_{mode}.log", "w")
    recorder = str(Path(sys.executable).parent / "recorder")
    rec = subprocess.Popen([recorder, "--ros-args", "-p", f"output:={out}",
                            "-p", "overwrite:=true", "-p", "topics:=[" + ",".join(topics) + "]", "-p", f"graph.clock_mode:={mode}"],
                           env=env, stdout=rec_log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    pubs = {node: subprocess.Popen([sys.executable, __file__, "--publisher", mode, "--topics", ",".join(ts),
                                    "--templates", str(templates), "--mix-rates", ",".join(rates),
                                    "--step-s", str(step_s), "--drain-s", str(drain_s)],
                                   env=env, stdout=subprocess.PIPE, stdin=subprocess.PIPE, text=True)
            for node, ts in groups.items()}
    rproc = psutil.Process(rec.pid)
    steps: dict[int, dict] = {}
    rss = []
    try:
        for node, p in pubs.items():
            info = json.loads(p.stdout.readline())
            if "error" in info:
                raise RuntimeError(f"{node}: {info['error']}")
        rss.append(("after start-up", rproc.memory_info().rss / 2**20))
        for p in pubs.values():
            p.stdin.write("go\n")
            p.stdin.flush()
        done = set()
        while len(done) < len(pubs):
            for node, p in pubs.items():
                if node in done:
                    continue
                info = json.loads(p.stdout.readline())
                if info.get("done"):
                    done.add(node)
                    continue
                st = steps.setdefault(info["step"], {"step": info["step"], "rate": info["rate"], "published": 0,
                                                     "wall_s": 0.0, "per_topic": {}})
                st["published"] += info["instants"] * len(groups[node])
                st["wall_s"] = max(st["wall_s"], info["wall_s"])
                for t in groups[node]:
                    st["per_topic"][t] = info["instants"]
                if len(st["per_topic"]) == len(topics):
                    st["rss_mb"] = rproc.memory_info().rss / 2**20
                    rss.append((f"after {info['rate']}", st["rss_mb"]))
        rec.send_signal(signal.SIGINT)
        rec.wait(timeout=120)
    finally:
        for p in pubs.values():
            try:
                p.stdin.close()
            except BrokenPipeError:
                pass
            p.wait(timeout=30)
        if rec.poll() is None:
            rec.kill()
        rec_log.close()
    received: dict[tuple[int, str], set[int]] = {}
    total = 0
    by_channel = {("/" + t).replace("//", "/"): t for t in topics}
    with open(out, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(topics=list(by_channel)):
            total += 1
            key = (message.log_time // (STEP_WINDOW_S * 1_000_000_000), by_channel[channel.topic])
            received.setdefault(key, set()).add(message.log_time)
    rows = []
    for i in sorted(steps):
        st = steps[i]
        st["received"] = sum(len(received.get((i, t), ())) for t in topics)
        st["lost"] = st["published"] - st["received"]
        st["lost_topics"] = sorted(t for t in topics if len(received.get((i, t), ())) < st["per_topic"][t])
        st["achieved_hz"] = st["published"] / st["wall_s"]
        rows.append(st)
    return {"mode": mode, "steps": rows, "rss": rss, "total_recorded": total, "topics": len(topics),
            "publishers": len(pubs)}


def print_mix_throughput(res: dict) -> None:
    factor = GRAPH_REALTIME_FACTOR[res["mode"]]
    graph_rate = GRAPH_MSGS_PER_SIM_S * factor
    print(f"\n[throughput] recorder, {res['mode']} QoS, the graph's mix: {res['topics']} topics from "
          f"{res['publishers']} publisher processes, real message bytes of an E1 run")
    print("  step  instants/s/publisher  published  achieved msg/s   received   lost  recorder RSS MB  lossy topics")
    for s in res["steps"]:
        print(f"  {s['step']:>4} {str(s['rate']):>21} {s['published']:>10} {s['achieved_hz']:>15.0f} "
              f"{s['received']:>10} {s['lost']:>6} {s.get('rss_mb', float('nan')):>16.1f}  "
              f"{','.join(s['lost_topics']) or '-'}")
    best = highest_lossless(res["steps"])
    if best is None:
        print("  every step lost messages")
    else:
        print(f"  highest rate without loss (every slower step lossless too): {best['achieved_hz']:.0f} msg/s "
              f"(step {best['rate']}, {best['published']} messages); the graph needs ~{graph_rate:.0f} msg/s "
              f"at {factor:g}x real time: headroom {best['achieved_hz'] / graph_rate:.1f}x")
    print("  recorder RSS: " + ", ".join(f"{label} {mb:.1f} MB" for label, mb in res["rss"])
          + f"; recorded {res['total_recorded']} messages in all")


# ----------------------------------------------------------------------------------- tiling


def record_source(workdir: Path, domain: int) -> Path:
    """One real lockstep graph run of E1 (24 s), recorded."""
    out = workdir / "e1_source.mcap"
    cmd = [sys.executable, "-m", "ghv_ros.cli.main", "launch",
           "--params", str(REPO / "config/experiments/e01_tracking.yaml"), "--record", str(out),
           "--overwrite"]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, env=_env(domain), capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        raise RuntimeError(f"ghv launch failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    print(f"[analysis] source: E1 on the graph, recorded to {out} ({out.stat().st_size / 1e6:.2f} MB) "
          f"in {time.perf_counter() - t0:.1f} s wall")
    return out


def tile(source: Path, minutes: float, out: Path) -> int:
    """Write ``out``: ``source`` repeated in time up to ``minutes`` of flight (SYNTHETIC)."""
    from mcap.reader import make_reader

    from ghv_ros.recording.mcap_writer import RunWriter

    with open(source, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        channels = summary.channels
        schemas = summary.schemas
        msgs = [(channels[m.channel_id].topic, m.log_time, m.publish_time, m.data)
                for _, _, m in reader.iter_messages()]
        f.seek(0)
        metadata = [(r.name, dict(r.metadata)) for r in make_reader(f).iter_metadata()]
    stage = [lt for topic, lt, _, _ in msgs if topic == "/truth/state"]
    period_ns = 10_000_000
    offset = max(stage) - min(stage) + period_ns  # the next tile's t = 0 continues the 10 ms grid
    end_ns = int(round(minutes * 60e9))
    w = RunWriter(str(out), library="ghv_ros bench_recording (synthetic tiling)", overwrite=True)
    for ch in channels.values():
        w.add_channel(ch.topic, schemas[ch.schema_id].name, ch.metadata.get("offered_qos_profiles", ""))
    n = 0
    j = 0
    while j * offset < end_ns:
        shift = j * offset
        for topic, lt, pt, data in msgs:
            if j > 0 and topic == "/ghv/publish_counts":
                continue
            if lt + shift >= end_ns:
                continue
            if len(data) >= 12 and data[1] == 1:
                sec, nsec = struct.unpack_from("<iI", data, 4)
                if sec * 1_000_000_000 + nsec == lt:  # the stamp the recorder logged it at
                    ns = lt + shift
                    b = bytearray(data)
                    struct.pack_into("<iI", b, 4, ns // 1_000_000_000, ns % 1_000_000_000)
                    data = bytes(b)
            w.write(topic, data, lt + shift, pt + shift)
            n += 1
        j += 1
    for name, values in metadata:
        w.add_metadata(name, values)
    w.add_metadata("ghv_ros.synthetic_tiling", {
        "source": str(source), "tiles": str(j), "tile_offset_ns": str(offset), "minutes": str(minutes),
        "note": "benchmark file: one recorded run repeated in time; not a flight"})
    w.finish()
    return n


# ----------------------------------------------------------------------------------- loading


def _old_load_run(path: str):
    """The former ``load_run`` (before the streaming loader), kept here only to measure its memory:
    every decoded message is kept until the columns are built."""
    import numpy as np
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    from ghv_ros.analysis.load import Run, TopicData, _stamp

    def columns(msgs):
        first = msgs[0]
        names = [n for n in getattr(first, "__slots__", []) if n != "header"]
        out = {}
        for name in names:
            values = [getattr(m, name) for m in msgs]
            v0 = values[0]
            if isinstance(v0, (bool, int, float, np.floating, np.integer)):
                out[name] = np.asarray(values)
            elif isinstance(v0, str):
                out[name] = values
            elif isinstance(v0, (list, tuple, np.ndarray)):
                try:
                    out[name] = np.asarray(values, dtype=float) if len({len(v) for v in values}) == 1 else values
                except (TypeError, ValueError):
                    out[name] = values
            else:
                out[name] = values
        return out

    per_topic = {}
    with open(path, "rb") as f:
        for schema, channel, message, msg in make_reader(
                f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            e = per_topic.setdefault(channel.topic, (schema.name, [], [], []))
            e[1].append(_stamp(msg))
            e[2].append(message.publish_time * 1e-9)
            e[3].append(msg)
    return Run(path, {t: TopicData(t, s, np.asarray(a), np.asarray(b), columns(m))
                      for t, (s, a, b, m) in per_topic.items()}, {})


def load_main(which: str, path: str) -> int:
    """Child process: load ``path`` one way and print the wall time."""
    t0 = time.perf_counter()
    if which == "old":
        run = _old_load_run(path)
    else:
        from ghv_ros.analysis.load import load_run
        from ghv_ros.analysis.report import analysis_fields

        run = load_run(path, fields=analysis_fields() if which == "selected" else None)
    wall = time.perf_counter() - t0
    out = {"wall_s": wall, "topics": len(run.topics)}
    if which == "selected":  # the full-array metrics, to compare with the streamed ones
        from ghv_ros.analysis.metrics import run_metrics

        out["metrics"] = run_metrics(run)
    print(json.dumps(out), flush=True)
    return 0


def measure(cmd: list[str], timeout: float = 3600.0) -> tuple[float, float, str]:
    """(wall s, peak RSS MB, stdout) of one child process."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    out = p.stdout.read()
    status, peak = _wait4(p, timeout)
    wall = time.perf_counter() - t0
    if status != 0:
        raise RuntimeError(f"{cmd} failed ({status}):\n{out[-3000:]}")
    return wall, peak, out


def analysis(minutes_list: list[float], old_max: float, workdir: Path, domain: int, source: Path | None) -> None:
    from mcap.reader import make_reader

    source = source or record_source(workdir, domain)
    rows = []
    for minutes in minutes_list:
        path = workdir / f"tiled_{minutes:g}min.mcap"
        t0 = time.perf_counter()
        n = tile(source, minutes, path)
        t_write = time.perf_counter() - t0
        with open(path, "rb") as f:
            assert make_reader(f).get_summary().statistics.message_count == n
        report_dir = workdir / f"report_{minutes:g}min"
        wall, peak, _ = measure([sys.executable, "-m", "ghv_ros.cli.main", "analyze", str(path),
                                 "--out", str(report_dir)])
        streamed = json.loads((report_dir / "metrics.json").read_text())
        loads = {}
        equal = None
        for which in ("selected",) + (("all", "old") if minutes <= old_max else ()):
            lw, lp, out = measure([sys.executable, __file__, "--load", which, str(path)])
            res = json.loads(out.strip().splitlines()[-1])
            loads[which] = (res["wall_s"], lp)
            if "metrics" in res:
                equal = res["metrics"] == streamed
        rows.append((minutes, path.stat().st_size / 1e6, n, wall, peak, loads, t_write, equal))
        print(f"[analysis] {minutes:g} min: tiled {n} messages in {t_write:.1f} s; ghv analyze {wall:.1f} s, "
              f"peak RSS {peak:.0f} MB; streamed metrics == full-array metrics: {equal}", flush=True)
    print("\n[analysis] ghv analyze of SYNTHETIC files: one recorded 24 s E1 graph run tiled in time "
          "(see the module docstring)")
    print("  minutes  file MB   messages  analyze wall s  s per minute  peak RSS MB  metrics == full-array")
    for minutes, mb, n, wall, peak, _, _, equal in rows:
        print(f"  {minutes:>7g} {mb:>8.1f} {n:>10} {wall:>15.1f} {wall / minutes:>13.2f} {peak:>12.0f}  {equal}")
    print("\n[analysis] loading the whole run into arrays instead (each in its own process): wall s / peak RSS MB")
    print("  minutes  load_run (analyze's fields) + run_metrics   load_run, all fields   former loader (keeps every message)")
    for minutes, _, _, _, _, loads, _, _ in rows:
        cells = []
        for which in ("selected", "all", "old"):
            cells.append(f"{loads[which][0]:.1f} s / {loads[which][1]:.0f} MB" if which in loads else "not run")
        print(f"  {minutes:>7g}   {cells[0]:>27}   {cells[1]:>21}   {cells[2]:>20}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rates", default="1000,2000,5000,10000,20000,max")
    ap.add_argument("--mix", default="one,graph", help="throughput traffic: 'one' (truth/state from one "
                    "publisher) and/or 'graph' (the graph's 11 topics from 7 publisher processes)")
    ap.add_argument("--mix-rates", default="100,200,400,800,1600,max",
                    help="graph mix: instants per wall second per publisher (each publishes all its topics)")
    ap.add_argument("--topics", help=argparse.SUPPRESS)
    ap.add_argument("--templates", help=argparse.SUPPRESS)
    ap.add_argument("--step-s", type=float, default=3.0)
    ap.add_argument("--drain-s", type=float, default=2.0)
    ap.add_argument("--modes", default="lockstep,realtime")
    ap.add_argument("--minutes", default="1,10,60")
    ap.add_argument("--old-max-minutes", type=float, default=10.0,
                    help="load all fields, and with the former loader (it keeps every message), the files "
                         "up to this long")
    ap.add_argument("--source", help="a recorded run to tile instead of recording E1")
    ap.add_argument("--workdir", help="where the files go (default: a new temporary folder)")
    ap.add_argument("--domain", type=int, default=0, help="ROS_DOMAIN_ID (default: 61-100 by process id; "
                    "the analysis' graph run uses the next one)")
    ap.add_argument("--skip-throughput", action="store_true")
    ap.add_argument("--skip-analysis", action="store_true")
    ap.add_argument("--publisher", help=argparse.SUPPRESS)
    ap.add_argument("--load", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.publisher and args.topics:
        return mix_publisher_main(args.publisher, args.topics.split(","), Path(args.templates),
                                  args.mix_rates.split(","), args.step_s, args.drain_s)
    if args.publisher:
        return publisher_main(args.publisher, args.rates.split(","), args.step_s, args.drain_s)
    if args.load:
        return load_main(*args.load)
    workdir = Path(args.workdir or tempfile.mkdtemp(prefix="bench_recording_"))
    workdir.mkdir(parents=True, exist_ok=True)
    domain = args.domain or os.getpid() % 40 + 61
    print(f"bench_recording: load average {os.getloadavg()[0]:.2f} (2-core machine); files in {workdir}",
          flush=True)
    mixes = args.mix.split(",")
    source = Path(args.source) if args.source else None
    if not args.skip_throughput and "one" in mixes:
        from ghv_msgs.msg import VehicleState
        from rclpy.serialization import serialize_message

        size = len(serialize_message(VehicleState(vehicle="ghv6dof")))
        for mode in args.modes.split(","):
            res = throughput(mode, args.rates.split(","), args.step_s, args.drain_s, workdir, domain)
            res["msg_bytes"] = size
            print_throughput(res)
            print(f"  load average now {os.getloadavg()[0]:.2f}", flush=True)
    if not args.skip_throughput and "graph" in mixes:
        source = source or record_source(workdir, domain + 1)
        templates = write_templates(source, workdir / "templates.pkl")
        for mode in args.modes.split(","):
            res = mix_throughput(mode, args.mix_rates.split(","), args.step_s, args.drain_s, workdir,
                                 domain, templates)
            print_mix_throughput(res)
            print(f"  load average now {os.getloadavg()[0]:.2f}", flush=True)
    if not args.skip_analysis:
        analysis([float(m) for m in args.minutes.split(",")], args.old_max_minutes, workdir, domain + 1,
                 source)
        print(f"  load average now {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
