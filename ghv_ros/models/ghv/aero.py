"""Aerodynamic coefficients of the GHV: the NASA Langley winged-cone polynomial database.

Data: ``ghv_ros/data/ghv_winged_cone/aero_polynomials.json`` (Keshmiri, Colgren, Mirmirani,
AIAA 2005-6257 fits of the NASA TM-102610 winged-cone data, as transcribed from GHV_open;
see the README next to it). Three Mach regimes (low M < 1.15, medium 1.35 ≤ M < 3.9, high
M ≥ 4.1, linear blends in between) × 28 components, 972 terms. Variant ``paper`` (default)
applies errata E1-E6 (two code bugs of the MATLAB transcription and four last-digit
mismatches), ``bugfix`` E1-E2, ``as_coded`` none.

Compilation
-----------
Every component is a polynomial in α (deg), M, CL_bv (only for CD_bv, Cm_bv in the low and
medium regimes) and at most one surface deflection δ (deg). It is compiled into *slots*:
for component c and deflection power k the slot S[c, k](α, M) sums the coefficient times
the α, M and CL_bv monomials of the terms with δ^k, so that
``component(δ) = Σ_k S[c, k]·δ^k`` (a fixed 8-term dot product with the powers of δ) and
``∂component/∂δ`` is exact and cheap. Two equivalent evaluators fill the slots:

* the term arrays (coefficient, slot index, α, M and CL_bv exponents) summed by one loop
  over power tables, for any variant (:func:`compile_tables`, :func:`_slots`);
* for the default ``paper`` variant, straight-line code generated from the JSON into
  ``_aero_paper_slots.py`` (:func:`generate_slot_source`), about 15× faster once compiled
  (60 ns against 1 µs per evaluation at Mach 6): the loop's additions into the same slot
  form one long dependency chain, the generated sums are independent.

All kernels are plain scalar Python compiled by numba when available
(:mod:`ghv_ros.models._jit`). Components multiplied by β (rad) or by the nondimensional rates
p̂ = p·b/(2V), q̂ = q·c̄/(2V), r̂ = r·b/(2V) (rad/s, ft, ft/s) are combined as the database
``totals`` prescribe; the Mach schedule (low / blend / medium / blend / high) is the
database's, with both regimes evaluated at the actual M inside a blend band.

Four-surface control vector (dissertation eq. (1.29))
----------------------------------------------------
The dissertation's GHV has two elevons and two ruddervators, ``δ = [δf,r, δf,l, δt,r, δt,l]``
(rad); the database has two elevons (RE, LE; positive trailing edge up, TEU) and one rudder
(RUD; positive trailing edge left). Convention here: **every δ is positive trailing edge
down (TED)**, the usual aircraft convention (a +δ elevon gives −Cm), so
``δRE = −δf,r``, ``δLE = −δf,l`` in the database's TEU degrees.

The ruddervators are modelled as a V-tail pair replacing the database's rudder, each panel
at dihedral Γ from the horizontal (``ruddervator_dihedral_deg``, default 45°). A TEU
deflection ε of a panel pushes the panel along its lower normal: for the right panel
(0, +sinΓ, +cosΓ) in body axes (down and to the right), for the left panel (0, −sinΓ, +cosΓ).
Its vertical component acts like a horizontal surface on that side (down force aft of the
c.g., nose up, as a TEU elevon), its lateral component like a rudder (force to the right
aft of the c.g., nose left, as a +RUD deflection: TM-102610 p.6-7, −Cn). With εr = −δt,r and
εl = −δt,l (TEU degrees):

* pitch/horizontal part: the elevon increment of the same side, evaluated at the projected
  deflection ``εr·cosΓ`` (``εl·cosΓ``) minus its value at zero deflection, so the
  δ-independent part of the elevon polynomials is counted once only;
* lateral part: the database rudder evaluated at the combined projected deflection
  ``δRUD,eq = sinΓ·(εr − εl)``, so a symmetric ruddervator deflection gives exactly no
  rudder input (no lateral force) and an antisymmetric one acts as a rudder.

Each panel is thus given the effectiveness of the database surfaces for its projected
deflection; there is no published ruddervator data for this vehicle.

Deflection range: the polynomials were fitted to data at −20..+20 deg of deflection and
extrapolate freely beyond. The elevon fits (5th order) stay moderate up to the ±30 deg
actuator limit, but the rudder's 7th-order Cm fit does not: its pitching-moment increment is
−0.008 at 22.6 deg, −0.08 at 28.3 deg and −1.5 at 42.4 deg of equivalent rudder (both elevons at
±30 deg give about ±0.03), and a ruddervator differential of 2·30 deg reaches 42.4 deg. So the
equivalent rudder deflection is held at ±20 deg (``RUDDER_EQUIVALENT_LIMIT_DEG``, 28.3 deg of
differential at Γ = 45 deg), with zero slope beyond: a stated modelling choice, found when the
β doublets' large differentials pitched the vehicle through the spurious moment. With this geometry the
moment effectiveness H = ∂[Cl, Cm, Cn]/∂δ (eq. (1.42)) has full row rank (elevons: roll and
pitch; ruddervators: pitch and yaw), checked in ``test/test_ghv_aero.py`` near Mach 6,
80,000 ft, α = 1-3 deg.

Moment reference
----------------
The database moments are about the wind-tunnel moment reference centre (124.01 ft aft of
the nose). ``x_cg_ft`` (distance from that centre to the c.g., positive aft) transfers them to
the c.g. with the published relations (TM-102610 p.9-10): ``Cm,cg = Cm − (x_cg/c̄)·CZ`` with
``CZ = −CD sinα − CL cosα``, ``Cn,cg = Cn + (x_cg/b)·CY``. The default 0 gives the database's
own reference point.

Units: inputs in rad, rad/s, ft/s; outputs nondimensional; derivatives per rad.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ghv_ros.models._jit import njit, njit_inline
from ghv_ros.models.ghv._aero_paper_slots import slots_high, slots_low, slots_medium

DATA_DIR = Path(__file__).resolve().parents[2] / "data" / "ghv_winged_cone"
"""Folder of the copied winged-cone JSON files."""

S_REF_FT2 = 3603.0
"""Reference (wing) area S, ft² (TM-102610 Table I)."""
B_REF_FT = 60.0
"""Reference span b, ft."""
C_REF_FT = 80.0
"""Mean aerodynamic chord c̄, ft."""
X_MRC_FT = 124.01
"""Moment reference centre, ft aft of the nose."""

REGIMES = ("low", "medium", "high")
COMPONENTS = (
    "CL_bv", "CL_RE", "CL_LE",
    "CD_bv", "CD_RE", "CD_LE", "CD_RUD",
    "CY_beta", "CY_RE", "CY_LE", "CY_RUD",
    "Cl_beta", "Cl_RE", "Cl_LE", "Cl_RUD", "Cl_p", "Cl_r",
    "Cm_bv", "Cm_RE", "Cm_LE", "Cm_RUD", "Cm_q",
    "Cn_beta", "Cn_RE", "Cn_LE", "Cn_RUD", "Cn_p", "Cn_r",
)  # fmt: skip
_CI = {name: i for i, name in enumerate(COMPONENTS)}
N_COMPONENTS = len(COMPONENTS)
N_DPOW = 8
"""Slots per component: deflection powers 0..7 (Cm_RUD reaches δRUD^7)."""
N_SLOTS = N_COMPONENTS * N_DPOW
DEFLECTION_DEGREE = (0, 5, 5, 0, 5, 5, 5, 0, 5, 5, 5, 0, 5, 5, 1, 0, 0, 0, 5, 5, 7, 0, 0, 5, 5,
                     1, 0, 0)
"""Highest deflection power of each component over all regimes (checked at compilation)."""
_W_DPOW = 25 + N_SLOTS  # start of the deflection power tables in the scratch buffer
N_WORK = _W_DPOW + 10 * N_DPOW
"""Size of the kernels' scratch buffer (power tables, one regime's slots, the powers of the
five database deflections and their derivatives)."""
_SURFACE_VAR = {"RE": "delta_RE_deg", "LE": "delta_LE_deg", "RUD": "delta_RUD_deg"}
VARIANTS = ("paper", "bugfix", "as_coded")
TOTAL_NAMES = ("CL", "CD", "CY", "Cl", "Cm", "Cn")

# Mach schedule of the database (README step 4): interval includes its lower end only.
MACH_LOW_END = 1.15
MACH_MEDIUM_START = 1.35
MACH_MEDIUM_END = 3.9
MACH_HIGH_START = 4.1

_DEG = 180.0 / math.pi

RUDDER_EQUIVALENT_LIMIT_DEG = 20.0
"""Largest equivalent rudder deflection |δRUD,eq| = sinΓ·|εr − εl| given to the database, deg:
the edge of the deflection grid the rudder polynomials were fitted to (±20 deg, TM-102610 p.7
and AIAA 2005-6257 p.5)."""


class AeroCoefficients(NamedTuple):
    """Total aerodynamic coefficients (nondimensional).

    CL, CD, CY: lift, drag, side force (wind axes, as in eqs. (1.37)-(1.39));
    Cl, Cm, Cn: roll, pitch, yaw moments (body axes, b, c̄, b reference lengths).
    """

    CL: float
    CD: float
    CY: float
    Cl: float
    Cm: float
    Cn: float


# --------------------------------------------------------------------------------------
# Loading and compiling the JSON
# --------------------------------------------------------------------------------------


def _same_powers(a: dict, b: dict) -> bool:
    return {k: v for k, v in a.items() if v} == {k: v for k, v in b.items() if v}


def load_terms(variant: str = "paper", path: Path | None = None) -> dict:
    """Term lists of every regime and component after applying the variant's errata.

    Returns
    -------
    dict
        ``{regime: {component: [(coef, powers_dict), ...]}}``.
    """
    if variant not in VARIANTS:
        raise ValueError(f"variant {variant!r} is not known; allowed: {VARIANTS}")
    path = DATA_DIR / "aero_polynomials.json" if path is None else Path(path)
    data = json.loads(path.read_text())
    terms = {
        reg: {
            comp: [(float(t["coef"]), dict(t["powers"])) for t in spec["terms"]]
            for comp, spec in data["regimes"][reg]["components"].items()
        }
        for reg in REGIMES
    }
    errata = {e["id"]: e for e in data["errata"]}
    for eid in data["variants"][variant]["apply"]:
        for op in errata[eid]["apply_ops"]:
            lst = terms[op["regime"]][op["component"]]
            if op["op"] == "replace_terms":
                for rp in op["remove_powers"]:
                    hits = [i for i, (_, pw) in enumerate(lst) if _same_powers(pw, rp)]
                    if len(hits) != 1:
                        raise ValueError(f"erratum {eid}: {len(hits)} terms match {rp}")
                    del lst[hits[0]]
                lst.extend((float(t["coef"]), dict(t["powers"])) for t in op["add_terms"])
            elif op["op"] == "set_coef":
                hits = [i for i, (_, pw) in enumerate(lst) if _same_powers(pw, op["powers"])]
                if not hits:
                    raise ValueError(f"erratum {eid}: no term matches {op['powers']}")
                for i in hits:
                    lst[i] = (float(op["coef"]), lst[i][1])
            else:
                raise ValueError(f"erratum {eid}: unknown op {op['op']!r}")
    return terms


class CompiledTables(NamedTuple):
    """Flat term arrays of the three regimes (see module docstring)."""

    coef: np.ndarray  # (n,) float64
    slot: np.ndarray  # (n,) int64, component*N_DPOW + deflection power
    p_alpha: np.ndarray  # (n,) int64
    p_mach: np.ndarray  # (n,) int64
    p_clbv: np.ndarray  # (n,) int64
    bounds: np.ndarray  # (9,) int64: [start, split, end] per regime; CL_bv terms first


def compile_tables(terms: dict) -> CompiledTables:
    """Flatten :func:`load_terms` output into the kernel's arrays."""
    coef, slot, pa, pm, pc, bounds = [], [], [], [], [], []
    for reg in REGIMES:
        comps = terms[reg]
        if set(comps) != set(COMPONENTS):
            raise ValueError(f"regime {reg}: components differ from {COMPONENTS}")
        start = len(coef)
        split = None
        # CL_bv first: the other components may use its value (README step 2).
        for comp in ("CL_bv",) + tuple(c for c in COMPONENTS if c != "CL_bv"):
            if comp != "CL_bv" and split is None:
                split = len(coef)
            surf = comp.split("_", 1)[1]
            dvar = _SURFACE_VAR.get(surf)
            for c, pw in comps[comp]:
                unknown = set(pw) - {"alpha_deg", "mach", "CL_bv", dvar}
                if unknown:
                    raise ValueError(f"{reg}/{comp}: unexpected variables {unknown}")
                k = pw.get(dvar, 0) if dvar else 0
                if k > DEFLECTION_DEGREE[_CI[comp]] or pw.get("alpha_deg", 0) > 7 or pw.get("mach", 0) > 7:
                    raise ValueError(f"{reg}/{comp}: power too high in {pw}")
                if comp == "CL_bv" and pw.get("CL_bv", 0):
                    raise ValueError("CL_bv cannot depend on itself")
                coef.append(c)
                slot.append(_CI[comp] * N_DPOW + k)
                pa.append(pw.get("alpha_deg", 0))
                pm.append(pw.get("mach", 0))
                pc.append(pw.get("CL_bv", 0))
        bounds += [start, split, len(coef)]
    as_i = lambda v: np.asarray(v, dtype=np.int64)  # noqa: E731
    return CompiledTables(np.asarray(coef, dtype=np.float64), as_i(slot), as_i(pa), as_i(pm),
                          as_i(pc), as_i(bounds))


