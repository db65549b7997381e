"""Monte Carlo robustness studies (sections 4.7 and 5.7): a grid of assumed-parameter errors,
episodes per cell, the average integrated square error (4.138)-(4.139) per cell.

The engine is independent of the study: a :class:`Study` names its grid (table rows and
columns), the number of episodes per cell, how the random inputs of an episode are drawn and
the episode function, ``"module:function"``, a pure function ``params -> {metric: value}`` that
imports nothing of ROS. Studies E6 and E8 are in :mod:`ghv_ros.sim.montecarlo_studies`.

Seeding. Episode ``k`` of *every* cell draws its random inputs (doublet size, noise variances,
the noise realisation) from ``SeedSequence([seed, k])``: common random numbers, so that two
cells differ only by their parameter errors and the table's trends are not buried in the
episode-to-episode scatter. The dissertation does not say how it drew them.

Execution. ``workers = 1`` runs in this process; ``engine = "local"`` uses a process pool over
the local cores; ``engine = "dask"`` submits to a Dask distributed cluster (an existing
scheduler address, or a ``LocalCluster`` started here). Each finished episode is appended to
the CSV at once, so a run that is stopped (Ctrl-C, a lost machine) resumes where it was: the
same command skips the episodes already in the file. A sidecar ``<csv>.study.json`` holds the
study's definition; resuming with a different definition is refused.

An episode that raises is recorded with its message and ``status = diverged`` (a
FloatingPointError: the closed loop diverged) or ``status = error`` (anything else); its
metrics are empty, the cell's average leaves it out and the table marks the cell and counts
the failures, so a failure is never silently averaged away.
"""

from __future__ import annotations

import csv
import importlib
import json
import math
import os
import sys
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

ENGINES = ("local", "dask")


@dataclass(frozen=True)
class GridAxis:
    """One axis of the study grid: the parameter name passed to the episode, its values and
    the label the tables print (e.g. ``"ΔL1"``)."""

    name: str
    label: str
    values: tuple[float, ...]


@dataclass(frozen=True)
class Metric:
    """A metric the episode returns: key, title in the tables, unit."""

    key: str
    title: str
    unit: str


@dataclass(frozen=True)
class Study:
    """A Monte Carlo study.

    Attributes
    ----------
    name : str
        Short name (``"e6"``), used on the command line.
    title : str
        One line for the tables' heading.
    episode : str
        ``"module:function"`` of the episode, ``params (dict) -> {metric key: float}``.
    rows, cols : GridAxis
        The table's rows and columns (the dissertation: rows Δmq or ΔY1, columns ΔL1).
    episodes_per_cell : int
        N_ep of (4.139).
    tf_s : float
        Simulated time per episode, s.
    sampler : str
        ``"module:function"``, ``(rng: numpy Generator, k: int) -> dict`` of episode ``k``'s
        random inputs (JSON-serialisable scalars).
    metrics : tuple of Metric
    fixed : dict
        Parameters passed unchanged to every episode (estimator, ...).
    """

    name: str
    title: str
    episode: str
    rows: GridAxis
    cols: GridAxis
    episodes_per_cell: int
    tf_s: float
    sampler: str
    metrics: tuple[Metric, ...]
    fixed: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.episodes_per_cell < 1:
            raise ValueError(f"episodes_per_cell = {self.episodes_per_cell} must be >= 1")
        if not (self.tf_s > 0.0):
            raise ValueError(f"tf_s = {self.tf_s} must be > 0 s")
        for axis in (self.rows, self.cols):
            if not axis.values:
                raise ValueError(f"grid axis {axis.name} has no values")

    @property
    def n_episodes(self) -> int:
        return len(self.rows.values) * len(self.cols.values) * self.episodes_per_cell

    def describe(self, seed: int) -> dict:
        """What identifies a run of this study (stored beside the CSV)."""
        return {"study": asdict(self), "seed": int(seed)}


