"""Truth simulator: the higher-fidelity model behind the sealed test flights of the diagnosis.

The diagnosis (``effects.md``) is scored on flights whose answer it cannot see. They come
from this module, which is written apart from the baseline simulator on purpose, so that
the diagnosis cannot recognise the equations of its own model: its own right-hand side,
taken from ``conventions.md`` in vector form, integrated by scipy's DOP853 (rtol 1e-9)
piece by piece between the wind samples, where the linearly interpolated wind has kinks
that an error-controlled integrator should not have to step over. With no effect switched
on it reproduces :func:`pendctl.simulation.simulate` (``model="full"``) to a few 1e-9 rad.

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

Effects
-------
Each effect of :data:`~.effects.EFFECTS` is switched on with a dimensionless magnitude in
[0, 1] that maps to a documented physical range (:attr:`~.effects.EffectSpec.range`,
formula in :attr:`~.effects.EffectSpec.mapping`); magnitude 0 switches it off, so the run
is exactly the baseline. The truth forms differ on purpose from the candidate
augmentations the diagnosis fits (:attr:`~.effects.EffectSpec.candidate`);
``docs/effects_truth.md`` gives the formulas. ``canopy_breathing`` and ``out_of_plane``
lie outside the diagnosis' library.

A sealed case (:func:`~.cases.make_case`) is a training and a holdout flight of one
vehicle (the ``cdt311`` parameters with the five aerodynamic parameters varied by up to
10 %) carrying the same effect, with different winds, initial states and noise. The
flights hold the columns of :data:`FLIGHT_COLUMNS` and a sidecar of name, n_chutes and
the sea-level density, whatever the effect; the answer stays in the
:class:`~.cases.TruthCase`.

Examples
--------
>>> import pendctl
>>> from pendctl.gapbench.effects import EFFECTS
>>> from pendctl.gapbench.truth import simulate_truth
>>> EFFECTS["capsule_drag"].range
(0.0, 400.0)
>>> run = simulate_truth(pendctl.preset("cdt311"), {"capsule_drag": 0.5}, duration_s=60.0)
>>> run.time_s.size, run.settings["capsule_drag"]["CDS_capsule_ft2"]
(601, 200.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.signal import lfilter, lfilter_zi

from ..flightdata import FlightData
from ..params import G_FTPS2, Parameters
from ..simulation import Wind
from ..synthetic import FlightRecipe, _gauss_markov
from .effects import _SECH2_ONE, ALL_EFFECTS, resolve_effects

__all__ = [
    "FLIGHT_COLUMNS",
    "STATE_NAMES",
    "icao_density_ratio",
    "TruthRun",
    "simulate_truth",
]

#: Columns of every truth flight, whatever its effect.
FLIGHT_COLUMNS = (
    "time_s",
    "theta_rad",
    "v_down_air_fps",
    "v_lat_air_fps",
    "wind_plane_fps",
    "altitude_ft",
)
#: Rigid-equivalent states of :attr:`TruthRun.states` (CM and the canopy-capsule line).
STATE_NAMES = ("x_ft", "z_ft", "u_fps", "w_fps", "theta_rad", "theta_dot_rad_s")

_M_PER_FT = 0.3048
# Time tolerance when sorting output samples into integration pieces, s.
_T_TOL = 1e-9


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

        self.oop = on("out_of_plane")
        if self.oop:
            s = settings["out_of_plane"]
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
        """Yaw of the swing plane from the recorded plane, rad (out_of_plane)."""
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
            r = realisation["out_of_plane"]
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


# ------------------------------------------------------------------------------ results
@dataclass(eq=False)
class TruthRun:
    """One truth flight: the record as a sensor sees it, and what lies behind it.

    Attributes
    ----------
    time_s : ndarray
        Sample times, s (0 to the duration).
    theta_rad, v_down_air_fps, v_lat_air_fps : ndarray
        Measured channels: sensor effects and (if asked) noise included. V_n3,air is
        formed against the known winds only, so it carries an unmeasured vertical wind.
    wind_plane_fps : ndarray
        Best-estimated horizontal wind in the recorded plane (what the record holds).
    altitude_ft : ndarray
        CM altitude.
    states : ndarray, shape (N, 6)
        True CM position and velocity and the canopy-capsule line's angle and rate
        (:data:`STATE_NAMES`); for ``out_of_plane`` in the yawed swing plane.
    clean : dict of ndarray
        The three measured channels without noise.
    truth : dict of ndarray
        ``theta_true_rad`` (line angle in the recorded plane before the sensor),
        ``alpha_rad``, ``rho_slug_ft3``, ``area_factor``, ``cn_static`` (quasi-steady
        C_N(alpha)) and ``cn_effective`` (after the lag), ``wind_down_true_fps`` (known +
        unmeasured), ``riser_stretch_ft``, ``riser_tension_lbf``, ``phi_rad`` (transverse
        swing).
    params : Parameters
    settings : dict
        Physical settings of the effects that are on (:func:`resolve_effects`).
    realisation : dict
        The flight's random draws per effect (phases, periods, initial disturbances).
    seed : int
    """

    time_s: np.ndarray
    theta_rad: np.ndarray
    v_down_air_fps: np.ndarray
    v_lat_air_fps: np.ndarray
    wind_plane_fps: np.ndarray
    altitude_ft: np.ndarray
    states: np.ndarray
    clean: dict
    truth: dict
    params: Parameters
    settings: dict
    realisation: dict
    seed: int
    state_names: tuple = STATE_NAMES

    def to_flight(self, name: str = "truth") -> FlightData:
        """The record as :class:`~pendctl.flightdata.FlightData` (:data:`FLIGHT_COLUMNS`).

        Sidecar: ``name``, ``n_chutes`` and the sea-level ``rho_slug_ft3`` the baseline
        holds; nothing about the effects.
        """
        return FlightData(
            time_s=self.time_s.copy(),
            theta_rad=self.theta_rad.copy(),
            v_down_air_fps=self.v_down_air_fps.copy(),
            v_lat_air_fps=self.v_lat_air_fps.copy(),
            wind_plane_fps=self.wind_plane_fps.copy(),
            altitude_ft=self.altitude_ft.copy(),
            name=name,
            n_chutes=self.params.n_chutes,
            rho_slug_ft3=self.params.rho_slug_ft3,
        )

    def plot(self, axes=None):
        """Measured and true swing angle, and V_n3,air, against time; returns the axes."""
        import matplotlib.pyplot as plt

        if axes is None:
            _, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
        ax_th, ax_v = axes
        ax_th.plot(self.time_s, np.degrees(self.theta_rad), lw=0.8, label="theta, measured")
        ax_th.plot(self.time_s, np.degrees(self.truth["theta_true_rad"]), lw=1.0,
                   label="theta, true")  # fmt: skip
        ax_th.set_ylabel("swing angle [deg]")
        ax_v.plot(self.time_s, self.v_down_air_fps, lw=0.8, label="V_n3,air, measured")
        ax_v.set_ylabel("V_n3,air [ft/s]")
        ax_v.set_xlabel("time [s]")
        on = ", ".join(self.settings) or "no effect"
        ax_th.set_title(f"truth flight ({on})")
        for ax in axes:
            ax.grid(True, alpha=0.3)
            ax.legend(loc="upper right")
        return axes

    def __repr__(self) -> str:
        on = ", ".join(self.settings) or "none"
        return (
            f"TruthRun(effects=[{on}], n={self.time_s.size}, "
            f"t=[0, {self.time_s[-1]:g}] s, seed={self.seed})"
        )


def simulate_truth(
    params: Parameters,
    effects=None,
    wind: Wind | None = None,
    initial_state=None,
    duration_s: float = 300.0,
    dt_s: float = 0.1,
    seed: int = 0,
    *,
    altitude0_ft: float = 15000.0,
    wind_perp_fps=None,
    noise=None,
    rtol: float = 1e-9,
) -> TruthRun:
    """Simulate one truth flight with the given effects switched on.

    Parameters
    ----------
    params : Parameters
        Truth parameter set (the baseline's Table 1 / Table 2 values, possibly varied).
    effects : mapping, optional
        Effect name to magnitude in [0, 1] or to explicit settings
        (:func:`resolve_effects`). Several may be on at once. Default: none.
    wind : pendctl.simulation.Wind, optional
        Known winds: in-plane horizontal and vertical (the vertical part is known and
        subtracted from V_n3,air, unlike ``vertical_wind``). Default still air.
    initial_state : array_like of 6, optional
        ``x, z, u, w, theta, theta_dot`` of the CM and the line at t = 0. Default:
        steady descent at V_ss drifting with the wind, theta = 0.05 rad.
    duration_s, dt_s : float
        Record length and sample interval, s.
    seed : int
        Seeds the per-flight random draws of the effects (one independent stream per
        effect) and the noise.
    altitude0_ft : float
        Altitude of the CM at t = 0 (density and the ``altitude_ft`` column).
    wind_perp_fps : array_like, optional
        Horizontal wind across the recorded plane on ``wind.time_s``; only
        ``out_of_plane`` uses it. Default zero.
    noise : bool or pendctl.synthetic.FlightRecipe, optional
        Measurement noise by the synthetic-flight recipe (white + AR(1)); True takes the
        default :class:`~pendctl.synthetic.FlightRecipe` levels. Default none.
    rtol : float
        Relative tolerance of DOP853 (absolute tolerance ``rtol``, too).

    Returns
    -------
    TruthRun

    Notes
    -----
    Magnitudes give the random signs of ``sensor_bias`` and ``out_of_plane`` as +1;
    :func:`make_case` draws them. With ``sensor_delay`` the angle before the record comes
    from integrating back from t = 0 over the delay plus eight filter time constants (an
    ``aero_lag`` state is held there, since a lag integrated backwards diverges); the
    record itself is the same as without the delay.

    Examples
    --------
    >>> import numpy as np, pendctl
    >>> p = pendctl.preset("cdt311")
    >>> run = simulate_truth(p, {"sensor_bias": 0.5}, duration_s=30.0)
    >>> round(float(np.degrees(np.mean(run.theta_rad - run.truth["theta_true_rad"]))), 6)
    1.5
    """
    wind, perp = _checked_inputs(
        params, wind, duration_s, dt_s, seed, altitude0_ft, wind_perp_fps, rtol
    )
    settings = resolve_effects(effects)
    streams = np.random.SeedSequence(int(seed)).spawn(len(ALL_EFFECTS) + 1)
    noise_stream = streams[-1]
    rngs = {name: np.random.default_rng(streams[i]) for i, name in enumerate(ALL_EFFECTS)}
    realisation = {
        name: _realise(name, s, rngs[name], params, duration_s) for name, s in settings.items()
    }

    n_out = int(round(duration_s / dt_s)) + 1
    time_s = np.arange(n_out) * float(dt_s)
    duration = float(time_s[-1])
    model = _TruthModel(params, settings, realisation, wind, perp, altitude0_ft, duration)
    grid = _sensor_grid(settings.get("sensor_delay"), time_s, dt_s)
    S0 = _start_state(initial_state, wind, params, settings, realisation)
    breaks = list(wind.time_s) + [0.0]
    if "initial_conditions" in settings:
        breaks.append(settings["initial_conditions"]["fill_time_s"])
    y0 = model.initial_vector(S0, 0.0, realisation)
    Y = _integrate(model, y0, grid["t"], breaks, rtol)
    theta_seen, theta_meas = _sensor_theta(model, settings, grid, y0, Y, breaks, rtol, time_s)

    # Velocity channels and truth diagnostics on the record's samples.
    Y_out = Y[grid["out_index"]]
    states = model.rigid_states(Y_out)
    column = _probe_columns(model, time_s, Y_out, breaks)
    wx_true, wz_true, wp_true = column("wind_x_fps"), column("wind_z_fps"), column("wind_perp_fps")
    wx_known, wz_known = wind.at(time_s)
    u_rel = states[:, 2] - wx_true
    if model.oop:
        v_lat = np.hypot(u_rel, Y_out[:, model.i_oop] - wp_true)
    else:
        v_lat = np.abs(u_rel)
    clean = {
        "theta_rad": theta_meas,
        "v_down_air_fps": states[:, 3] - wz_known,
        "v_lat_air_fps": v_lat,
    }
    measured = _with_noise(clean, noise, noise_stream, n_out, dt_s)
    truth = {
        "theta_true_rad": theta_seen[grid["out_index"]],
        "alpha_rad": column("alpha_rad"),
        "rho_slug_ft3": column("rho_slug_ft3"),
        "area_factor": column("area_factor"),
        "wind_down_true_fps": wz_true,
        "cn_static": column("cn_static"),
        "cn_effective": column("cn_effective"),
        "riser_stretch_ft": column("stretch_ft"),
        "riser_tension_lbf": column("tension_lbf"),
        "phi_rad": Y_out[:, model.i_oop + 1] if model.oop else np.zeros(n_out),
    }
    return TruthRun(
        time_s=time_s,
        theta_rad=measured["theta_rad"],
        v_down_air_fps=measured["v_down_air_fps"],
        v_lat_air_fps=measured["v_lat_air_fps"],
        wind_plane_fps=np.asarray(wx_known, dtype=float),
        altitude_ft=float(altitude0_ft) - states[:, 1],
        states=states,
        clean=clean,
        truth=truth,
        params=params,
        settings=settings,
        realisation=realisation,
        seed=int(seed),
    )


def _checked_inputs(params, wind, duration_s, dt_s, seed, altitude0_ft, wind_perp_fps, rtol):
    """One-line errors for bad arguments of :func:`simulate_truth`; the wind (still air by
    default) and the cross wind as arrays."""
    if not isinstance(params, Parameters):
        raise ValueError(f"params: expected a pendctl.Parameters, got {type(params).__name__}")
    for key, value in (("duration_s", duration_s), ("dt_s", dt_s)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
            raise ValueError(f"{key}: expected a number of seconds, got {value!r}")
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{key}: must be a positive number of seconds, got {value!r}")
    if duration_s < dt_s:
        raise ValueError(f"duration_s: must be at least dt_s = {dt_s!r}, got {duration_s!r}")
    if not (isinstance(altitude0_ft, (int, float, np.number)) and math.isfinite(altitude0_ft)):
        raise ValueError(f"altitude0_ft: must be a finite number, got {altitude0_ft!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    if not (0.0 < rtol < 1e-3):
        raise ValueError(f"rtol: must be in (0, 1e-3), got {rtol!r}")
    wind = Wind.constant() if wind is None else wind
    if not isinstance(wind, Wind):
        raise ValueError(f"wind: expected a pendctl.simulation.Wind, got {type(wind).__name__}")
    perp = None
    if wind_perp_fps is not None:
        perp = np.asarray(wind_perp_fps, dtype=float)
        if perp.shape != wind.time_s.shape or not np.all(np.isfinite(perp)):
            raise ValueError("wind_perp_fps: expected finite values on wind.time_s")
    return wind, perp


def _sensor_grid(delay, time_s, dt_s) -> dict:
    """Integration output grid ``t`` and the record's samples on it (``out_index``); with a
    sensor delay a fine grid, and the pre-roll grid before t = 0."""
    n_out = time_s.size
    if not delay:
        return {"t": time_s, "out_index": np.arange(n_out), "delay": None}
    # The delayed angle needs the motion before the record: integrate back from t = 0
    # over a pre-roll (delay + 8 filter time constants) on a grid of 200 Hz or finer.
    per_sample = max(1, math.ceil(dt_s / 0.005 - 1e-9))
    h_fine = dt_s / per_sample
    steps_pre = math.ceil((delay["delay_s"] + 8.0 * delay["filter_time_s"]) / h_fine - 1e-9)
    return {
        "t": np.arange((n_out - 1) * per_sample + 1) * h_fine,
        "out_index": np.arange(n_out) * per_sample,
        "delay": delay,
        "h_fine": h_fine,
        "steps_pre": steps_pre,
        "t_pre": -np.arange(steps_pre + 1) * h_fine,
    }


def _start_state(initial_state, wind, params, settings, realisation) -> np.ndarray:
    """Rigid initial state, with the disturbances of ``initial_conditions``."""
    if initial_state is None:
        wx0, _ = wind.at(0.0)
        S0 = np.array([0.0, 0.0, float(wx0), params.V_ss_fps, 0.05, 0.0])
    else:
        S0 = np.asarray(initial_state, dtype=float).copy()
        if S0.shape != (6,) or not np.all(np.isfinite(S0)):
            raise ValueError(
                "initial_state: expected 6 finite values (x_ft, z_ft, u_fps, w_fps, "
                "theta_rad, theta_dot_rad_s)"
            )
    if "initial_conditions" in settings:
        s, r = settings["initial_conditions"], realisation["initial_conditions"]
        S0[2] += r["extra_lateral_fps"]
        S0[3] /= math.sqrt(s["initial_area_fraction"])  # terminal speed of the smaller area
        S0[5] += r["extra_rate_rad_s"]
    return S0


def _sensor_theta(model, settings, grid, y0, Y, breaks, rtol, time_s):
    """The angle in the recorded plane on the grid, and as measured on the record's
    samples: delayed and filtered, biased."""
    theta_seen = model.theta_seen(grid["t"], Y)
    out_index = grid["out_index"]
    theta_meas = theta_seen[out_index]
    delay = grid["delay"]
    if delay:
        t_pre_grid, h_fine = grid["t_pre"], grid["h_fine"]
        model.frozen_lag = True  # a lag integrated backwards would blow up; hold it
        Y_pre = _integrate(model, y0, t_pre_grid, breaks, rtol)
        model.frozen_lag = False
        t_all = np.concatenate([t_pre_grid[:0:-1], grid["t"]])
        seen_all = np.concatenate([model.theta_seen(t_pre_grid, Y_pre)[:0:-1], theta_seen])
        shifted = np.interp(t_all - delay["delay_s"], t_all, seen_all)
        tau = delay["filter_time_s"]
        a = math.exp(-h_fine / tau)
        b0 = 1.0 - tau * (1.0 - a) / h_fine  # exact for an input linear between grid points
        b1 = tau * (1.0 - a) / h_fine - a
        zi = lfilter_zi([b0, b1], [1.0, -a]) * shifted[0]  # at rest before the pre-roll
        filtered = lfilter([b0, b1], [1.0, -a], shifted, zi=zi)[0]
        theta_meas = filtered[grid["steps_pre"] :][out_index]
    if "sensor_bias" in settings:
        s = settings["sensor_bias"]
        duration = float(time_s[-1])
        drift = 1.0 + s["drift_fraction"] * (time_s / duration - 0.5)
        theta_meas = theta_meas + math.radians(s["bias_deg"]) * drift
    return theta_seen, theta_meas


def _probe_columns(model, time_s, Y_out, breaks):
    """``column(key)``: a truth diagnostic of the right-hand side on the record's samples."""
    duration = float(time_s[-1])
    probes = []
    pieces = np.unique(np.concatenate([np.asarray(breaks, float), [0.0, duration]]))
    pieces = pieces[(pieces >= 0.0) & (pieces <= duration)]
    piece_of = np.clip(np.searchsorted(pieces, time_s, side="right"), 1, pieces.size - 1)
    for i in np.unique(piece_of):
        model.set_piece(pieces[i - 1], pieces[i])
        for k in np.flatnonzero(piece_of == i):
            probe = {}
            model.rhs(time_s[k], Y_out[k], probe)
            probes.append(probe)

    def column(key):
        return np.array([pr[key] for pr in probes])

    return column


def _with_noise(clean, noise, noise_stream, n_out, dt_s) -> dict:
    """The measured channels: ``clean`` plus the recipe's white and AR(1) noise."""
    measured = dict(clean)
    if noise is not None and noise is not False:
        recipe = FlightRecipe(name="noise", seed=0) if noise is True else noise
        if not isinstance(recipe, FlightRecipe):
            raise ValueError(f"noise: expected a bool or a FlightRecipe, got {noise!r}")
        rng = np.random.default_rng(noise_stream)
        for key in ("theta_rad", "v_down_air_fps", "v_lat_air_fps"):
            white = recipe.noise_std[key] * rng.standard_normal(n_out)
            colored = _gauss_markov(rng, n_out, dt_s, recipe.colored_std[key], recipe.noise_time_s)
            measured[key] = clean[key] + white + colored
    return measured