# --------------------------------------------------------------------------------------
# Generated straight-line code for the default variant
# --------------------------------------------------------------------------------------

GENERATED_MODULE = Path(__file__).with_name("_aero_paper_slots.py")
"""Generated slot functions of the ``paper`` variant (see :func:`generate_slot_source`)."""


def generate_slot_source(variant: str = "paper") -> str:
    """Python source of straight-line slot functions ``slots_<regime>(a, m, S)``.

    The array kernel sums the terms through a scatter loop whose additions into the same
    slot form one long dependency chain (about 4 ns per term); as straight-line code the
    products are independent and LLVM schedules them in parallel, which is needed for the
    plant's 500× real-time target. The file is generated from the JSON
    (``python -m ghv_ros.models.ghv.aero``) and a test checks it is up to date.
    """
    terms = load_terms(variant)
    lines = [
        f'"""Generated by ghv_ros.models.ghv.aero.generate_slot_source({variant!r}); do not',
        "edit. Slots S[c*8 + k] of the winged-cone polynomials (see aero.py), one function",
        'per Mach regime; a = alpha in deg, m = Mach."""',
        "",
        "from ghv_ros.models._jit import njit",
        "",
    ]
    for reg in REGIMES:
        lines += ["", "@njit", f"def slots_{reg}(a, m, S):"]
        lines.append("    " + "; ".join(f"a{i} = a{i - 1} * a" if i > 1 else "a1 = a"
                                       for i in range(1, 8)))
        lines.append("    " + "; ".join(f"m{i} = m{i - 1} * m" if i > 1 else "m1 = m"
                                       for i in range(1, 8)))
        order = ("CL_bv",) + tuple(c for c in COMPONENTS if c != "CL_bv")
        for comp in order:
            surf = comp.split("_", 1)[1]
            dvar = _SURFACE_VAR.get(surf)
            by_k: dict[int, list[str]] = {}
            for c, pw in terms[reg][comp]:
                k = pw.get(dvar, 0) if dvar else 0
                f = [repr(float(c))]
                if pw.get("alpha_deg", 0):
                    f.append(f"a{pw['alpha_deg']}")
                if pw.get("mach", 0):
                    f.append(f"m{pw['mach']}")
                if pw.get("CL_bv", 0):
                    f.append(f"cl{pw['CL_bv']}")
                by_k.setdefault(k, []).append(" * ".join(f))
            base = _CI[comp] * N_DPOW
            for k in range(N_DPOW):
                expr = " + ".join(by_k.get(k, [])) or "0.0"
                lines.append(f"    S[{base + k}] = {expr}")
            if comp == "CL_bv":
                lines.append("    cl1 = S[0]; " + "; ".join(f"cl{i} = cl{i - 1} * cl1"
                                                          for i in range(2, 9)))
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # regenerate the straight-line code
    GENERATED_MODULE.write_text(generate_slot_source("paper"))
    print(f"wrote {GENERATED_MODULE}")


