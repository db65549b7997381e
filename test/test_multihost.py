"""Two hosts on one machine: the plant and the sensors in one network namespace, the estimator,
both NDI levels, the unstart monitor, the reference and the recorder in another, joined by a
veth pair; DDS (UDPv4 only, so nothing can pass through shared memory) discovers and talks across
it. The lockstep result equals the one-host run sample for sample."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO
from ghv_ros.analysis.load import load_run

HOST_A = ("plant", "sensors")
HOST_B = ("estimator", "position_ndi", "velocity_ndi", "unstart_monitor", "reference", "recorder")


def _ip(*args):
    r = subprocess.run(["ip", *args], capture_output=True, text=True)
    assert r.returncode == 0, f"ip {' '.join(args)}: {r.stderr}"
    return r.stdout


@pytest.fixture
def two_hosts():
    """Namespaces ghvA<pid>/ghvB<pid> with 10.78.x.1/2 on a veth pair, multicast routed."""
    tag = str(os.getpid() % 100000)
    a, b = f"ghvA{tag}", f"ghvB{tag}"
    va, vb = f"va{tag}", f"vb{tag}"
    _ip("netns", "add", a)
    _ip("netns", "add", b)
    try:
        _ip("link", "add", va, "type", "veth", "peer", "name", vb)
        _ip("link", "set", va, "netns", a)
        _ip("link", "set", vb, "netns", b)
        for ns, dev, addr in ((a, va, "10.78.0.1/24"), (b, vb, "10.78.0.2/24")):
            _ip("-n", ns, "addr", "add", addr, "dev", dev)
            _ip("-n", ns, "link", "set", "lo", "up")
            _ip("-n", ns, "link", "set", dev, "up", "multicast", "on")
            _ip("-n", ns, "route", "add", "224.0.0.0/4", "dev", dev)
        yield a, b, vb
    finally:
        subprocess.run(["ip", "netns", "del", a], capture_output=True)
        subprocess.run(["ip", "netns", "del", b], capture_output=True)


def _rx_bytes(ns, dev) -> int:
    out = _ip("-n", ns, "-s", "link", "show", dev).splitlines()
    i = next(k for k, line in enumerate(out) if line.strip().startswith("RX:"))
    return int(out[i + 1].split()[0])


def _launch(env, tmp_path, name, extra_args):
    short = tmp_path / "short.yaml"
    short.write_text("plant:\n  ros__parameters:\n    duration_s: 3.0\n")
    mcap = tmp_path / f"{name}.mcap"
    r = subprocess.run([sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch",
                        "--params", str(REPO / "config/experiments/e01_tracking.yaml"),
                        "--params", str(short), "--record", str(mcap), "--wall-limit", "200",
                        *extra_args], env=env, capture_output=True, text=True, timeout=260)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return load_run(str(mcap)), r


def test_graph_split_over_two_network_namespaces_equals_one_host(ros_env, tmp_path, two_hosts):
    a, b, vb = two_hosts
    one, _ = _launch(ros_env, tmp_path, "one_host", [])
    env = dict(ros_env, ROS_AUTOMATIC_DISCOVERY_RANGE="SUBNET", FASTDDS_BUILTIN_TRANSPORTS="UDPv4")
    before = _rx_bytes(b, vb)
    netns = [f"--netns={n}={a}" for n in HOST_A] + [f"--netns={n}={b}" for n in HOST_B]
    two, r = _launch(env, tmp_path, "two_hosts", netns)
    crossed = _rx_bytes(b, vb) - before
    assert "started 8 nodes" in r.stdout
    # Truth, measurements and commands crossed the veth: 301 samples of several topics.
    assert crossed > 200_000, crossed
    for topic, fields in (("truth/state", ("alpha", "beta", "p", "q", "r", "airspeed")),
                          ("control/surface_command", ("deflection",)),
                          ("control/body_rate_command", ("p", "q", "r"))):
        assert len(two[topic]) == len(one[topic]) == 301, topic
        np.testing.assert_array_equal(two[topic].t, one[topic].t)
        for f in fields:
            np.testing.assert_array_equal(np.asarray(two[topic][f]), np.asarray(one[topic][f]),
                                          err_msg=f"{topic}.{f}")


def test_netns_option_names_a_missing_namespace(ros_env):
    r = subprocess.run([sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--no-record",
                        "--netns", "plant=ghv_no_such_ns"], env=ros_env, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2 and "ghv_no_such_ns" in r.stderr and "ip netns add" in r.stderr
    assert "started" not in r.stdout
