"""Winged-cone aerodynamic database evaluator (ghv_ros.models.ghv.aero)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from ghv_ros.models.atmosphere import us76
from ghv_ros.models.ghv import aero as aero_mod
from ghv_ros.models.ghv.aero import GhvAero, load_terms

SHARED = Path("/work/shared/data/ghv_winged_cone")
DEG = 180.0 / math.pi


# ---- an independent reference evaluator: term by term from the JSON dicts -------------

def _component(terms, reg, comp, env):
    total = 0.0
    for c, pw in terms[reg][comp]:
        v = c
        for var, k in pw.items():
            v *= env[var] ** k
        total += v
    return total


def _regime_totals(terms, reg, a_deg, mach, d_re, d_le, d_rud, beta, ph, qh, rh, hr, hl):
    env = {"alpha_deg": a_deg, "mach": mach, "delta_RE_deg": d_re, "delta_LE_deg": d_le,
           "delta_RUD_deg": d_rud}
    env["CL_bv"] = _component(terms, reg, "CL_bv", env)
    comp = lambda name, **kw: _component(terms, reg, name, {**env, **kw})  # noqa: E731
    # Ruddervator horizontal parts: elevon increment at the projected deflection minus at 0.
    tail = lambda t: (comp(f"{t}_RE", delta_RE_deg=hr) - comp(f"{t}_RE", delta_RE_deg=0.0)  # noqa: E731
                      + comp(f"{t}_LE", delta_LE_deg=hl) - comp(f"{t}_LE", delta_LE_deg=0.0))
    out = {}
    out["CL"] = comp("CL_bv") + comp("CL_RE") + comp("CL_LE") + tail("CL")
    out["CD"] = comp("CD_bv") + comp("CD_RE") + comp("CD_LE") + comp("CD_RUD") + tail("CD")
    out["CY"] = beta * comp("CY_beta") + comp("CY_RE") + comp("CY_LE") + comp("CY_RUD") + tail("CY")
    out["Cl"] = (beta * comp("Cl_beta") + comp("Cl_RE") + comp("Cl_LE") + comp("Cl_RUD")
                 + ph * comp("Cl_p") + rh * comp("Cl_r") + tail("Cl"))
    out["Cm"] = (comp("Cm_bv") + comp("Cm_RE") + comp("Cm_LE") + comp("Cm_RUD")
                 + qh * comp("Cm_q") + tail("Cm"))
    out["Cn"] = (beta * comp("Cn_beta") + comp("Cn_RE") + comp("Cn_LE") + comp("Cn_RUD")
                 + ph * comp("Cn_p") + rh * comp("Cn_r") + tail("Cn"))
    return np.array([out[k] for k in ("CL", "CD", "CY", "Cl", "Cm", "Cn")])


def reference(terms, mach, alpha, beta, p, q, r, V, delta, gamma_deg=45.0):
    """Reference totals: database README steps 1-4 plus the documented ruddervator map."""
    g = math.radians(gamma_deg)
    d_re, d_le = -delta[0] * DEG, -delta[1] * DEG
    e_r, e_l = -delta[2] * DEG, -delta[3] * DEG
    hr, hl, d_rud = e_r * math.cos(g), e_l * math.cos(g), math.sin(g) * (e_r - e_l)
    d_rud = min(max(d_rud, -20.0), 20.0)       # held at the fitted data range (aero.py)
    args = (alpha * DEG, mach, d_re, d_le, d_rud, beta, p * 60 / (2 * V), q * 80 / (2 * V),
            r * 60 / (2 * V), hr, hl)
    if mach < 1.15:
        return _regime_totals(terms, "low", *args)
    if mach < 1.35:
        w = (mach - 1.15) / 0.2
        return (1 - w) * _regime_totals(terms, "low", *args) + w * _regime_totals(terms, "medium", *args)
    if mach < 3.9:
        return _regime_totals(terms, "medium", *args)
    if mach < 4.1:
        w = (mach - 3.9) / 0.2
        return (1 - w) * _regime_totals(terms, "medium", *args) + w * _regime_totals(terms, "high", *args)
    return _regime_totals(terms, "high", *args)


def verification_points(n_random=60, seed=1):
    """Points drawn like verification.json's: M 1-20 random, low-Mach, both blend bands,
    M 20-24 and the band edges; α −5..15 deg, β ±5 deg, deflections ±25 deg, rates ±0.1."""
    spec = json.loads((SHARED / "verification.json").read_text())["aero_points"]
    assert spec["ranges"]["alpha_deg"] == [-5, 15]
    rng = np.random.default_rng(seed)
    machs = list(rng.uniform(1, 20, n_random)) + list(rng.uniform(0.3, 1.15, 10)) + \
        list(rng.uniform(1.15, 1.35, 10)) + list(rng.uniform(3.9, 4.1, 10)) + \
        list(rng.uniform(20, 24, 5)) + [1.15, 1.35, 3.9, 4.1]
    pts = []
    for m in machs:
        pts.append((m, math.radians(rng.uniform(-5, 15)), math.radians(rng.uniform(-5, 5)),
                    *rng.uniform(-0.1, 0.1, 3), 1000.0 * m,
                    np.radians(rng.uniform(-25, 25, 4))))
    return pts


@pytest.fixture(scope="module")
def aero():
    return GhvAero()


def test_term_counts_match_the_json():
    data = json.loads((SHARED / "aero_polynomials.json").read_text())
    n = sum(len(c["terms"]) for r in data["regimes"].values() for c in r["components"].values())
    assert n == 972
    assert GhvAero("as_coded").n_terms == 972
    assert GhvAero("paper").n_terms == 973  # E1 replaces one as-coded term by two


@pytest.mark.parametrize("variant,generated", [("paper", True), ("paper", False),
                                               ("bugfix", False), ("as_coded", False)])
def test_agrees_with_independent_evaluator(variant, generated):
    # verification.json: two independent evaluators agree with Octave to ≤ 5e-12 relative
    # (per component) and ≤ 3.3e-14 of each coefficient's RMS (totals); ask the same here.
    ev = GhvAero(variant, use_generated=generated)
    terms = load_terms(variant)
    got, ref = [], []
    for pt in verification_points():
        got.append(ev.coefficients(*pt))
        ref.append(reference(terms, *pt))
    got, ref = np.array(got), np.array(ref)
    rms = np.sqrt(np.mean(ref**2, axis=0))
    assert np.max(np.abs(got - ref) / rms) < 1e-12


def test_variants_differ_where_the_errata_say():
    pt = (2.0, math.radians(5.0), 0.0, 0.0, 0.0, 0.0, 2000.0, np.radians([5.0, 5.0, 0, 0]))
    cl_coded = GhvAero("as_coded").coefficients(*pt).CL
    cl_paper = GhvAero("paper").coefficients(*pt).CL
    # E2: the as-coded right-elevon CL has 1.0·α³ instead of 1.4092e-4·α³ (α = 5 deg).
    assert cl_coded - cl_paper == pytest.approx(125.0 * (1.0 - 1.4092e-4), rel=1e-3)


def test_generated_code_is_up_to_date():
    assert aero_mod.GENERATED_MODULE.read_text() == aero_mod.generate_slot_source("paper")


def test_units_degrees_vs_radians(aero):
    """Per-rad derivatives of the evaluator equal the database's per-degree derivatives × 180/π.

    A degree/radian mix-up anywhere (α, δ, the rate nondimensionalisation) would give a
    factor 57.3 here.
    """
    terms = load_terms("paper")
    mach, V = 6.0, 5865.7
    a0 = math.radians(2.0)
    d0 = np.radians([1.0, -2.0, 3.0, 1.5])
    h_deg = 1e-4
    # α: database finite difference per degree (reference evaluator, α in deg inside)
    ref = lambda a, d: reference(terms, mach, a, 0.01, 0.0, 0.0, 0.0, V, d)  # noqa: E731
    dref_dalpha_deg = (ref(a0 + math.radians(h_deg), d0) - ref(a0 - math.radians(h_deg), d0)) / (2 * h_deg)
    h_rad = 1e-6
    f = lambda a: np.array(aero.coefficients(mach, a, 0.01, 0, 0, 0, V, d0))  # noqa: E731
    dgot_dalpha_rad = (f(a0 + h_rad) - f(a0 - h_rad)) / (2 * h_rad)
    assert np.allclose(dgot_dalpha_rad, dref_dalpha_deg * DEG, rtol=1e-5, atol=1e-9)
    # δ: exact Jacobian (per rad) against the database's per-degree slope of each surface
    jac = aero.control_derivatives(mach, a0, 0.01, 0, 0, 0, V, d0)
    for j in range(4):
        dp, dm = d0.copy(), d0.copy()
        dp[j] += math.radians(h_deg)
        dm[j] -= math.radians(h_deg)
        per_deg = (ref(a0, dp) - ref(a0, dm)) / (2 * h_deg)
        assert np.allclose(jac[:, j], per_deg * DEG, rtol=1e-5, atol=1e-10)
    # rates: Cm_q multiplies q̂ = q c̄/(2V) with q in rad/s
    cq = _component(terms, "high", "Cm_q", {"alpha_deg": 2.0, "mach": mach})
    dcm = (aero.coefficients(mach, a0, 0, 0, 0.01, 0, V, d0).Cm
           - aero.coefficients(mach, a0, 0, 0, 0.0, 0, V, d0).Cm)
    assert dcm == pytest.approx(cq * 0.01 * 80.0 / (2 * V), rel=1e-9)


def test_jacobian_matches_finite_difference(aero):
    pt = (6.0, math.radians(2.5), math.radians(0.5), 0.01, -0.02, 0.005, 5865.7)
    d0 = np.radians([3.0, -1.0, 2.0, -4.0])
    jac = aero.control_derivatives(*pt, d0)
    for j in range(4):
        e = np.zeros(4)
        e[j] = 1e-6
        fd = (np.array(aero.coefficients(*pt, d0 + e)) - np.array(aero.coefficients(*pt, d0 - e))) / 2e-6
        assert np.allclose(jac[:, j], fd, rtol=1e-6, atol=1e-10)


@pytest.mark.parametrize("alpha_deg", [1.0, 2.0, 3.0])
def test_moment_effectiveness_full_row_rank(alpha_deg, aero):
    V = 6.0 * us76(80_000.0).a
    for d in (np.zeros(4), np.radians([8.0, 8.0, 0.0, 0.0])):  # neutral and near trim
        H = aero.moment_effectiveness(6.0, math.radians(alpha_deg), 0.0, 0, 0, 0, V, d)
        assert H.shape == (3, 4)
        assert np.linalg.matrix_rank(H) == 3
        s = np.linalg.svd(H, compute_uv=False)
        assert s[-1] / s[0] > 0.05  # well conditioned, not merely rank 3 numerically
    # Signs of the TED convention: +δ elevon → nose down; right elevon TED → left roll.
    assert H[1, 0] < 0 and H[1, 1] < 0 and H[0, 0] < 0 < H[0, 1]
    # Ruddervators: both give pitch, opposite yaw.
    assert H[1, 2] < 0 and H[1, 3] < 0 and H[2, 2] * H[2, 3] < 0


def test_symmetric_inputs_give_no_lateral_coefficients(aero):
    for mach in (0.8, 1.2, 2.5, 4.0, 6.0, 10.0):
        c = aero.coefficients(mach, math.radians(3.0), 0.0, 0.0, 0.02, 0.0, 1000.0 * mach,
                              np.radians([4.0, 4.0, -6.0, -6.0]))
        assert abs(c.CY) < 1e-15 and abs(c.Cl) < 1e-15 and abs(c.Cn) < 1e-15


def test_mach_schedule_is_continuous_at_band_edges(aero):
    d = np.radians([2.0, 1.0, -1.0, 3.0])
    for edge in (1.15, 1.35, 3.9, 4.1):
        lo = np.array(aero.coefficients(edge - 1e-9, 0.05, 0.01, 0, 0, 0, 1000.0 * edge, d))
        hi = np.array(aero.coefficients(edge, 0.05, 0.01, 0, 0, 0, 1000.0 * edge, d))
        assert np.allclose(lo, hi, rtol=1e-6, atol=1e-10)


def test_parameter_validation():
    with pytest.raises(ValueError, match="variant"):
        GhvAero("nope")
    with pytest.raises(ValueError, match="ruddervator_dihedral_deg"):
        GhvAero(ruddervator_dihedral_deg=90.0)
    with pytest.raises(ValueError, match="use_generated"):
        GhvAero("as_coded", use_generated=True)
    a = GhvAero()
    with pytest.raises(ValueError, match="mach"):
        a.coefficients(-1.0, 0, 0, 0, 0, 0, 100.0, np.zeros(4))


def test_equivalent_rudder_is_held_at_the_fitted_range(aero):
    """Beyond ±20 deg of equivalent rudder (the fits' data range) the rudder part is held: the
    7th-order Cm_RUD fit would otherwise give −1.5 of Cm at a 2×30 deg differential (aero.py,
    "Deflection range"); the Jacobian keeps matching finite differences there."""
    pt = (6.0, math.radians(2.4), 0.0, 0.0, 0.0, 0.0, 5865.0)
    lim = math.radians(aero_mod.RUDDER_EQUIVALENT_LIMIT_DEG / math.sin(math.radians(45.0)) / 2)
    cm = []
    for half in np.radians([5.0, 10.0, 15.0, 20.0, 25.0, 30.0]):
        c = aero.coefficients(*pt, np.array([0.0, 0.0, half, -half]))
        cm.append(c.Cm)
        assert abs(c.Cm) < 0.05, (math.degrees(half), c.Cm)
    # Yaw from the rudder part stops growing past the limit (14.14 deg per panel at 45 deg):
    # only the panels' horizontal (elevon-like) parts still change Cn.
    d = np.array([0.0, 0.0, 1.0, -1.0])
    cn_in = aero.coefficients(*pt, 0.9 * lim * d).Cn - aero.coefficients(*pt, 0.5 * lim * d).Cn
    cn_out = aero.coefficients(*pt, 1.9 * lim * d).Cn - aero.coefficients(*pt, 1.5 * lim * d).Cn
    assert abs(cn_out) < 0.2 * abs(cn_in)
    u = np.radians([3.0, -2.0, 25.0, -25.0])
    jac = aero.control_derivatives(*pt, u)
    h = 1e-6
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        fd = (np.array(aero.coefficients(*pt, u + e)) - np.array(aero.coefficients(*pt, u - e))) / (2 * h)
        np.testing.assert_allclose(jac[:, j], fd, rtol=1e-5, atol=1e-8)
