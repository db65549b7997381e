"""The verdict of a run: complete, degraded or incomplete, with the counts behind it (ROS-free).

Every node sends one end-of-run report (``ghv_msgs/PublishCounts``: why its run ended, its
publish counts and its health counters). From the reports of the launched nodes, the recorder's
loss accounting (``recording/loss.py``) and, in the launcher, the nodes' exit statuses,
``decide`` gives the verdict:

* **incomplete**: a launched node sent no report (killed, crashed), or one ended its run for a
  reason other than the end of the run (the plant: ``stalled``, ``diverged``, ``another graph``),
  or the plant stopped before its ``duration_s``, or a node exited with a failure, or the
  recording holds messages that no node of the run says it published (another graph or a replay
  on the domain);
* **degraded**: the run flew its duration, but an input was stale at some instant, an input or
  a surface command was rejected, messages were lost between the nodes and the recording, or the
  late instants (realtime) of a node exceed ``max_late_fraction`` of its instants;
* **complete** otherwise. Clipped reference commands, samples dropped by fault injection and
  late instants within the threshold are listed as notes of a complete run.

Exit status of ``ghv launch`` (``exit_status``): 0 complete; 3 incomplete; 4 degraded, unless the
run asked for faults (``fault.*`` parameters, ``faults_requested``) or the user allowed
degradation (``--allow-degraded``), then 0. 2 is a configuration error, 1 any other failure.

The recorder stores the verdict in the MCAP file as the metadata record ``ghv_verdict``
(``to_metadata``; ``from_metadata`` reads it back); ``ghv analyze`` shows it first.
"""

from __future__ import annotations

import json
import signal
from dataclasses import dataclass, field

METADATA_NAME = "ghv_verdict"
COMPLETE, DEGRADED, INCOMPLETE = "complete", "degraded", "incomplete"
#: ``ghv launch`` exit statuses (README, "Exit status").
EXIT_COMPLETE, EXIT_FAILURE, EXIT_BAD_INPUT, EXIT_INCOMPLETE, EXIT_DEGRADED = 0, 1, 2, 3, 4
#: Default ``max_late_fraction``: late instants (realtime) tolerated in a complete run, per node.
MAX_LATE_FRACTION = 0.001

#: Health counters that make a run degraded when nonzero, and the words for them.
_DEGRADING = {"stale_instants": "stale instants", "rejected_inputs": "rejected input samples",
              "rejected_commands": "rejected surface commands"}
_NOTED = {"clipped_references": "clipped reference commands",
          "dropped_inputs": "input samples dropped by fault injection"}
#: Reasons a node ends its run with when the run itself is over.
_END_REASONS = ("run_complete", "SIGINT", "SIGTERM", "shutdown")


@dataclass
class NodeReport:
    """One node's end-of-run report."""

    node: str
    reason: str
    t_end_ns: int
    health: dict[str, int] = field(default_factory=dict)


@dataclass
class Verdict:
    status: str                                   # COMPLETE, DEGRADED or INCOMPLETE
    reasons: list[str] = field(default_factory=list)   # why not complete
    notes: list[str] = field(default_factory=list)     # what a complete run still had
    counts: dict[str, int] = field(default_factory=dict)  # health counters summed over the nodes
    faults: list[str] = field(default_factory=list)    # fault.* parameters the run set

    def exit_status(self, allow_degraded: bool = False) -> int:
        if self.status == INCOMPLETE:
            return EXIT_INCOMPLETE
        if self.status == DEGRADED and not (allow_degraded or self.faults):
            return EXIT_DEGRADED
        return EXIT_COMPLETE

    def format(self) -> str:
        """One headline and one line per reason or note."""
        head = f"verdict: {self.status.upper()}"
        shown = {k: v for k, v in self.counts.items() if v}
        if shown:
            head += " (" + ", ".join(f"{k} {v}" for k, v in shown.items()) + ")"
        if self.faults:
            head += f"; faults requested: {', '.join(self.faults)}"
        return "\n".join([head] + [f"  - {r}" for r in self.reasons] + [f"  - note: {n}" for n in self.notes])


def report_from_message(msg) -> NodeReport:
    """A ``ghv_msgs/PublishCounts`` message as a ``NodeReport``."""
    health = dict(zip(msg.health, (int(c) for c in msg.health_counts)))
    stamp = msg.header.stamp
    return NodeReport(msg.node, msg.reason, stamp.sec * 1_000_000_000 + stamp.nanosec, health)


