"""The project's own launcher: node executables as separate processes, like `ros2 launch`.

Each node runs as its own process with ``--ros-args --params-file FILE`` (ROS-format YAML,
``node_name: ros__parameters:``). The launcher watches them: the plant ending (its ``duration_s``
reached, or the run stopped by the plant itself) ends the run; when any other node dies, it
reports which one and how (exit status or signal). Either way, and on SIGINT/SIGTERM to the
launcher, every node is stopped with SIGINT (then SIGABRT, SIGTERM, SIGKILL), the recorder last,
so that it records until the end and finishes its file. The run's verdict and the exit status of
``ghv launch`` come from the nodes' end-of-run reports (``cli/bringup.py``,
``recording/verdict.py``).

If the launcher itself is killed (even by SIGKILL), the kernel sends every node SIGTERM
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


def _child_setup(rt_priority: int | None):
    """preexec_fn of a node process: die with the launcher, hold SIGINT back until the node's
    entry module has its handler (``nodes/entry.py`` unblocks it) and, with ``rt_priority``, run
    under SCHED_RR at that priority (every thread the node then creates, DDS's included, inherits
    it).

    Ctrl-C in a terminal signals the launcher and every node at once. A node still in Python's
    own start-up (``site`` and its ``.pth`` files, before any of our code runs) would die of it
    with a "Fatal Python error" and a traceback. Blocked, the signal stays pending across exec
    and is delivered once the entry module can end the process with one line."""
    def setup() -> None:  # pragma: no cover - runs in the child between fork and exec
        _die_with_launcher()
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        if rt_priority is not None:
            os.sched_setscheduler(0, os.SCHED_RR, os.sched_param(rt_priority))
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
    """The node processes of one run: start, watch, stop."""

    def __init__(self, nodes: list[NodeSpec], params_files: list[str], env: dict | None = None,
                 log_dir: Path | None = None) -> None:
        self.nodes = nodes
        self.params_files = list(params_files)
        self.env = dict(os.environ if env is None else env)
        self.log_dir = log_dir
        self.procs: dict[str, subprocess.Popen] = {}
        self._stop = False
        self._old_handlers: dict = {}

    def start(self) -> None:
        """Start every node; from now on SIGINT/SIGTERM to the launcher stop the run."""
        self._old_handlers = {s: signal.signal(s, self._request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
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
            # Niceness comes after the bring-up (``lower_background_priority``): a node started at a
            # low priority on busy cores can take longer to start than the bring-up may take.
            self.procs[spec.executable] = subprocess.Popen(argv, env=self.env, stdin=subprocess.DEVNULL,
                                                           preexec_fn=_child_setup(spec.rt_priority))
        print(f"[ghv] started {len(self.procs)} nodes: {', '.join(self.procs)}", flush=True)

    def lower_background_priority(self) -> None:
        """Give every node with a ``nice`` its niceness, in every thread it has (Linux niceness is
        per thread; the DDS threads exist once the node is up)."""
        for spec in self.nodes:
            proc = self.procs.get(spec.executable)
            if not spec.nice or proc is None or proc.poll() is not None:
                continue
            try:
                tids = [int(t) for t in os.listdir(f"/proc/{proc.pid}/task")]
            except OSError:
                continue
            for tid in tids:
                try:
                    os.setpriority(os.PRIO_PROCESS, tid, os.getpriority(os.PRIO_PROCESS, tid) + spec.nice)
                except OSError:
                    pass  # a thread that has just ended

    def _request_stop(self, signum, _frame) -> None:
        self._stop = True

    @property
    def stop_requested(self) -> bool:
        return self._stop

    def exited(self) -> dict[str, int]:
        """Node -> exit status of every node process that has ended."""
        return {n: p.returncode for n, p in self.procs.items() if p.poll() is not None}

    def wait(self, wall_limit_s: float | None = None) -> str:
        """Run until the plant ends the run, another node dies, a signal arrives or
        ``wall_limit_s`` of wall time pass; then stop every node. Returns what ended the run."""
        t_end = None if wall_limit_s is None else time.monotonic() + wall_limit_s
        outcome = ""
        try:
            while not outcome:
                if self._stop:
                    outcome = "stopped by a signal to the launcher"
                elif t_end is not None and time.monotonic() >= t_end:
                    outcome = f"the wall-clock limit of {wall_limit_s:g} s was reached"
                for name, rc in self.exited().items():
                    if outcome:
                        break
                    if name.endswith("plant") and rc in (0, 3):
                        outcome = ("the plant ended the run" if rc == 0 else
                                   "the plant stopped the run (exit status 3: see its reason above)")
                    else:
                        outcome = f"node '{name}' died: {_describe(rc)}"
                time.sleep(0.05)
            print(f"[ghv] {outcome}; stopping the others", file=sys.stderr if "died" in outcome else sys.stdout,
                  flush=True)
        finally:
            self.stop()
        return outcome

    def stop(self, timeout: float = 10.0, quiet: bool = False) -> bool:
        """Stop every node, the recorder last; True when each ended with exit status 0. Restores
        the launcher's signal handlers. ``quiet`` (a bring-up that did not complete): SIGTERM, which
        ends a node still importing its modules at once and without a traceback (a started node
        handles it as SIGINT), and no line per node."""
        stop_signal = signal.SIGTERM if quiet else signal.SIGINT
        # Recorder last: it must still be recording while the others finish.
        order = sorted(self.procs, key=lambda n: n.endswith("recorder"))
        for group in ([n for n in order if not n.endswith("recorder")],
                      [n for n in order if n.endswith("recorder")]):
            for n in group:
                if self.procs[n].poll() is None:
                    self.procs[n].send_signal(stop_signal)
            deadline = time.monotonic() + timeout
            for n in group:
                p = self.procs[n]
                try:
                    p.wait(timeout=max(0.1, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    if quiet:  # a node of a run that never started (e.g. still compiling): nothing to lose
                        p.kill()
                        p.wait()
                        continue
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
        for s, h in self._old_handlers.items():
            signal.signal(s, h)
        self._old_handlers = {}
        bad = {n: p.returncode for n, p in self.procs.items() if p.returncode not in (0, None)}
        for n, rc in ({} if quiet else bad).items():
            print(f"[ghv] node '{n}' ended with {_describe(rc)}", file=sys.stderr, flush=True)
        return not bad
