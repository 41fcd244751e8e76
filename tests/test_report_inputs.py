"""The report's inputs: the user's flights, a stated start, refusals before any work.

The identification section on a flight that pendctl's cdt311 parameters did not make
(other Table 1 and Table 2 values, another seed), started from a parameter TOML that is
not its truth and without a holdout flight.
"""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import pendctl  # noqa: E402
from pendctl.params import AERO_NAMES  # noqa: E402
from pendctl.report import build_report  # noqa: E402
from pendctl.report.inputs import ReportInputs, database_start, resolve_start  # noqa: E402

TRUTH = pendctl.preset("cdt311").replace(
    name="other_vehicle",
    CA0=0.86,
    CA_alpha=-0.28,
    alpha_o=0.26,
    CN_alpha=0.48,
    CN_alphadot=1.25,
    W_L_lbf=19500.0,
)


def test_database_start_is_the_least_squares_fit_of_eqs_5_6():
    from scipy.optimize import curve_fit

    from pendctl.aero import CA_cubic, CN_cubic, example_database

    db = example_database()
    keep = np.abs(db.alpha_rad) <= 0.6
    a = db.alpha_rad[keep]
    # the nonlinear fit in (CN_alpha, alpha_o) is the same problem as the linear one in
    # (c3, c1) that database_start solves; curve_fit gets there by another route
    (cn_alpha, alpha_o), _ = curve_fit(CN_cubic, a, db.CN_table[keep], p0=(0.3, 0.35))
    (ca0, ca_alpha), _ = curve_fit(
        lambda x, c0, c1: CA_cubic(x, c0, c1, alpha_o), a, db.CA_table[keep], p0=(0.8, -0.1)
    )
    start = database_start()
    assert start.CN_alpha == pytest.approx(cn_alpha, rel=1e-6)
    assert start.alpha_o == pytest.approx(alpha_o, rel=1e-6)
    assert start.CA0 == pytest.approx(ca0, rel=1e-6)
    assert start.CA_alpha == pytest.approx(ca_alpha, rel=1e-5)
    assert start.CN_alphadot == pytest.approx(np.mean(db.CNadot_table[keep]), rel=1e-12)
    # Table 1 untouched, and the start is not the truth behind the built-in flights
    assert start.W_L_lbf == pendctl.preset("cdt311").W_L_lbf
    assert abs(start.CN_alphadot - 1.5) > 0.5 and abs(start.alpha_o - 0.3) > 0.05


def test_bad_inputs_are_refused_before_any_work(tmp_path, capsys):
    from pendctl.cli import main

    out = tmp_path / "out"
    missing = tmp_path / "nosuch.csv"
    with pytest.raises(ValueError, match="nosuch.csv: flight file not found"):
        build_report(out, flight=missing)
    with pytest.raises(ValueError, match="holdout: a holdout flight needs a training flight"):
        ReportInputs(holdout=str(missing))
    with pytest.raises(ValueError, match="start: expected 'database', a preset"):
        resolve_start("cdt999")
    with pytest.raises(ValueError, match="start.toml: parameter file not found"):
        resolve_start(str(tmp_path / "start.toml"))
    assert not out.exists()
    # the command line: one line, exit status 2, nothing written
    assert main(["report", str(missing), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nosuch.csv: flight file not found" in err
    assert main(["report", "--params", "cdt999", "--out", str(out)]) == 2
    assert "start: expected" in capsys.readouterr().err
    assert main(["report", "--preset", "nosuch", "--out", str(out)]) == 2
    assert not out.exists()


@pytest.fixture(scope="module")
def users_flight(tmp_path_factory):
    """A 150-s flight of another vehicle (other seed) as CSV + sidecar, and a start TOML."""
    from pendctl.flightdata.writer import write_flight
    from pendctl.synthetic import synthetic_flight

    folder = tmp_path_factory.mktemp("users_flight")
    flight = synthetic_flight("cdt311", seed=4242, params=TRUTH, duration_s=150.0)
    flight.name = "drop_A"
    write_flight(flight, folder / "drop_A.csv")
    (folder / "my.toml").write_text('preset = "cdt311"\nname = "my_start"\n')
    return folder


def _record_figures(self, fig, name, caption, dpi=None):
    """Report.figure without the drawing (the report's own test draws every figure)."""
    import matplotlib.pyplot as plt

    self.figures[name] = None
    self.blocks.append({"kind": "figure", "name": name, "caption": caption})
    plt.close(fig)


@pytest.mark.slow
def test_identification_section_on_a_users_flight_without_holdout(users_flight, monkeypatch):
    from pendctl.report.cache import ResultCache
    from pendctl.report.context import BuildContext, BuildSettings
    from pendctl.report.document import Report
    from pendctl.report.sections import identification_section

    sources = ReportInputs(
        flight=str(users_flight / "drop_A.csv"), start=str(users_flight / "my.toml")
    )
    cache = ResultCache(users_flight / "cache", enabled=False)
    ctx = BuildContext(BuildSettings(fast=True, sources=sources), cache)
    rep = Report(users_flight / "out", "test")
    monkeypatch.setattr(Report, "figure", _record_figures)
    numbers = identification_section(rep, ctx)
    # Table 1 from the sidecar (this vehicle's capsule weight), the start from the TOML
    assert ctx.start.W_L_lbf == 19500.0
    paper = pendctl.preset("cdt311")
    assert numbers["start"] == {n: getattr(paper, n) for n in AERO_NAMES}
    assert numbers["flights"] == {"train": "drop_A", "holdout": None}
    assert numbers["prediction_cdt312"] is None
    # started away from the truth, ended within 4 colored standard errors of it
    for name in AERO_NAMES:
        est, _, sc = ctx.identification.estimates[name]
        truth = getattr(TRUTH, name)
        assert abs(est - truth) < 4.0 * sc, name
        assert numbers["reference"][name] == truth
    away = [
        abs(getattr(paper, n) - getattr(TRUTH, n)) / ctx.identification.estimates[n][2]
        for n in AERO_NAMES
    ]
    assert min(away) > 3.0 and max(away) > 15.0
    # the missing holdout is said, not replaced by the demo flight
    text = " ".join(b.get("text", "") + b.get("caption", "") for b in rep.blocks)
    assert "No holdout flight was given (--holdout)" in text
    assert "CDT 3-12" not in text and "drop_A" in text
    assert set(rep.figures) == {
        "fig03_winds_cdt311",
        "fig04_fit_cdt311",
        "fig05_cn_vs_database",
        "fig06_cnadot_vs_database",
        "fig07_ca_vs_database",
    }
    assert {"identification_start", "identification_convergence"} <= set(rep.tables)