# --------------------------------------------------------------------------------------
# Kernels (plain scalar code, compiled by numba when available)
# --------------------------------------------------------------------------------------

# Component indices as plain ints for the kernels.
_CL_BV, _CL_RE, _CL_LE = 0, 1, 2
_CD_BV, _CD_RE, _CD_LE, _CD_RUD = 3, 4, 5, 6
_CY_B, _CY_RE, _CY_LE, _CY_RUD = 7, 8, 9, 10
_CLL_B, _CLL_RE, _CLL_LE, _CLL_RUD, _CLL_P, _CLL_R = 11, 12, 13, 14, 15, 16
_CM_BV, _CM_RE, _CM_LE, _CM_RUD, _CM_Q = 17, 18, 19, 20, 21
_CN_B, _CN_RE, _CN_LE, _CN_RUD, _CN_P, _CN_R = 22, 23, 24, 25, 26, 27


@njit
def _accumulate_regime(coef, slot, p_alpha, p_mach, p_clbv, start, split, end,
                       alpha_deg, mach, weight, S, work):
    """Add ``weight`` × the slots S[c, k](α, M) of one regime into ``S`` (flat, N_SLOTS).

    ``work`` (≥ N_WORK floats) holds the power tables and, for a blend, the regime's own
    slots; passing it avoids allocations in the plant's inner loop.
    """
    # work[0:8] α powers, [8:16] M powers, [16:25] CL_bv powers, [25:25+N_SLOTS] local slots
    work[0] = 1.0
    work[8] = 1.0
    for i in range(1, 8):
        work[i] = work[i - 1] * alpha_deg
        work[8 + i] = work[7 + i] * mach
    if weight == 1.0:
        dst = S
    else:
        dst = work[25:25 + N_SLOTS]
        for j in range(N_SLOTS):
            dst[j] = 0.0
    for i in range(start, split):
        dst[slot[i]] += coef[i] * work[p_alpha[i]] * work[8 + p_mach[i]]
    clbv = dst[_CL_BV * N_DPOW]
    work[16] = 1.0
    for i in range(1, 9):
        work[16 + i] = work[15 + i] * clbv
    for i in range(split, end):
        dst[slot[i]] += (coef[i] * work[p_alpha[i]] * work[8 + p_mach[i]]
                         * work[16 + p_clbv[i]])
    if weight != 1.0:
        for j in range(N_SLOTS):
            S[j] += weight * dst[j]


