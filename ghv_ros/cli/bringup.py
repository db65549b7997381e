"""The launcher's lifecycle manager: the graph's bring-up, one graph per domain, end-of-run reports.

``ghv launch`` owns one rclpy node, ``ghv_launch_<run id>``, spun in a thread of its own for the
whole run. Like nav2's lifecycle manager it brings the graph up in an explicit, bounded phase
(``bring_up``):

1. every launched node is *configured* (``lifecycle_msgs/srv/ChangeState``) as soon as its
   service is there; configured, it reports its endpoints on /ghv/bringup;
2. the manager waits until every endpoint of the graph has matched
   (``graph.unmatched_endpoints`` over the reports; and its own subscription to the end-of-run
   reports has matched every node);
3. every node is *activated*, the plant last: only then does simulated time start.

Step 1 is bounded by ``startup_s`` of wall time (the node processes import their modules and
build their components: tens of seconds on two busy cores), steps 2 and 3 by ``deadline_s``
from the moment every node is configured; past either, ``BringupError`` names each unmatched
endpoint and the node that owns it, and each node not yet configured. A launched process that
exits during the bring-up ends it at once.

One graph per domain: another ghv graph on the domain ends the bring-up with
``ForeignGraphError`` before this run has activated anything. The launcher's node name carries
its start time (``ghv_launch_<ms>_<run id>``), so that of two launches on one domain the younger
refuses and the older goes on: it disregards the younger's nodes (two nodes of one name, a
bring-up report of another run) while that launcher is there and for ``YOUNGER_GRACE_S`` after,
as its nodes stop. Nodes of another graph without a younger launcher end the bring-up too.
``free_domain`` finds a domain that holds no ghv graph, for a launch without ``ROS_DOMAIN_ID``.

During the run the manager receives every node's end-of-run report (/ghv/publish_counts) and
acknowledges it, so that the launcher gives the run's verdict with or without a recorder.
"""

from __future__ import annotations

import json
import threading
import time
import uuid

import rclpy
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import String

from ghv_ros.graph import NODES, unmatched_endpoints
from ghv_ros.recording.verdict import NodeReport, report_from_message
from ghv_ros.topics import BRINGUP, PUBLISH_COUNTS, PUBLISH_COUNTS_ACK

#: Names the nodes of a ghv graph have on the ROS graph.
GRAPH_NODE_NAMES = frozenset(NODES) | {"recorder_streams"}
MANAGER_PREFIX = "ghv_launch_"
#: Wall s after the last sighting of a younger launcher during which its nodes are disregarded.
YOUNGER_GRACE_S = 15.0
#: Wall s a transition request may go unanswered before its node's state is asked for.
TRANSITION_RETRY_S = 3.0
#: Activation order: every node before the plant, whose activation starts simulated time.
ACTIVATION_ORDER = ("recorder", "sensors", "estimator", "unstart_monitor", "position_ndi", "velocity_ndi",
                    "reference", "plant")


class BringupError(RuntimeError):
    """The bring-up did not complete; the message names what was missing."""


class ForeignGraphError(BringupError):
    """Another ghv graph is on this domain."""


def new_run_id() -> str:
    """A run's id: "r" and 12 hex digits. The letter keeps it a string for rcl: the nodes get it
    as ``-p run_id:=ID``, and bare hex digits can read as an integer (``642388977090``) or a
    double (``12e4567``), which the string parameter refuses."""
    return "r" + uuid.uuid4().hex[:12]


def _report_qos():
    from ghv_ros.nodes.executable import qos_for

    return qos_for(PUBLISH_COUNTS)


def ghv_nodes_on_domain(domain: int, wait_s: float = 0.5) -> list[str]:
    """Names of the ghv graph nodes (and launchers) discovered on ``domain`` within ``wait_s``."""
    from ghv_ros.nodes.executable import use_fastdds_profile

    use_fastdds_profile()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    try:
        node = rclpy.create_node(f"ghv_probe_{uuid.uuid4().hex[:8]}", context=context,
                                 start_parameter_services=False, enable_rosout=False)
        deadline = time.monotonic() + wait_s
        found: list[str] = []
        while time.monotonic() < deadline:
            found = sorted({n for n, _ns in node.get_node_names_and_namespaces()
                            if n in GRAPH_NODE_NAMES or n.startswith(MANAGER_PREFIX)})
            if found:
                break
            time.sleep(0.05)
        node.destroy_node()
        return found
    finally:
        rclpy.shutdown(context=context)
        context.destroy()  # the participant goes now, not when the garbage collector runs


def free_domain(start: int, wait_s: float = 0.5, tries: int = 20) -> int:
    """The first domain id from ``start`` (wrapping in 0-101) that holds no ghv graph."""
    for k in range(tries):
        domain = (start + k) % 102
        if not ghv_nodes_on_domain(domain, wait_s):
            return domain
    raise BringupError(f"no free ROS_DOMAIN_ID among {tries} tried from {start}; set ROS_DOMAIN_ID")


