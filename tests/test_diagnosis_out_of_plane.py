"""The ``out_of_plane`` candidate of the parachute diagnosis (docs/effects.md,
docs/spatial.md "The planar projection"): the 3-D dumbbell seen in the recorded plane.

The synthetic records here are flown by the compiled 3-D model directly and projected by
hand from the link vector b1 (not by the candidate's projection); the planar reference is
the full planar model of :class:`pendctl.simulation.Simulator`.
"""

import math

import numpy as np
import pytest

import pendctl
from pendctl.diagnosis.engine import GapDiagnosis
from pendctl.diagnosis.parachute import ParachuteFamily
from pendctl.flightdata import FlightData
from pendctl.model.spatial import run_spatial, spatial_aux
from pendctl.models import pack_params
from pendctl.simulation import Simulator, Wind

P = pendctl.preset("cdt311")
DT = 0.1


def _record(duration_s, theta0, phi0, phi_dot0, v0, wind_fps=5.0, noise=0.0, seed=0):
    """A record of the 3-D model in a uniform in-plane wind, projected from b1 by hand."""
    n = int(round(duration_s / DT)) + 1
    s0 = np.array([0.0, 0.0, 0.0, wind_fps + 1.0, v0, P.V_ss_fps, theta0, phi0, 0.02, phi_dot0])
    Y = run_spatial(s0[None], pack_params(P)[None], np.zeros((1, 3, 2)) + [[[wind_fps], [0], [0]]],
                    spatial_aux(0.0, 1000.0), DT / 2, 2 * (n - 1), 2)[0]  # fmt: skip
    th, ph = Y[:, 6], Y[:, 7]
    b1 = np.stack([np.sin(th), -np.cos(th) * np.sin(ph), np.cos(th) * np.cos(ph)])
    rng = np.random.default_rng(seed)
    z = [np.arctan(b1[0] / b1[2]), Y[:, 5], np.hypot(Y[:, 3] - wind_fps, Y[:, 4])]
    z = [
        c + noise * s * rng.standard_normal(n) for c, s in zip(z, (0.004, 0.25, 0.25), strict=True)
    ]
    return FlightData(
        time_s=np.arange(n) * DT, theta_rad=z[0], v_down_air_fps=z[1], v_lat_air_fps=z[2],
        wind_plane_fps=np.full(n, wind_fps), name="oop",
    )  # fmt: skip


def test_projection_of_a_planar_flight_is_the_planar_model():
    """The candidate's prediction of an exactly planar start (phi = phi_dot = v = 0) equals
    the planar full model's channels (an independent simulator path) to 1e-9."""
    n = 601
    t = np.arange(n) * DT
    gusts = 6.0 + 3.0 * np.sin(2 * np.pi * np.arange(61) / 17.0)
    flight = FlightData(
        time_s=t, theta_rad=0.3 * np.sin(0.45 * t), v_down_air_fps=25 + np.cos(0.9 * t),
        v_lat_air_fps=np.abs(np.cos(0.45 * t)),
        wind_plane_fps=np.interp(t, np.arange(61.0), gusts), name="planar",
    )  # fmt: skip
    fam = ParachuteFamily(P)
    prob = fam.problem([flight], "out_of_plane")
    start = dict(theta0_rad=0.25, theta_dot0_rad_s=-0.05, u_air0_fps=2.0, w_air0_fps=P.V_ss_fps)
    p = np.array([start.get(k.split("@")[0], v) for k, v in zip(prob.names, prob.p0, strict=True)])
    assert [p[prob.names.index(k)] for k in ("phi0_rad@0", "phi_dot0_rad_s@0", "v_air0_fps@0")] == [
        0.0
    ] * 3
    Y = prob.model_batch(p[None])[0]

    wind = Wind(np.arange(61.0), gusts, np.zeros(61))
    sim = Simulator(P, "full", duration_s=60.0, dt_s=DT, wind=wind)
    s = sim.run(S0=np.array([[0.0, 0.0, gusts[0] + 2.0, P.V_ss_fps, 0.25, -0.05]]))[0]
    wx = np.interp(t, np.arange(61.0), gusts)
    ref = np.column_stack([s[:, 4], s[:, 3], np.abs(s[:, 2] - wx)])
    assert np.max(np.abs(Y - ref)) < 1e-9