@njit
def _slots(coef, slot, p_alpha, p_mach, p_clbv, bounds, alpha_deg, mach, S, work):
    """Fill ``S`` with the Mach-scheduled (blended) slots; database README step 4."""
    for j in range(N_SLOTS):
        S[j] = 0.0
    if mach < MACH_LOW_END:
        w_a, r_a, w_b, r_b = 1.0, 0, 0.0, 1
    elif mach < MACH_MEDIUM_START:
        w_b = (mach - MACH_LOW_END) / (MACH_MEDIUM_START - MACH_LOW_END)
        w_a, r_a, r_b = 1.0 - w_b, 0, 1
    elif mach < MACH_MEDIUM_END:
        w_a, r_a, w_b, r_b = 1.0, 1, 0.0, 2
    elif mach < MACH_HIGH_START:
        w_b = (mach - MACH_MEDIUM_END) / (MACH_HIGH_START - MACH_MEDIUM_END)
        w_a, r_a, r_b = 1.0 - w_b, 1, 2
    else:
        w_a, r_a, w_b, r_b = 1.0, 2, 0.0, 1
    _accumulate_regime(coef, slot, p_alpha, p_mach, p_clbv, bounds[3 * r_a],
                       bounds[3 * r_a + 1], bounds[3 * r_a + 2], alpha_deg, mach, w_a, S,
                       work)
    if w_b != 0.0:
        _accumulate_regime(coef, slot, p_alpha, p_mach, p_clbv, bounds[3 * r_b],
                           bounds[3 * r_b + 1], bounds[3 * r_b + 2], alpha_deg, mach, w_b,
                           S, work)


