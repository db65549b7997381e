"""Shared start-up and shutdown of every ghv_ros node executable.

Conventions (as in the ROS 2 ``examples`` package): ``rclpy.init`` parses ``--ros-args``
(``--params-file``, remapping, ``use_sim_time``); SIGINT and SIGTERM end the spin and the process
exits 0; an invalid parameter ends it with exit status 2 and a message naming the parameter; any
other failure is logged with its traceback and gives exit status 1, never silently absorbed.

End of a run: SIGINT/SIGTERM are handled here, not by rclpy (``SignalHandlerOptions.NO``), so that
the ROS context is still valid when the spin ends. The node's ``end_of_run(executor, reason)`` then
runs (every node publishes its publish counts and waits, bounded, for the recorder's
acknowledgement; the recorder waits, bounded, for the counts of the nodes it expects), then its
``close()``. The spin checks for a signal at least every ``SPIN_POLL_S`` of wall time. A node
ends its own run by setting its ``run_complete`` attribute, as the plant does at ``duration_s``
(exit status 0), or when the run cannot go on (a stalled lockstep, another graph on the domain:
the node's ``exit_status`` 3, its ``end_reason`` saying why).

Bring-up: a node with ``autostart`` (the default) configures and activates itself once
constructed; otherwise it waits for a lifecycle manager (``ghv launch``) to do so.
"""

from __future__ import annotations

import faulthandler
import os
import signal
import sys
import traceback
from typing import Callable

import rclpy
from rclpy.signals import SignalHandlerOptions
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy._rclpy_pybind11 import RCLError
from rclpy.node import Node
from rclpy.qos import (QoSDurabilityPolicy, QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy,
                       qos_profile_sensor_data)

from ghv_ros.topics import BY_NAME


def message_class(msg_type: str):
    """'pkg/msg/Type' -> the generated Python message class."""
    import importlib

    pkg, _, name = msg_type.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


class ConfigurationError(ValueError):
    """A parameter value outside its allowed set; the message names parameter and range."""


#: Lockstep history of every graph stream, samples (``qos_for``).
LOCKSTEP_HISTORY = 100


def qos_for(topic: str, clock_mode: str = "realtime") -> QoSProfile:
    """QoS of a graph topic (see README, "Nodes and topics").

    realtime: sensor streams best effort, keep last 10 (a late sample is worth less than the next
    one); commands reliable and transient-local, keep last 10 (latched: a stage that matches its
    producer late still gets the command of instant 0, which the reference node sends at start).
    lockstep: every stream reliable and transient-local with a history of 100, so that no sample a
    stage waits for is lost and a node that joins late still receives the samples it needs.
    report (/ghv/publish_counts, both modes): reliable, transient-local, keep last 100 (one
    message per node and run).
    """
    is_report = topic in BY_NAME and BY_NAME[topic].qos == "report"
    if is_report or clock_mode == "lockstep":
        return QoSProfile(depth=LOCKSTEP_HISTORY, reliability=QoSReliabilityPolicy.RELIABLE,
                          durability=QoSDurabilityPolicy.TRANSIENT_LOCAL,
                          history=QoSHistoryPolicy.KEEP_LAST)
    if BY_NAME[topic].qos == "sensor":
        return qos_profile_sensor_data
    return QoSProfile(depth=10, reliability=QoSReliabilityPolicy.RELIABLE,
                      durability=QoSDurabilityPolicy.TRANSIENT_LOCAL, history=QoSHistoryPolicy.KEEP_LAST)


def say(text: str, file=None, flush: bool = True) -> None:
    """Print one line of a node's output in a single write.

    Every node of ``ghv launch`` writes to the launcher's stdout. ``print`` writes the text and the
    newline in two calls, so another node's line could land between them and glue two lines
    together (a test then missed a node's end-of-run line). One ``os.write`` of a line shorter
    than the pipe's atomic size (4096 bytes) cannot be split. ``flush`` is accepted for the
    ``print`` signature; the line is always written at once."""
    stream = sys.stdout if file is None else file
    data = (str(text) + "\n").encode("utf-8", errors="replace")
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):  # a replaced stream (e.g. captured): no descriptor
        stream.write(str(text) + "\n")
        stream.flush()
        return
    stream.flush()  # whatever is buffered goes first
    while data:
        data = data[os.write(fd, data):]


#: Longest wall time, s, between two checks for SIGINT/SIGTERM while spinning.
SPIN_POLL_S = 0.1


class _StopRequest:
    """SIGINT/SIGTERM handler: remembers the signal; the spin loop ends at its next check."""

    def __init__(self) -> None:
        self.signal_name: str | None = None
        for s in (signal.SIGINT, signal.SIGTERM):
            signal.signal(s, self._handle)

    def _handle(self, signum, _frame) -> None:
        self.signal_name = signal.Signals(signum).name


#: Executors a node can spin with (environment variable GHV_EXECUTOR).
EXECUTORS = ("single", "events")


def make_executor():
    """The executor of a node process, chosen by the environment variable GHV_EXECUTOR:
    rclpy's C++ EventsExecutor ("events", default; ``rclpy.experimental``) or its
    SingleThreadedExecutor ("single"). The events executor dispatches each event as it comes
    instead of rebuilding a wait set in Python on every spin: the lockstep E3 graph ran 1.64x
    faster with it (benchmarks/bench_graph.py). Both are single-threaded: callbacks never overlap."""
    name = os.environ.get("GHV_EXECUTOR", "events") or "events"
    if name not in EXECUTORS:
        raise ConfigurationError(f"environment variable GHV_EXECUTOR = {name!r}; allowed: {list(EXECUTORS)}")
    if name == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor()
    return SingleThreadedExecutor()


