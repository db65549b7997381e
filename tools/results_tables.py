"""Write the generated tables of docs/results.md from `ghv sim` of the experiment files.

    python tools/results_tables.py            # rewrites the generated blocks of docs/results.md
    python tools/results_tables.py --check    # exit 1 if a block differs from a fresh run

A generated block sits between ``<!-- generated: NAME -->`` and ``<!-- end: NAME -->``; every
other line of the file is left alone. Blocks:

* ``e10``: the E10 files (F-16, both laws, T = 0.1 and 0.4 s): peak |y − ym| and its RMS from
  8 s per axis (p, q, r), deg/s, over the files' 10 s.
* ``e11``: E11 (GHV, both laws) at T = 0.01, 0.05, 0.1, 0.15, 0.2 s (the T = 0.1 s files with a
  layer setting ``graph.velocity_ndi_rate_hz``): the same figures with the files' assumed-model
  seed 1, and the largest stable T of each law (``analysis.metrics.rate_tracking_stable``) with
  seed 1 and seed 0.

y − ym is ``analysis.metrics.rate_tracking_error`` (the truth's body rates at the 10 ms outputs
against the reference-model output between the law's samples). Takes about 30 s.
"""

from __future__ import annotations

import math
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "results.md"
DEG = 180.0 / math.pi
E11_PERIODS = (0.01, 0.05, 0.1, 0.15, 0.2)


def _fly(files: list[str]):
    """(t, e, diverged) of `ghv sim` of ``files``."""
    from ghv_ros.analysis.metrics import rate_tracking_error
    from ghv_ros.runtime.config_io import node_parameters
    from ghv_ros.sim.divergence import DivergedError
    from ghv_ros.sim.runner import run

    try:
        streams, diverged = run(files).streams, False
    except DivergedError as exc:
        streams, diverged = exc.result.streams, True
    bw = node_parameters(files, "velocity_ndi")["sampled_data.reference_bandwidth_rad_s"]
    t, e = rate_tracking_error(streams, bw)
    return t, e, diverged


def _figures(t, e, diverged: bool) -> str:
    peak = np.max(np.abs(e), axis=0) * DEG
    rms = np.sqrt(np.mean(e[t >= 8.0] ** 2, axis=0)) * DEG
    text = "peak " + " / ".join(f"{v:.3g}" for v in peak) + ", RMS " + " / ".join(f"{v:.2g}" for v in rms)
    return text + (f" (DIVERGED at {t[-1]:.2f} s)" if diverged else "")


def _experiment(name: str) -> str:
    return str(REPO / "config" / "experiments" / f"{name}.yaml")


def e10_block() -> list[str]:
    lines = ["| law | T = 0.1 s | T = 0.4 s |", "|---|---|---|"]
    for law, label in (("sampled_data", "sampled-data"), ("continuous_zoh", "continuous + ZOH")):
        cells = [_figures(*_fly([str(REPO / "config/default.yaml"), _experiment(f"e10_f16_{law}_T0p{k}")]))
                 for k in (1, 4)]
        lines.append(f"| {label} | {cells[0]} | {cells[1]} |")
    return lines


def _e11(tmp: Path, law: str, T: float, seed: int):
    layer = tmp / f"layer_{T:g}_{seed}.yaml"
    layer.write_text(f"/**:\n  ros__parameters:\n    graph.velocity_ndi_rate_hz: {1.0 / T!r}\n"
                     f"velocity_ndi:\n  ros__parameters:\n    assumed.uncertainty_seed: {seed}\n")
    base = "e11_ghv_sampled_data_T0p1" if law == "sampled_data" else "e11_ghv_continuous_zoh_T0p1"
    return _fly([str(REPO / "config/default.yaml"), _experiment(base), str(layer)])


def e11_block(tmp: Path) -> list[str]:
    from ghv_ros.analysis.metrics import rate_tracking_stable

    lines = ["| T, s | sampled-data | continuous + ZOH |", "|---|---|---|"]
    laws = ("sampled_data", "continuous_zoh")
    runs = {(law, T, seed): _e11(tmp, law, T, seed) for law in laws for T in E11_PERIODS for seed in (1, 0)}
    for T in E11_PERIODS:
        lines.append(f"| {T:g} | " + " | ".join(_figures(*runs[(law, T, 1)]) for law in laws) + " |")
    lines += ["", "Largest stable T of these (`metrics.rate_tracking_stable`):", ""]
    for seed in (1, 0):
        best = {}
        for law in laws:
            ok = [T for T in E11_PERIODS
                  if not runs[(law, T, seed)][2] and rate_tracking_stable(*runs[(law, T, seed)][:2])]
            best[law] = f"{max(ok):g} s" if ok else "none of these"
        lines.append(f"- assumed-model seed {seed}: sampled-data {best['sampled_data']}, "
                     f"continuous + ZOH {best['continuous_zoh']}")
    return lines


def blocks() -> dict[str, list[str]]:
    with tempfile.TemporaryDirectory() as tmp:
        return {"e10": e10_block(), "e11": e11_block(Path(tmp))}


def rewrite(text: str, new: dict[str, list[str]]) -> str:
    """``text`` with each generated block replaced; ValueError if a block's markers are missing."""
    for name, lines in new.items():
        begin, end = f"<!-- generated: {name} -->", f"<!-- end: {name} -->"
        if begin not in text or end not in text:
            raise ValueError(f"{DOC}: no block '{name}' ({begin} ... {end})")
        head, rest = text.split(begin, 1)
        _, tail = rest.split(end, 1)
        text = head + begin + "\n" + "\n".join(lines) + "\n" + end + tail
    return text


def main(argv: list[str]) -> int:
    from _generated_doc import write_or_check  # tools/ is on sys.path: this script's folder

    return write_or_check(DOC, rewrite(DOC.read_text(), blocks()), argv, "tools/results_tables.py")


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