@njit
def _slots_generated(alpha_deg, mach, S, work):
    """As :func:`_slots`, with the generated straight-line code of the ``paper`` variant."""
    if mach < MACH_LOW_END:
        slots_low(alpha_deg, mach, S)
        return
    if mach < MACH_MEDIUM_START:
        w_b = (mach - MACH_LOW_END) / (MACH_MEDIUM_START - MACH_LOW_END)
        tmp = work[25:25 + N_SLOTS]
        slots_low(alpha_deg, mach, S)
        slots_medium(alpha_deg, mach, tmp)
        for j in range(N_SLOTS):
            S[j] = (1.0 - w_b) * S[j] + w_b * tmp[j]
        return
    if mach < MACH_MEDIUM_END:
        slots_medium(alpha_deg, mach, S)
        return
    if mach < MACH_HIGH_START:
        w_b = (mach - MACH_MEDIUM_END) / (MACH_HIGH_START - MACH_MEDIUM_END)
        tmp = work[25:25 + N_SLOTS]
        slots_medium(alpha_deg, mach, S)
        slots_high(alpha_deg, mach, tmp)
        for j in range(N_SLOTS):
            S[j] = (1.0 - w_b) * S[j] + w_b * tmp[j]
        return
    slots_high(alpha_deg, mach, S)