def faults_requested(resolved: dict[str, dict]) -> list[str]:
    """``node:parameter`` of every fault injection the resolved parameters (node -> {name:
    value}, ``/**`` already applied) ask for."""
    out = []
    for node, params in sorted(resolved.items()):
        topics = [t for t in params.get("fault.drop_topics") or [] if t]
        if topics and float(params.get("fault.drop_fraction", 0.0) or 0.0) > 0.0:
            out.append(f"{node}:fault.drop_fraction")
        if [t for t in params.get("fault.no_publisher_topics") or [] if t]:
            out.append(f"{node}:fault.no_publisher_topics")
        if float(params.get("fault.stop_at_s", -1.0)) >= 0.0:
            out.append(f"{node}:fault.stop_at_s")
    return out


def _describe_exit(status: int) -> str:
    if status < 0:
        try:
            return f"killed by {signal.Signals(-status).name}"
        except ValueError:
            return f"killed by signal {-status}"
    return f"exit status {status}"


def decide(reports: dict[str, NodeReport], launched: list[str], loss=None,
           exits: dict[str, int] | None = None, max_late_fraction: float = MAX_LATE_FRACTION,
           faults: list[str] | None = None, foreign: list[str] | None = None) -> Verdict:
    """The verdict of a run from its nodes' reports (node -> ``NodeReport``), the launched nodes
    that send one (every node but the recorder), the loss report (``recording.loss.LossReport``;
    None: not recorded), the exit statuses of the launched processes (node -> status, the
    recorder's included; None: not known, as in the recorder itself) and the nodes of other
    runs whose reports arrived (``foreign``)."""
    reasons: list[str] = []
    if foreign:
        reasons.append(f"end-of-run reports of another run arrived from {', '.join(sorted(foreign))} "
                       "(another graph on the domain)")
    notes: list[str] = []
    exits = exits or {}
    for node in launched:
        rep = reports.get(node)
        rc = exits.get(node)
        if rep is None:
            how = f" ({_describe_exit(rc)})" if rc not in (None, 0) else ""
            reasons.append(f"node {node} sent no end-of-run report{how}: it stopped before the end of the run")
        elif not rep.reason.startswith(_END_REASONS):
            reasons.append(f"node {node}: {rep.reason}")
        elif rc not in (None, 0):
            reasons.append(f"node {node} ended with {_describe_exit(rc)}")
    for node, rc in sorted(exits.items()):
        if node not in launched and rc != 0:
            reasons.append(f"node {node} ended with {_describe_exit(rc)}")
    plant = reports.get("plant")
    if "plant" in launched and plant is not None and plant.reason.startswith(_END_REASONS) \
            and not plant.health.get("reached_duration", 0):
        reasons.append(f"the plant stopped at t = {plant.t_end_ns * 1e-9:.3f} s ({plant.reason}) before its "
                       "duration_s")
    if loss is not None and loss.extra_total:
        reasons.append(f"the recording holds {loss.extra_total} message(s) that no node of this run published "
                       "(another graph or a replay on the domain)")
    counts: dict[str, int] = {}
    for rep in reports.values():
        for k, v in rep.health.items():
            if k in _DEGRADING or k in _NOTED or k == "late_instants":
                counts[k] = counts.get(k, 0) + int(v)
    degraded = [f"{counts[k]} {words}" for k, words in _DEGRADING.items() if counts.get(k)]
    for k, words in _NOTED.items():
        if counts.get(k):
            notes.append(f"{counts[k]} {words}")
    for node, rep in sorted(reports.items()):
        late, instants = rep.health.get("late_instants", 0), rep.health.get("computed_instants", 0)
        if late:
            text = f"node {node}: {late} late instants of {instants}"
            (degraded if late > max_late_fraction * max(instants, 1) else notes).append(
                text + f" (threshold {max_late_fraction:g} of its instants)")
    if loss is not None and loss.lost_total:
        degraded.append(f"{loss.lost_total} message(s) lost between the nodes and the recording")
    if reasons:
        status = INCOMPLETE
    elif degraded:
        status = DEGRADED
    else:
        status = COMPLETE
    return Verdict(status, reasons + degraded, notes, counts, sorted(faults or []))


def to_metadata(verdict: Verdict) -> dict[str, str]:
    return {"status": verdict.status, "reasons": json.dumps(verdict.reasons), "notes": json.dumps(verdict.notes),
            "counts": json.dumps(verdict.counts, sort_keys=True), "faults": json.dumps(verdict.faults)}


def from_metadata(record: dict[str, str]) -> Verdict:
    try:
        return Verdict(record["status"], list(json.loads(record["reasons"])), list(json.loads(record["notes"])),
                       {k: int(v) for k, v in json.loads(record["counts"]).items()},
                       list(json.loads(record.get("faults", "[]"))))
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"metadata record '{METADATA_NAME}' is malformed: {exc}") from None
