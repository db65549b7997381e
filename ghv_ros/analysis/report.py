"""`ghv analyze` and `ghv compare`: metrics and figures of recorded runs, as PNG files and a
one-page Markdown report."""

from __future__ import annotations

import json
import math
from pathlib import Path

from ghv_ros.analysis import metrics, plots
from ghv_ros.analysis.metrics import run_metrics  # noqa: F401 - part of this module's API
from ghv_ros.analysis.load import Run, load_run
from ghv_ros.graph import DEFAULT_RATES_HZ, PRODUCER


def analysis_fields() -> dict[str, tuple[str, ...]]:
    """The fields ``analyze`` and ``compare`` keep per topic (``load_run(fields=...)``): those of
    the metrics and the figures; any other topic keeps only its stamps (for the timing table)."""
    out: dict[str, tuple[str, ...]] = {"*": ()}
    for table in (metrics.FIELDS, plots.FIELDS):
        for topic, names in table.items():
            out[topic] = tuple(dict.fromkeys(out.get(topic, ()) + names))
    return out


def stage_periods(run: Run) -> dict[str, float]:
    """Stage periods (s) from the run's recorded parameters, else the defaults."""
    rates = dict(DEFAULT_RATES_HZ)
    params = run.metadata.get("ghv_ros.parameters", {})
    graph = json.loads(params.get("resolved", "{}")).get("/**", {}).get("ros__parameters", {}) if params else {}
    for stage in rates:
        rates[stage] = float(graph.get(f"graph.{stage}_rate_hz", rates[stage]))
    return {stage: 1.0 / hz for stage, hz in rates.items()}


def timing_table(run: Run) -> list[tuple[str, dict[str, float]]]:
    periods = stage_periods(run)
    rows = []
    for topic, data in sorted(run.topics.items()):
        producer = PRODUCER.get(topic.lstrip("/")) or PRODUCER.get(topic)
        row = metrics.timing(data.t, periods.get(producer) if producer else None)
        row.update(metrics.latency(data.t, data.log_t))
        rows.append((topic, row))
    return rows


def loss_section(run: Run) -> list[str]:
    """Markdown of the recorder's loss accounting (metadata record ``ghv_loss``)."""
    from ghv_ros.recording import loss

    head = ["## Message loss (what each publisher reported it published - what was recorded)", ""]
    record = run.metadata.get(loss.METADATA_NAME)
    if record is None:
        return head + ["No loss accounting in this file (recorded before it existed, or the recorder "
                       "was killed)."]
    rep = loss.from_metadata(record)
    lines = head + [f"{rep.lost_total} message(s) lost; publish counts from {len(rep.reported)} node(s): "
                    f"{', '.join(rep.reported) or 'none'}"
                    + (f"; **no report from {', '.join(rep.missing_reports)}**" if rep.missing_reports else "") + ".",
                    "", "| topic | published | recorded | lost | publishers |", "| --- | --- | --- | --- | --- |"]
    for t in rep.topics.values():
        who = ", ".join(f"{n} {c}" for n, c in t.publishers.items())
        lines.append(f"| {t.topic} | {'-' if t.published is None else t.published} | {t.recorded} | "
                     f"{'-' if t.lost is None else t.lost} | {who} |")
    return lines


def analyze(path: str, out_dir: str) -> Path:
    run = load_run(path, fields=analysis_fields())  # streams: memory of these columns only
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figs = []
    if run.has("truth/state"):
        figs.append(plots.aero_angles_surfaces_speed([run], ["run"], out / "aero_angles_surfaces_speed.png"))
        figs.append(plots.euler_and_rates([run], ["run"], out / "euler_and_rates.png"))
        figs.append(plots.alpha_beta_plane([run], ["run"], out / "alpha_beta_plane.png"))
    fig = plots.adaptive_parameters([run], ["run"], out / "adaptive_parameters.png")
    if fig is not None:
        figs.append(fig)
    m = run_metrics(run)
    (out / "metrics.json").write_text(json.dumps(m, indent=2, sort_keys=True))
    lines = [f"# Run report: `{Path(path).name}`", ""]
    info = run.metadata.get("ghv_ros", {})
    if info:
        lines += [f"Software: ghv_ros {info.get('version', '?')}; seed {info.get('seed', '?')}.", ""]
    lines += ["## Metrics", "", "| metric | value |", "| --- | --- |"]
    lines += [f"| {k} | {v:.6g} |" for k, v in sorted(m.items())]
    lines += ["", "## Timing (stamps on simulated time; latency = recorder receive time - stamp, simulated s)", "",
              "| topic | samples | rate, Hz | jitter, s | missing instants | mean latency, s |",
              "| --- | --- | --- | --- | --- | --- |"]
    for topic, row in timing_table(run):
        lines.append(f"| {topic} | {row.get('samples', 0):.0f} | {row.get('rate_hz', math.nan):.2f} | "
                     f"{row.get('period_jitter_s', math.nan):.2e} | {row.get('missing_samples', math.nan):.0f} | "
                     f"{row.get('latency_mean_s', math.nan):.2e} |")
    lines += ["", *loss_section(run)]
    lines += ["", "## Figures", ""] + [f"![{f.stem}]({f.name})" for f in figs]
    report = out / "report.md"
    report.write_text("\n".join(lines) + "\n")
    return report


def compare(paths: list[str], out_dir: str, labels: list[str] | None = None) -> Path:
    runs = [load_run(p, fields=analysis_fields()) for p in paths]
    labels = labels or [Path(p).stem for p in paths]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figs = [plots.aero_angles_surfaces_speed(runs, labels, out / "compare_aero_angles.png"),
            plots.euler_and_rates(runs, labels, out / "compare_euler_rates.png"),
            plots.alpha_beta_plane(runs, labels, out / "compare_alpha_beta_plane.png")]
    table = [run_metrics(r) for r in runs]
    keys = sorted(set().union(*table))
    lines = ["# Comparison", "", "| metric | " + " | ".join(labels) + " |",
             "| --- |" + " --- |" * len(labels)]
    for k in keys:
        lines.append(f"| {k} | " + " | ".join(f"{t.get(k, math.nan):.6g}" for t in table) + " |")
    lines += ["", "## Figures", ""] + [f"![{f.stem}]({f.name})" for f in figs]
    report = out / "compare.md"
    report.write_text("\n".join(lines) + "\n")
    return report
