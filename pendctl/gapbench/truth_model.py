"""The truth simulator's right-hand side: the planar dumbbell with every truth effect,
integrated by DOP853 piece by piece between the wind samples (:func:`_integrate`).

Vector form
-----------
Planar vectors are complex numbers, ``n1 -> 1`` and ``n3 -> 1j`` (down), so that
``b1 = sin(theta) + 1j cos(theta)`` (canopy P_C to capsule P_L) and ``b3 = 1j * b1``.
The rigid dumbbell is written as two particles held at distance L:

* the canopy carries its weight ``W_C n3`` and the aerodynamic force
  ``F_C = -A_x b1 + A_z b3``; the capsule its weight ``W_L n3`` (and, with
  ``capsule_drag``, ``F_L``);
* the centre of mass moves with ``(F_C + F_L + (W_C + W_L) n3) / (m_C + m_L)`` (Eq. 1);
* the line turns with the b3-component of the particles' relative acceleration,
  ``-L theta_ddot = b3 . (a_L - a_C)``, the riser tension (along b1) dropping out; this
  is Eq. 2 (``W_L = m_L g``);
* the canopy's air velocity is ``v_C = v_CM - W + R_C theta_dot b3`` with R_C = L - R_L
  (Table 1), ``alpha = theta - atan2(v_C . n1, v_C . n3)``, ``q = rho |v_C|^2 / 2``.

Neither particle's lever arm enters the turning equation, so Table 1's R_L, which does
not follow from the masses (erratum E1), only sets the point where the canopy meets the
air. The elastic riser keeps that: its two particles sit at the mass-centre arms and the
aerodynamic reference point lies on the CM-canopy line at R_C from the CM, so a stiff
riser tends to the rigid model.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from ..params import G_FTPS2, Parameters
from .effects import _SECH2_ONE
from .truth_spatial import realise_out_of_plane

__all__ = ["icao_density_ratio"]

_M_PER_FT = 0.3048
# Time tolerance when sorting output samples into integration pieces, s.
_T_TOL = 1e-9


# ------------------------------------------------------------------------- atmosphere
_DENSITY_TABLE: tuple | None = None


def _density_ratio_table():
    """rho_ICAO(h) / rho_ICAO(0) on a 20-ft grid from -2,000 to 60,000 ft (ambiance)."""
    global _DENSITY_TABLE
    if _DENSITY_TABLE is None:
        from ambiance import Atmosphere

        h_ft = np.arange(-2000.0, 60000.0 + 20.0, 20.0)
        rho = np.asarray(Atmosphere(h_ft * _M_PER_FT).density, dtype=float)
        rho0 = float(Atmosphere(0.0).density[0])
        _DENSITY_TABLE = (float(h_ft[0]), 20.0, rho / rho0)
    return _DENSITY_TABLE


def icao_density_ratio(altitude_ft):
    """rho/rho(sea level) of the ICAO standard atmosphere (``ambiance``), array or scalar."""
    h0, dh, table = _density_ratio_table()
    return np.interp(np.asarray(altitude_ft, dtype=float), h0 + dh * np.arange(table.size), table)


# ------------------------------------------------------------------------------ model
def _dot(a: complex, b: complex) -> float:
    return a.real * b.real + a.imag * b.imag


class _TruthModel:
    """Prepared right-hand side of one truth flight (constants, settings, realisation)."""

    def __init__(self, params, settings, realisation, wind, wind_perp, altitude0_ft, duration_s):
        p = params
        self.p = p
        self.settings = settings
        self.wind = wind
        self.wind_perp = np.zeros_like(wind.time_s) if wind_perp is None else wind_perp
        self.h0 = float(altitude0_ft)
        self.duration = float(duration_s)
        self.m_C, self.m_L = p.m_C_slug, p.m_L_slug
        self.m = self.m_C + self.m_L
        self.L, self.R_C, self.R_L = p.L_ft, p.R_C_ft, p.R_L_ft
        self.W_C, self.W_L = p.W_C_lbf, p.W_L_lbf
        self.nS = p.n_chutes * p.S_ref_ft2
        self.rho = p.rho_slug_ft3
        self.buoyancy = self.m_C * G_FTPS2 - self.W_C  # entrapped air: mass without weight
        on = settings.__contains__

        # density
        self.density_factor = (
            settings["density_altitude"]["density_altitude_factor"]
            if on("density_altitude")
            else 0.0
        )
        if self.density_factor:
            self._dens = _density_ratio_table()

        # aerodynamics: Eq. 5, the static C_N (cubic or database shape), C_Nadot(alpha)
        self.ca0 = p.CA0 - 0.5 * p.CA_alpha * p.alpha_o
        self.ca2 = 0.5 * p.CA_alpha / p.alpha_o
        self.cn_shape = on("cn_shape")
        if self.cn_shape:
            s = settings["cn_shape"]
            a = p.alpha_o * s["alpha_o_ratio"]
            g0 = 0.5 * p.CN_alpha / a**2  # keeps the cubic's slope -C_N_alpha/2 at 0
            ga = 0.5 * p.CN_alpha * s["slope_ratio"] / a**2  # slope 2 a^2 g(a) at alpha = a
            self.cn_a = a
            self.cn_ginf = (ga - _SECH2_ONE * g0) / (1.0 - _SECH2_ONE)
            self.cn_gdip = g0 - self.cn_ginf
        self.cn3 = 0.5 * p.CN_alpha / p.alpha_o**2
        self.ao2 = p.alpha_o**2
        self.cnad = p.CN_alphadot
        self.damping_alpha = on("damping_alpha")
        if self.damping_alpha:
            s = settings["damping_alpha"]
            self.dip_depth = s["dip_depth"]
            self.dip_w = s["dip_width_ratio"] * p.alpha_o

        # drag-area law: inflation at the start, breathing
        self.fill = on("initial_conditions")
        if self.fill:
            s = settings["initial_conditions"]
            self.fill_time = s["fill_time_s"]
            self.fill_f0 = s["initial_area_fraction"]
        self.breathing = on("canopy_breathing")
        if self.breathing:
            self.breath_a = settings["canopy_breathing"]["amplitude"]
            self.breath_w = 2.0 * math.pi * realisation["canopy_breathing"]["frequency_hz"]
            self.breath_phase = realisation["canopy_breathing"]["phase_rad"]

        self.vertical_wind = on("vertical_wind")
        if self.vertical_wind:
            r = realisation["vertical_wind"]
            self.vw = tuple(
                zip(r["amplitude_fps"], 2.0 * np.pi / np.asarray(r["period_s"]), r["phase_rad"],
                    strict=True)
            )  # fmt: skip

        self.cds_L = settings["capsule_drag"]["CDS_capsule_ft2"] if on("capsule_drag") else 0.0

        self.apparent = on("apparent_mass")
        if self.apparent:
            s = settings["apparent_mass"]
            self.m_n = s["normal_mass_ratio"] * self.m_C
            self.m_a = s["axial_to_normal"] * self.m_n

        self.riser = on("riser_elasticity")
        # Mass-centre arms (erratum E1: Table 1's R_L is not m_C L / m).
        self.Rbar_C = self.m_L * self.L / self.m
        self.Rbar_L = self.m_C * self.L / self.m
        if self.riser:
            s = settings["riser_elasticity"]
            mu = self.m_C * self.m_L / self.m  # reduced mass of the stretch mode
            omega = 2.0 * math.pi * s["bounce_hz"]
            self.k_riser = mu * omega**2
            self.c_riser = 2.0 * s["damping_ratio"] * math.sqrt(self.k_riser * mu)
            self.l_rest = self.L - self.W_L / self.k_riser  # length L under the capsule's weight
            # aerodynamic reference point on the CM-canopy line, at R_C from the CM
            self.lam = self.R_C / self.Rbar_C

        self.lag = on("aero_lag")
        if self.lag:
            self.lag_tau = 0.5 * settings["aero_lag"]["time_constant_s"]
            self.lag_share = settings["aero_lag"]["lagged_fraction"]

        self.oop = on("transverse_swing")
        if self.oop:
            s = settings["transverse_swing"]
            self.cn_phi = s["transverse_CN_slope"]
            self.cross_share = s["cross_wind_share"]
            self.yaw_rate = math.radians(s["yaw_deg"]) / self.duration

        self.n_mech = 8 if self.riser else 6
        self.i_lag = self.n_mech
        self.i_oop = self.n_mech + (2 if self.lag else 0)
        self.n_states = self.i_oop + (3 if self.oop else 0)
        self._seg = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        self.frozen_lag = False

    # ---------------------------------------------------------------- environment
    def set_piece(self, a: float, b: float) -> None:
        """Winds on [a, b] as value + slope (the piece lies between two wind samples)."""
        wt = self.wind.time_s
        ta, tb = (a, b) if b > a else (a, a + 1.0)
        wx = np.interp([ta, tb], wt, self.wind.wind_plane_fps)
        wz = np.interp([ta, tb], wt, self.wind.wind_down_fps)
        wp = np.interp([ta, tb], wt, self.wind_perp)
        span = tb - ta
        self._seg = (
            a,
            wx[0], (wx[1] - wx[0]) / span,
            wz[0], (wz[1] - wz[0]) / span,
            wp[0], (wp[1] - wp[0]) / span,
        )  # fmt: skip

    def psi(self, t):
        """Yaw of the swing plane from the recorded plane, rad (transverse_swing)."""
        return self.yaw_rate * np.clip(t, 0.0, self.duration)

    def air(self, t: float):
        """(W_x, W_z, W_perp) of the swing plane at t: known winds + the unmeasured W_z."""
        a, wx, sx, wz, sz, wp, sp = self._seg
        dt = t - a
        wx += sx * dt
        wz += sz * dt
        wp += sp * dt
        if self.vertical_wind:
            wz += self.unmeasured_wz(t)
        if self.oop:
            psi = self.yaw_rate * min(max(t, 0.0), self.duration)
            c, s = math.cos(psi), math.sin(psi)
            wx, wp = c * wx + s * wp, self.cross_share * (c * wp - s * wx)
        return wx, wz, wp

    def unmeasured_wz(self, t: float) -> float:
        return sum(a * math.sin(w * t + ph) for a, w, ph in self.vw)

    def area_factor(self, t: float) -> float:
        f = 1.0
        if self.fill:
            x = min(max(t / self.fill_time, 0.0), 1.0)
            f = self.fill_f0 + (1.0 - self.fill_f0) * x**3 * (10.0 + x * (6.0 * x - 15.0))
        if self.breathing:
            f *= 1.0 + self.breath_a * math.sin(self.breath_w * t + self.breath_phase)
        return f

    def density(self, altitude_ft: float) -> float:
        if not self.density_factor:
            return self.rho
        h0, dh, table = self._dens
        r = (self.density_factor * altitude_ft - h0) / dh
        i = min(max(int(r), 0), table.size - 2)
        f = r - i
        return self.rho * (table[i] + f * (table[i + 1] - table[i]))

    # --------------------------------------------------------------- aerodynamics
    def static_cn(self, alpha: float) -> float:
        if self.cn_shape:
            a = self.cn_a
            sech2 = 1.0 / math.cosh(alpha / a) ** 2
            return alpha * (alpha * alpha - a * a) * (self.cn_ginf + self.cn_gdip * sech2)
        return self.cn3 * (alpha * alpha - self.ao2) * alpha

    def cnadot(self, alpha: float) -> float:
        if self.damping_alpha:
            return self.cnad * (1.0 - self.dip_depth * math.exp(-((alpha / self.dip_w) ** 2)))
        return self.cnad

    def canopy_force(self, t, s, th, thd, b1, b3, v_rel, altitude_ft, phi, phid, probe):
        """(F_C, A_x, A_z,phi, C_N,qs): the in-plane aerodynamic force on the canopy as a
        complex vector, its axial part, the transverse normal force and the quasi-steady
        C_N that drives the lag."""
        vp = 0.0
        alpha_p = 0.0
        if self.oop:
            vp = s[self.i_oop] - self._wp - self.R_C * phid * math.cos(phi)
            alpha_p = phi - math.atan2(vp, v_rel.imag)
        rho = self.density(altitude_ft)
        q = 0.5 * rho * (v_rel.real**2 + v_rel.imag**2 + vp * vp)
        alpha = th - math.atan2(v_rel.real, v_rel.imag)
        nqs = self.nS * q * self.area_factor(t)
        ca = self.ca0 + self.ca2 * (alpha * alpha + alpha_p * alpha_p)
        cn_qs = self.static_cn(alpha)
        if self.lag:
            # Wagner-like: a share responds at once, the rest through the two-pole lag.
            cn = (1.0 - self.lag_share) * cn_qs + self.lag_share * s[self.i_lag + 1]
        else:
            cn = cn_qs
        a_x = nqs * ca
        a_z = -nqs * (cn - self.cnadot(alpha) * thd)
        a_zp = -nqs * self.cn_phi * alpha_p if self.oop else 0.0
        if probe is not None:
            probe.update(alpha_rad=alpha, q_psf=q, rho_slug_ft3=rho, cn_static=cn_qs,
                         cn_effective=cn, area_factor=self.area_factor(t),
                         alpha_phi_rad=alpha_p)  # fmt: skip
        return -a_x * b1 + a_z * b3, a_x, a_zp, cn_qs

    def capsule_force(self, v_rel: complex, altitude_ft: float) -> complex:
        if not self.cds_L:
            return 0j
        return -0.5 * self.density(altitude_ft) * self.cds_L * abs(v_rel) * v_rel

    # -------------------------------------------------------------------- the rhs
    def rhs(self, t, s, probe=None):
        wx, wz, self._wp = self.air(t)
        air = complex(wx, wz)
        phi = phid = 0.0
        if self.oop:
            phi, phid = s[self.i_oop + 1], s[self.i_oop + 2]
        out = np.empty(self.n_states)
        if self.riser:
            th, thd, f_c, a_x, a_zp, cn_qs, v_cm = self._riser(t, s, air, phi, phid, out, probe)
        else:
            th, thd, f_c, a_x, a_zp, cn_qs, v_cm = self._rigid(t, s, air, phi, phid, out, probe)
        if self.lag:
            c1, c2 = s[self.i_lag], s[self.i_lag + 1]
            if self.frozen_lag:
                out[self.i_lag] = out[self.i_lag + 1] = 0.0
            else:
                out[self.i_lag] = (cn_qs - c1) / self.lag_tau
                out[self.i_lag + 1] = (c1 - c2) / self.lag_tau
        if self.oop:
            # Transverse plane (n2, n3): the analogue of Eqs. 1-2 with a stable C_N slope,
            # in axes turning with the swing plane (the rotating-frame term -psi' u).
            v_y = s[self.i_oop]
            out[self.i_oop] = -(a_x * math.sin(phi) + a_zp * math.cos(phi)) / self.m - (
                self.yaw_rate * v_cm.real
            )
            out[self.i_oop + 1] = phid
            out[self.i_oop + 2] = -(self.buoyancy * math.sin(phi) - a_zp) / (self.m_C * self.L)
            if self.riser:
                out[2] += self.yaw_rate * v_y
                out[6] += self.yaw_rate * v_y
            else:
                out[2] += self.yaw_rate * v_y
        if probe is not None:
            probe.update(wind_x_fps=wx, wind_z_fps=wz, wind_perp_fps=self._wp, theta_rad=th,
                         theta_dot_rad_s=thd)  # fmt: skip
        return out

    def _rigid(self, t, s, air, phi, phid, out, probe):
        z, u, w, th, thd = s[1], s[2], s[3], s[4], s[5]
        sin_th, cos_th = math.sin(th), math.cos(th)
        b1 = complex(sin_th, cos_th)
        b3 = 1j * b1
        v_cm = complex(u, w)
        v_c = v_cm - air + self.R_C * thd * b3
        f_c, a_x, a_zp, cn_qs = self.canopy_force(
            t, s, th, thd, b1, b3, v_c, self.h0 - z + self.R_C * cos_th, phi, phid, probe
        )
        f_l = self.capsule_force(v_cm - air - self.R_L * thd * b3, self.h0 - z - self.R_L * cos_th)
        force = f_c + f_l + (self.W_C + self.W_L) * 1j
        # m_C L theta_ddot without added mass: the b3-part of the canopy's and capsule's
        # accelerations, -L theta_ddot = b3 . (a_L - a_C).
        g_rot = _dot(b3, self.W_C * 1j + f_c) - self.m_C / self.m_L * _dot(b3, self.W_L * 1j + f_l)
        if self.apparent:
            # Added-mass reaction -(m_a a_C1 b1 + m_n a_C3 b3) on the canopy, with the
            # canopy's acceleration a_C = a_CM + R_C theta_ddot b3 + R_C theta_dot^2 b1.
            m_n, m_a, r_c = self.m_n, self.m_a, self.R_C
            a1 = (_dot(b1, force) - m_a * r_c * thd * thd) / (self.m + m_a)
            m11, m12 = self.m + m_n, m_n * r_c
            m21, m22 = m_n, self.m_C * self.L + m_n * r_c
            f3 = _dot(b3, force)
            det = m11 * m22 - m12 * m21
            a3 = (f3 * m22 - m12 * g_rot) / det
            thdd = (m11 * g_rot - m21 * f3) / det
            acc = a1 * b1 + a3 * b3
        else:
            acc = force / self.m
            thdd = g_rot / (self.m_C * self.L)
        out[0], out[1], out[2], out[3], out[4], out[5] = u, w, acc.real, acc.imag, thd, thdd
        if probe is not None:
            probe.update(tension_lbf=math.nan, stretch_ft=0.0)
        return th, thd, f_c, a_x, a_zp, cn_qs, v_cm

    def _riser(self, t, s, air, phi, phid, out, probe):
        r_c, v_c = complex(s[0], s[1]), complex(s[2], s[3])
        r_l, v_l = complex(s[4], s[5]), complex(s[6], s[7])
        d = r_l - r_c
        length = abs(d)
        b1 = d / length
        b3 = 1j * b1
        th = math.atan2(d.real, d.imag)
        dv = v_l - v_c
        length_dot = _dot(b1, dv)
        thd = -_dot(b3, dv) / length
        v_cm = (self.m_C * v_c + self.m_L * v_l) / self.m
        v_ref = v_cm + self.lam * (v_c - v_cm) - air
        f_c, a_x, a_zp, cn_qs = self.canopy_force(
            t, s, th, thd, b1, b3, v_ref, self.h0 - r_c.imag, phi, phid, probe
        )
        f_l = self.capsule_force(v_l - air, self.h0 - r_l.imag)
        tension = max(0.0, self.k_riser * (length - self.l_rest) + self.c_riser * length_dot)
        f_canopy = self.W_C * 1j + f_c + tension * b1
        if self.apparent:
            acc_c = (_dot(b1, f_canopy) / (self.m_C + self.m_a)) * b1 + (
                _dot(b3, f_canopy) / (self.m_C + self.m_n)
            ) * b3
        else:
            acc_c = f_canopy / self.m_C
        acc_l = (self.W_L * 1j + f_l - tension * b1) / self.m_L
        out[0], out[1], out[2], out[3] = v_c.real, v_c.imag, acc_c.real, acc_c.imag
        out[4], out[5], out[6], out[7] = v_l.real, v_l.imag, acc_l.real, acc_l.imag
        if probe is not None:
            probe.update(tension_lbf=tension, stretch_ft=length - self.L)
        return th, thd, f_c, a_x, a_zp, cn_qs, v_cm

    # ------------------------------------------------------------------ state maps
    def initial_vector(self, rigid_state, t0: float, realisation) -> np.ndarray:
        x, z, u, w, th, thd = (float(v) for v in rigid_state)
        y = np.zeros(self.n_states)
        if self.riser:
            b1 = complex(math.sin(th), math.cos(th))
            b3 = 1j * b1
            r, v = complex(x, z), complex(u, w)
            r_c, r_l = r - self.Rbar_C * b1, r + self.Rbar_L * b1
            v_c, v_l = v + self.Rbar_C * thd * b3, v - self.Rbar_L * thd * b3
            y[:8] = r_c.real, r_c.imag, v_c.real, v_c.imag, r_l.real, r_l.imag, v_l.real, v_l.imag
        else:
            y[:6] = x, z, u, w, th, thd
        if self.oop:
            r = realisation["transverse_swing"]
            self.set_piece(t0, t0 + 1.0)
            y[self.i_oop] = self.air(t0)[2]  # drifting with the transverse wind
            y[self.i_oop + 1] = r["phi0_rad"]
            y[self.i_oop + 2] = r["phi_dot0_rad_s"]
        if self.lag:
            self.set_piece(t0, t0 + 1.0)
            probe = {}
            self.rhs(t0, y, probe)
            y[self.i_lag] = y[self.i_lag + 1] = probe["cn_static"]
        return y

    def rigid_states(self, Y: np.ndarray) -> np.ndarray:
        """(N, 6) CM position and velocity, line angle and rate from integrated states."""
        if not self.riser:
            return Y[:, :6].copy()
        r_c, v_c = Y[:, 0] + 1j * Y[:, 1], Y[:, 2] + 1j * Y[:, 3]
        r_l, v_l = Y[:, 4] + 1j * Y[:, 5], Y[:, 6] + 1j * Y[:, 7]
        r = (self.m_C * r_c + self.m_L * r_l) / self.m
        v = (self.m_C * v_c + self.m_L * v_l) / self.m
        d, dv = r_l - r_c, v_l - v_c
        b3 = 1j * d / np.abs(d)
        th = np.arctan2(d.real, d.imag)
        thd = -(b3.real * dv.real + b3.imag * dv.imag) / np.abs(d)
        return np.column_stack([r.real, r.imag, v.real, v.imag, th, thd])

    def theta_seen(self, time_s: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """The swing angle a sensor in the recorded plane sees (before sensor effects)."""
        th = self.rigid_states(Y)[:, 4]
        if not self.oop:
            return th
        # Riser direction (tan theta, tan phi, 1) in the swing plane, turned by psi into
        # the recorded plane and projected on it.
        psi = self.psi(time_s)
        tan_phi = np.tan(Y[:, self.i_oop + 1])
        return np.arctan(np.tan(th) * np.cos(psi) - tan_phi * np.sin(psi))


# ------------------------------------------------------------------------ integration
def _integrate(model: _TruthModel, y0, t_eval, breaks, rtol):
    """DOP853 piece by piece between ``breaks``, forward or backward along ``t_eval``.

    Returns the states at ``t_eval`` (monotonic; ``t_eval[0]`` is the time of ``y0``).
    """
    t0, t_end = float(t_eval[0]), float(t_eval[-1])
    sign = 1.0 if t_end >= t0 else -1.0
    b = np.asarray(breaks, dtype=float)
    inner = np.unique(b[(sign * (b - t0) > _T_TOL) & (sign * (t_end - b) > _T_TOL)])
    pieces = np.concatenate([inner[:: int(sign)], [t_end]])
    ordered = sign * np.asarray(t_eval, dtype=float)  # increasing
    Y = np.empty((ordered.size, np.size(y0)))
    Y[0] = y0
    y, a, j = np.asarray(y0, dtype=float), t0, 1
    for b in pieces:
        lo, hi = min(a, b), max(a, b)
        model.set_piece(lo, hi)
        k = j + int(np.searchsorted(ordered[j:], sign * b + _T_TOL, side="right"))
        te = np.clip(t_eval[j:k], lo, hi)
        if te.size == 0 or abs(te[-1] - b) > _T_TOL:
            te = np.append(te, b)
        sol = solve_ivp(model.rhs, (a, b), y, method="DOP853", rtol=rtol, atol=rtol, t_eval=te)
        if sol.status != 0 or not np.all(np.isfinite(sol.y)):
            raise RuntimeError(f"truth integration failed after t = {a:.6g} s: {sol.message}")
        Y[j:k] = sol.y[:, : k - j].T
        y, a, j = sol.y[:, -1], b, k
    return Y


def _realise(name, settings, rng, params: Parameters, duration_s):
    """Per-flight random draws of an effect (phases, frequencies, initial disturbances)."""
    if name == "vertical_wind":
        n = int(settings["n_modes"])
        lo, hi = settings["period_min_s"], settings["period_max_s"]
        period = np.exp(rng.uniform(math.log(lo), math.log(hi), n))
        phase = rng.uniform(0.0, 2.0 * math.pi, n)
        weight = rng.uniform(0.5, 1.0, n)
        amp = weight * settings["rms_fps"] * math.sqrt(2.0 / float(np.sum(weight**2)))
        return {"period_s": period, "phase_rad": phase, "amplitude_fps": amp}
    if name == "canopy_breathing":
        ratio = rng.uniform(settings["frequency_ratio_min"], settings["frequency_ratio_max"])
        return {
            "frequency_hz": ratio * _natural_frequency_hz(params),
            "phase_rad": rng.uniform(0.0, 2.0 * math.pi),
        }
    if name == "initial_conditions":
        return {
            "extra_rate_rad_s": settings["rate_std_rad_s"] * rng.standard_normal(),
            "extra_lateral_fps": settings["lateral_std_fps"] * rng.standard_normal(),
        }
    if name == "out_of_plane":
        return realise_out_of_plane(settings, rng)
    if name == "transverse_swing":
        amp = math.radians(settings["transverse_swing_deg"])
        phase = rng.uniform(0.0, 2.0 * math.pi)
        c = params.n_chutes * params.q_ss_psf * params.S_ref_ft2 / (params.m_C_slug * params.L_ft)
        k = (params.m_C_slug * G_FTPS2 - params.W_C_lbf) / (params.m_C_slug * params.L_ft)
        omega = math.sqrt(k + c * settings["transverse_CN_slope"])
        return {
            "phi0_rad": amp * math.cos(phase),
            "phi_dot0_rad_s": -amp * omega * math.sin(phase),
        }
    return {}


def _natural_frequency_hz(params: Parameters) -> float:
    """Small-swing frequency of the rigid model (gravity and the C_N slope at 0), Hz."""
    mL = params.m_C_slug * params.L_ft
    k = (params.m_C_slug * G_FTPS2 - params.W_C_lbf) / mL
    c = params.n_chutes * params.q_ss_psf * params.S_ref_ft2 / mL
    k1 = k - 0.5 * c * params.CN_alpha
    return math.sqrt(k1) / (2.0 * math.pi) if k1 > 0 else math.sqrt(k) / (2.0 * math.pi)