@pytest.mark.slow
def test_grid_start_and_fit_recover_the_out_of_plane_start():
    """On a 40-s record of a swing leaving its plane (phi0 = 0.12 rad, phi_dot0 = -0.06 rad/s,
    v0 = 1.5 ft/s), the grid start and the fit with the baseline parameters fixed recover
    the out-of-plane start; the fitted record matches the noise-free one."""
    truth = {"phi0_rad@0": 0.12, "phi_dot0_rad_s@0": -0.06, "v_air0_fps@0": 1.5}
    flight = _record(40.0, 0.3, 0.12, -0.06, 1.5)
    fam = ParachuteFamily(P)
    fixed = {k: getattr(P, k) for k in ("CA0", "CA_alpha", "alpha_o", "CN_alpha", "CN_alphadot")}
    fixed["__effect__"] = "out_of_plane"
    base = fam.problem([flight], fixed=fixed)
    base_res = base.fit(**fam.estimator_settings)
    start = fam.candidate_start("out_of_plane", [flight], base, base_res)
    assert (start["phi0_rad@0"], start["phi_dot0_rad_s@0"]) != (0.0, 0.0)  # not the plane
    prob = fam.problem([flight], "out_of_plane", fixed=fixed)
    warm = dict(zip(base.names, base_res.parameters, strict=True))
    res = prob.fit(start={**warm, **start}, **fam.estimator_settings)
    got = dict(zip(prob.names, res.parameters, strict=True))
    # the projection is even under the reflection n2 -> -n2: the start up to its sign
    sign = math.copysign(1.0, got["phi0_rad@0"])
    got.update({k: sign * got[k] for k in truth})
    assert got["phi0_rad@0"] == pytest.approx(0.12, abs=2e-4)
    assert got["phi_dot0_rad_s@0"] == pytest.approx(-0.06, abs=2e-4)
    assert got["v_air0_fps@0"] == pytest.approx(1.5, abs=5e-3)
    assert got["theta0_rad@0"] == pytest.approx(0.3, abs=2e-4)
    assert math.sqrt(np.mean(res.residuals[:, 0] ** 2)) < 1e-5
    assert set(truth) <= set(got)


@pytest.mark.slow
def test_a_planar_flight_does_not_prefer_out_of_plane():
    """On planar records (the 3-D model started in the plane, with noise) the candidate
    starts in the plane, gains nothing and pays for its extras: Delta BIC > 0."""
    train = _record(60.0, 0.3, 0.0, 0.0, 0.0, noise=1.0, seed=1)
    holdout = _record(60.0, -0.25, 0.0, 0.0, 0.0, noise=1.0, seed=2)
    res = GapDiagnosis(ParachuteFamily(P), effects=["out_of_plane"]).fit([train], [holdout])
    cand = res.ranking[0]
    assert cand.effect == "out_of_plane" and not cand.supported
    # three extras per record, each charged ln(n_eff) > 0: the fit stays in the plane
    assert cand.delta_bic > 0.0 and cand.delta_bic_holdout > 0.0
    assert abs(cand.shrink_train_pct) < 0.1
    assert res.verdict["effect"] == "none"


def test_out_of_plane_bounds_are_documented_and_sign_free():
    """Each out-of-plane start's bounds are the row of docs/effects.md, symmetric (the
    reflection n2 -> -n2 maps a start onto its negative), and the grid lies inside them."""
    import re
    from pathlib import Path

    from pendctl.diagnosis.parachute.candidates import OUT_OF_PLANE_GRID, OUT_OF_PLANE_STATE

    text = (Path(__file__).resolve().parents[1] / "docs" / "effects.md").read_text()
    rows = dict(
        (name, (float(lo), float(hi)))
        for name, lo, hi in re.findall(r"^\| `([^`]+)@<i>` \| ([^|]+) \| ([^|]+) \|", text, re.M)
    )
    for name, (lo, hi) in OUT_OF_PLANE_STATE.items():
        assert rows[name] == (lo, hi) and lo == -hi
    phi_hi, rate_hi = OUT_OF_PLANE_STATE["phi0_rad"][1], OUT_OF_PLANE_STATE["phi_dot0_rad_s"][1]
    assert all(0.0 <= p < phi_hi and abs(r) < rate_hi for p, r in OUT_OF_PLANE_GRID)
    assert (0.0, 0.0) not in OUT_OF_PLANE_GRID  # the plane is the alternative start
