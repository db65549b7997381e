"""Aerodynamic table lookups of the Stevens & Lewis F-16 (textbook Appendix A).

The tables live in ``ghv_ros/data/f16_stevens_lewis/aero_tables.json`` (copied from the
shared data set, see its README). Every table axis is uniformly spaced, so a lookup is
the textbook's integer-index scheme: ``s = (x - x0)/dx``, index ``k = int(s)`` limited to
the first and last interval, fraction ``s - k`` *not* limited. That is linear
interpolation inside the data and linear extension of the end interval outside it
(rule ``LIN_EXTRAP`` of the data file); it is never clamped.

All table inputs are in degrees, as in the book. The lookups are scalar functions on
Python floats (no numpy) because the equations of motion call them about a dozen times
per derivative evaluation and numpy's per-call overhead would dominate.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

DATA_DIR = Path(__file__).resolve().parents[2] / "data" / "f16_stevens_lewis"


@lru_cache(maxsize=None)
def load_json(name: str) -> dict:
    """Load one JSON file of the F-16 data set shipped with the package.

    Parameters
    ----------
    name : str
        ``"aero_tables.json"``, ``"vehicle.json"`` or ``"validation.json"``.
    """
    path = DATA_DIR / name
    if not path.is_file():
        raise ValueError(f"F-16 data file {name!r} not found in {DATA_DIR}")
    with path.open() as fh:
        return json.load(fh)


class UniformAxis:
    """A uniformly spaced breakpoint axis with the textbook's index arithmetic.

    Parameters
    ----------
    values : sequence of float
        Breakpoints, strictly increasing with constant spacing (checked to 1e-9 relative).
    name : str
        Axis name used in error messages.
    """

    __slots__ = ("name", "x0", "dx", "inv_dx", "n", "kmax")

    def __init__(self, values, name: str = "axis"):
        vals = [float(v) for v in values]
        if len(vals) < 2:
            raise ValueError(f"axis {name!r} needs at least 2 breakpoints, got {len(vals)}")
        dx = vals[1] - vals[0]
        if dx <= 0.0:
            raise ValueError(f"axis {name!r} must be strictly increasing")
        for a, b in zip(vals, vals[1:]):
            if abs((b - a) - dx) > 1e-9 * abs(dx):
                raise ValueError(f"axis {name!r} must be uniformly spaced (spacing {dx})")
        self.name = name
        self.x0 = vals[0]
        self.dx = dx
        self.inv_dx = 1.0 / dx
        self.n = len(vals)
        self.kmax = self.n - 2  # last usable interval start index

    def locate(self, x: float) -> tuple[int, float]:
        """Interval index ``k`` (limited to ``0..n-2``) and unlimited fraction of ``x``."""
        s = (x - self.x0) * self.inv_dx
        k = int(s)  # truncation; negative s ends up at k <= 0 and is limited to 0 below
        if k < 0:
            k = 0
        elif k > self.kmax:
            k = self.kmax
        return k, s - k

    @property
    def breakpoints(self) -> list[float]:
        return [self.x0 + i * self.dx for i in range(self.n)]


class Table1D:
    """``y(x)`` on a uniform axis, LIN_EXTRAP."""

    __slots__ = ("axis", "values")

    def __init__(self, axis: UniformAxis, values):
        vals = [float(v) for v in values]
        if len(vals) != axis.n:
            raise ValueError(f"table on {axis.name!r} needs {axis.n} values, got {len(vals)}")
        self.axis = axis
        self.values = vals

    def __call__(self, x: float) -> float:
        k, f = self.axis.locate(x)
        v = self.values
        return v[k] + f * (v[k + 1] - v[k])


class Table2D:
    """``y(r, c)`` stored as ``values[i][j]`` (row axis ``i``, column axis ``j``), LIN_EXTRAP.

    Bilinear interpolation with the end intervals extended in both directions, which equals
    the textbook's two successive linear interpolations.
    """

    __slots__ = ("row_axis", "col_axis", "values")

    def __init__(self, row_axis: UniformAxis, col_axis: UniformAxis, values):
        rows = [[float(v) for v in row] for row in values]
        if len(rows) != row_axis.n or any(len(r) != col_axis.n for r in rows):
            raise ValueError(
                f"table must be {row_axis.n} x {col_axis.n} "
                f"({row_axis.name} x {col_axis.name})"
            )
        self.row_axis = row_axis
        self.col_axis = col_axis
        self.values = rows

    def __call__(self, r: float, c: float) -> float:
        i, fr = self.row_axis.locate(r)
        j, fc = self.col_axis.locate(c)
        v0 = self.values[i]
        v1 = self.values[i + 1]
        a = v0[j] + fc * (v0[j + 1] - v0[j])
        b = v1[j] + fc * (v1[j + 1] - v1[j])
        return a + fr * (b - a)


class AeroTables:
    """The aerodynamic data of the textbook model, as callables with degree inputs.

    Attributes are named after the textbook functions (``CX(ALPHA, EL)`` etc.); every
    angle argument is in degrees. See ``aero_tables.json`` for the build-up rules.
    """

    DAMP_NAMES = ("CXq", "CYr", "CYp", "CZq", "Clr", "Clp", "Cmq", "Cnr", "Cnp")

    def __init__(self, data: dict | None = None):
        d = load_json("aero_tables.json") if data is None else data
        ax = d["axes"]
        self.alpha_axis = UniformAxis(ax["alpha_deg"]["values"], "alpha_deg")
        self.el_axis = UniformAxis(ax["elevator_deg"]["values"], "elevator_deg")
        self.abs_beta_axis = UniformAxis(ax["abs_beta_deg"]["values"], "abs_beta_deg")
        self.beta_axis = UniformAxis(ax["beta_deg"]["values"], "beta_deg")
        t = d["tables"]
        self.cx_table = Table2D(self.el_axis, self.alpha_axis, t["CX"]["values"])
        self.cm_table = Table2D(self.el_axis, self.alpha_axis, t["CM"]["values"])
        self.cz_alpha = Table1D(self.alpha_axis, t["CZ_alpha"]["values"])
        self.cl_table = Table2D(self.abs_beta_axis, self.alpha_axis, t["CL_roll"]["values"])
        self.cn_table = Table2D(self.abs_beta_axis, self.alpha_axis, t["CN_yaw"]["values"])
        self.dlda = Table2D(self.beta_axis, self.alpha_axis, t["DLDA"]["values"])
        self.dldr = Table2D(self.beta_axis, self.alpha_axis, t["DLDR"]["values"])
        self.dnda = Table2D(self.beta_axis, self.alpha_axis, t["DNDA"]["values"])
        self.dndr = Table2D(self.beta_axis, self.alpha_axis, t["DNDR"]["values"])
        dv = t["DAMP"]["values"]
        self.damp_tables = tuple(Table1D(self.alpha_axis, dv[n]) for n in self.DAMP_NAMES)
        # Damping as one 9-column table: one index computation per evaluation.
        self._damp_cols = [[dv[n][j] for n in self.DAMP_NAMES] for j in range(self.alpha_axis.n)]
        cy = t["CY"]["coefficients"]
        self.cy_beta = float(cy["per_beta_deg"])
        self.cy_ail = float(cy["aileron_full_scale"]) / float(cy["aileron_normaliser_deg"])
        self.cy_rdr = float(cy["rudder_full_scale"]) / float(cy["rudder_normaliser_deg"])

    # --- textbook functions (degrees in) -------------------------------------------------
    def CX(self, alpha_deg: float, el_deg: float) -> float:
        """Basic body-x force coefficient CX(alpha, el)."""
        return self.cx_table(el_deg, alpha_deg)

    def CY(self, beta_deg: float, ail_deg: float, rdr_deg: float) -> float:
        """Side-force coefficient: -0.02 beta + 0.021 ail/20 + 0.086 rdr/30."""
        return self.cy_beta * beta_deg + self.cy_ail * ail_deg + self.cy_rdr * rdr_deg

    def CZ(self, alpha_deg: float, beta_deg: float, el_deg: float) -> float:
        """Body-z force coefficient: CZ_alpha (1 - (beta/57.3)^2) - 0.19 el/25."""
        b = beta_deg / 57.3
        return self.cz_alpha(alpha_deg) * (1.0 - b * b) - 0.19 * (el_deg / 25.0)

    def CM(self, alpha_deg: float, el_deg: float) -> float:
        """Basic pitching-moment coefficient about xcgr."""
        return self.cm_table(el_deg, alpha_deg)

    def CL(self, alpha_deg: float, beta_deg: float) -> float:
        """Basic rolling-moment coefficient, odd in beta (table against |beta|)."""
        v = self.cl_table(abs(beta_deg), alpha_deg)
        return v if beta_deg > 0.0 else (-v if beta_deg < 0.0 else 0.0)

    def CN(self, alpha_deg: float, beta_deg: float) -> float:
        """Basic yawing-moment coefficient, odd in beta (table against |beta|)."""
        v = self.cn_table(abs(beta_deg), alpha_deg)
        return v if beta_deg > 0.0 else (-v if beta_deg < 0.0 else 0.0)

    def DLDA(self, alpha_deg: float, beta_deg: float) -> float:
        return self.dlda(beta_deg, alpha_deg)

    def DLDR(self, alpha_deg: float, beta_deg: float) -> float:
        return self.dldr(beta_deg, alpha_deg)

    def DNDA(self, alpha_deg: float, beta_deg: float) -> float:
        return self.dnda(beta_deg, alpha_deg)

    def DNDR(self, alpha_deg: float, beta_deg: float) -> float:
        return self.dndr(beta_deg, alpha_deg)

    def damping(self, alpha_deg: float) -> list[float]:
        """The nine damping derivatives at ``alpha_deg``, in the order of ``DAMP_NAMES``."""
        k, f = self.alpha_axis.locate(alpha_deg)
        a = self._damp_cols[k]
        b = self._damp_cols[k + 1]
        return [a[i] + f * (b[i] - a[i]) for i in range(9)]


def bilinear_cells(*tables: Table2D) -> list[tuple]:
    """Per-cell bilinear coefficients of tables that share both axes, for fast evaluation.

    For cell ``(i, j)`` (stored flat at ``i*(ncol-1) + j``) and each table in order, the
    tuple holds ``(v00, v10 - v00, v01 - v00, v11 - v10 - v01 + v00)`` so that the table value
    at fractions ``(fi, fj)`` is ``a + fi*b + fj*(c + fi*d)``: the same bilinear function as
    ``Table2D.__call__`` (equal up to rounding), with one list index per table group.
    """
    t0 = tables[0]
    for t in tables[1:]:
        if t.row_axis is not t0.row_axis or t.col_axis is not t0.col_axis:
            raise ValueError("bilinear_cells needs tables on the same axes")
    cells = []
    for i in range(t0.row_axis.n - 1):
        for j in range(t0.col_axis.n - 1):
            cell = []
            for t in tables:
                v = t.values
                v00, v01, v10, v11 = v[i][j], v[i][j + 1], v[i + 1][j], v[i + 1][j + 1]
                cell += [v00, v10 - v00, v01 - v00, v11 - v10 - v01 + v00]
            cells.append(tuple(cell))
    return cells


def linear_cells(*tables: Table1D) -> list[tuple]:
    """Per-interval ``(v0, v1 - v0)`` pairs of 1-D tables on a shared axis, concatenated."""
    t0 = tables[0]
    for t in tables[1:]:
        if t.axis is not t0.axis:
            raise ValueError("linear_cells needs tables on the same axis")
    cells = []
    for j in range(t0.axis.n - 1):
        cell = []
        for t in tables:
            cell += [t.values[j], t.values[j + 1] - t.values[j]]
        cells.append(tuple(cell))
    return cells
