"""The middleware floor of the lockstep graph: the E3 topic graph with no numerics, in one run.

    .venv/bin/python benchmarks/bench_graph_floor.py [--seconds 10] [--no-recorder]

Why: issue 7 asks the lockstep E3 graph to fly at least 3x faster than real time on this 2-core
machine. This benchmark asks how fast the *messaging alone* can go. It starts eight processes
with the graph's real topology (the nodes, topics, message types and lockstep QoS of the E3
truth-estimator graph, `ghv_ros.topics` / `nodes/*.py`), each on rclpy's `EventsExecutor` as
the real nodes are, but with every computation removed:

* "plant": publishes truth/state, /clock and truth/actuators for instant t (the lockstep
  order), waits for control/surface_command stamped t, then goes on with t + 10 ms;
* every stage computes instant t as the real stages do in lockstep (once time has reached t,
  shown by /clock or by an input stamped t, and each input's sample stamped t has arrived) and
  publishes its outputs stamped t, with nothing computed in between (default-valued messages,
  smaller than the real ones); as in the real graph only the stage without inputs (the
  reference) subscribes to /clock;
* "recorder": takes /clock and every data topic in batches every 5 ms and drops them; it and
  the sensors run at niceness 10, as ``ghv launch`` starts E3's background nodes.

The plant prints the wall time of the instants and every process its CPU time. The real graph
cannot be faster than this floor: it sends the same messages and also computes. Beside the floor
it flies the real graph on the same experiment and duration (`ghv launch`, recorded), so the two
real-time factors and CPU costs per instant come from one run of the machine.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PERIOD_NS = 10_000_000  # every stage of E3 runs at 100 Hz

#: role -> (inputs, outputs): the E3 graph with the truth estimator (nodes/*.py add_input / publisher)
ROLES: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "plant": (("control/surface_command",), ("truth/state", "/clock", "truth/actuators")),
    "sensors": (("truth/state",), ("sensors/measurement",)),
    "estimator": (("truth/state",), ("estimate/state",)),
    "reference": ((), ("reference/command",)),
    "unstart_monitor": (("truth/state",), ("inlet/status",)),
    "position_ndi": (("estimate/state", "reference/command", "inlet/status"),
                     ("control/body_rate_command", "control/position_diagnostics")),
    "velocity_ndi": (("estimate/state", "control/body_rate_command"),
                     ("control/surface_command", "control/velocity_diagnostics")),
}
RECORDED = ("/clock", "truth/state", "truth/actuators", "sensors/measurement", "estimate/state",
            "reference/command", "control/body_rate_command", "control/surface_command",
            "control/position_diagnostics", "control/velocity_diagnostics", "inlet/status")


def _node(role: str, seconds: float, expected: int) -> int:
    """One process of the floor graph (see the module docstring)."""
    import rclpy
    from rclpy.experimental import EventsExecutor

    from ghv_ros.nodes.executable import message_class, qos_for
    from ghv_ros.topics import BY_NAME

    if role in ("recorder", "sensors"):
        os.nice(10)  # the launcher's background nodes of E3 (graph.background_nodes)
    rclpy.init()
    node = rclpy.create_node(f"floor_{role}")
    cls = {t: message_class(BY_NAME[t].msg_type) for t in RECORDED}
    qos = {t: qos_for(t, "lockstep") for t in RECORDED}
    n_instants = int(round(seconds * 1e9 / PERIOD_NS))
    done = [False]
    cpu0 = time.process_time()

    if role == "recorder":
        counts = dict.fromkeys(RECORDED, 0)

        def make_sink(topic):
            def sink(_msg):
                counts[topic] += 1
                if topic == "control/surface_command" and counts[topic] >= n_instants + 1:
                    done[0] = True
            return sink
        # batched take, as nodes/recorder.py: subscriptions on a node no executor spins
        data_node = rclpy.create_node(f"floor_{role}_streams")
        subs = {t: data_node.create_subscription(cls[t], t, make_sink(t), qos[t], raw=True) for t in RECORDED}
        def drain():
            for t, sub in subs.items():
                while True:
                    with sub.handle:
                        got = sub.handle.take_message(sub.msg_type, sub.raw)
                    if got is None:
                        break
                    sub.callback(got[0])
        from rclpy.clock import Clock as RC, ClockType
        node.create_timer(0.005, drain, clock=RC(clock_type=ClockType.STEADY_TIME))
    else:
        inputs, outputs = ROLES[role]
        pubs = {t: node.create_publisher(cls[t], t, qos[t]) for t in outputs}
        arrived: dict[str, set[int]] = {t: set() for t in inputs}
        state = {"clock": -1, "next": 0, "t_first": None}

        def publish(t_ns: int) -> None:
            sec, nsec = divmod(t_ns, 1_000_000_000)
            for topic, pub in pubs.items():
                msg = cls[topic]()
                stamp = msg.clock if topic == "/clock" else msg.header.stamp
                stamp.sec, stamp.nanosec = sec, nsec
                pub.publish(msg)

        if role == "plant":
            def on_command(msg) -> None:
                t = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
                if t != state["next"]:
                    return
                if state["next"] == 0:
                    state["t_first"] = time.perf_counter()
                state["next"] += PERIOD_NS
                if state["next"] > n_instants * PERIOD_NS:
                    wall = time.perf_counter() - state["t_first"]
                    print(f"[floor plant] {n_instants} instants in {wall:.2f} s wall: "
                          f"{seconds / wall:.2f}x real time", flush=True)
                    done[0] = True
                    return
                publish(state["next"])
            node.create_subscription(cls["control/surface_command"], "control/surface_command", on_command,
                                     qos["control/surface_command"])
            while sum(node.count_subscribers(t) for t in RECORDED[:3]) < expected:
                rclpy.spin_once(node, timeout_sec=0.05)
            time.sleep(1.0)  # every match settled (the real plant waits for the recorder's ready)
            cpu0 = time.process_time()
            publish(0)
        else:
            def advance() -> None:
                while state["next"] <= state["clock"] and all(state["next"] in s for s in arrived.values()):
                    t = state["next"]
                    for s in arrived.values():
                        s.discard(t)
                    publish(t)
                    state["next"] += PERIOD_NS
                    if state["next"] > n_instants * PERIOD_NS:
                        done[0] = True

            def on_clock(msg) -> None:
                state["clock"] = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec
                advance()

            def make_input(topic):
                def on_input(msg) -> None:
                    st = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
                    arrived[topic].add(st)
                    state["clock"] = max(state["clock"], st)  # a stamp is evidence of time
                    advance()
                return on_input
            if not inputs:  # the others take their time from their inputs' stamps
                node.create_subscription(cls["/clock"], "/clock", on_clock, qos["/clock"])
            for t in inputs:
                node.create_subscription(cls[t], t, make_input(t), qos[t])

    executor = EventsExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + 600.0
    while not done[0] and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.1)
    print(f"[floor {role}] CPU {time.process_time() - cpu0:.2f} s", flush=True)
    time.sleep(0.5)  # let the last samples reach the others before the participant goes
    os._exit(0)


def fly_floor(seconds: float, recorder: bool) -> tuple[float, dict[str, float]]:
    roles = list(ROLES) + (["recorder"] if recorder else [])
    # subscribers of /clock, truth/state, truth/actuators the plant waits for before t = 0
    # /clock: the reference (and the recorder); truth/state: sensors, estimator, unstart monitor
    # (and the recorder); truth/actuators: the recorder
    expected = (2 if recorder else 1) + 3 + (2 if recorder else 0)
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE=os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST"))
    procs = [subprocess.Popen([sys.executable, __file__, "--role", r, "--seconds", str(seconds),
                               "--expected", str(expected)], stdout=subprocess.PIPE, text=True, env=env)
             for r in roles]
    out = "".join(p.communicate(timeout=900)[0] for p in procs)
    m = re.search(r"in ([0-9.]+) s wall", out)
    cpu = {r: float(c) for r, c in re.findall(r"\[floor (\w+)\] CPU ([0-9.]+) s", out)}
    if m is None or any(p.returncode for p in procs):
        raise SystemExit("floor graph failed:\n" + out)
    return float(m.group(1)), cpu


def fly_graph(seconds: float, experiment: str) -> tuple[float, float]:
    """The real graph (`ghv launch`, recorded): (wall s from t = 0, CPU s of all processes)."""
    files = [REPO / "config/default.yaml", REPO / "config/experiments" / f"{experiment}.yaml"]
    tmp = Path(tempfile.mkdtemp(prefix="bench_floor_"))
    layer = tmp / "duration.yaml"
    layer.write_text(f"plant:\n  ros__parameters:\n    duration_s: {seconds}\n")
    cmd = [sys.executable, "-m", "ghv_ros.cli.main", "launch", "--record", str(tmp / "run.mcap")]
    for f in files + [layer]:
        cmd += ["--params", str(f)]
    before = os.times()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=900)
    after = os.times()
    m = re.search(r"\[plant\] lockstep: .* simulated in ([0-9.]+) s wall", proc.stdout)
    if proc.returncode or m is None:
        raise SystemExit("graph run failed:\n" + proc.stdout[-3000:])
    cpu = (after.children_user + after.children_system) - (before.children_user + before.children_system)
    return float(m.group(1)), cpu


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated s (default 10)")
    ap.add_argument("--experiment", default="e03_bfsc_beta6")
    ap.add_argument("--no-recorder", action="store_true", help="fly the floor graph without the recorder")
    ap.add_argument("--skip-graph", action="store_true", help="the floor only")
    ap.add_argument("--role", help=argparse.SUPPRESS)
    ap.add_argument("--expected", type=int, default=0, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.role:
        return _node(args.role, args.seconds, args.expected)

    n = args.seconds * 100
    print(f"lockstep floor, {args.seconds:g} s simulated ({n:.0f} instants of 10 ms), load average before "
          f"{os.getloadavg()[0]:.2f}")
    wall, cpu = fly_floor(args.seconds, not args.no_recorder)
    total = sum(cpu.values())
    print(f"  floor graph (no numerics, {len(cpu)} processes): {args.seconds / wall:5.2f}x real time, "
          f"{1e3 * wall / n:.2f} ms wall and {1e3 * total / n:.2f} ms CPU per instant")
    print("    CPU per instant, ms: " + ", ".join(f"{r} {1e3 * c / n:.2f}" for r, c in sorted(cpu.items())))
    if not args.skip_graph:
        g_wall, g_cpu = fly_graph(args.seconds, args.experiment)
        print(f"  real graph ({args.experiment}, recorded):        {args.seconds / g_wall:5.2f}x real time, "
              f"{1e3 * g_wall / n:.2f} ms wall per instant; {g_cpu:.1f} s CPU in all processes, start-up included")
        print(f"  real graph / floor wall per instant: {g_wall / wall:.2f}")
    print(f"  2 cores at 3x real time give at most {2 * 10 / 3:.2f} ms of CPU per 10 ms instant; "
          f"load average after {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
