"""`ghv analyze` and `ghv compare`: metrics and figures of recorded runs, as PNG files and a
one-page Markdown report."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ghv_ros.analysis import metrics, plots
from ghv_ros.analysis.load import Run, load_run
from ghv_ros.graph import DEFAULT_RATES_HZ, PRODUCER

DEG = 180.0 / math.pi


def stage_periods(run: Run) -> dict[str, float]:
    """Stage periods (s) from the run's recorded parameters, else the defaults."""
    rates = dict(DEFAULT_RATES_HZ)
    params = run.metadata.get("ghv_ros.parameters", {})
    graph = json.loads(params.get("resolved", "{}")).get("/**", {}).get("ros__parameters", {}) if params else {}
    for stage in rates:
        rates[stage] = float(graph.get(f"graph.{stage}_rate_hz", rates[stage]))
    return {stage: 1.0 / hz for stage, hz in rates.items()}


def run_metrics(run: Run) -> dict[str, float]:
    m: dict[str, float] = {}
    if run.has("truth/state"):
        s = run["truth/state"]
        m["duration_s"] = float(s.t[-1] - s.t[0]) if len(s) else 0.0
        m["alpha_max_deg"] = float(np.max(s["alpha"]) * DEG)
        m["alpha_min_deg"] = float(np.min(s["alpha"]) * DEG)
        m["beta_max_abs_deg"] = float(np.max(np.abs(s["beta"])) * DEG)
        # Constraint set of E2-E4 with the dissertation's figure limits ([-4.5, 13.5], ±4.5 deg).
        m["alpha_exceedance_deg"] = metrics.exceedance(s["alpha"] * DEG, -4.5, 13.5)
        m["beta_exceedance_deg"] = metrics.exceedance(s["beta"] * DEG, -4.5, 4.5)
        ref = run["reference/command"] if run.has("reference/command") else None
        if ref is not None:
            for f in ("alpha", "beta", "phi", "theta", "psi", "p", "q", "r"):
                cmd = np.asarray(ref[f], dtype=float)
                if np.any(np.isfinite(cmd)) and np.any(cmd != 0):
                    y = np.interp(ref.t, s.t, s[f])
                    m[f"ise_{f}_deg2s"] = metrics.ise(ref.t, (y - np.nan_to_num(cmd)) * DEG)
    if run.has("estimate/state") and run.has("truth/state"):
        e, s = run["estimate/state"], run["truth/state"]
        for f in ("alpha", "beta"):
            err = (np.asarray(e[f]) - np.interp(e.t, s.t, s[f])) * DEG
            m[f"ise_{f}_estimate_deg2s"] = metrics.ise(e.t, err)
            m[f"{f}_estimate_error_max_deg"] = float(np.max(np.abs(err))) if len(err) else 0.0
    if run.has("inlet/status"):
        i = run["inlet/status"]
        ev = metrics.events(i.t, i["unstarted"])
        m["unstart_events"] = float(len(ev))
        restarts = [b - a for a, b in ev if b is not None]
        if restarts:
            m["time_to_restart_s"] = float(max(restarts))
    if run.has("truth/actuators"):
        a = run["truth/actuators"]
        pl = np.asarray(a["position_limited"], dtype=bool)
        rl = np.asarray(a["rate_limited"], dtype=bool)
        if pl.ndim == 2:
            m["time_position_saturated_s"] = metrics.time_true(a.t, pl.any(axis=1))
            m["time_rate_saturated_s"] = metrics.time_true(a.t, rl.any(axis=1))
    return m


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
    run = load_run(path)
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
    runs = [load_run(p) for p in paths]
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
