"""pendctl.report: the fast build writes every figure and table, the page is self-contained,
its numbers are the API's, a re-run comes from the cache; and the pieces (document, PDF,
mathtext, cache keys) on their own."""

import csv
import html as html_lib
import json
import math
import re
from html.parser import HTMLParser
from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

import pendctl  # noqa: E402
from pendctl.report import FIGURES, TABLES, Report, build_report  # noqa: E402
from pendctl.report.cache import ResultCache, module_closure  # noqa: E402
from pendctl.report.mathtex import is_renderable, split_inline_math, to_mathtext  # noqa: E402
from pendctl.report.sections import TABLE2_FORMATS  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
P = pendctl.preset("cdt311")  # the truth behind the built-in stand-in flights


@pytest.fixture(scope="module")
def built(fast_report):
    """The session's fast build (cold), then the same build again (everything from the cache)."""
    out, first = fast_report
    second = build_report(out, fast=True, progress=False, pdf=False)
    return out, first, second


@pytest.fixture(scope="module")
def start():
    """The default start: Eqs. 5-6 fitted to the example database (checked against an
    independent fit in test_report_inputs.py)."""
    from pendctl.report.inputs import database_start

    return database_start()


@pytest.fixture(scope="module")
def identified(cdt311_flight, start):
    """identify on the stand-in from the default start: what the report must show."""
    return pendctl.identify(cdt311_flight, start)


@pytest.fixture(scope="module")
def identified_cycles(identified):
    """find_limit_cycle of the identified parameters, both models."""
    from pendctl.analysis import find_limit_cycle

    return {m: find_limit_cycle(identified.parameters, m) for m in ("rotational", "full")}


