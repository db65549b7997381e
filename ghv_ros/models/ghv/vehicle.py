"""GHV geometry, mass properties and propulsion (imperial units).

Geometry: the NASA Langley winged cone (TM-102610 Table I; AIAA 2005-6257 Table 1):
S = 3603 ft², b = 60 ft, c̄ = 80 ft, moment reference centre 124.01 ft aft of the nose.

Mass properties (choice and source)
-----------------------------------
The dissertation gives no mass data for its (AFRL) GHV. The winged cone weighs 300,000 lb
at take-off and 140,000 lb at engine shut-down (TM-102610 p.6, p.11). The default here is a
mid-mission weight of **200,000 lb** (6,216 slug), which trims level at α ≈ 2.4 deg at
Mach 6, 80,000 ft (the dissertation's condition; α ≈ 1-3 deg is the range its constraints
are built around), with δth ≈ 0.33. The data README (``ghv_ros/data/ghv_winged_cone``)
notes that the GHV_open inertia fits are 17-60 % above TM-102610 Fig. 33, so they are not
used: the moments of inertia are interpolated linearly in weight between the Fig. 33 values
read at 140,000 lb (Ixx = 4.3e5, Iyy = Izz = 4.2e6 slug·ft²) and at 295,000 lb (8.4e5,
8.3e6 slug·ft²), giving Ixx ≈ 5.89e5 and Iyy = Izz ≈ 5.79e6 slug·ft² at 200,000 lb.
Products of inertia are neglected as in TM-102610 (Ixz = 0, configurable). Mass is held
constant during a run (runs are ≤ 40 s; the fuel burnt, a few hundred lb, changes the
dynamics negligibly).

c.g. position (a stated departure from the winged cone): **at the moment reference centre**
(``x_cg_ft = 0``, 124.01 ft aft of the nose), so the database moments are the moments about
the c.g. The winged cone's own c.g. (the GHV_open fit ``x_cg(m) = 1.65e-10·m² − 5.57e-5·m +
7.37``, m in kg, :func:`x_cg_from_weight`: 12.06 ft aft of the reference at 200,000 lb)
makes the vehicle directionally unstable (Cn_β about the c.g. −0.066/rad against +0.040
about the reference) and leaves the two elevons and two ruddervators too little authority
for the dissertation's β manoeuvres: holding β = 4 deg takes 29 deg of surface and 6 deg is
out of reach within ±30 deg, whereas the dissertation flies 10 deg β doublets "without
violating actuator limitations" (section 2.5.1). With the c.g. at the reference, the moment
balance at β = 4, 6, 10 and 12 deg needs 7.3, 9.5, 16.0 and 18.7 deg of surface, and the
vehicle is statically stable in pitch and yaw (short period −0.147 ± 2.15j 1/s, Dutch roll
−0.205 ± 1.75j 1/s, :func:`ghv_ros.models.ghv.trim.modes`). The dissertation publishes no
c.g., so this is a modelling choice; ``x_cg_ft = x_cg_from_weight(weight_lb)`` restores the
winged cone's.

Propulsion (choice and source)
------------------------------
The published model (TM-102610 pp.11-12) gives thrust as T = C_T·q̄ with C_T tabulated
against fuel equivalence ratio, q̄ and Mach; those tables are not transcribed, and the
GHV_open ramjet polynomial gives ten times the published 330,000 lbf maximum. Chosen model:
an air-breathing engine whose thrust is proportional to dynamic pressure (captured mass flow
× velocity increment) and to the throttle command,

    T = δth · C_T,max · q̄,   capped at T_max = 330,000 lbf (AIAA 2005-6257 p.19),

with C_T,max = 100 ft² by default, i.e. 147,000 lbf at full throttle at Mach 6, 80,000 ft
(q̄ = 1474 lbf/ft²), which trims level at δth ≈ 0.38 (T ≈ D ≈ 55,600 lbf), leaving room
both ways for the VT PID. C_T,max is a modelling choice, not TM data.

Throttle input: the dissertation's control vector (eq. (1.28)) contains δth; its VT PID
outputs "the air-fuel equivalence ratio", "translated into a throttle command δth"
(section 1.4), and section 3.7.1 writes "equivalence ratio (throttle)". Here δth ∈ [0, 1] is
that throttle command, read as the fuel equivalence ratio normalised by its stoichiometric
value (δth = 1: φ = 1, full thrust); values outside [0, 1] are clipped by the plant.

The thrust acts along the body x axis through a point ``thrust_point_ft`` relative to the
c.g. (body axes, ft); its moment is M_T = r_T × F_T. The default point lies on the x axis
(no thrust moment) because no thrust-line offset is published for the winged cone.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ghv_ros.models.ghv.aero import B_REF_FT, C_REF_FT, S_REF_FT2, X_MRC_FT

#: The four control surfaces (right and left flaps, right and left tails), in the order of the
#: input vector and of every surface command on the graph.
SURFACE_NAMES = ("delta_f_r", "delta_f_l", "delta_t_r", "delta_t_l")

G0_FPS2 = 32.174049
"""Standard gravity, ft/s²."""
EARTH_RADIUS_FT = 20_925_646.3
"""Earth radius for the inverse-square gravity g = g0·(Re/(Re + h))², ft (6,378,137 m)."""
LB_PER_KG = 2.2046226218
FT_PER_M = 1.0 / 0.3048

# TM-102610 Fig. 33 (read by eye, see the data README): weight lb -> Ixx, Iyy = Izz slug·ft².
_FIG33_W_LB = (140_000.0, 295_000.0)
_FIG33_IXX = (4.3e5, 8.4e5)
_FIG33_IYY = (4.2e6, 8.3e6)


def inertia_from_weight(weight_lb: float) -> tuple[float, float, float]:
    """(Ixx, Iyy, Izz) in slug·ft² at ``weight_lb``, linear in weight through TM Fig. 33."""
    if not (_FIG33_W_LB[0] <= weight_lb <= 300_000.0):
        raise ValueError(f"weight_lb = {weight_lb!r} must be in [140000, 300000] lb")
    s = (weight_lb - _FIG33_W_LB[0]) / (_FIG33_W_LB[1] - _FIG33_W_LB[0])
    ixx = _FIG33_IXX[0] + s * (_FIG33_IXX[1] - _FIG33_IXX[0])
    iyy = _FIG33_IYY[0] + s * (_FIG33_IYY[1] - _FIG33_IYY[0])
    return ixx, iyy, iyy


def x_cg_from_weight(weight_lb: float) -> float:
    """c.g. distance aft of the moment reference centre, ft (GHV_open fit, SI inside)."""
    m_kg = weight_lb / LB_PER_KG
    return (1.65e-10 * m_kg**2 - 5.57e-5 * m_kg + 7.37) * FT_PER_M


@dataclass
class GhvVehicle:
    """Vehicle constants used by the 6-DOF plant.

    Attributes
    ----------
    weight_lb : float
        Weight at g0, lb, in [140000, 300000]; the mass is weight/g0 slug.
    Ixx, Iyy, Izz, Ixz : float or None
        Moments/product of inertia, slug·ft²; None takes the TM Fig. 33 interpolation
        (Ixz = 0).
    x_cg_ft : float or None
        c.g. aft of the moment reference centre, ft, in [-60, 60]; default 0 (at the
        reference, see the module notes); None takes the winged cone's GHV_open fit.
    ct_max_ft2 : float
        Full-throttle thrust coefficient C_T,max = T/q̄, ft², in (0, 1000].
    thrust_max_lbf : float
        Thrust cap, lbf, in (0, 330000].
    thrust_point_ft : ndarray, shape (3,)
        Thrust application point relative to the c.g., body axes, ft.
    ruddervator_dihedral_deg : float
        V-tail panel dihedral used by the aero model, deg, in (0, 90).
    unstart_drag_factor : float
        Drag multiplier while the inlet is unstarted, in [1, 3] (default 1.25: spilled
        inlet flow; section 3.7.1 gives no value, only "an increase in the magnitude of
        aerodynamic drag").
    """

    weight_lb: float = 200_000.0
    Ixx: float | None = None
    Iyy: float | None = None
    Izz: float | None = None
    Ixz: float = 0.0
    x_cg_ft: float | None = 0.0
    ct_max_ft2: float = 100.0
    thrust_max_lbf: float = 330_000.0
    thrust_point_ft: np.ndarray = field(default_factory=lambda: np.zeros(3))
    ruddervator_dihedral_deg: float = 45.0
    unstart_drag_factor: float = 1.25
    S_ft2: float = S_REF_FT2
    b_ft: float = B_REF_FT
    c_ft: float = C_REF_FT

    def __post_init__(self):
        ixx, iyy, izz = inertia_from_weight(self.weight_lb)
        self.Ixx = ixx if self.Ixx is None else float(self.Ixx)
        self.Iyy = iyy if self.Iyy is None else float(self.Iyy)
        self.Izz = izz if self.Izz is None else float(self.Izz)
        if self.x_cg_ft is None:
            self.x_cg_ft = x_cg_from_weight(self.weight_lb)
        for name in ("Ixx", "Iyy", "Izz"):
            if not (getattr(self, name) > 0.0):
                raise ValueError(f"{name} = {getattr(self, name)!r} must be > 0 slug·ft²")
        if not (self.Ixz * self.Ixz < self.Ixx * self.Izz):
            raise ValueError(f"Ixz = {self.Ixz!r} must satisfy Ixz² < Ixx·Izz")
        if not (-60.0 <= self.x_cg_ft <= 60.0):
            raise ValueError(f"x_cg_ft = {self.x_cg_ft!r} must be in [-60, 60] ft")
        if not (0.0 < self.ct_max_ft2 <= 1000.0):
            raise ValueError(f"ct_max_ft2 = {self.ct_max_ft2!r} must be in (0, 1000] ft²")
        if not (0.0 < self.thrust_max_lbf <= 330_000.0):
            raise ValueError(
                f"thrust_max_lbf = {self.thrust_max_lbf!r} must be in (0, 330000] lbf")
        self.thrust_point_ft = np.asarray(self.thrust_point_ft, dtype=float).reshape(3)
        if not (0.0 < self.ruddervator_dihedral_deg < 90.0):
            raise ValueError(f"ruddervator_dihedral_deg = {self.ruddervator_dihedral_deg!r}"
                             " must be in (0, 90)")
        if not (1.0 <= self.unstart_drag_factor <= 3.0):
            raise ValueError(
                f"unstart_drag_factor = {self.unstart_drag_factor!r} must be in [1, 3]")

    @property
    def mass_slug(self) -> float:
        """Mass, slug."""
        return self.weight_lb / G0_FPS2

    @property
    def inertia_matrix(self) -> np.ndarray:
        """Inertia matrix of eq. (1.33), shape (3, 3), slug·ft²."""
        return np.array([[self.Ixx, 0.0, -self.Ixz], [0.0, self.Iyy, 0.0],
                         [-self.Ixz, 0.0, self.Izz]])

    @property
    def x_cg_from_nose_ft(self) -> float:
        """c.g. position from the nose, ft."""
        return X_MRC_FT + self.x_cg_ft

    def thrust_lbf(self, throttle: float, qbar_psf: float) -> float:
        """Thrust magnitude T = clip(δth, 0, 1)·C_T,max·q̄, capped at T_max, lbf."""
        th = min(max(throttle, 0.0), 1.0)
        return min(th * self.ct_max_ft2 * qbar_psf, self.thrust_max_lbf)
