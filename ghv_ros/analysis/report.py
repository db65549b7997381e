"""`ghv analyze` and `ghv compare`: metrics and figures of recorded runs, as PNG files and a
one-page Markdown report.

Both read each file in one streaming pass (``stream.summarize_file``): memory that does not
grow with the length of the run, the metrics equal (==) to ``metrics.run_metrics`` of the same
run loaded whole (``load.load_run``)."""

from __future__ import annotations

import json
import math
from pathlib import Path

from ghv_ros.analysis import plots, stream
from ghv_ros.analysis.metrics import run_metrics  # noqa: F401 - part of this module's API
from ghv_ros.analysis.load import Run
from ghv_ros.analysis.stream import RunSummary, analysis_fields, summarize_file  # noqa: F401 - API


def stage_periods(run) -> dict[str, float]:
    """Stage periods (s) from the run's recorded parameters, else the defaults."""
    return stream.stage_periods(run.metadata)


def timing_table(run) -> list[tuple[str, dict[str, float]]]:
    """Per topic (sorted): samples, rate, jitter, missing instants, latency - of a summary as
    computed in its pass, of a run in memory (``load.Run``) with the same accumulators."""
    if isinstance(run, RunSummary):
        return run.timing
    periods = stage_periods(run)
    rows = []
    for topic, data in sorted(run.topics.items()):
        acc = stream.topic_timing(topic, periods)
        acc.add(data.t, data.log_t)
        row = acc.timing()
        row.update(acc.latency())
        rows.append((topic, row))
    return rows


def _summary(run) -> RunSummary:
    if isinstance(run, RunSummary):
        return run
    if isinstance(run, Run):
        return stream.summarize(run)
    from ghv_ros.recording.check import check_recording, reading

    with reading(check_recording(run)):
        return summarize_file(str(run))


def loss_section(run) -> list[str]:
    """Markdown of the recorder's loss accounting (metadata record ``ghv_loss``) of a run or a
    summary (anything with the file's ``metadata``)."""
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


def verdict_section(run) -> list[str]:
    """Markdown of the run's verdict (metadata record ``ghv_verdict``): the report's first words."""
    from ghv_ros.recording import verdict

    record = run.metadata.get(verdict.METADATA_NAME)
    if record is None:
        return ["**Verdict: unknown.** This file has no verdict: its recorder did not finish the run "
                "(killed; the file recovered with `ghv recover`), or it was recorded before verdicts existed. "
                "Treat its results as those of an incomplete run."]
    v = verdict.from_metadata(record)
    counts = ", ".join(f"{k.replace('_', ' ')} {n}" for k, n in sorted(v.counts.items()) if n) or "no degradation counted"
    lines = [f"**Verdict: {v.status.upper()}** ({counts})."]
    if v.faults:
        lines[0] += f" Faults requested: {', '.join(v.faults)}."
    lines += [f"- {r}" for r in v.reasons] + [f"- note: {n}" for n in v.notes]
    return lines


#: What the report's tracking ISE is measured against (the figures of the text use other references
#: in places: the chapter-7 tests measure the error to the reference-model output ym
#: (``metrics.reference_model_output``), which lags a step command, so their ISE is smaller than
#: this one of the same run).
METRICS_NOTE = ("ISE (4.138) of a tracking error `ise_<f>_deg2s`: the truth minus the command as published on "
                "/reference/command (the truth interpolated at the command's stamps, trapezoidal rule), not "
                "minus a reference-model output; of an estimation error `ise_<f>_estimate_deg2s`: the estimate "
                "minus the truth at the estimate's stamps. Angles in deg, rates in deg/s.")


def analyze(path, out_dir: str) -> Path:
    """The report of one run: ``path`` a recorded file (read in one streaming pass), or a run
    already summarised / in memory (``RunSummary``, ``load.Run``)."""
    run = _summary(path)
    name = Path(run.path).name
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figs = []
    if run.has("truth/state"):
        tr = [run.traces]
        figs.append(plots.aero_angles_surfaces_speed(tr, ["run"], out / "aero_angles_surfaces_speed.png"))
        figs.append(plots.euler_and_rates(tr, ["run"], out / "euler_and_rates.png"))
        figs.append(plots.alpha_beta_plane(tr, ["run"], out / "alpha_beta_plane.png"))
    fig = plots.adaptive_parameters([run.traces], ["run"], out / "adaptive_parameters.png")
    if fig is not None:
        figs.append(fig)
    m = run.metrics
    (out / "metrics.json").write_text(json.dumps(m, indent=2, sort_keys=True))
    lines = [f"# Run report: `{name}`", "", *verdict_section(run), ""]
    info = run.metadata.get("ghv_ros", {})
    if info:
        lines += [f"Software: ghv_ros {info.get('version', '?')}; seed {info.get('seed', '?')}.", ""]
    lines += ["## Metrics", "", METRICS_NOTE, "", "| metric | value |", "| --- | --- |"]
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


def compare(paths: list, out_dir: str, labels: list[str] | None = None) -> Path:
    """Metrics side by side and figures overlaid; each file read in its own streaming pass (only
    its summary is kept: memory of one run's pass plus the fixed-size traces of each)."""
    runs = [_summary(p) for p in paths]
    labels = labels or [Path(r.path).stem for r in runs]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tr = [r.traces for r in runs]
    figs = [plots.aero_angles_surfaces_speed(tr, labels, out / "compare_aero_angles.png"),
            plots.euler_and_rates(tr, labels, out / "compare_euler_rates.png"),
            plots.alpha_beta_plane(tr, labels, out / "compare_alpha_beta_plane.png")]
    table = [r.metrics for r in runs]
    keys = sorted(set().union(*table))
    lines = ["# Comparison", "", "| metric | " + " | ".join(labels) + " |",
             "| --- |" + " --- |" * len(labels)]
    for k in keys:
        lines.append(f"| {k} | " + " | ".join(f"{t.get(k, math.nan):.6g}" for t in table) + " |")
    lines += ["", "## Figures", ""] + [f"![{f.stem}]({f.name})" for f in figs]
    report = out / "compare.md"
    report.write_text("\n".join(lines) + "\n")
    return report