@njit_inline
def _powers(d, work, j):
    """Powers d^0..d^7 into table j and their derivatives k·d^(k−1) into table j + 5."""
    base = _W_DPOW + j * N_DPOW
    dbase = _W_DPOW + (j + 5) * N_DPOW
    work[base] = 1.0
    work[dbase] = 0.0
    for k in range(1, N_DPOW):
        work[base + k] = work[base + k - 1] * d
        work[dbase + k] = k * work[base + k - 1]


@njit_inline
def _dot(S, comp, work, j):
    """Σ_k S[comp, k]·P_j[k]: the value (j < 5) or slope (j ≥ 5) of a component.

    A fixed 8-term dot product (slots above a component's degree are zero), which the
    compiler unrolls and vectorises, instead of a Horner chain.
    """
    base = comp * N_DPOW
    pbase = _W_DPOW + j * N_DPOW
    v = 0.0
    for k in range(N_DPOW):
        v += S[base + k] * work[pbase + k]
    return v


# Power tables of the five database deflections (index j of _powers/_dot).
_P_RE, _P_LE, _P_HR, _P_HL, _P_RUD = 0, 1, 2, 3, 4
_D = 5  # offset of the derivative tables


@njit_inline
def _surface_total(S, c_re, c_le, c_rud, work, cos_g, sin_g, jrow, want_jac):
    """Surface part of one total and its 4 derivatives (per rad, TED δ) into ``jrow``.

    c_rud < 0 means the total has no rudder component (CL).
    """
    v = (_dot(S, c_re, work, _P_RE) + _dot(S, c_le, work, _P_LE)
         + _dot(S, c_re, work, _P_HR) - S[c_re * N_DPOW]
         + _dot(S, c_le, work, _P_HL) - S[c_le * N_DPOW])
    if c_rud >= 0:
        v += _dot(S, c_rud, work, _P_RUD)
    if not want_jac:
        return v
    drud = 0.0
    if c_rud >= 0:
        drud = _dot(S, c_rud, work, _D + _P_RUD)
    # Chain rule: database deflections are TEU degrees, δ are TED radians.
    jrow[0] = -_DEG * _dot(S, c_re, work, _D + _P_RE)
    jrow[1] = -_DEG * _dot(S, c_le, work, _D + _P_LE)
    jrow[2] = -_DEG * (_dot(S, c_re, work, _D + _P_HR) * cos_g + drud * sin_g)
    jrow[3] = -_DEG * (_dot(S, c_le, work, _D + _P_HL) * cos_g - drud * sin_g)
    return v


