"""The recorder node's parameters (``nodes/recorder.py``), declared from this schema and listed in
docs/parameters.md (``tools/parameter_table.py``). ROS-free. ``ghv launch`` sets ``output``,
``run_parameter_files``, ``expected_publishers``, ``max_late_fraction`` and ``overwrite``."""

from __future__ import annotations

from ghv_ros.recording.verdict import MAX_LATE_FRACTION
from ghv_ros.runtime.parameters import ParamSpec
from ghv_ros.topics import TOPICS

RECORDER_PARAMETERS = (
    ParamSpec("output", "run.mcap", "MCAP file to write (refused if it exists, unless overwrite)"),
    ParamSpec("overwrite", False, "replace an existing output file (when the new one is finished)"),
    ParamSpec("topics", tuple(t.name for t in TOPICS), "topics to record"),
    ParamSpec("run_parameter_files", ("",), "parameter YAML files of the run, stored in the MCAP file"),
    ParamSpec("chunk_size_kib", 256, "uncompressed MCAP chunk size (what a SIGKILL can lose at most)", "KiB",
              1, 65536),
    ParamSpec("expected_publishers", ("",), "nodes whose end-of-run publish counts the recorder waits for"),
    ParamSpec("max_late_fraction", MAX_LATE_FRACTION, "verdict: late instants (realtime) a node may have, as a "
              "fraction of its instants, in a run that is not degraded", "", 0.0, 1.0),
    ParamSpec("counts_timeout_s", 5.0, "longest wait for the expected publish counts after the stop request, "
              "wall time", "s", 0.0, 60.0),
    ParamSpec("drain_period_ms", 5.0, "wall time between two takes of every recorded stream's samples", "ms",
              0.1, 1000.0),
)