class Manager:
    """The launcher's node: bring-up, foreign-graph watch, end-of-run reports."""

    def __init__(self, run_id: str, launched: list[str], domain: str) -> None:
        self.run_id = run_id
        self.launched = list(launched)
        self.domain = domain
        from ghv_ros.nodes.executable import use_fastdds_profile

        use_fastdds_profile()  # the nodes, started after, inherit it
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self._age = (int(time.time() * 1000), run_id)
        self.node = rclpy.create_node(f"{MANAGER_PREFIX}{self._age[0]}_{run_id}", context=self.context,
                                      start_parameter_services=False)
        self._younger_seen = -1e9  # monotonic s of the last sighting of a younger launcher
        self.bringup: dict[str, dict] = {}       # node -> its latest bring-up report
        self.foreign: set[str] = set()           # what shows another graph
        self.reports: dict[str, NodeReport] = {}  # node -> its end-of-run report
        self.foreign_reports: list[str] = []
        self._lock = threading.Lock()
        self.node.create_subscription(String, BRINGUP, self._on_bringup, _report_qos())
        from ghv_msgs.msg import PublishCounts

        self._counts_sub = self.node.create_subscription(PublishCounts, PUBLISH_COUNTS, self._on_report,
                                                         _report_qos())
        self._ack = self.node.create_publisher(String, PUBLISH_COUNTS_ACK, _report_qos())
        self._change = {n: self.node.create_client(ChangeState, f"/{n}/change_state") for n in launched}
        self._get = {n: self.node.create_client(GetState, f"/{n}/get_state") for n in launched}
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, name="ghv_launch", daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:  # noqa: BLE001 - the context was shut down under the executor
                if not self.context.ok():
                    return
                raise

    def close(self) -> None:
        """Shut the launcher's node down and finalize its context, so that its DDS participant
        is gone before the launcher removes the shared-memory files of dead ones: a live
        participant still sending to a killed node's port re-creates that port file, without
        a lock, after a clean-up."""
        if self.context.ok():
            rclpy.shutdown(context=self.context)
        self._thread.join(timeout=2.0)
        if not self._thread.is_alive():
            self.node.destroy_node()
            self.context.destroy()

    # -- callbacks (executor thread) ----------------------------------------------------------
    def _on_bringup(self, msg: String) -> None:
        try:
            rep = json.loads(msg.data)
        except ValueError:
            return
        with self._lock:
            if rep.get("run_id") != self.run_id:
                self.foreign.add(f"node {rep.get('node', '?')} of run {rep.get('run_id') or '?'}")
            else:
                self.bringup[rep.get("node", "?")] = rep

    def _on_report(self, msg) -> None:
        with self._lock:
            if msg.run_id == self.run_id:
                self.reports[msg.node] = report_from_message(msg)
            else:
                self.foreign_reports.append(f"{msg.node} (run {msg.run_id or '?'})")
        self._ack.publish(String(data=msg.node))

    # -- one graph per domain -------------------------------------------------------------------
    @staticmethod
    def _launcher_age(name: str) -> tuple[int, str]:
        ms, _, run = name[len(MANAGER_PREFIX):].partition("_")
        return (int(ms), run) if ms.isdigit() else (0, run)  # a name without a time: the oldest

    def foreign_nodes(self) -> list[str]:
        """What shows another ghv graph on the domain that this run must not share it with: an
        older launcher; nodes of another graph (two nodes of one name, a bring-up report of
        another run) unless a younger launcher, which will refuse and stop them, is (or was just)
        there."""
        names = [n for n, _ns in self.node.get_node_names_and_namespaces()]
        others = [n for n in names if n.startswith(MANAGER_PREFIX) and n != self.node.get_name()]
        older = sorted(n for n in others if self._launcher_age(n) < self._age)
        if len(older) < len(others):
            self._younger_seen = time.monotonic()
        out = [f"launcher {n}" for n in older]
        if time.monotonic() - self._younger_seen > YOUNGER_GRACE_S:
            out += sorted({f"two nodes named {n}" for n in names if n in GRAPH_NODE_NAMES and names.count(n) > 1})
        if self._younger_seen < 0:  # reports of another run (transient-local): a younger launcher's, if one came
            with self._lock:
                out += sorted(self.foreign)
        return out

    def check_domain(self) -> None:
        found = self.foreign_nodes()
        if found:
            raise ForeignGraphError(
                f"another ghv graph is on ROS_DOMAIN_ID={self.domain} ({'; '.join(found)}): its samples would "
                "mix with this run's. Pick another domain (export ROS_DOMAIN_ID=N, 0-101) or unset "
                "ROS_DOMAIN_ID and ghv launch picks a free one")

    # -- bring-up ---------------------------------------------------------------------------------
    def _transition(self, nodes: list[str], transition: int, goal: int, deadline: float, alive) -> None:
        """Take every node of ``nodes`` through ``transition`` to the state ``goal``. Each request is
        sent once, when the node's service is there; a response can be lost (its writer not yet
        matched to this client), so while one is awaited the node's state is asked for every
        ``TRANSITION_RETRY_S``."""
        label = {Transition.TRANSITION_CONFIGURE: "configure", Transition.TRANSITION_ACTIVATE: "activate"}[transition]
        sent: dict[str, object] = {}        # node -> its ChangeState future
        probes: dict[str, tuple] = {}       # node -> (GetState future or None, time of the next probe)
        refused: set[str] = set()           # nodes whose ChangeState failed: one probe decides
        pending = list(nodes)
        while pending:
            alive()
            self.check_domain()
            now = time.monotonic()
            blocked = self._not_addressable(pending)
            for n in list(pending):
                if n not in sent:
                    if n not in blocked and self._change[n].service_is_ready():
                        sent[n] = self._change[n].call_async(
                            ChangeState.Request(transition=Transition(id=transition)))
                        probes[n] = (None, now + TRANSITION_RETRY_S)
                    continue
                future = sent[n]
                if future.done() and n not in refused:
                    res = future.result()
                    if res is not None and res.success:
                        pending.remove(n)
                        continue
                    # A failure can be another node's answer (one of the same name, of another
                    # graph, is leaving): the node's own state decides.
                    refused.add(n)
                    probes[n] = (None, now)
                probe, at = probes[n]
                if probe is not None and probe.done():
                    res = probe.result()
                    if res is not None and res.current_state.id == goal:
                        pending.remove(n)
                        continue
                    if n in refused:
                        raise BringupError(f"node {n} refused the {label} transition (see its log above)")
                    probe = None
                if probe is None and now >= at and n not in blocked and self._get[n].service_is_ready():
                    probe, at = self._get[n].call_async(GetState.Request()), now + TRANSITION_RETRY_S
                probes[n] = (probe, at)
            if pending and now > deadline:
                def why(n: str) -> str:
                    if n in sent:
                        return "no answer: still constructing?"
                    return blocked.get(n) or "no lifecycle service yet: still starting?"
                waiting = ", ".join(f"{n} ({why(n)})" for n in sorted(pending))
                raise BringupError(f"the {label} transition did not complete for: {waiting}")
            time.sleep(0.02)

    def _not_addressable(self, nodes: list[str]) -> dict[str, str]:
        """The nodes of ``nodes`` a request to /<node>/change_state could miss, with the reason:
        no bring-up report of this run from them yet (the service may be another graph's node of
        the same name), or two nodes of that name on the domain."""
        names = [n for n, _ns in self.node.get_node_names_and_namespaces()]
        with self._lock:
            reported = set(self.bringup)
        out = {}
        for n in nodes:
            if n not in reported:
                out[n] = "no bring-up report of this run yet: still starting?"
            elif names.count(n) > 1:
                out[n] = f"{names.count(n)} nodes named {n} on the domain"
        return out

    def unmatched(self) -> list[str]:
        with self._lock:
            reports = dict(self.bringup)
        lines = unmatched_endpoints(reports, self.launched)
        reporting = [n for n in self.launched if n != "recorder"]
        matched = self._counts_sub.get_publisher_count()
        if matched < len(reporting):
            lines.append(f"{PUBLISH_COUNTS}: the launcher's subscription has matched {matched} of the "
                         f"{len(reporting)} nodes' end-of-run report publishers")
        return lines

    def bring_up(self, deadline_s: float, startup_s: float, alive) -> float:
        """Configure (within ``startup_s``), wait for every endpoint to match and activate, the
        plant last (within ``deadline_s`` of the last node configured); returns the wall time it
        took, s (``phases``: when each phase ended, s from the start). ``alive()`` raises when a
        launched process has exited."""
        t0 = time.monotonic()
        self.phases: dict[str, float] = {}
        deadline = t0 + startup_s
        self.check_domain()
        try:
            self._transition(self.launched, Transition.TRANSITION_CONFIGURE, State.PRIMARY_STATE_INACTIVE,
                             deadline, alive)
        except BringupError as exc:
            if time.monotonic() <= deadline:
                raise
            missing = [m for m in self.unmatched() if "no bring-up report" not in m]
            raise BringupError(f"{exc}" + ("; and endpoints not matched:\n" + "\n".join(
                f"    {m}" for m in missing) if missing else "")) from None
        self.phases["configured"] = time.monotonic() - t0
        deadline = time.monotonic() + deadline_s
        while True:
            alive()
            self.check_domain()
            missing = self.unmatched()
            if not missing:
                break
            if time.monotonic() > deadline:
                raise BringupError("endpoints not matched:\n" + "\n".join(f"    {m}" for m in missing))
            time.sleep(0.02)
        self.phases["matched"] = time.monotonic() - t0
        first = [n for n in ACTIVATION_ORDER if n in self.launched and n != "plant"]
        self._transition(first, Transition.TRANSITION_ACTIVATE, State.PRIMARY_STATE_ACTIVE, deadline, alive)
        if "plant" in self.launched:
            self._transition(["plant"], Transition.TRANSITION_ACTIVATE, State.PRIMARY_STATE_ACTIVE, deadline, alive)
        return time.monotonic() - t0