@njit_inline
def aero_kernel(coef, slot, p_alpha, p_mach, p_clbv, bounds, mach, alpha_rad, beta_rad,
                p_rps, q_rps, r_rps, V_fps, d_fr, d_fl, d_tr, d_tl, cos_g, sin_g,
                x_cg_ft, want_jac, use_generated, out, jac, S, work):
    """Total coefficients ``out`` (6,) = [CL, CD, CY, Cl, Cm, Cn] and ``jac`` (6, 4) =
    ∂out/∂δ (per rad) at one flight condition; moments about the point ``x_cg_ft`` aft
    of the moment reference centre. Arguments as :meth:`GhvAero.coefficients`; ``S``
    (N_SLOTS,) and ``work`` (N_WORK,) are scratch buffers; ``jac`` is only filled when
    ``want_jac`` is true. ``use_generated`` selects the generated code of the ``paper``
    variant instead of the term arrays (same polynomials, faster)."""
    alpha_deg = alpha_rad * _DEG
    if use_generated:
        _slots_generated(alpha_deg, mach, S, work)
    else:
        _slots(coef, slot, p_alpha, p_mach, p_clbv, bounds, alpha_deg, mach, S, work)
    # Database (TEU, deg) deflections of the four-surface vehicle (module docstring).
    d_re = -d_fr * _DEG
    d_le = -d_fl * _DEG
    e_r = -d_tr * _DEG
    e_l = -d_tl * _DEG
    h_r = e_r * cos_g
    h_l = e_l * cos_g
    d_rud = sin_g * (e_r - e_l)
    # The equivalent rudder deflection is held at the edge of the fitted data (module notes,
    # "Deflection range"): beyond it the rudder adds nothing, and its slope is zero.
    rud_held = d_rud > RUDDER_EQUIVALENT_LIMIT_DEG or d_rud < -RUDDER_EQUIVALENT_LIMIT_DEG
    if d_rud > RUDDER_EQUIVALENT_LIMIT_DEG:
        d_rud = RUDDER_EQUIVALENT_LIMIT_DEG
    elif d_rud < -RUDDER_EQUIVALENT_LIMIT_DEG:
        d_rud = -RUDDER_EQUIVALENT_LIMIT_DEG
    _powers(d_re, work, _P_RE)
    _powers(d_le, work, _P_LE)
    _powers(h_r, work, _P_HR)
    _powers(h_l, work, _P_HL)
    _powers(d_rud, work, _P_RUD)
    if rud_held:
        dbase = _W_DPOW + (_D + _P_RUD) * N_DPOW
        for k in range(N_DPOW):
            work[dbase + k] = 0.0
    half_v = 0.5 / V_fps
    p_hat = p_rps * B_REF_FT * half_v
    q_hat = q_rps * C_REF_FT * half_v
    r_hat = r_rps * B_REF_FT * half_v
    out[0] = S[_CL_BV * N_DPOW] + _surface_total(
        S, _CL_RE, _CL_LE, -1, work, cos_g, sin_g, jac[0], want_jac)
    out[1] = S[_CD_BV * N_DPOW] + _surface_total(
        S, _CD_RE, _CD_LE, _CD_RUD, work, cos_g, sin_g, jac[1], want_jac)
    out[2] = S[_CY_B * N_DPOW] * beta_rad + _surface_total(
        S, _CY_RE, _CY_LE, _CY_RUD, work, cos_g, sin_g, jac[2], want_jac)
    out[3] = (S[_CLL_B * N_DPOW] * beta_rad + S[_CLL_P * N_DPOW] * p_hat
              + S[_CLL_R * N_DPOW] * r_hat + _surface_total(
                  S, _CLL_RE, _CLL_LE, _CLL_RUD, work, cos_g, sin_g,
                  jac[3], want_jac))
    out[4] = S[_CM_BV * N_DPOW] + S[_CM_Q * N_DPOW] * q_hat + _surface_total(
        S, _CM_RE, _CM_LE, _CM_RUD, work, cos_g, sin_g, jac[4], want_jac)
    out[5] = (S[_CN_B * N_DPOW] * beta_rad + S[_CN_P * N_DPOW] * p_hat
              + S[_CN_R * N_DPOW] * r_hat + _surface_total(
                  S, _CN_RE, _CN_LE, _CN_RUD, work, cos_g, sin_g,
                  jac[5], want_jac))
    if x_cg_ft != 0.0:
        # Published transfer to the c.g. (TM-102610 p.9-10), applied to the derivatives too.
        sa = math.sin(alpha_rad)
        ca = math.cos(alpha_rad)
        kz = x_cg_ft / C_REF_FT
        ky = x_cg_ft / B_REF_FT
        out[4] += kz * (out[1] * sa + out[0] * ca)
        out[5] += ky * out[2]
        for j in range(4 if want_jac else 0):
            jac[4, j] += kz * (jac[1, j] * sa + jac[0, j] * ca)
            jac[5, j] += ky * jac[2, j]


# --------------------------------------------------------------------------------------
# Public evaluator
# --------------------------------------------------------------------------------------


