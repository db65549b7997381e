"""Shared fixtures: isolated ROS 2 environments and node processes for the tests.

Every test that touches DDS gets its own ROS_DOMAIN_ID (so parallel or leftover processes never
cross-talk) and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST.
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

# Domain ids 1..100, spread by process id so that concurrent test sessions differ too.
_domains = itertools.count((os.getpid() * 7) % 60 + 1)


def _next_domain() -> int:
    return (next(_domains) - 1) % 100 + 1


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
