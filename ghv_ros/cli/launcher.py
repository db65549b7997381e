"""The project's own launcher: node executables as separate processes, like `ros2 launch`.

Each node runs as its own process with ``--ros-args --params-file FILE`` (ROS-format YAML,
``node_name: ros__parameters:``). The launcher watches them: the plant ending with status 0 (its ``duration_s`` reached) ends the
run normally; when any other node dies (or the plant fails), it reports which
one and how (exit status or signal), stops the others with SIGINT (then SIGTERM, then SIGKILL)
and returns non-zero. On SIGINT/SIGTERM to the launcher, every node is stopped the same way and
the recorder is stopped last, so that it records until the end and finishes its file.

A node that ends with exit status 2 (a configuration error) makes the launcher return 2. If the
launcher itself is killed (even by SIGKILL), the kernel sends every node SIGTERM
(``PR_SET_PDEATHSIG``, Linux): they stop as on SIGTERM (the recorder finishes its file) instead
of running on as orphans.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

_PR_SET_PDEATHSIG = 1


def _die_with_launcher() -> None:  # pragma: no cover - runs in the child between fork and exec
    """In the child: SIGTERM when the launcher dies (Linux prctl); no-op where unavailable."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
    except (OSError, AttributeError):
        pass


def _child_setup(rt_priority: int | None, nice: int = 0):
    """preexec_fn of a node process: die with the launcher and, with ``rt_priority``, run under
    SCHED_RR at that priority, with ``nice`` > 0 at that lower priority (every thread the node then
    creates, DDS's included, inherits either)."""
    def setup() -> None:  # pragma: no cover - runs in the child between fork and exec
        _die_with_launcher()
        if rt_priority is not None:
            os.sched_setscheduler(0, os.SCHED_RR, os.sched_param(rt_priority))
        if nice > 0:
            os.nice(nice)
    return setup


def check_rt_priority(priority: int) -> None:
    """Refuse ``--rt-priority`` values outside 1-99 or that this process may not use (it needs
    root or CAP_SYS_NICE), with a message naming the option; tried on the launcher itself and
    undone."""
    if not 1 <= priority <= 99:
        raise ValueError(f"--rt-priority {priority}: allowed 1-99 (SCHED_RR priority)")
    before, param = os.sched_getscheduler(0), os.sched_getparam(0)
    try:
        os.sched_setscheduler(0, os.SCHED_RR, os.sched_param(priority))
    except PermissionError:
        raise ValueError(f"--rt-priority {priority}: SCHED_RR is not permitted here (needs root or "
                         "CAP_SYS_NICE, and a nonzero RLIMIT_RTPRIO for other users)") from None
    os.sched_setscheduler(0, before, param)


@dataclass
class NodeSpec:
    """A node to start: its executable, extra ``--ros-args`` and, optionally, the network
    namespace (``ip netns``) to start it in, to spread the graph over hosts on one machine."""

    executable: str
    args: list[str] = field(default_factory=list)
    netns: str | None = None
    #: SCHED_RR priority of the node's process (``ghv launch --rt-priority``); None: the default
    rt_priority: int | None = None
    #: niceness added to the node's process (``ghv launch --recorder-nice``); 0: the default
    nice: int = 0


def _describe(status: int) -> str:
    if status < 0:
        return f"killed by signal {signal.Signals(-status).name}"
    return f"exit status {status}"


class Launcher:
    def __init__(self, nodes: list[NodeSpec], params_files: list[str], env: dict | None = None,
                 log_dir: Path | None = None) -> None:
        self.nodes = nodes
        self.params_files = list(params_files)
        self.env = dict(os.environ if env is None else env)
        self.log_dir = log_dir
        self.procs: dict[str, subprocess.Popen] = {}
        self._stop = False

    def start(self) -> None:
        for spec in self.nodes:
            argv = [spec.executable]
            ros_args = list(spec.args)
            for f in reversed(self.params_files):  # later files override earlier ones
                ros_args = ["--params-file", f] + ros_args
            if ros_args:
                argv += ["--ros-args"] + ros_args
            if spec.netns:
                # `ip netns exec` enters the namespace and execs the node: same PID, same signals.
                argv = ["ip", "netns", "exec", spec.netns] + argv
            self.procs[spec.executable] = subprocess.Popen(argv, env=self.env, stdin=subprocess.DEVNULL,
                                                           preexec_fn=_child_setup(spec.rt_priority, spec.nice))
        print(f"[ghv] started {len(self.procs)} nodes: {', '.join(self.procs)}", flush=True)

    def _request_stop(self, signum, _frame) -> None:
        self._stop = True

    def wait(self, duration: float | None) -> int:
        """Run until ``duration`` s have passed, a node dies or a signal arrives; then stop all."""
        old = {s: signal.signal(s, self._request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
        status = 0
        t_end = None if duration is None else time.monotonic() + duration
        try:
            while not self._stop and (t_end is None or time.monotonic() < t_end):
                for name, proc in self.procs.items():
                    rc = proc.poll()
                    if rc == 0 and name.endswith("plant"):
                        print("[ghv] the plant reached its duration: run complete", flush=True)
                        self._stop = True
                        break
                    if rc is not None:
                        print(f"[ghv] node '{name}' died: {_describe(rc)}; stopping the others",
                              file=sys.stderr, flush=True)
                        status = 1
                        self._stop = True
                        break
                time.sleep(0.05)
        finally:
            clean = self.stop()
            for s, h in old.items():
                signal.signal(s, h)
        if any(p.returncode == 2 for p in self.procs.values()):
            bad = [n for n, p in self.procs.items() if p.returncode == 2]
            print(f"[ghv] configuration error in node(s) {', '.join(bad)} (see the message above); "
                  "every node stopped", file=sys.stderr, flush=True)
            return 2
        return status if clean else (status or 1)

    def stop(self, timeout: float = 10.0) -> bool:
        """Stop every node; True when each ended with exit status 0."""
        # Recorder last: it must still be recording while the others finish.
        order = sorted(self.procs, key=lambda n: n.endswith("recorder"))
        for group in ([n for n in order if not n.endswith("recorder")],
                      [n for n in order if n.endswith("recorder")]):
            for n in group:
                if self.procs[n].poll() is None:
                    self.procs[n].send_signal(signal.SIGINT)
            deadline = time.monotonic() + timeout
            for n in group:
                p = self.procs[n]
                try:
                    p.wait(timeout=max(0.1, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    # SIGABRT makes the node's faulthandler print where it hangs, then SIGTERM.
                    print(f"[ghv] node '{n}' ignored SIGINT for {timeout} s; SIGABRT (traceback) "
                          "then SIGTERM", file=sys.stderr)
                    p.send_signal(signal.SIGABRT)
                    try:
                        p.wait(timeout=2.0)
                    except subprocess.TimeoutExpired:
                        pass
                    if p.poll() is None:
                        p.terminate()
                    try:
                        p.wait(timeout=5.0)
                    except subprocess.TimeoutExpired:
                        print(f"[ghv] node '{n}' ignored SIGTERM; SIGKILL", file=sys.stderr)
                        p.kill()
                        p.wait()
        bad = {n: p.returncode for n, p in self.procs.items() if p.returncode not in (0, None)}
        for n, rc in bad.items():
            print(f"[ghv] node '{n}' ended with {_describe(rc)}", file=sys.stderr, flush=True)
        return not bad
