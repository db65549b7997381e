"""Assumed (design) model of the F-16 rate dynamics for the sampled-data NDI law, section 7.5.1.

The sampled-data law (7.13) needs an assumed model of the controlled outputs
y = C x = [p, q, r] in the control-affine form (7.4), ``ydot = C f(x) + C Lambda g(x) u`` with
``u = [delta_a, delta_e, delta_r]`` (the order of the Adams-Bashforth output equation in
7.5.1). Section 7.5.1 builds it from the rigid-body moment equations with *estimated*
inertias (Ix + 10, Iy + 20, Iz + 20, Ixz + 5 slug ft^2 in experiment E10) and constant-
coefficient polynomials for the moment coefficients:

    Cl_hat = TL1 beta + TL2 (b/2VT) p + TL3 (b/2VT) r + TL4 da + TL5 dr
    Cm_hat = TM1 + TM2 alpha + (cbar/2VT) q (TM3 + TM4 alpha + TM5 alpha^2 + TM6 alpha^3)
             + TM7 alpha^4 + de (TM8 + TM9 alpha^2 + TM10 alpha^3)
    Cn_hat = TN1 beta + TN2 (b/2VT) p + TN3 (b/2VT) r + TN4 beta^2 + TN5 beta^3
             + TN6 da + TN7 dr

"The nonlinear coefficients associated with the control effectors made up the matrix
C Lambda_hat g(x) while the remaining terms were included in C f_hat(x)": ``Cf_hat`` is the
moment-equation right-hand side with the control terms of the polynomials removed, ``Cg`` the
derivative of it with respect to (da, de, dr).

Deviations and choices (the dissertation gives no numbers, it cites [74]):

* The printed Cl_hat has "TL3 b/(2VT)" with no rate; it is read as ``TL3 (b/2VT) r``, which
  is also what the basis b(x) of 7.5.1 contains.
* The printed q-dot equation divides the pitching moment by Ix; it is taken as Iy (a typo:
  the moment equations are the textbook ones).
* The Theta_hat are fitted here by least squares to the *total* Stevens & Lewis moment
  coefficients about the actual c.g. (``F16Model.aero_coefficients``, including the c.g.
  shift and rate damping) on random samples of an envelope around the E10 flight
  (``E10_ENVELOPE``; an assumption, stated there).
* alpha, beta and the surface deflections enter the polynomials in **radians**; Theta_hat
  are per radian.
* The rotor angular momentum hx is kept in the assumed model, as in the 7.5.1 equations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ghv_ros.models.f16.state import ALPHA, BETA, H, P, Q, R, VT

from .model import DEG2RAD, F16Model, moment_constants_from_inertia

#: E10 inertia-estimate errors (Ix, Iy, Iz, Ixz), slug ft^2 (section 7.5.1).
E10_INERTIA_ERRORS = (10.0, 20.0, 20.0, 5.0)

#: Sampling envelope of the fit (radians, rad/s, ft/s). E10 trims at VT = 750 ft/s,
#: h = 20 000 ft (alpha about 1.8 deg) and flies a roll-rate doublet and a pitch-rate step;
#: the ranges below cover that manoeuvre with margin (they are this project's assumption,
#: the dissertation does not give them). Surfaces span their full travel.
E10_ENVELOPE = {
    "alpha_rad": (-5.0 * DEG2RAD, 15.0 * DEG2RAD),
    "beta_rad": (-5.0 * DEG2RAD, 5.0 * DEG2RAD),
    "p_rad_s": (-1.5, 1.5),
    "q_rad_s": (-0.5, 0.5),
    "r_rad_s": (-0.5, 0.5),
    "elevator_rad": (-25.0 * DEG2RAD, 25.0 * DEG2RAD),
    "aileron_rad": (-21.5 * DEG2RAD, 21.5 * DEG2RAD),
    "rudder_rad": (-30.0 * DEG2RAD, 30.0 * DEG2RAD),
    "VT_ft_s": (650.0, 850.0),
}

CL_TERMS = ("beta", "b2V_p", "b2V_r", "da", "dr")
CM_TERMS = ("1", "alpha", "c2V_q", "c2V_alpha_q", "c2V_alpha2_q", "c2V_alpha3_q", "alpha4",
            "de", "alpha2_de", "alpha3_de")
CN_TERMS = ("beta", "b2V_p", "b2V_r", "beta2", "beta3", "da", "dr")

#: Basis b(x) of eq. (7.15) as listed in section 7.5.1 (16 entries).
BASIS_NAMES = ("beta", "b2V_p", "b2V_r", "1", "alpha", "c2V_q", "c2V_alpha_q", "c2V_alpha2_q",
               "c2V_alpha3_q", "alpha4", "beta2", "beta3", "pr", "pq", "qr", "r2_minus_p2")


def cl_regressors(alpha, beta, p, q, r, vt, de, da, dr, b, cbar):
    """Rows of the Cl_hat polynomial (arrays broadcast), shape (..., 5)."""
    k = b / (2.0 * vt)
    return np.stack(np.broadcast_arrays(beta, k * p, k * r, da, dr), axis=-1)


def cm_regressors(alpha, beta, p, q, r, vt, de, da, dr, b, cbar):
    """Rows of the Cm_hat polynomial, shape (..., 10)."""
    cq = cbar / (2.0 * vt) * q
    a2 = alpha * alpha
    a3 = a2 * alpha
    one = np.ones_like(np.asarray(alpha, dtype=float))
    return np.stack(np.broadcast_arrays(one, alpha, cq, cq * alpha, cq * a2, cq * a3, a2 * a2,
                                        de, a2 * de, a3 * de), axis=-1)


def cn_regressors(alpha, beta, p, q, r, vt, de, da, dr, b, cbar):
    """Rows of the Cn_hat polynomial, shape (..., 7)."""
    k = b / (2.0 * vt)
    return np.stack(np.broadcast_arrays(beta, k * p, k * r, beta * beta, beta ** 3, da, dr),
                    axis=-1)


@dataclass
class FitResult:
    """Least-squares Theta_hat and fit quality.

    Attributes
    ----------
    theta_l, theta_m, theta_n : ndarray (5,), (10,), (7,)
        Coefficients of Cl_hat, Cm_hat, Cn_hat (per radian), ordered as ``CL_TERMS`` etc.
    rms : dict
        RMS residual of each coefficient fit (non-dimensional), keys "Cl", "Cm", "Cn".
    r2 : dict
        Coefficient of determination R^2, same keys.
    n_samples : int
    xcg : float
    envelope : dict
    """

    theta_l: np.ndarray
    theta_m: np.ndarray
    theta_n: np.ndarray
    rms: dict
    r2: dict
    n_samples: int
    xcg: float
    envelope: dict


def sample_envelope(envelope: dict, n: int, seed: int = 0) -> dict:
    """Uniform random samples of each envelope variable, dict of arrays (n,)."""
    rng = np.random.default_rng(seed)
    out = {}
    for key in E10_ENVELOPE:
        if key not in envelope:
            raise ValueError(f"envelope misses {key!r}; needs {tuple(E10_ENVELOPE)}")
        lo, hi = envelope[key]
        if not lo <= hi:
            raise ValueError(f"envelope[{key!r}] must satisfy low <= high, got {(lo, hi)}")
        out[key] = rng.uniform(lo, hi, n)
    return out


def fit_assumed_coefficients(model: F16Model, envelope: dict | None = None,
                             n_samples: int = 20000, seed: int = 0) -> FitResult:
    """Fit Theta_hat of section 7.5.1 to the model's moment-coefficient tables.

    Parameters
    ----------
    model : F16Model
        Truth model (its c.g. is the one the coefficients refer to; E10 uses xcg = 0.25).
    envelope : dict, optional
        Ranges ``(low, high)`` for every key of ``E10_ENVELOPE`` (default that envelope).
    n_samples : int
        Number of random samples (>= 100).
    seed : int
        Seed of the sampler (the fit is deterministic for a given seed).
    """
    if n_samples < 100:
        raise ValueError(f"n_samples must be >= 100, got {n_samples}")
    env = dict(E10_ENVELOPE if envelope is None else envelope)
    s = sample_envelope(env, n_samples, seed)
    alpha, beta = s["alpha_rad"], s["beta_rad"]
    p, q, r, vt = s["p_rad_s"], s["q_rad_s"], s["r_rad_s"], s["VT_ft_s"]
    de, da, dr = s["elevator_rad"], s["aileron_rad"], s["rudder_rad"]
    coeffs = np.empty((n_samples, 3))
    for i in range(n_samples):
        x = [vt[i], alpha[i], beta[i], 0.0, 0.0, 0.0, p[i], q[i], r[i], 0.0, 0.0, 20000.0, 50.0]
        c = model.aero_coefficients(x, [0.5, de[i], da[i], dr[i]])
        coeffs[i] = (c[3], c[4], c[5])
    args = (alpha, beta, p, q, r, vt, de, da, dr, model.b_ft, model.cbar_ft)
    thetas, rms, r2 = [], {}, {}
    for name, reg, y in (("Cl", cl_regressors, coeffs[:, 0]), ("Cm", cm_regressors, coeffs[:, 1]),
                         ("Cn", cn_regressors, coeffs[:, 2])):
        A = reg(*args)
        th, *_ = np.linalg.lstsq(A, y, rcond=None)
        res = y - A @ th
        rms[name] = float(np.sqrt(np.mean(res ** 2)))
        r2[name] = float(1.0 - np.sum(res ** 2) / np.sum((y - y.mean()) ** 2))
        thetas.append(th)
    return FitResult(theta_l=thetas[0], theta_m=thetas[1], theta_n=thetas[2], rms=rms, r2=r2,
                     n_samples=n_samples, xcg=model.xcg, envelope=env)


class F16AssumedModel:
    """``C f_hat(x)`` and ``C g(x)`` of the F-16 rate dynamics (sections 7.2.2 and 7.5.1).

    Parameters
    ----------
    model : F16Model, optional
        Truth model supplying geometry, true inertias, hx, atmosphere and (for the fit) the
        tables; default ``F16Model(xcg=0.25)`` as in E10.
    inertia_errors : sequence of 4 floats
        Additive errors (Ix, Iy, Iz, Ixz) of the inertia estimate, slug ft^2; default the E10
        values (+10, +20, +20, +5).
    fit : FitResult, optional
        Theta_hat to use; default ``fit_assumed_coefficients(model)``.

    Notes
    -----
    ``Cf_hat(x)`` (shape (3,), rad/s^2) and ``Cg(x)`` (shape (3, 3), rad/s^2 per rad,
    columns delta_a, delta_e, delta_r) satisfy, for the assumed model,
    ``[pdot, qdot, rdot] = Cf_hat(x) + Cg(x) @ [da, de, dr]``.
    """

    output_names = ("p_rad_s", "q_rad_s", "r_rad_s")
    control_names = ("aileron_rad", "elevator_rad", "rudder_rad")

    def __init__(self, model: F16Model | None = None, inertia_errors=E10_INERTIA_ERRORS,
                 fit: FitResult | None = None):
        self.model = F16Model(xcg=0.25) if model is None else model
        err = [float(v) for v in inertia_errors]
        if len(err) != 4:
            raise ValueError(f"inertia_errors must be 4 values (Ix, Iy, Iz, Ixz), got {err}")
        J = self.model.inertia
        self.inertia_errors = tuple(err)
        self.inertia_hat = {"Jxx": J["Jxx"] + err[0], "Jyy": J["Jyy"] + err[1],
                            "Jzz": J["Jzz"] + err[2], "Jxz": J["Jxz"] + err[3]}
        self.c_hat = moment_constants_from_inertia(**self.inertia_hat)
        self.fit = fit_assumed_coefficients(self.model) if fit is None else fit
        self.theta_l = np.asarray(self.fit.theta_l, dtype=float)
        self.theta_m = np.asarray(self.fit.theta_m, dtype=float)
        self.theta_n = np.asarray(self.fit.theta_n, dtype=float)
        if self.theta_l.shape != (5,) or self.theta_m.shape != (10,) or self.theta_n.shape != (7,):
            raise ValueError("fit must hold theta_l (5,), theta_m (10,), theta_n (7,)")

    # ------------------------------------------------------------------ pieces
    def _air(self, x):
        vt, h = float(x[VT]), float(x[H])
        if not vt > 0.0:
            raise ValueError(f"VT must be > 0 ft/s, got {vt}")
        _, qbar = self.model.atmosphere.adc(vt, h)
        return vt, qbar

    def moment_coefficients_hat(self, x, u_surfaces=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Polynomial ``[Cl_hat, Cm_hat, Cn_hat]`` at state x (13,) and surfaces
        ``[da, de, dr]`` (rad)."""
        m = self.model
        vt = float(x[VT])
        args = (float(x[ALPHA]), float(x[BETA]), float(x[P]), float(x[Q]), float(x[R]), vt,
                float(u_surfaces[1]), float(u_surfaces[0]), float(u_surfaces[2]), m.b_ft, m.cbar_ft)
        return np.array([cl_regressors(*args) @ self.theta_l, cm_regressors(*args) @ self.theta_m,
                         cn_regressors(*args) @ self.theta_n])

    def _rates_from_moments(self, p, q, r, L, M, N, with_gyro: bool):
        """Moment equations (textbook c-form) with the estimated inertias, rad/s^2."""
        c1, c2, c3, c4, c5, c6, c7, c8, c9 = self.c_hat
        hx = self.model.hx
        if with_gyro:
            Nq = N + hx * q
            return np.array([(c1 * r + c2 * p) * q + c3 * L + c4 * Nq,
                             (c5 * p - c7 * hx) * r + c6 * (r * r - p * p) + c7 * M,
                             (c8 * p - c2 * r) * q + c4 * L + c9 * Nq])
        return np.array([c3 * L + c4 * N, c7 * M, c4 * L + c9 * N])

    # ------------------------------------------------------------------ the law's inputs
    def Cf_hat(self, x) -> np.ndarray:
        """Assumed open-loop output dynamics ``C f_hat(x)``, shape (3,), rad/s^2.

        Rigid-body moment equations with the estimated inertias, the gyroscopic and rotor
        terms, and the non-control part of the polynomial coefficients.
        """
        vt, qbar = self._air(x)
        m = self.model
        cl, cm, cn = self.moment_coefficients_hat(x)
        qs = qbar * m.S_ft2
        return self._rates_from_moments(float(x[P]), float(x[Q]), float(x[R]),
                                        qs * m.b_ft * cl, qs * m.cbar_ft * cm, qs * m.b_ft * cn,
                                        with_gyro=True)

    def Cg(self, x) -> np.ndarray:
        """Control effectiveness ``C Lambda_hat g(x)``, shape (3, 3), rad/s^2 per rad.

        Columns: aileron, elevator, rudder (the 7.5.1 order); rows: p, q, r.
        """
        vt, qbar = self._air(x)
        m = self.model
        alpha = float(x[ALPHA])
        tl, tm, tn = self.theta_l, self.theta_m, self.theta_n
        qs = qbar * m.S_ft2
        qsb, qsc = qs * m.b_ft, qs * m.cbar_ft
        cm_de = tm[7] + tm[8] * alpha ** 2 + tm[9] * alpha ** 3
        cols = [self._rates_from_moments(0.0, 0.0, 0.0, qsb * tl[3], 0.0, qsb * tn[5], False),
                self._rates_from_moments(0.0, 0.0, 0.0, 0.0, qsc * cm_de, 0.0, False),
                self._rates_from_moments(0.0, 0.0, 0.0, qsb * tl[4], 0.0, qsb * tn[6], False)]
        return np.column_stack(cols)

    def basis(self, x) -> np.ndarray:
        """Basis ``b(x)`` of eq. (7.15) listed in section 7.5.1, shape (16,) (``BASIS_NAMES``)."""
        vt = float(x[VT])
        alpha, beta, p, q, r = (float(x[i]) for i in (ALPHA, BETA, P, Q, R))
        kb = self.model.b_ft / (2.0 * vt)
        cq = self.model.cbar_ft / (2.0 * vt) * q
        return np.array([beta, kb * p, kb * r, 1.0, alpha, cq, cq * alpha, cq * alpha ** 2,
                         cq * alpha ** 3, alpha ** 4, beta ** 2, beta ** 3,
                         p * r, p * q, q * r, r * r - p * p])

    @staticmethod
    def surfaces(u_model) -> np.ndarray:
        """``[da, de, dr]`` (rad) from a model input ``[throttle, de, da, dr]``."""
        return np.array([float(u_model[2]), float(u_model[1]), float(u_model[3])])