def _csv_rows(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


class _Tables(HTMLParser):
    """The cells of every <table id=...> of the page, by id."""

    def __init__(self):
        super().__init__()
        self.tables, self._id, self._row, self._cell = {}, None, None, None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self._id = dict(attrs).get("id")
            self.tables[self._id] = []
        elif tag == "tr" and self._id:
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = ""

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append(self._cell.strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.tables[self._id].append(self._row)
            self._row = None
        elif tag == "table":
            self._id = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


@pytest.fixture(scope="module")
def page(built):
    out, first, _ = built
    text = first.html_path.read_text(encoding="utf-8")
    parser = _Tables()
    parser.feed(text)
    return text, parser.tables


# ----------------------------------------------------------------------------- outputs
@pytest.mark.slow
def test_every_figure_written_as_png_and_svg(built):
    out, first, _ = built
    assert sorted(first.figures) == sorted(FIGURES)
    for name in FIGURES:
        png, svg = out / "figures" / f"{name}.png", out / "figures" / f"{name}.svg"
        image = mpimg.imread(png)
        assert image.shape[0] > 200 and image.shape[1] > 300, name
        # not a blank canvas: a plot has many distinct colours
        assert np.unique(image.reshape(-1, image.shape[-1])[::37], axis=0).shape[0] > 20, name
        text = svg.read_text(encoding="utf-8")
        assert text.lstrip().startswith("<?xml") and "<svg" in text and len(text) > 5000, name


@pytest.mark.slow
def test_every_table_written_as_csv(built):
    out, first, _ = built
    assert sorted(first.tables) == sorted(TABLES)
    for name in TABLES:
        rows = _csv_rows(out / "tables" / f"{name}.csv")
        assert rows and all(any(v for v in r.values()) for r in rows), name


@pytest.mark.slow
def test_html_is_self_contained_and_pdf_has_pages(built, page):
    out, first, _ = built
    text, _ = page
    # nothing to fetch: no scripts, no remote sources; figures and formulas are data URIs
    assert "<script" not in text
    assert not re.search(r"""(src|href)=["']https?:""", text)
    assert text.count('src="data:image/png;base64,') == len(FIGURES)
    assert text.count('src="data:image/svg+xml;base64,') > 40  # Eqs. 11, 14, 19, errata...
    assert 'class="tex"' not in text  # no formula fell back to its LaTeX source
    for name in FIGURES:
        assert f'href="figures/{name}.svg"' in text
    pdf = first.pdf_path.read_bytes()
    assert pdf.startswith(b"%PDF") and pdf.rstrip().endswith(b"%%EOF")
    assert len(re.findall(rb"/Type\s*/Page\b", pdf)) > 15
    numbers = json.loads(first.json_path.read_text(encoding="utf-8"))
    assert numbers["settings"]["fast"] is True
    assert set(numbers["sections"]) >= {"model", "identification", "diagnosis"}


@pytest.mark.slow
def test_sections_in_the_papers_order(page):
    text, _ = page
    headings = re.findall(r"<h2 [^>]*>([^<]+)</h2>", text)
    order = [
        "Summary",
        "II. Planar",
        "III. Output-error",
        "IV.A Phase",
        "IV.B Describing",
        "IV.C Lyapunov",
        "Linearisation",
        "Errata",
        "Sim-to-real",
        "How to reproduce",
    ]
    positions = [next(i for i, h in enumerate(headings) if h.startswith(o)) for o in order]
    assert positions == sorted(positions)
    figure_order = [text.index(f'id="{name}"') for name in FIGURES]
    assert figure_order == sorted(figure_order)


# ----------------------------------------------------------------------------- numbers
@pytest.mark.slow
def test_table2_equals_identify(built, page, identified, start):
    out, first, _ = built
    _, tables = page
    est = identified
    rows = {r["parameter"]: r for r in _csv_rows(out / "tables" / "table2_estimates.csv")}
    html_rows = {
        r[0]: dict(zip(tables["table2_estimates"][0], r, strict=True))
        for r in tables["table2_estimates"][1:]
    }
    starts = {r["parameter"]: r for r in _csv_rows(out / "tables" / "identification_start.csv")}
    assert set(rows) == set(est.estimates) == set(pendctl.params.AERO_NAMES) == set(starts)
    for name, (e, s, sc) in est.estimates.items():
        csv_row = rows[name]
        # the CSV keeps full precision
        assert float(csv_row["estimate"]) == pytest.approx(e, rel=1e-9)
        assert float(csv_row["s (Cramér-Rao)"]) == pytest.approx(s, rel=1e-6)
        assert float(csv_row["s (colored residuals)"]) == pytest.approx(sc, rel=1e-6)
        # the page shows them to the printed precision
        cell = html_rows[name]
        assert cell["estimate"] == TABLE2_FORMATS["estimate"].format(e)
        assert cell["s (colored residuals)"] == TABLE2_FORMATS["s (colored residuals)"].format(sc)
        # the stated start is the database fit, not the truth that made the flight
        assert float(starts[name]["start"]) == pytest.approx(getattr(start, name), rel=1e-6)
        assert float(starts[name]["sidecar value"]) == getattr(P, name)
        # and the synthetic truth (Table 2 of the paper) lies within 4 colored errors
        assert abs(e - getattr(P, name)) < 4.0 * sc, name
        assert sc > s > 0.0
    # the start is far from the truth in units of the final errors: the fit had work to do
    away = [abs(getattr(start, n) - getattr(P, n)) / est.estimates[n][2] for n in est.estimates]
    assert min(away) > 5.0 and max(away) > 50.0
    # the convergence history: stages ending on the whole record, the last one converged
    stages = _csv_rows(out / "tables" / "identification_convergence.csv")
    assert [int(r["stage"]) for r in stages] == list(range(1, len(est.stages) + 1))
    assert float(stages[-1]["window end [s]"]) == pytest.approx(est.flight.time_s[-1])
    assert stages[-1]["converged"] == "True" and est.converged


@pytest.mark.slow
def test_limit_cycle_table_equals_the_analysis_api(built, identified, identified_cycles):
    """The analysis is of the identified parameters (not of the truth)."""
    out, _, _ = built
    from pendctl.analysis import parachute_describing_function

    P = identified.parameters
    rows = {
        (r["method"], r["model"]): r
        for r in _csv_rows(out / "tables" / "limit_cycle_three_ways.csv")
    }
    for model in ("rotational", "full"):
        lc = identified_cycles[model]
        row = rows[("shooting", model)]
        assert float(row["amplitude [rad]"]) == pytest.approx(lc.amplitude_rad, rel=1e-9)
        assert float(row["period [s]"]) == pytest.approx(lc.period_s, rel=1e-9)
        # the 900-s simulation settles on the shooting cycle
        sim = rows[("simulation, 900 s", model)]
        assert float(sim["amplitude [rad]"]) == pytest.approx(lc.amplitude_rad, rel=1e-4)
    df = parachute_describing_function(P)
    row = rows[("describing function (numeric N)", "rotational")]
    assert float(row["amplitude [rad]"]) == pytest.approx(df.amplitude_rad, rel=1e-9)
    # the DF approximates the rotational cycle it is derived from within a few per cent
    rot = float(rows[("shooting", "rotational")]["amplitude [rad]"])
    assert float(row["amplitude [rad]"]) == pytest.approx(rot, rel=0.05)
    # the reported error is (DF - full) / full
    full = float(rows[("shooting", "full")]["amplitude [rad]"])
    err = float(row["amplitude error [%]"])
    assert err == pytest.approx(100 * (df.amplitude_rad - full) / full, rel=1e-9)


@pytest.mark.slow
def test_beyond_the_plane_equals_the_spatial_api(built, page, identified, identified_cycles):
    """The 3-D section: its figures in the page, its multipliers those of the spatial API
    called here, the in-plane ones the planar model's, the counts behind the map and the
    trigger plot stated."""
    from pendctl.analysis.spatial import coning_solution, embedded_planar_cycle
    from pendctl.analysis.spatial_trigger import steady_descent_eigenvalues
    from pendctl.report.spatial_study import FAST

    out, first, _ = built
    text, tables = page
    assert '<h2 id="beyond-the-plane-the-cluster-in-3-d">' in text
    for name in ("spatial_trajectories", "spatial_regime_map", "spatial_trigger_probability"):
        assert f'<figure id="{name}"><img' in text
    P = identified.parameters
    cyc = embedded_planar_cycle(P, planar=identified_cycles["full"])
    cone = coning_solution(P)
    got = {}
    for r in _csv_rows(out / "tables" / "spatial_floquet.csv"):
        got.setdefault((r["solution"], r["block"]), []).append(
            complex(float(r["Re μ"]), float(r["Im μ"]))
        )
    for key, want in (
        (("planar cycle", "in-plane"), cyc.in_plane_multipliers),
        (("planar cycle", "out-of-plane"), cyc.out_of_plane_multipliers),
        (("steady coning", "all"), cone.floquet_multipliers),
    ):
        assert np.allclose(got[key], want, rtol=1e-6, atol=1e-9), key
    # reflection symmetry: the in-plane block is the planar full model's cycle, and the
    # cycle turned about the vertical is a cycle (multiplier 1)
    planar = sorted(identified_cycles["full"].floquet_multipliers, key=abs)
    assert np.allclose(sorted(got[("planar cycle", "in-plane")], key=abs), planar, atol=1e-6)
    assert abs(got[("planar cycle", "out-of-plane")][0] - 1.0) < 1e-6
    modes = {r["motion"]: r for r in _csv_rows(out / "tables" / "spatial_modes.csv")}
    co = modes["steady coning"]
    assert float(co["amplitude or cone angle [rad]"]) == pytest.approx(
        cone.cone_angle_rad, rel=1e-8
    )
    assert float(co["rotation rate Ω [rad/s]"]) == pytest.approx(cone.rotation_rate_rad_s, rel=1e-8)
    assert float(co["period [s]"]) == pytest.approx(
        2 * np.pi / abs(cone.rotation_rate_rad_s), rel=1e-6
    )
    assert (co["stable in 3-D"] == "True") == cone.stable
    html_row = dict(zip(tables["spatial_modes"][0], tables["spatial_modes"][2], strict=True))
    assert html_row["amplitude or cone angle [rad]"] == f"{cone.cone_angle_rad:.5g}"
    row = modes["planar limit cycle in 3-D"]
    assert float(row["amplitude or cone angle [rad]"]) == pytest.approx(cyc.amplitude_rad, rel=1e-9)
    # the map and the trigger plot state how many simulations are behind them
    numbers = first.numbers["spatial"]
    n_map = len(FAST.cn_alpha_factors) * len(FAST.alpha_o_factors) * len(FAST.cn_alphadot_factors)
    assert numbers["regime_map"]["n_simulations"] == n_map * FAST.n_initial
    counts = np.array(numbers["regime_map"]["counts"])
    assert counts.shape == (2, 2, 3, 5) and np.all(counts.sum(axis=-1) == FAST.n_initial)
    assert f"{n_map * FAST.n_initial} simulations at h = 0.1 s" in text
    assert f"{FAST.trigger_runs} simulations of {FAST.trigger_duration_s:g} s" in text
    assert text.count(" s wall time") >= 2
    lam = steady_descent_eigenvalues(P)[0].real
    assert numbers["trigger"]["lam_per_s"] == pytest.approx(lam, rel=1e-9)
    # the onsets plotted grow as exp(lambda t): ten times the gradient, ln(10)/lambda sooner
    tr = numbers["trigger"]
    g, on, gust = (
        np.array(tr[k], dtype=float) for k in ("gradient_per_s", "onset_time_s", "has_gust")
    )
    use = (gust == 0) & np.isfinite(on)
    assert use.sum() >= 10
    slope = np.polyfit(np.log(g[use]), on[use], 1)[0]
    assert slope == pytest.approx(-1.0 / lam, rel=0.02)


@pytest.mark.slow
def test_eq19_and_table1_equal_the_derivation(built, page, identified):
    out, _, _ = built
    from pendctl.derivation import eq19_coefficients_numeric

    P = identified.parameters
    co = eq19_coefficients_numeric(P)
    rows = {r["coefficient"]: r for r in _csv_rows(out / "tables" / "eq19_coefficients.csv")}
    for key in ("b", "k1", "k2", "a1", "a2", "a3"):
        assert float(rows[key]["value (pinned sign)"]) == pytest.approx(co[key], rel=1e-12)
    # b from the closed form of Eq. 14's damping: -(n q S / (m_C L)) (C_Nadot + C_Nalpha tau / 2)
    c = P.n_chutes * P.q_ss_psf * P.S_ref_ft2 / (P.m_C_slug * P.L_ft)
    tau = P.R_C_ft / P.V_ss_fps
    assert co["b"] == pytest.approx(-c * (P.CN_alphadot + 0.5 * P.CN_alpha * tau), rel=1e-9)
    t1 = {
        r["parameter"]: float(r["value"])
        for r in _csv_rows(out / "tables" / "table1_system_parameters.csv")
    }
    assert t1["S_ref (single parachute)"] == 10563.0 and t1["capsule weight"] == 21906.0
    assert t1["canopy lever arm L − R_L"] == pytest.approx(121.0)


@pytest.mark.slow
def test_diagnosis_verdicts(built):
    out, first, _ = built
    rows = _csv_rows(out / "tables" / "diagnosis_verdicts.csv")
    assert [r["answer"] for r in rows] == ["none", "capsule_drag"]
    # the fast build still finds the sealed answer, and nothing in the baseline's own data
    assert [r["verdict"] for r in rows] == ["none", "capsule_drag"]
    case = first.numbers["diagnosis"]["diagnosis"]["case"]["verdict"]
    assert float(rows[1]["gap after"]) == pytest.approx(case["gap_after"], rel=1e-12)
    assert case["gap_after"] < 0.8 * case["gap_before"]


# ----------------------------------------------------------------------------- cache
@pytest.mark.slow
def test_rerun_comes_from_the_cache(built):
    out, first, second = built
    assert not any(first.cached.values())
    assert all(second.cached.values()) and set(second.cached) == set(first.cached)
    assert second.wall_time_s < 0.5 * first.wall_time_s
    assert sorted(second.figures) == sorted(FIGURES)
    assert second.numbers["identification"] == first.numbers["identification"]
    for name in FIGURES:
        assert (out / "figures" / f"{name}.png").stat().st_size > 0


@pytest.mark.slow
def test_a_damaged_cache_is_recomputed_to_the_same_numbers(built, capsys):
    """An altered number and a truncated figure in the cache: dropped, redone, same report."""
    out, first, _ = built
    sections = out / ".cache" / "sections"
    (errata,) = sections.glob("errata-fast-*")
    index = errata / "section.json"
    count = str(first.numbers["errata"]["errata"]["count"]).encode()
    raw = index.read_bytes()
    assert b'"count": ' + count in raw
    index.write_bytes(raw.replace(b'"count": ' + count, b'"count": 99', 1))
    (model,) = sections.glob("model-fast-*")
    png = model / "files" / "figures" / "fig01_cn_ca_stable_unstable.png"
    png.write_bytes(png.read_bytes()[:200])
    capsys.readouterr()
    third = build_report(out, fast=True, progress=False, pdf=False)
    notes = [line for line in capsys.readouterr().err.splitlines() if line.startswith("cache:")]
    assert len(notes) == 2, notes
    assert any("errata-fast-" in n and "does not match its hash" in n for n in notes)
    assert any("fig01_cn_ca_stable_unstable.png does not match its hash" in n for n in notes)
    assert third.cached["errata"] is False and third.cached["model"] is False
    assert sum(third.cached.values()) == len(third.cached) - 2
    assert json.dumps(third.numbers, sort_keys=True) == json.dumps(first.numbers, sort_keys=True)
    assert mpimg.imread(out / "figures" / "fig01_cn_ca_stable_unstable.png").shape[0] > 200


def test_cache_key_follows_inputs_and_sources(tmp_path):
    cache = ResultCache(tmp_path / "cache")
    src = tmp_path / "module.py"
    src.write_text("x = 1\n")
    key = cache.key("demo", {"a": 1}, ("pendctl.params",), files=[src])
    assert key == cache.key("demo", {"a": 1}, ("pendctl.params",), files=[src])
    assert key != cache.key("demo", {"a": 2}, ("pendctl.params",), files=[src])
    assert key != cache.key("demo", {"a": 1}, ("pendctl.simulation",), files=[src])
    src.write_text("x = 2\n")
    assert key != cache.key("demo", {"a": 1}, ("pendctl.params",), files=[src])
    # the closure follows imports: the simulator needs the parameters and the kernels
    closure = module_closure(["pendctl.simulation"])
    assert {"pendctl.params", "pendctl.model.integrator", "pendctl.simulation"} <= set(closure)
    assert "pendctl.diagnosis.engine" not in closure
    # an object that cannot be pickled is simply not cached
    assert cache.store_result("demo", key, lambda: None) is False
    assert cache.load_result("demo", key) is None
    disabled = ResultCache(tmp_path / "cache", enabled=False)
    assert cache.store_result("demo", key, {"v": 1}) and disabled.load_result("demo", key) is None


# ----------------------------------------------------------------------------- pieces
def test_report_document_round_trip(tmp_path):
    rep = Report(tmp_path, "Demo", "subtitle")
    rep.section("First", "Text with $\\alpha^2$ inline.")
    rep.equation(r"\left[\begin{matrix}1 & 2\end{matrix}\right]", "a matrix")
    rep.table(
        [
            {"name": "x", "value": 1.23456789, "ok": True, "missing": None},
            {"name": "y", "value": math.nan, "ok": False, "missing": None},
        ],
        "demo_table",
        "A table.",
        "{:.3f}",
    )
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    rep.figure(fig, "demo_figure", "A figure.")
    plt.close(fig)
    html_path, pdf_path = rep.write("demo"), rep.write_pdf("demo")
    text = html_path.read_text(encoding="utf-8")
    assert "<td>1.235</td>" in text and "<td>yes</td>" in text and "<td>–</td>" in text
    assert text.count("data:image/svg+xml") == 2  # the inline alpha^2 and the matrix
    assert (tmp_path / "figures" / "demo_figure.svg").stat().st_size > 1000
    rows = _csv_rows(tmp_path / "tables" / "demo_table.csv")
    assert float(rows[0]["value"]) == 1.23456789  # full precision in the CSV
    assert pdf_path.read_bytes().startswith(b"%PDF")
    # The figure is drawn from its own PDF (vectors), as a form on a page.
    from pypdf import PdfReader

    assert (tmp_path / "figures" / "demo_figure.pdf").stat().st_size > 1000
    forms = []
    for page in PdfReader(pdf_path).pages:
        xobjects = page["/Resources"].get_object().get("/XObject")
        if xobjects is not None:
            forms += [x.get_object()["/Subtype"] for x in xobjects.get_object().values()]
    # At least the figure's form (matplotlib 3.8's PDF backend may add one of its own).
    assert forms.count("/Form") >= 1
    with pytest.raises(ValueError, match="demo_empty"):
        rep.table([], "demo_empty", "no rows")
    with pytest.raises(ValueError, match="layout"):
        rep.table([{"a": 1}], "demo_layout", "bad", layout="columns")


@pytest.mark.slow
def test_mathtext_rewrites_and_errata_render():
    assert to_mathtext(r"\underbrace{a + b}_{\text{linear}} + c") == "a + b + c"
    assert to_mathtext(r"\left[\begin{matrix}0 & 0\end{matrix}\right]") == r"\left[0,\ 0\right]"
    assert not is_renderable(r"\frac{a}{")
    assert split_inline_math(r"cost \$5 and $x$") == [(r"cost \$5 and ", False), ("x", True)]
    from pendctl.derivation import errata_table

    formulas = [
        piece
        for row in errata_table()
        for col in (row.printed, row.derived, row.difference)
        for piece, is_math in split_inline_math(col)
        if is_math
    ]
    assert len(formulas) > 30
    assert all(is_renderable(to_mathtext(f)) for f in formulas)


def test_command_line_rejects_bad_usage(capsys):
    from pendctl.report.__main__ import main

    with pytest.raises(SystemExit) as exc:
        main(["--no-such-option"])
    assert exc.value.code == 2
    assert "usage" in capsys.readouterr().err


def test_readme_shows_a_report_figure_and_the_two_commands():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", readme)
    assert images, "README shows no figure"
    for image in images:
        path = ROOT / html_lib.unescape(image)
        assert path.is_file() and path.stat().st_size > 10_000, image
        assert path.stem in FIGURES
    setup = readme.split("## Set-up", 1)[1].split("##", 1)[0]
    commands = re.findall(r"^make \w+", setup, flags=re.M)
    assert commands == ["make reports", "make test"]


class _Stream:
    """A text stream that says whether it is a terminal."""

    def __init__(self, tty: bool):
        self.tty, self.parts = tty, []

    def isatty(self):
        return self.tty

    def write(self, text):
        self.parts.append(text)

    def flush(self):
        pass

    @property
    def text(self):
        return "".join(self.parts)


def test_progress_bar_on_a_terminal_lines_in_a_log_nothing_when_quiet():
    from pendctl.report.build import _Progress

    def run(stream, enabled=True):
        bar = _Progress(2, enabled=enabled, stream=stream)
        for title in ("first step", "second step"):
            start = bar.start(title)
            bar.detail("a sub-step")
            bar.done(start)
        bar.warn("cache: dropped x (reason); recomputing")
        bar.close()
        return stream.text

    terminal = run(_Stream(tty=True))
    assert (
        "second step: 100%" in terminal and "2/2 [" in terminal and "first step: 0.0 s" in terminal
    )
    assert "\r" in terminal and "[1/2]" not in terminal  # a redrawn bar, not step lines
    log = run(_Stream(tty=False))
    assert "\r" not in log
    assert log.splitlines()[:2] == ["[1/2] first step ...", "        a sub-step"]
    assert "[2/2] second step: " in log
    quiet = run(_Stream(tty=True), enabled=False)
    assert quiet == "cache: dropped x (reason); recomputing\n"  # only the cache note


@pytest.mark.slow
def test_residual_panels_read_like_the_main_panels_and_their_legends_cover_no_trace():
    """Fit figures: residual labels and ticks at the main panels' size; every legend beside
    the axes, not over the traces."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.transforms import Bbox

    from pendctl.flightdata import FlightData
    from pendctl.report.figures import STYLE, fit_residual_figure, styled

    t = np.arange(0.0, 60.0, 0.1)
    swing = 0.3 * np.sin(2 * np.pi * t / 14)
    flight = FlightData(time_s=t, theta_rad=swing, v_down_air_fps=32 + 3 * swing,
                        v_lat_air_fps=4 * swing, name="x")  # fmt: skip
    simulated = {"theta_rad": 0.98 * swing, "v_down_air_fps": 32 + 2.9 * swing,
                 "v_lat_air_fps": 3.9 * swing}  # fmt: skip
    with styled():
        fig = fit_residual_figure(flight, simulated, "x")  # laid out by tight_layout
        renderer = fig.canvas.get_renderer()
        axes = fig.axes
        assert len(axes) == 6
        for main, resid in zip(axes[0::2], axes[1::2], strict=True):
            for ax in (main, resid):
                assert ax.yaxis.label.get_size() == pytest.approx(STYLE["axes.labelsize"])
                tick = ax.get_yticklabels()[0]
                assert tick.get_size() == pytest.approx(STYLE["ytick.labelsize"])
            legend = resid.get_legend()
            assert legend is not None and "rms" in legend.get_texts()[0].get_text()
        for ax in axes:
            legend = ax.get_legend()
            if legend is None:
                continue
            box = legend.get_window_extent(renderer)
            inside = Bbox.intersection(box, ax.get_window_extent(renderer))
            assert inside is None or inside.width <= 0 or inside.height <= 0
        # The residual labels fit their panels' height (no overlap with the next label).
        for resid in axes[1::2]:
            label = resid.yaxis.label.get_window_extent(renderer)
            assert label.height <= resid.get_window_extent(renderer).height
