"""Shared fixtures: isolated ROS 2 environments and node processes for the tests.

Every test that touches DDS gets its own ROS_DOMAIN_ID (so parallel or leftover processes never
cross-talk; GHV_TEST_DOMAINS=76-80 keeps them to those ids) and
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST.
"""

from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
VENV_PREFIX = Path(sys.prefix)


def _domain_ids() -> list[int]:
    """The ROS_DOMAIN_IDs the tests use: 1..100, or those of GHV_TEST_DOMAINS ("76-80", "3,5,9-12")
    where other graphs run on this machine on the remaining ids."""
    spec = os.environ.get("GHV_TEST_DOMAINS", "").strip()
    if not spec:
        return list(range(1, 101))
    ids = []
    for part in spec.split(","):
        low, _, high = part.strip().partition("-")
        ids += range(int(low), int(high or low) + 1)
    if not ids or not all(0 <= i <= 232 for i in ids):
        raise ValueError(f"GHV_TEST_DOMAINS={spec!r}: ROS domain ids are 0-232")
    return ids


def _worker_share(ids: list[int]) -> list[int]:
    """This pytest-xdist worker's share of ``ids`` (every n-th from its index), so that two
    workers flying graphs at once never take the same domain; all of them outside xdist."""
    worker, count = os.environ.get("PYTEST_XDIST_WORKER", ""), os.environ.get("PYTEST_XDIST_WORKER_COUNT", "")
    if not worker.startswith("gw") or not count.isdigit() or int(count) < 2:
        return ids
    share = ids[int(worker[2:]) % int(count)::int(count)]
    if not share:
        raise ValueError(f"GHV_TEST_DOMAINS gives {len(ids)} domain id(s) for {count} pytest-xdist workers")
    return share


# Domain ids spread by process id so that concurrent test sessions differ too.
_DOMAIN_IDS = _worker_share(_domain_ids())
_domains = itertools.count((os.getpid() * 7) % 60 + 1)


def _next_domain() -> int:
    return _DOMAIN_IDS[(next(_domains) - 1) % len(_DOMAIN_IDS)]


@pytest.fixture
def ros_env(monkeypatch):
    """Environment for child processes, and this process, isolated on a fresh domain id."""
    domain = _next_domain()
    env = dict(os.environ)
    env.update(
        ROS_DOMAIN_ID=str(domain),
        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
        AMENT_PREFIX_PATH=str(VENV_PREFIX),
        PYTHONUNBUFFERED="1",
        RCUTILS_LOGGING_BUFFERED_STREAM="0",
    )
    for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "AMENT_PREFIX_PATH"):
        monkeypatch.setenv(k, env[k])
    return env


class NodeProcess:
    """A node executable in its own process, output captured to a file."""

    def __init__(self, argv: list[str], env: dict, log_dir: Path, name: str) -> None:
        self.name = name
        self.log_path = log_dir / f"{name}.log"
        self._log = open(self.log_path, "wb")
        self.proc = subprocess.Popen(argv, env=env, stdout=self._log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL)

    def output(self) -> str:
        self._log.flush()
        return self.log_path.read_text(errors="replace")

    def interrupt(self, timeout: float = 15.0) -> int:
        """SIGINT, then wait; returns the exit status (kills and fails if it hangs)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            raise AssertionError(f"{self.name} did not exit within {timeout} s of SIGINT:\n{self.output()}")

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self._log.close()


@pytest.fixture
def node_processes(tmp_path):
    """Factory for NodeProcess; every process still running at teardown is killed."""
    started: list[NodeProcess] = []

    def start(argv: list[str], env: dict, name: str | None = None) -> NodeProcess:
        p = NodeProcess(argv, env, tmp_path, name or Path(argv[0]).name + f"_{len(started)}")
        started.append(p)
        return p

    yield start
    for p in started:
        p.close()


def wait_for(predicate, timeout: float, interval: float = 0.05, what: str = "condition"):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(interval)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def duration_layer(tmp_path, seconds: float):
    """A parameter file setting the plant's ``duration_s`` (layered last, it shortens a run)."""
    path = tmp_path / "duration.yaml"
    path.write_text(f"plant:\n  ros__parameters:\n    duration_s: {seconds}\n")
    return path


