"""Each layout and metric is defined once: no state index written as a number, one ISE (4.138).

The source scans are checked on small snippets that break each rule, so that a scan which finds
nothing fails.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from ghv_ros.analysis.metrics import ise

PACKAGE = Path(__file__).resolve().parents[1] / "ghv_ros"

#: A state vector indexed by a number: ``x[5]``, ``xs[:, 5]``, ``x_hat[0:3]``, ``truth[..., 4]``.
STATE_INDEX_LITERAL = re.compile(
    r"\b(x|x0|x1|xs|xk|x_hat|xhat|xh|state|states|truth|xt|x_true|x_est|xe)"
    r"\[(:, ?|\.\.\., ?)?[0-9]+(:[0-9]+)?\]")
#: A quadrature of a squared error outside ``analysis.metrics.ise``: ``np.sum(e * e) * T``,
#: ``np.sum(e ** 2) * dt``, ``np.trapezoid(...)``, a hand-written trapezoid ``0.5 * (e2[1:] + ...``.
SECOND_ISE = re.compile(
    r"np\.trapezoid\(|np\.trapz\(|sum\([^()]*(\*\* ?2|\b(\w+) ?\* ?\2\b)[^()]*\)[^#\n]*\* ?(T|dt)\b"
    r"|0\.5 \* \(\w+\[1:\] \+ \w+\[:-1\]\)")


def scan(pattern: re.Pattern, skip=()) -> list[str]:
    out = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.relative_to(PACKAGE).as_posix() in skip:
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            code = line.split("#", 1)[0]
            if pattern.search(code) and not code.lstrip().startswith(('"', "'")):
                out.append(f"{path.relative_to(PACKAGE.parent)}:{n}: {line.strip()}")
    return out


@pytest.mark.parametrize("snippet", ["a = x[5]", "b = xs[:, 5]", "c = x_hat[0:3]", "d = truth[..., 4]"])
def test_the_state_index_scan_finds_a_literal(snippet):
    assert STATE_INDEX_LITERAL.search(snippet)


@pytest.mark.parametrize("snippet", ["a = x[ALPHA]", "b = xs[:, BETA]", "c = x[BODY_RATES]", "d = ex[5]"])
def test_the_state_index_scan_passes_named_indices(snippet):
    assert not STATE_INDEX_LITERAL.search(snippet)


def test_no_state_index_is_a_number():
    """Every state vector is indexed by the names of ``models/ghv/state.py`` / ``models/f16/state.py``."""
    hits = scan(STATE_INDEX_LITERAL)
    assert not hits, "state indices written as numbers:\n" + "\n".join(hits)


@pytest.mark.parametrize("snippet", [
    'out[f"ise_{name}"] = float(np.sum(e * e) * T)',
    'out["ise_q_meas"] = float(np.sum(meas ** 2) * T)',
    "return np.sum(0.5 * (e2[1:] + e2[:-1]) * np.diff(self.t)[:, None], axis=0)",
    "v = np.trapezoid(e * e, t)",
    "return np.sum(e**2, axis=0) * dt",
])
def test_the_ise_scan_finds_a_second_quadrature(snippet):
    assert SECOND_ISE.search(snippet)


def test_the_ise_is_computed_in_one_place():
    """The ISE (4.138) has one quadrature, ``analysis.metrics.ise`` and its streaming form."""
    hits = scan(SECOND_ISE)
    assert not hits, "a second ISE quadrature:\n" + "\n".join(hits)


def test_ise_is_the_trapezoidal_integral_of_the_squared_error():
    """(4.138) ISE = ∫ e² dt. For e(t) = t on [0, 1] sampled at h the trapezoidal rule gives
    1/3 + h²/6 (its error term (b − a) h² f''/12 with f = t²); at uneven steps each interval
    counts with its own width."""
    h = 0.01
    t = np.arange(101) * h
    assert ise(t, t) == pytest.approx(1.0 / 3.0 + h * h / 6.0, rel=1e-14)
    t2 = np.array([0.0, 0.1, 0.4, 1.0])
    e2 = np.array([1.0, 2.0, 0.0, 3.0])
    expect = 0.1 * (1 + 4) / 2 + 0.3 * (4 + 0) / 2 + 0.6 * (0 + 9) / 2
    assert ise(t2, e2) == pytest.approx(expect, rel=1e-15)
    with pytest.raises(ValueError, match="same length"):
        ise(t2, e2[:3])


def test_the_in_process_loop_reports_the_one_ise():
    """The observer-based loop's ISE figures (the Monte Carlo tables' source) are ``ise`` of its
    own samples."""
    from ghv_ros.stages.observer_based_law import LoopParams
    from ghv_ros.sim.observer_loops import run_loop

    res = run_loop(LoopParams(experiment="E5", tf_s=2.0))
    m = res.metrics()
    assert m["ise_alpha"] == ise(res.t, res.alpha_error_deg())
    assert m["ise_alpha"] > 0.0