class GhvAero:
    """Evaluator of the winged-cone database for the four-surface GHV.

    Parameters
    ----------
    variant : {"paper", "bugfix", "as_coded"}
        Errata applied to the transcription (module docstring); default ``"paper"``.
    ruddervator_dihedral_deg : float
        Dihedral Γ of each ruddervator panel from the horizontal, deg, in (0, 90).
    x_cg_ft : float
        Moment reference for the returned moments, ft aft of the database's moment
        reference centre (124.01 ft from the nose); 0 keeps the database's reference.
        Allowed range [−60, 60] ft.
    use_generated : bool or None
        Evaluate with the generated straight-line code (only for ``variant="paper"``);
        None (default) uses it whenever the variant is ``"paper"``.
    """

    def __init__(self, variant: str = "paper", ruddervator_dihedral_deg: float = 45.0,
                 x_cg_ft: float = 0.0, use_generated: bool | None = None):
        if not (0.0 < ruddervator_dihedral_deg < 90.0):
            raise ValueError(
                f"ruddervator_dihedral_deg = {ruddervator_dihedral_deg!r} must be in (0, 90)")
        if not (-60.0 <= x_cg_ft <= 60.0):
            raise ValueError(f"x_cg_ft = {x_cg_ft!r} must be in [-60, 60] ft")
        self.variant = variant
        if use_generated is None:
            use_generated = variant == "paper"
        if use_generated and variant != "paper":
            raise ValueError(f"use_generated is only available for variant 'paper', not {variant!r}")
        self.use_generated = bool(use_generated)
        self.terms = load_terms(variant)
        self.tables = compile_tables(self.terms)
        self.ruddervator_dihedral_deg = float(ruddervator_dihedral_deg)
        g = math.radians(ruddervator_dihedral_deg)
        self.cos_g = math.cos(g)
        self.sin_g = math.sin(g)
        self.x_cg_ft = float(x_cg_ft)
        self._out = np.empty(6)
        self._jac = np.empty((6, 4))
        self._S = np.empty(N_SLOTS)
        self._work = np.empty(N_WORK)

    @property
    def n_terms(self) -> int:
        """Number of compiled polynomial terms (972 for ``as_coded``)."""
        return int(self.tables.coef.size)

    def _eval(self, mach, alpha_rad, beta_rad, p_rps, q_rps, r_rps, V_fps, delta_rad):
        if not (mach >= 0.0):
            raise ValueError(f"mach = {mach!r} must be >= 0")
        if not (V_fps > 0.0):
            raise ValueError(f"V_fps = {V_fps!r} must be > 0")
        d = np.asarray(delta_rad, dtype=float).reshape(-1)
        if d.size != 4:
            raise ValueError(f"delta_rad must have 4 entries [δf,r, δf,l, δt,r, δt,l], got {d.size}")
        t = self.tables
        aero_kernel(t.coef, t.slot, t.p_alpha, t.p_mach, t.p_clbv, t.bounds, float(mach),
                    float(alpha_rad), float(beta_rad), float(p_rps), float(q_rps),
                    float(r_rps), float(V_fps), d[0], d[1], d[2], d[3], self.cos_g,
                    self.sin_g, self.x_cg_ft, True, self.use_generated, self._out, self._jac, self._S, self._work)

    def coefficients(self, mach: float, alpha_rad: float, beta_rad: float, p_rps: float,
                     q_rps: float, r_rps: float, V_fps: float,
                     delta_rad) -> AeroCoefficients:
        """Total coefficients at one flight condition.

        Parameters
        ----------
        mach : float
            Free-stream Mach number (≥ 0).
        alpha_rad, beta_rad : float
            Angle of attack and sideslip, rad.
        p_rps, q_rps, r_rps : float
            Body roll, pitch, yaw rates, rad/s.
        V_fps : float
            True airspeed, ft/s (> 0), for the rate nondimensionalisation.
        delta_rad : array_like, shape (4,)
            [δf,r, δf,l, δt,r, δt,l], rad, positive trailing edge down.

        Returns
        -------
        AeroCoefficients
        """
        self._eval(mach, alpha_rad, beta_rad, p_rps, q_rps, r_rps, V_fps, delta_rad)
        return AeroCoefficients(*(float(v) for v in self._out))

    def control_derivatives(self, mach, alpha_rad, beta_rad, p_rps, q_rps, r_rps, V_fps,
                            delta_rad) -> np.ndarray:
        """∂[CL, CD, CY, Cl, Cm, Cn]/∂δ, shape (6, 4), per rad (exact, from the polynomials)."""
        self._eval(mach, alpha_rad, beta_rad, p_rps, q_rps, r_rps, V_fps, delta_rad)
        return self._jac.copy()

    def moment_effectiveness(self, mach, alpha_rad, beta_rad, p_rps, q_rps, r_rps, V_fps,
                             delta_rad) -> np.ndarray:
        """Control effectiveness H of eq. (1.42), shape (3, 4), ft/rad.

        Rows [b·∂Cl/∂δ, c̄·∂Cm/∂δ, b·∂Cn/∂δ]; columns δf,r, δf,l, δt,r, δt,l.
        """
        j = self.control_derivatives(mach, alpha_rad, beta_rad, p_rps, q_rps, r_rps, V_fps,
                                     delta_rad)
        return np.array([B_REF_FT * j[3], C_REF_FT * j[4], B_REF_FT * j[5]])
