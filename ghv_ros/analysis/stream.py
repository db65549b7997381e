"""The analysis of a recorded run in one pass over the file, in memory that does not grow with
the length of the run (issue 8): what ``ghv analyze`` and ``ghv compare`` read.

``summarize_file(path)`` reads the MCAP front to back, one MCAP chunk at a time
(``file_order``: each topic's samples in the order the indexed reader gives them, without its
chunk indexes; a file where they are not is read in log-time order instead), decodes with the
loader's code (``load._add_messages``; only the fields of the metrics and the figures, every
other topic gives its stamps from the CDR bytes), and every ``chunk_messages`` messages hands
each topic's rows so far to the accumulators, then drops them:

* ``metrics.RunMetrics`` - the metrics of ``metrics.run_metrics``, equal (==) to those of the
  same samples in memory, however the stream is cut;
* ``metrics.Timing`` per topic - samples, rate, period jitter, missing instants, latency (the
  report's timing table);
* ``traces.FigureTraces`` - the figures' series as min/max envelopes of a fixed size.

What stays in memory: the accumulators (a few numbers each), the envelopes (fixed size), the
truth samples between the latest reference / estimate stamp and the newest truth stamp (and
the reference / estimate samples newer than the newest truth one, until the truth's last
sample, known from the file's message counts), one chunk of rows, and the reader's current
MCAP chunk. ``summarize(run)`` gives the same summary of a
run already in memory (``load.load_run``, ``load.run_from_sim``), each topic in one chunk.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

from mcap.reader import make_reader

from ghv_ros.analysis import metrics, traces
from ghv_ros.analysis.file_order import OutOfOrder, messages_in_file_order, summary_records
from ghv_ros.analysis.load import _add_messages, _TopicColumns, read_metadata
from ghv_ros.graph import DEFAULT_RATES_HZ, PRODUCER

#: messages read between two hand-overs to the accumulators (all topics together, so that the
#: reference and the truth reach the comparison at about the same stamps)
CHUNK_MESSAGES = 20_000


def analysis_fields() -> dict[str, tuple[str, ...]]:
    """The fields decoded per topic: those of the metrics and the figures; any other topic keeps
    only its stamps (for the timing table)."""
    out: dict[str, tuple[str, ...]] = {"*": ()}
    for table in (metrics.FIELDS, traces.FIELDS):
        for topic, names in table.items():
            out[topic] = tuple(dict.fromkeys(out.get(topic, ()) + names))
    return out


def stage_periods(metadata: dict[str, dict[str, str]]) -> dict[str, float]:
    """Stage periods (s) from the run's recorded parameters (metadata ``ghv_ros.parameters``),
    else the defaults."""
    rates = dict(DEFAULT_RATES_HZ)
    params = metadata.get("ghv_ros.parameters", {})
    graph = json.loads(params.get("resolved", "{}")).get("/**", {}).get("ros__parameters", {}) if params else {}
    for stage in rates:
        rates[stage] = float(graph.get(f"graph.{stage}_rate_hz", rates[stage]))
    return {stage: 1.0 / hz for stage, hz in rates.items()}


def topic_timing(topic: str, periods: dict[str, float]) -> metrics.Timing:
    """The timing accumulator of a topic, with its producing stage's period when it has one."""
    producer = PRODUCER.get(topic.lstrip("/")) or PRODUCER.get(topic)
    return metrics.Timing(periods.get(producer) if producer else None)


@dataclass
class RunSummary:
    """What the report shows of a run: metrics, timing rows (topic, row) sorted by topic, the
    figures' series, the MCAP metadata, and the samples per topic."""

    path: str
    metadata: dict[str, dict[str, str]]
    metrics: dict[str, float]
    timing: list[tuple[str, dict[str, float]]]
    traces: traces.FigureTraces
    samples: dict[str, int] = field(default_factory=dict)

    def has(self, topic: str) -> bool:
        return self.samples.get("/" + topic.lstrip("/"), 0) > 0


class RunAnalysis:
    """The accumulators of a summary, fed topic chunks (``feed``), then ``summary()``."""

    def __init__(self, metadata: dict[str, dict[str, str]], topics=None) -> None:
        self.metadata = metadata
        self.periods = stage_periods(metadata)
        self.metrics = metrics.RunMetrics(topics)
        self.timing: dict[str, metrics.Timing] = {}
        self.traces = traces.FigureTraces()

    def feed(self, topic: str, data) -> None:
        if len(data.t) == 0:
            return
        acc = self.timing.get(topic)
        if acc is None:
            acc = self.timing[topic] = topic_timing(topic, self.periods)
        acc.add(data.t, data.log_t)
        self.metrics.feed(topic, data)
        self.traces.feed(topic, data)

    def summary(self, path: str) -> RunSummary:
        rows = []
        for topic, acc in sorted(self.timing.items()):
            row = acc.timing()
            row.update(acc.latency())
            rows.append((topic, row))
        return RunSummary(path, self.metadata, self.metrics.result(), rows, self.traces,
                          {t: a.n for t, a in self.timing.items()})


def summarize_file(path: str, chunk_messages: int = CHUNK_MESSAGES) -> RunSummary:
    """The summary of a recorded run in one streaming pass (see the module docstring)."""
    with open(path, "rb") as f:
        metadata, counts = summary_records(f)
        if metadata is None:  # no summary offsets: the metadata records by a linear scan
            metadata = read_metadata(f)
        try:
            return _one_pass(f, path, metadata, counts, messages_in_file_order(f), chunk_messages)
        except OutOfOrder:
            # A topic out of log-time order in the file: read in log-time order (the loader's
            # order; the indexed reader holds the chunk indexes: memory grows with the file).
            f.seek(0)
            return _one_pass(f, path, metadata, counts, make_reader(f).iter_messages(), chunk_messages)


def _one_pass(f, path: str, metadata, counts, records, chunk_messages: int) -> RunSummary:
    analysis = RunAnalysis(metadata, counts)
    per_topic: dict[str, _TopicColumns] = {}

    def hand_over() -> None:
        for topic, cols in per_topic.items():
            if len(cols):
                analysis.feed(topic, cols.take())

    n = 0
    for _ in _add_messages(f, path, per_topic, None, analysis_fields(), records):
        n += 1
        if n == chunk_messages:
            hand_over()
            n = 0
    hand_over()
    return analysis.summary(path)


def summarize(run) -> RunSummary:
    """The summary of a run in memory (``load.Run``): each topic in one chunk, the same numbers
    as ``summarize_file`` of its file."""
    analysis = RunAnalysis(run.metadata, {t: len(d) for t, d in run.topics.items()})
    for topic, data in run.topics.items():
        analysis.feed(topic, data)
    return analysis.summary(run.path)
