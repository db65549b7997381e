"""The stages of the node graph, their default rates and the topics each produces (ROS-free).

Every node declares the rates of *all* stages (parameters ``graph.<stage>_rate_hz``, normally set
once for every node by the ``/**:`` section of the experiment's parameter file), so that a
consumer knows each producer's period and can apply the latency semantics of
``ghv_ros.runtime.schedule``. ``graph.clock_mode`` is ``lockstep`` or ``realtime``.
"""

from __future__ import annotations

from ghv_ros.topics import TOPICS

#: stage -> default rate, Hz. The plant's rate here is its *output* rate (it integrates at 1/dt_s).
DEFAULT_RATES_HZ: dict[str, float] = {
    "plant": 100.0,
    "sensors": 100.0,
    "estimator": 100.0,
    "position_ndi": 100.0,
    "velocity_ndi": 100.0,
    "unstart_monitor": 100.0,
    "reference": 100.0,
}

CLOCK_MODES = ("lockstep", "realtime")

#: Nodes that subscribe to truth/state: the plant starts once all of those launched are there.
TRUTH_SUBSCRIBERS = ("sensors", "estimator", "unstart_monitor", "recorder")

#: Every node of the graph (``ghv launch`` starts a selection of them) and the other sections a
#: parameter file may hold.
NODES = ("plant", "sensors", "estimator", "position_ndi", "velocity_ndi", "unstart_monitor",
         "reference", "recorder")
FILE_SECTIONS = ("/**", "launcher") + NODES

#: topic -> stage that produces it
PRODUCER: dict[str, str] = {t.name: t.publisher for t in TOPICS}


def measurement_read_by_a_stage(params: dict[str, dict]) -> bool:
    """Whether a stage of the graph with these resolved parameters (node -> {name: value}) reads
    sensors/measurement (the estimator unless it passes the truth through, the velocity level
    with the observer-based law: their ``add_input`` calls), or the plant waits for it
    (``lockstep_wait_for``)."""
    return (params.get("estimator", {}).get("estimator", "truth") != "truth"
            or params.get("velocity_ndi", {}).get("law", "tracking") == "observer_based"
            or "sensors/measurement" in params.get("plant", {}).get("lockstep_wait_for", ()))


def background_nodes(params: dict[str, dict], launched: list[str]) -> list[str]:
    """Launched nodes that no stage waits for in lockstep: the recorder, and the sensors when no
    stage reads their measurements (E1-E4, E10, E11: full state feedback). ``ghv launch`` runs
    them at a lower priority (``--background-nice``) so that the loop's chain gets the cores
    first; the plant's ``recorder_lag_max_s`` keeps them from falling behind."""
    out = [n for n in ("sensors", "recorder") if n in launched]
    if "sensors" in out and measurement_read_by_a_stage(params):
        out.remove("sensors")
    return out


def _expected_producers(topic: str, launched: list[str]) -> list[str]:
    """Launched nodes that publish ``topic`` (relative or fully qualified) in a complete graph."""
    from ghv_ros.topics import (INPUTS_READY, PARAMETER_CHANGES, PUBLISH_COUNTS, PUBLISH_COUNTS_ACK,
                                RECORDER_PROGRESS, RECORDER_READY, TUNABLE_NODES)

    name = "/" + topic.lstrip("/")
    if name == PUBLISH_COUNTS:
        return [n for n in launched if n != "recorder"]
    if name == PARAMETER_CHANGES:
        return [n for n in launched if n in TUNABLE_NODES]
    if name in (PUBLISH_COUNTS_ACK, RECORDER_READY, RECORDER_PROGRESS):
        return [n for n in launched if n == "recorder"]
    if name == INPUTS_READY:
        return [n for n in launched if n not in ("plant", "recorder")]
    producer = PRODUCER.get(topic.lstrip("/"), PRODUCER.get(name))
    return [producer] if producer in launched else []


def unmatched_endpoints(reports: dict[str, dict], launched: list[str]) -> list[str]:
    """What keeps the graph from being brought up, one line per endpoint (empty: every endpoint
    matched).

    ``reports``: node -> its bring-up report (``{"pub": {topic: matched}, "sub": {topic:
    matched}}``, as ``nodes/base.GhvNode.bringup_report``). Complete when every launched node has
    reported; every publisher has matched at least as many subscriptions as the reports hold on
    its topic; every subscription has matched at least as many publishers as the reports hold,
    and at least one where a launched node produces the topic."""
    lines = [f"node {n}: no bring-up report (not started, or not discovered)"
             for n in launched if n not in reports]
    pubs: dict[str, dict[str, int]] = {}
    subs: dict[str, dict[str, int]] = {}
    for node, rep in reports.items():
        for topic, matched in rep.get("pub", {}).items():
            pubs.setdefault(topic, {})[node] = int(matched)
        for topic, matched in rep.get("sub", {}).items():
            subs.setdefault(topic, {})[node] = int(matched)
    for topic in sorted(set(pubs) | set(subs)):
        writers, readers = pubs.get(topic, {}), subs.get(topic, {})
        for node, matched in sorted(writers.items()):
            if matched < len(readers):
                lines.append(f"{topic}: the publisher of node {node} has matched {matched} of its "
                             f"{len(readers)} subscribers ({', '.join(sorted(readers))})")
        absent = [p for p in _expected_producers(topic, launched) if p not in writers and p in reports]
        for node, matched in sorted(readers.items()):
            if absent and not writers:
                continue  # said once below
            if matched < len(writers):
                lines.append(f"{topic}: the subscription of node {node} has matched {matched} of its "
                             f"{len(writers)} publishers ({', '.join(sorted(writers))})")
        if absent and readers:
            lines.append(f"{topic}: node {', '.join(absent)} has not created its publisher "
                         f"(subscribers waiting: {', '.join(sorted(readers))})")
    return lines