def _start_profile():
    """cProfile of the spin loop when GHV_PROFILE_DIR names a directory (developer aid: where a
    node's time goes; ``python -m pstats DIR/<node>.prof``)."""
    if not os.environ.get("GHV_PROFILE_DIR"):
        return None
    import cProfile

    profile = cProfile.Profile()
    profile.enable()
    return profile


def _stop_profile(profile, name: str) -> None:
    if profile is None:
        return
    profile.disable()
    out = os.path.join(os.environ["GHV_PROFILE_DIR"], f"{name}.prof")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    profile.dump_stats(out)


#: Environment variable that names Fast DDS's XML profiles file.
FASTDDS_PROFILES = "FASTDDS_DEFAULT_PROFILES_FILE"


def use_fastdds_profile() -> None:
    """Make the project's Fast DDS profile (``fastdds_profile.xml`` beside this module: type
    propagation off) the participant default of this process, before its first ROS context,
    unless the environment names a profiles file of its own.

    With type propagation on (Fast DDS 3's default), a participant that discovers a remote
    endpoint before it has registered that endpoint's type itself asks the remote participant
    for the type and matches the endpoint only once the answer has come: a lost answer leaves
    the pair unmatched for good. The recorder and the plant register their types seconds after
    their participant exists (they build their components first), exactly the late case; every
    ghv_ros process has every type compiled in, so nothing is lost by not propagating them."""
    if not os.environ.get(FASTDDS_PROFILES):
        os.environ[FASTDDS_PROFILES] = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                    "fastdds_profile.xml")


def run(node_factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create the node, spin it until shutdown, and return the process exit status."""
    use_fastdds_profile()
    # A node that hangs (e.g. in DDS teardown) can be asked where with SIGABRT: the launcher does
    # so before it kills a node that ignored SIGINT, and the tracebacks land in the node's log.
    faulthandler.enable()
    stop = _StopRequest()  # before anything slow: a signal during start-up is kept, not lost
    try:
        rclpy.init(args=args if args is not None else sys.argv,
                   signal_handler_options=SignalHandlerOptions.NO)
    except RCLError as exc:  # e.g. a --params-file that rcl cannot parse
        say(f"[ghv_ros] configuration error: {exc}", file=sys.stderr)
        os._exit(2)
    # Our own executor, shut down before the node is destroyed: the executor's callback generator
    # holds the node's handles, and destroying a node whose handles are still held blocks
    # (seen as a rare hang in destroy_node after SIGINT).
    executor = None
    node = None
    status = 0
    reason = "error"
    try:
        node = node_factory()
        executor = make_executor()
        check = getattr(node, "check_unknown_parameters", None)
        if check is not None:
            check()
        executor.add_node(node)
        if getattr(node, "autostart", False):
            node.trigger_configure()
            node.trigger_activate()
        # A node ends its run normally by setting ``run_complete`` (the plant at duration_s);
        # not by raising from a callback, which the events executor logs as a fatal error.
        profile = _start_profile()
        while stop.signal_name is None and rclpy.ok() and not getattr(node, "run_complete", False):
            executor.spin_once(timeout_sec=SPIN_POLL_S)
        _stop_profile(profile, node.get_name())
        reason = "run_complete" if getattr(node, "run_complete", False) else (stop.signal_name or "shutdown")
        status = int(getattr(node, "exit_status", 0))
    except (KeyboardInterrupt, ExternalShutdownException):
        reason = "SIGINT"
    except ConfigurationError as exc:
        say(f"[ghv_ros] configuration error: {exc}", file=sys.stderr)
        status = 2
    except Exception as exc:  # noqa: BLE001 - reported, with traceback, and turned into exit status 1
        if isinstance(exc, RCLError) and not rclpy.ok():
            reason = "shutdown"  # the context was shut down while the executor built a wait set
        else:
            traceback.print_exc()
            status = 1
    finally:
        # Teardown must not hang for ever: after 8 s (before the launcher's 10 s SIGINT timeout),
        # dump every thread's traceback and exit 1, so the hang is reported by the node itself.
        faulthandler.dump_traceback_later(8.0, exit=True)
        end = getattr(node, "end_of_run", None) if node is not None and status != 2 else None
        if end is not None and executor is not None and rclpy.ok():
            try:
                end(executor, reason)  # publish counts / collect them (bounded waits)
            except Exception:  # noqa: BLE001 - reported, and the exit status says so
                traceback.print_exc()
                status = status or 1
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                try:
                    close()  # e.g. the recorder finishing its MCAP file
                except OSError as exc:  # e.g. no space left for the file: one line, exit status 1
                    where = f": {exc.filename}" if exc.filename else ""
                    say(f"[ghv_ros] {node.get_name()}: {exc.strerror or exc}{where}",
                        file=sys.stderr)
                    status = status or 1
                except Exception:  # noqa: BLE001 - reported, and the exit status says so
                    traceback.print_exc()
                    status = status or 1
        # Leave without tearing the node and its DDS entities down one by one: that teardown has
        # hung (destroy_node) and crashed (SIGSEGV) in rare runs here, after every result was
        # already out (the recorder's file is finished in close()). The process exit releases
        # everything; peers see the participant leave.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    return status  # pragma: no cover - os._exit above