def launch_argv(files, record=None, extra: list[str] | None = None) -> list[str]:
    """`ghv launch` of the parameter files (layered on config/default.yaml), recorded to ``record``."""
    argv = [sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch"]
    for f in files:
        argv += ["--params", str(f)]
    if record is not None:
        argv += ["--record", str(record)]
    return argv + list(extra or [])


def child_pids(parent: int) -> dict[str, int]:
    """Node executable name -> pid of every child process of ``parent`` (e.g. the launcher's)."""
    out = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
            argv = (d / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid != parent or not argv or not argv[0]:
            continue
        # console scripts run as `python /venv/bin/<node> --ros-args ...`
        exe = argv[1] if Path(argv[0].decode()).name.startswith("python") and len(argv) > 1 else argv[0]
        out[Path(exe.decode()).name] = int(d.name)
    return out


def processes_matching(marker: str) -> list[str]:
    """Command lines of the processes whose command line contains ``marker`` (pgrep -f)."""
    r = subprocess.run(["pgrep", "-a", "-f", marker], capture_output=True, text=True)
    return [line for line in r.stdout.splitlines() if "pgrep" not in line]


def spin_until_shutdown(ctx, executor, period_s: float = 0.05) -> None:
    """Spin ``executor`` until its rclpy context ``ctx`` is shut down (a test participant's
    background thread)."""
    try:
        while ctx.ok():
            executor.spin_once(timeout_sec=period_s)
    except Exception:  # noqa: BLE001 - the context was shut down under the spin
        pass


class ClockProbe:
    """The graph's simulated time as seen from the test process: /clock on a private rclpy
    context, spun in a background thread. Use it as a context manager."""

    def __init__(self) -> None:
        import threading

        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile, QoSReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        self.t = -1.0
        self._ctx = rclpy.Context()
        rclpy.init(context=self._ctx)
        self._node = rclpy.create_node("clock_probe", context=self._ctx)
        # reliable + volatile matches the plant's /clock in both clock modes
        self._node.create_subscription(Clock, "/clock", self._on_clock,
                                       QoSProfile(depth=10, reliability=QoSReliabilityPolicy.RELIABLE))
        self._executor = SingleThreadedExecutor(context=self._ctx)
        self._executor.add_node(self._node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _on_clock(self, msg) -> None:
        self.t = max(self.t, msg.clock.sec + 1e-9 * msg.clock.nanosec)

    def _spin(self) -> None:
        spin_until_shutdown(self._ctx, self._executor, 0.1)

    def wait_until(self, t_s: float, timeout: float, proc=None) -> float:
        """Wait until simulated time reaches t_s (s); fail after ``timeout`` wall s or if ``proc``
        (a Popen) ends first."""
        deadline = time.monotonic() + timeout
        while self.t < t_s:
            if proc is not None and proc.poll() is not None:
                raise AssertionError(f"the process ended (status {proc.returncode}) before t = {t_s} s")
            if time.monotonic() > deadline:
                raise AssertionError(f"simulated time reached only {self.t} s of {t_s} s in {timeout} s")
            time.sleep(0.02)
        return self.t

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        import rclpy

        rclpy.shutdown(context=self._ctx)
        self._thread.join(timeout=5.0)


@pytest.fixture
def read_only_dir(tmp_path):
    """A folder nobody can create files in: mode 0555, or, for root (who ignores modes), the
    immutable attribute (chattr +i)."""
    d = tmp_path / "ro"
    d.mkdir()
    if os.geteuid() != 0:
        d.chmod(0o555)
        try:
            yield d
        finally:
            d.chmod(0o755)
        return
    r = subprocess.run(["chattr", "+i", str(d)], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"chattr +i not possible here: {r.stderr.strip()}")
    try:
        yield d
    finally:
        subprocess.run(["chattr", "-i", str(d)], check=True)


@pytest.hookimpl(tryfirst=True)  # before `-m` deselects by marker
def pytest_collection_modifyitems(config, items):
    """Mark every test that starts ROS 2 node processes (it takes ``ros_env``) as ``graph``.
    tools/test.sh runs the other tests on both cores (pytest-xdist), then the graph tests marked
    ``lockstep`` (their outcome does not depend on wall-clock timing) two at a time, then the rest
    one at a time (the realtime ones measure timing, others signal or kill nodes at set moments)."""
    for item in items:
        if "ros_env" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.graph)
