"""Monte Carlo run classes: the model's domain and two former diverging draws."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import pendctl
from pendctl.model.planar import P_H0, full_deriv
from pendctl.montecarlo import Dispersions, draw_runs, simulate_runs
from pendctl.montecarlo.runner import first_exit
from pendctl.params import AERO_NAMES

P = pendctl.preset("cdt311")


def _row(**state):
    s = np.zeros(6)
    for k, v in {"u": 2, "w": 3, "theta": 4, "theta_dot": 5}.items():
        s[v] = state.get(k, 0.0)
    return s


@pytest.mark.parametrize(
    ("state", "limit"),
    [
        (_row(w=33.0, theta=0.2), ""),  # steady descent with a swing: inside
        (_row(w=33.0, theta=1.6), "swing_angle"),  # beyond pi/2
        # Canopy moving sideways at 60 ft/s while descending at 10 ft/s, theta 0: the
        # air arrives at alpha = -atan2(60, 10) = -80.5 deg (inside), at theta -20 deg
        # -100.5 deg (beyond a quarter turn).
        (_row(u=60.0, w=10.0), ""),
        (_row(u=60.0, w=10.0, theta=math.radians(-20.0)), "angle_of_attack"),
        (_row(u=np.nan, w=33.0), "non_finite"),
    ],
)
def test_first_exit_names_the_limit(state, limit):
    p = pendctl.models.pack_params(P)[None, :]
    first, name = first_exit(state[None, None, :], p, np.zeros((1, 1)), np.zeros((1, 1)), 0.0)
    assert name[0] == limit and first[0] == (1 if limit == "" else 0)


def test_negative_axial_force_is_outside():
    # C_A(alpha) = C_A(0) + CA_alpha alpha^2 / (2 alpha_o) = 0.83 - alpha^2 / 3 < 0 for
    # alpha > 1.578 rad; at theta 0 the flow from 85 deg keeps C_A > 0, so alpha_o is
    # shrunk to make C_A(85 deg) = 0.8 + 0.5 (-0.2)(0.1)(2.2/0.01 - 1) = -1.39 < 0.
    p = pendctl.models.pack_params(P.replace(alpha_o=0.1))[None, :]
    vx = math.tan(math.radians(85.0)) * 10.0
    state = _row(u=vx, w=10.0)[None, None, :]
    _, name = first_exit(state, p, np.zeros((1, 1)), np.zeros((1, 1)), 0.0)
    assert name[0] == "axial_force"


def test_former_diverging_draws_leave_the_model_and_never_land():
    """Runs 944 and 521 of the default study with seed 11 (docs/montecarlo.md).

    Before the domain check, 944 was 'diverged' and 521 'landed' with a touchdown swing
    of 3,904 deg. Their draws: small CN_alpha (0.075, 0.115: 3.2 and 2.8 standard
    deviations below Table 2) with CA_alpha < 0.
    """
    runs = draw_runs(Dispersions.default(), P, seed=11, run_indices=[944, 521])
    aero = runs.inputs[list(AERO_NAMES)].to_numpy()
    np.testing.assert_allclose(aero[0], [0.795573, -0.303912, 0.233352, 0.075391, 2.067986],
                               atol=1e-6)  # fmt: skip
    np.testing.assert_allclose(aero[1, 3], 0.115317, atol=1e-6)
    out = simulate_runs(runs, P)
    assert list(out["status"]) == ["left_validity", "left_validity"]
    assert out["validity_limit"][0] == "axial_force"
    assert not out["reached_ground"].any() and out["swing_angle_deg"].isna().all()
    # An adaptive 8th-order integrator at rtol 1e-10 (independent of the fixed step)
    # finds the same runaway: |theta_dot| passes 50 rad/s about half a second after the
    # run left the domain. The equations blow up; no step would land this draw.
    from pendctl.simulation import Simulator, Wind

    wx = runs.wind_plane_fps[0]
    sim = Simulator(P, "full", 20.0, 0.5, wind=Wind(np.arange(wx.size, dtype=float), wx),
                    density="standard")  # fmt: skip
    row = sim.pack(aero[:1])[0]
    row[P_H0] = runs.inputs["release_altitude_ft"].iloc[0]
    U = sim.wind_tables(1, wx[None], runs.wind_down_fps[0][None])[0]

    def rhs(t, s):
        ds = np.empty(6)
        full_deriv(t, np.ascontiguousarray(s), row, U, sim.aux, ds)
        return ds

    def runaway(t, s):
        return abs(s[5]) - 50.0

    runaway.terminal = True
    sol = solve_ivp(rhs, (0.0, 20.0), runs.initial_states[0], method="DOP853", rtol=1e-10,
                    atol=1e-10, events=runaway)  # fmt: skip
    assert sol.status == 1
    assert 0.0 < sol.t_events[0][0] - out["diverged_at_s"][0] < 1.5
