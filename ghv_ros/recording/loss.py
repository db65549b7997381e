"""Loss accounting of a recorded run: what each publisher says it published against what the
recorder wrote, per topic (ROS-free).

Every node of the graph publishes, once at the end of its run, the number of messages it
published per topic (``ghv_msgs/msg/PublishCounts`` on /ghv/publish_counts). The recorder
collects those reports and, when it finishes, compares them with its own per-topic counts:

* ``published``: the sum over the reporting nodes of their count for the topic (None when no
  node reported the topic, e.g. a topic fed only by ``ghv replay`` or a test's injector);
* ``recorded``: messages the recorder wrote on the topic;
* ``lost = published - recorded`` (messages a publisher sent that never reached the file; < 0
  means the file has more than the reporting publishers sent, i.e. another publisher that does
  not report counts was on the topic).

The result is stored in the MCAP file as the metadata record ``ghv_loss`` (``to_metadata``,
read back by ``from_metadata``) and printed by the recorder and ``ghv analyze``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

METADATA_NAME = "ghv_loss"


@dataclass
class TopicLoss:
    """Published and recorded message counts of one topic (counts are numbers of messages)."""

    topic: str
    recorded: int
    published: int | None
    publishers: dict[str, int] = field(default_factory=dict)  # node -> messages it published

    @property
    def lost(self) -> int | None:
        return None if self.published is None else self.published - self.recorded


@dataclass
class LossReport:
    """The comparison of a run: per topic, and which expected nodes did not report."""

    topics: dict[str, TopicLoss]
    reported: list[str]          # nodes whose counts arrived
    missing_reports: list[str]   # expected nodes whose counts did not arrive

    @property
    def lost_total(self) -> int:
        """Messages lost over all topics (positive differences only)."""
        return sum(max(0, t.lost) for t in self.topics.values() if t.lost is not None)

    @property
    def extra_total(self) -> int:
        """Recorded messages beyond what the reporting publishers sent (non-reporting publishers)."""
        return sum(max(0, -t.lost) for t in self.topics.values() if t.lost is not None)

    @property
    def complete(self) -> bool:
        """Every expected node reported, no reported message is missing from the file, and the file
        holds no message beyond what the reporting publishers sent (a second publisher on a topic:
        another graph or a replay on the domain, whose messages mixed with the run's)."""
        return not self.missing_reports and self.lost_total == 0 and self.extra_total == 0


def compare(reports: dict[str, dict[str, int]], recorded: dict[str, int],
            expected_nodes: list[str] | tuple[str, ...] = (), ignore: tuple[str, ...] = ()) -> LossReport:
    """Compare the nodes' publish ``reports`` (node -> {topic: count}) with ``recorded``
    ({topic: count}, the recorder's own counts).

    Topics are compared by their fully qualified names; every topic that was reported or
    recorded appears, except those in ``ignore`` (e.g. the counts topic itself) and topics the
    recorder did not record (not in ``recorded``: nothing to compare with).
    """
    for node, counts in reports.items():
        for topic, n in counts.items():
            if int(n) < 0:
                raise ValueError(f"node {node!r} reported {n} messages on {topic}; counts must be >= 0")
    topics: dict[str, TopicLoss] = {}
    for topic in sorted(recorded):
        if topic in ignore:
            continue
        by_node = {node: int(c[topic]) for node, c in sorted(reports.items()) if topic in c}
        topics[topic] = TopicLoss(topic, int(recorded[topic]), sum(by_node.values()) if by_node else None, by_node)
    missing = sorted(set(expected_nodes) - set(reports))
    return LossReport(topics, sorted(reports), missing)


def format_report(report: LossReport) -> str:
    """A plain-text table of the comparison (what the recorder prints)."""
    lines = [f"loss accounting: {report.lost_total} message(s) lost over {len(report.topics)} topics "
             f"(publisher counts - recorded); reports from {len(report.reported)} node(s)"
             + (f"; NO REPORT from {', '.join(report.missing_reports)}" if report.missing_reports else "")]
    for t in report.topics.values():
        pub = "not reported" if t.published is None else str(t.published)
        who = ", ".join(f"{n} {c}" for n, c in t.publishers.items())
        lost = "-" if t.lost is None else str(t.lost)
        lines.append(f"  {t.topic:32s} published {pub:>12s} recorded {t.recorded:8d} lost {lost:>6s}"
                     + (f"  ({who})" if who else ""))
    if report.extra_total:
        lines.append(f"  FAILED: the file holds {report.extra_total} message(s) beyond what this run's publishers sent "
                     "(another graph or a replay on the domain: the run is not one run)")
    return "\n".join(lines)


def to_metadata(report: LossReport) -> dict[str, str]:
    """The ``ghv_loss`` MCAP metadata record (string values; the table as JSON)."""
    table = {t.topic: {"published": t.published, "recorded": t.recorded, "lost": t.lost,
                       "publishers": t.publishers} for t in report.topics.values()}
    return {"topics": json.dumps(table, sort_keys=True), "reported": json.dumps(report.reported),
            "missing_reports": json.dumps(report.missing_reports),
            "lost_total": str(report.lost_total), "complete": "true" if report.complete else "false"}


def from_metadata(record: dict[str, str]) -> LossReport:
    """Read a ``ghv_loss`` metadata record back (inverse of ``to_metadata``)."""
    try:
        table = json.loads(record["topics"])
        topics = {name: TopicLoss(name, int(v["recorded"]), None if v["published"] is None else int(v["published"]),
                                  {k: int(c) for k, c in v["publishers"].items()})
                  for name, v in table.items()}
        return LossReport(topics, list(json.loads(record["reported"])), list(json.loads(record["missing_reports"])))
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"metadata record '{METADATA_NAME}' is malformed: {exc}") from None