def resolve(path: str) -> Callable:
    """The function named ``"package.module:function"``."""
    module, _, name = path.partition(":")
    if not name:
        raise ValueError(f"{path!r} must be 'module:function'")
    return getattr(importlib.import_module(module), name)


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode: its cell (row index, column index), its number in the cell and the
    parameters the episode function gets."""

    row: int
    col: int
    k: int
    params: dict

    @property
    def key(self) -> tuple[int, int, int]:
        return (self.row, self.col, self.k)


def episode_seed(seed: int, k: int) -> int:
    """The seed of episode ``k`` (the same in every cell: common random numbers)."""
    return int(np.random.SeedSequence([int(seed), int(k)]).generate_state(1, dtype=np.uint32)[0])


def plan(study: Study, seed: int) -> list[EpisodeSpec]:
    """Every episode of the study, in row-major cell order, episodes inner."""
    sampler = resolve(study.sampler)
    draws = []
    for k in range(study.episodes_per_cell):
        s = episode_seed(seed, k)
        rng = np.random.default_rng(s)
        d = dict(sampler(rng, k))
        d["seed"] = s
        draws.append(d)
    specs = []
    for i, rv in enumerate(study.rows.values):
        for j, cv in enumerate(study.cols.values):
            for k, d in enumerate(draws):
                params = dict(study.fixed)
                params.update(d)
                params.update({study.rows.name: float(rv), study.cols.name: float(cv),
                               "tf_s": float(study.tf_s)})
                specs.append(EpisodeSpec(i, j, k, params))
    return specs


def run_episode(episode: str, spec: EpisodeSpec) -> dict:
    """Run one episode; returns its CSV row. Exceptions become ``status = error`` rows."""
    t0 = time.perf_counter()
    row = {"row": spec.row, "col": spec.col, "k": spec.k}
    try:
        metrics = resolve(episode)(dict(spec.params))
        row.update({k: float(v) for k, v in metrics.items()})
        row["status"] = "ok"
        row["message"] = ""
    except Exception as exc:  # noqa: BLE001 - recorded in the row, counted, reported
        # A diverged closed loop (a FloatingPointError by this package's convention) is a
        # result of the study; anything else is an error of the episode.
        row["status"] = "diverged" if isinstance(exc, FloatingPointError) else "error"
        row["message"] = f"{type(exc).__name__}: {exc}".replace("\n", " ")[:300]
        tb = traceback.format_exc(limit=3).replace("\n", " | ")
        row["message"] += f" [{tb[-200:]}]"
    row["wall_s"] = round(time.perf_counter() - t0, 4)
    return row


class _Progress:
    """A progress line on stderr: done/total, rate, ETA, failures."""

    def __init__(self, name: str, total: int, done: int, enabled: bool = True,
                 stream=sys.stderr):
        self.name, self.total, self.done, self.failed = name, total, done, 0
        self.enabled, self.stream = enabled, stream
        self.start_done, self.t0, self.last = done, time.monotonic(), 0.0
        self.tty = hasattr(stream, "isatty") and stream.isatty()

    def update(self, failed: bool) -> None:
        self.done += 1
        self.failed += int(failed)
        now = time.monotonic()
        final = self.done == self.total
        if not self.enabled or (not final and now - self.last < (0.5 if self.tty else 10.0)):
            return
        self.last = now
        rate = (self.done - self.start_done) / max(now - self.t0, 1e-9)
        eta = (self.total - self.done) / rate if rate > 0 else float("inf")
        msg = (f"[montecarlo] {self.name}: {self.done}/{self.total} episodes "
               f"({100.0 * self.done / self.total:.1f} %), {rate:.2f} episodes/s, "
               f"ETA {_duration(eta)}, {self.failed} failed")
        if self.tty:
            self.stream.write("\r" + msg + ("\n" if final else ""))
        else:
            self.stream.write(msg + "\n")
        self.stream.flush()


def _duration(s: float) -> str:
    if not math.isfinite(s):
        return "?"
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


def _columns(study: Study) -> list[str]:
    return ["row", "col", "k", study.rows.name, study.cols.name] + \
        [m.key for m in study.metrics] + ["status", "message", "wall_s"]


def _read_done(path: Path) -> dict[tuple[int, int, int], dict]:
    done = {}
    if path.is_file() and path.stat().st_size > 0:
        with open(path, newline="") as fh:
            for rec in csv.DictReader(fh):
                if rec.get("status") in ("ok", "error", "diverged"):
                    done[(int(rec["row"]), int(rec["col"]), int(rec["k"]))] = rec
    return done


def _check_sidecar(csv_path: Path, description: dict) -> None:
    side = csv_path.with_suffix(csv_path.suffix + ".study.json")
    if side.is_file():
        old = json.loads(side.read_text())
        if old != json.loads(json.dumps(description)):
            raise ValueError(
                f"{csv_path} belongs to another study definition or seed (see {side}); "
                "choose another --out or delete both files to start again")
    else:
        if csv_path.is_file() and csv_path.stat().st_size > 0:
            raise ValueError(f"{csv_path} exists without {side.name}; it is not a study file "
                             "of this tool: choose another --out")
        side.write_text(json.dumps(description, indent=1) + "\n")


def run_study(study: Study, out_csv: str | os.PathLike, seed: int = 1, workers: int = 1,
              engine: str = "local", scheduler: str | None = None,
              progress: bool = True) -> Path:
    """Run (or resume) a study; every finished episode is appended to ``out_csv``.

    Parameters
    ----------
    study : Study
    out_csv : path
        Result file, one row per episode; resumed if it exists for the same study and seed.
    seed : int
        Base seed of the study (episode seeds: :func:`episode_seed`).
    workers : int
        Processes (``local``) or workers of the local Dask cluster; 1 runs in this process.
    engine : {"local", "dask"}
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``); without it, ``dask``
        starts a ``LocalCluster`` of ``workers`` processes.
    progress : bool
        Print a progress line on stderr.

    Returns
    -------
    Path of the CSV file.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine = {engine!r} must be one of {ENGINES}")
    if workers < 1:
        raise ValueError(f"workers = {workers} must be >= 1")
    out = Path(out_csv)
    out.parent.mkdir(parents=True, exist_ok=True)
    _check_sidecar(out, study.describe(seed))
    specs = plan(study, seed)
    done = _read_done(out)
    todo = [s for s in specs if s.key not in done]
    bar = _Progress(study.name, len(specs), len(specs) - len(todo), progress)
    if progress and done:
        print(f"[montecarlo] {study.name}: resuming {out}: {len(done)} of {len(specs)} episodes "
              "already done", file=sys.stderr)
    cols = _columns(study)
    new_file = not out.is_file() or out.stat().st_size == 0
    with open(out, "a", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        if new_file:
            writer.writeheader()

        def record(spec: EpisodeSpec, row: dict) -> None:
            row[study.rows.name] = spec.params[study.rows.name]
            row[study.cols.name] = spec.params[study.cols.name]
            writer.writerow(row)
            fh.flush()
            bar.update(row["status"] != "ok")

        for spec, row in _execute(study.episode, todo, workers, engine, scheduler):
            record(spec, row)
    return out


def _execute(episode: str, todo: list[EpisodeSpec], workers: int, engine: str,
             scheduler: str | None) -> Iterable[tuple[EpisodeSpec, dict]]:
    if not todo:
        return
    if engine == "dask":
        yield from _execute_dask(episode, todo, workers, scheduler)
    elif workers == 1:
        for spec in todo:
            yield spec, run_episode(episode, spec)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            # Keep a bounded number in flight so that a stop loses little and memory stays flat.
            pending, it = {}, iter(todo)
            for spec in it:
                pending[pool.submit(run_episode, episode, spec)] = spec
                if len(pending) >= 2 * workers:
                    break
            while pending:
                finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in finished:
                    spec = pending.pop(fut)
                    yield spec, fut.result()
                    nxt = next(it, None)
                    if nxt is not None:
                        pending[pool.submit(run_episode, episode, nxt)] = nxt


def _execute_dask(episode: str, todo: list[EpisodeSpec], workers: int,
                  scheduler: str | None) -> Iterable[tuple[EpisodeSpec, dict]]:
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError as exc:  # pragma: no cover - distributed is pinned in requirements
        raise RuntimeError("engine 'dask' needs the 'distributed' package "
                           "(tools/requirements.txt)") from exc
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        futures = {client.submit(run_episode, episode, spec, pure=False): spec for spec in todo}
        for fut in as_completed(futures):
            yield futures[fut], fut.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# -- tables ------------------------------------------------------------------------------

def load_results(study: Study, csv_path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Average of each metric per cell (4.139), shape (n_rows, n_cols), plus ``"n_ok"`` and
    ``"n_error"`` counts per cell."""
    done = _read_done(Path(csv_path))
    shape = (len(study.rows.values), len(study.cols.values))
    sums = {m.key: np.zeros(shape) for m in study.metrics}
    n_ok, n_err = np.zeros(shape, int), np.zeros(shape, int)
    for (i, j, _), rec in done.items():
        if i >= shape[0] or j >= shape[1]:
            continue
        if rec["status"] == "ok":
            n_ok[i, j] += 1
            for m in study.metrics:
                sums[m.key][i, j] += float(rec[m.key])
        else:
            n_err[i, j] += 1
    with np.errstate(invalid="ignore", divide="ignore"):
        out = {k: np.where(n_ok > 0, v / np.maximum(n_ok, 1), np.nan) for k, v in sums.items()}
    out["n_ok"], out["n_error"] = n_ok, n_err
    return out


def format_tables(study: Study, csv_path: str | os.PathLike) -> str:
    """The tables in the dissertation's layout (rows: ``study.rows``, columns: ``study.cols``);
    a cell with failed episodes is marked ``*`` and the failures are counted below it."""
    res = load_results(study, csv_path)
    n_ok, n_err = res["n_ok"], res["n_error"]
    lines = []
    w = 14
    for m in study.metrics:
        lines.append(f"{study.title}: average integrated square error of the {m.title} over "
                     f"{study.tf_s:g} seconds, ISE [{m.unit}]")
        head = " " * w + "".join(f"{study.cols.label} = {v:+g}".rjust(w) for v in study.cols.values)
        lines.append(head)
        for i, rv in enumerate(study.rows.values):
            cells = []
            for j in range(len(study.cols.values)):
                v = res[m.key][i, j]
                txt = "—" if not np.isfinite(v) else f"{v:.2f}"
                cells.append((txt + ("*" if n_err[i, j] else "")).rjust(w))
            lines.append(f"{study.rows.label} = {rv:+g}".ljust(w) + "".join(cells))
        lines.append("")
    total = int(n_ok.sum() + n_err.sum())
    lines.append(f"episodes: {total} of {study.n_episodes} done, {int(n_err.sum())} failed "
                 "(diverged or error)" + (", their cells marked *" if n_err.sum() else ""))
    return "\n".join(lines)


def write_table_csvs(study: Study, csv_path: str | os.PathLike) -> list[Path]:
    """One CSV per metric beside the results (``<stem>_<metric>.csv``): the averaged grid."""
    res = load_results(study, csv_path)
    base = Path(csv_path)
    paths = []
    for m in study.metrics:
        p = base.with_name(f"{base.stem}_{m.key}.csv")
        with open(p, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow([f"{study.rows.name} \\ {study.cols.name}"] + list(study.cols.values))
            for i, rv in enumerate(study.rows.values):
                w.writerow([rv] + [f"{v:.6g}" for v in res[m.key][i]])
        paths.append(p)
    return paths
