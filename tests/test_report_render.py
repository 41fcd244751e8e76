"""The report as a reader sees it: the HTML opened in headless Chromium (every image decodes,
nothing is wider than the window, every internal link lands, a screenshot of the first
screen) and the PDF rasterised and read back by poppler (page count, figure resolution,
extractable text). See docs/report.md, "How the report is checked".

Without Chromium, ChromeDriver, selenium or poppler these tests skip and say how to install
them; where ``CI`` or ``PENDCTL_REQUIRE_BROWSER`` is set (``.ci/run`` does both) they fail
instead, so a green CI run always means the page was looked at.
"""

from __future__ import annotations

import html as html_lib
import os
import re
import shutil
import subprocess
from pathlib import Path
from urllib.parse import unquote, urlsplit

import matplotlib

matplotlib.use("Agg")

import matplotlib.image as mpimg  # noqa: E402
import pytest  # noqa: E402

from pendctl.report.pdf import TEXT_W_IN  # noqa: E402

pytestmark = pytest.mark.slow

#: Window widths a reader has: a laptop and a narrow (half-screen, tablet) window [px].
VIEWPORTS_PX = (1280, 800)
WINDOW_HEIGHT_PX = 800
#: Resolution a bitmap figure must have on the PDF page to stay sharp when zoomed [1/in].
MIN_FIGURE_PPI = 200.0

INSTALL = {
    "browser": "Debian/Ubuntu: `sudo apt-get install chromium chromium-driver`",
    "selenium": "`pip install 'pendctl[test]'` (or `pip install selenium`)",
    "poppler": "Debian/Ubuntu: `sudo apt-get install poppler-utils`",
}


def _required() -> bool:
    """In CI (``CI`` set, as CI services do) or with ``PENDCTL_REQUIRE_BROWSER`` the tools
    are part of the job: missing means failed, not skipped."""
    flags = (os.environ.get("CI", ""), os.environ.get("PENDCTL_REQUIRE_BROWSER", ""))
    return any(f.strip().lower() not in ("", "0", "false", "no") for f in flags)


def _missing(what: str, detail: str):
    message = f"{detail}; install with {INSTALL[what]}"
    if _required():
        pytest.fail(f"{message} (required here: CI or PENDCTL_REQUIRE_BROWSER is set)")
    pytest.skip(message)


def _which(*names: str) -> str | None:
    return next((p for p in map(shutil.which, names) if p), None)


def _poppler(tool: str) -> str:
    path = _which(tool)
    if path is None:
        _missing("poppler", f"{tool} (poppler-utils) not found")
    return path


def _run(*args) -> str:
    return subprocess.run(
        [str(a) for a in args], check=True, capture_output=True, text=True, timeout=120
    ).stdout


# ----------------------------------------------------------------------------- the browser
@pytest.fixture(scope="module")
def browser():
    """Headless Debian Chromium driven by its own ChromeDriver (nothing downloaded)."""
    try:
        from selenium import webdriver
        from selenium.common.exceptions import WebDriverException
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        _missing("selenium", "selenium is not installed")
    binary = _which("chromium", "chromium-browser", "google-chrome")
    driver_path = _which("chromedriver")
    if binary is None or driver_path is None:
        _missing("browser", "Chromium or ChromeDriver not found")
    options = webdriver.ChromeOptions()
    options.binary_location = binary
    for arg in (
        "--headless=new",
        "--no-sandbox",  # CI runs as root, where Chromium's sandbox refuses to start
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--hide-scrollbars",
        "--force-device-scale-factor=1",
        f"--window-size={VIEWPORTS_PX[0]},{WINDOW_HEIGHT_PX}",
    ):
        options.add_argument(arg)
    try:
        driver = webdriver.Chrome(service=Service(executable_path=driver_path), options=options)
    except WebDriverException as exc:
        pytest.fail(f"Chromium did not start under ChromeDriver: {exc.msg}")
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


def _viewport(driver, width_px: int):
    """The layout viewport (what CSS sees) at ``width_px`` x WINDOW_HEIGHT_PX, scale 1."""
    driver.execute_cdp_cmd(
        "Emulation.setDeviceMetricsOverride",
        {"width": width_px, "height": WINDOW_HEIGHT_PX, "deviceScaleFactor": 1, "mobile": False},
    )
    assert driver.execute_script("return window.innerWidth") == width_px


@pytest.fixture(scope="module")
def page(browser, request):
    """The report's HTML loaded from disk (a reader double-clicking the file). The build is
    asked for only once the browser is there, so a skip costs no build."""
    _, result = request.getfixturevalue("fast_report")
    out = request.getfixturevalue("fast_report_pages")
    _viewport(browser, VIEWPORTS_PX[0])
    browser.get((out / result.html_path.name).resolve().as_uri())
    assert browser.execute_script("return document.readyState") == "complete"
    return browser, out, result


_IMAGES_JS = """
const imgs = Array.from(document.images);
return Promise.all(imgs.map(i => i.decode().then(() => null, () => null))).then(() =>
  imgs.map(i => ({src: i.currentSrc.slice(0, 60), alt: i.alt, complete: i.complete,
                  w: i.naturalWidth, h: i.naturalHeight, shown: i.getBoundingClientRect().width,
                  figure: i.closest('figure') !== null})));
"""


def test_every_image_decodes(page):
    driver, _, result = page
    images = driver.execute_script(_IMAGES_JS)
    broken = [i for i in images if not i["complete"] or i["w"] == 0 or i["h"] == 0]
    assert not broken, f"{len(broken)} image(s) do not decode: {broken[:5]}"
    figures = [i for i in images if i["figure"]]
    assert len(figures) == len(result.figures)
    # a figure is drawn at a readable size, not shrunk to a thumbnail
    assert min(i["shown"] for i in figures) > 400, sorted(i["shown"] for i in figures)[:3]
    assert len(images) - len(figures) > 40  # the formulas (Eqs. 11, 14, 19, errata)


# The outermost elements reaching past the right edge of the window that no scrolling box
# holds (their descendants would only repeat them).
_OVERFLOW_JS = """
const limit = document.documentElement.clientWidth;
const scrolls = e => ['auto', 'scroll', 'hidden'].includes(getComputedStyle(e).overflowX);
const held = e => { for (let p = e.parentElement; p && p !== document.body; p = p.parentElement)
  if (scrolls(p)) return true; return false; };
const sticksOut = e => e.getBoundingClientRect().right > limit + 0.5;
const over = [];
for (const e of document.body.querySelectorAll('*')) {
  const r = e.getBoundingClientRect();
  if (r.width > 0 && sticksOut(e) && !held(e)
      && (e.parentElement === document.body || !sticksOut(e.parentElement)))
    over.push({name: e.tagName.toLowerCase() + (e.id ? '#' + e.id : ''),
               right: Math.round(r.right)});
}
return {scroll: document.documentElement.scrollWidth, client: limit, over: over};
"""

#: Overflows known and not yet mended (see docs/report.md, "How the report is checked").
#: Every table sits in a scrolling box (``div.table``), so none is expected; a name listed
#: here would make the test xfail instead of fail.
KNOWN_OVERFLOW: set[str] = set()


@pytest.mark.parametrize("width_px", VIEWPORTS_PX)
def test_nothing_wider_than_the_window(page, width_px):
    driver, _, _ = page
    _viewport(driver, width_px)
    try:
        found = driver.execute_script(_OVERFLOW_JS)
    finally:
        _viewport(driver, VIEWPORTS_PX[0])
    assert found["client"] == width_px
    over = {f"{o['name']} (right edge at {o['right']} px)": o["name"] for o in found["over"]}
    message = f"at {width_px} px the page is {found['scroll']} px wide: {sorted(over)}"
    if found["scroll"] <= found["client"]:
        assert not over, message
        return
    assert over, f"{message}, yet no element sticks out"
    unknown = sorted(k for k, name in over.items() if name not in KNOWN_OVERFLOW)
    assert not unknown, f"at {width_px} px these elements overflow the window: {unknown}"
    pytest.xfail(f"known overflow, {message}")


_LINKS_JS = """
return Array.from(document.querySelectorAll('a[href]')).map(a => ({
  raw: a.getAttribute('href'), url: a.href,
  ok: a.hash && a.origin === location.origin && a.pathname === location.pathname
      ? document.getElementById(decodeURIComponent(a.hash.slice(1))) !== null : null}));
"""


def test_internal_links_resolve(page):
    driver, out, result = page
    links = driver.execute_script(_LINKS_JS)
    anchors = [a for a in links if a["raw"].startswith("#")]
    files = [a for a in links if not a["raw"].startswith("#") and not urlsplit(a["raw"]).scheme]
    dangling = [a["raw"] for a in anchors if not a["ok"]]
    assert not dangling, f"links to no element: {dangling[:10]}"
    missing = []
    for a in files:
        path = Path(unquote(urlsplit(a["url"]).path))
        if not path.is_file() or path.stat().st_size == 0:
            missing.append(a["raw"])
        elif not path.resolve().is_relative_to(out.resolve()):
            missing.append(f"{a['raw']} (outside the report folder)")
    assert not missing, f"links to files that are not there: {missing[:10]}"
    # the contents list points at every section, each figure links its SVG
    assert len(anchors) >= 10
    assert {f"figures/{name}.svg" for name in result.figures} <= {a["raw"] for a in files}


def test_screenshot_of_the_first_screen(page, tmp_path_factory):
    driver, _, _ = page
    driver.execute_script("window.scrollTo(0, 0)")
    path = tmp_path_factory.mktemp("report-screenshot") / "report_first_screen_1280.png"
    assert driver.save_screenshot(str(path))
    print(f"screenshot of the report's first screen: {path}")
    shot = mpimg.imread(path)
    assert shot.shape[:2] == (WINDOW_HEIGHT_PX, VIEWPORTS_PX[0])
    # something is drawn: text and rules cover a fair part of the screen, not a blank page
    ink = (shot[..., :3].min(axis=-1) < 0.6).mean()
    assert 0.01 < ink < 0.5, ink


# ----------------------------------------------------------------------------- the PDF
POPPLER = ("pdfinfo", "pdftoppm", "pdfimages", "pdftotext")


@pytest.fixture(scope="module")
def pdf(request):
    """The PDF of the build (once poppler is known to be there)."""
    for tool in POPPLER:
        _poppler(tool)
    _, result = request.getfixturevalue("fast_report")
    return request.getfixturevalue("fast_report_pages") / result.pdf_path.name


def _pages(info: str) -> int:
    return int(re.search(r"^Pages:\s+(\d+)", info, flags=re.M).group(1))


def test_pdf_pages_render_and_are_numbered(pdf, tmp_path):
    pdfinfo, pdftoppm = _poppler("pdfinfo"), _poppler("pdftoppm")
    pages = _pages(_run(pdfinfo, pdf))
    _run(pdftoppm, "-r", "24", "-png", pdf, tmp_path / "page")
    images = sorted(tmp_path.glob("page-*.png"))
    assert len(images) == pages > 15
    for image in images:
        pixels = mpimg.imread(image)[..., :3]
        # A4 at 24 dpi, every page carries text (at least its footer) and nothing bleeds
        assert pixels.shape[:2] == pytest.approx((281, 198), abs=2), image.name
        assert (pixels.min(axis=-1) < 0.8).mean() > 1e-3, f"{image.name} is blank"
    # the typesetter's footer numbers run 1..N with N the PDF's own page count
    text = _run(_poppler("pdftotext"), "-layout", pdf, "-")
    footers = [int(n) for n in re.findall(r"·\s+(\d+)\s*$", text, flags=re.M)]
    assert footers == list(range(1, pages + 1)), (footers[:5], pages)


def test_pdf_figures_are_sharp(pdf):
    """Every bitmap on a page (the formulas; a figure is one only without its vector PDF)
    has at least MIN_FIGURE_PPI; vector drawing has no resolution to check."""
    listing = _run(_poppler("pdfimages"), "-list", pdf).splitlines()
    header = listing[0].split()
    rows = [dict(zip(header, line.split(), strict=False)) for line in listing[2:]]
    images = [r for r in rows if r["type"] == "image"]
    blurry = [
        f"page {r['page']}: {r['width']}x{r['height']} px at {r['x-ppi']}x{r['y-ppi']} ppi"
        for r in images
        if min(float(r["x-ppi"]), float(r["y-ppi"])) < MIN_FIGURE_PPI
    ]
    assert not blurry, f"{len(blurry)} of {len(images)} bitmaps below {MIN_FIGURE_PPI:g} ppi: " + (
        "; ".join(blurry[:5])
    )


def _bitmap_areas_in2(pdfimages: str, path) -> list[float]:
    """Areas that the bitmaps of ``path`` cover at their placed sizes, square inches."""
    listing = _run(pdfimages, "-list", path).splitlines()
    header = listing[0].split()
    rows = [dict(zip(header, line.split(), strict=False)) for line in listing[2:]]
    return [
        int(r["width"]) / float(r["x-ppi"]) * int(r["height"]) / float(r["y-ppi"]) for r in rows
    ]


def test_pdf_figures_are_vectors(pdf):
    """Every figure is drawn in the PDF from its own PDF: that file is vectors (a bitmap at
    most for a colour bar's gradient, which matplotlib rasterises), and its words (axis
    labels, legends, titles) are text of the report's PDF."""
    from pendctl.report.pdfvector import figure_size_pt

    pdfimages, pdftotext = _poppler("pdfimages"), _poppler("pdftotext")
    folder = pdf.parent / "figures"
    figures = sorted(folder.glob("*.pdf"))
    assert len(figures) == len(list(folder.glob("*.png"))) >= 10
    report_text = " ".join(_run(pdftotext, pdf, "-").split())
    missing, placed_in2 = {}, []
    for figure in figures:
        w_pt, h_pt = figure_size_pt(figure)
        bitmaps = sum(_bitmap_areas_in2(pdfimages, figure))
        assert bitmaps < 0.05 * w_pt * h_pt / 72**2, f"{figure.name}: {bitmaps:.2f} in2 bitmap"
        placed_in2.append(TEXT_W_IN**2 * h_pt / w_pt)  # at most this big on the page
        words = {w for w in _run(pdftotext, figure, "-").split() if len(w) >= 4 and w.isalpha()}
        assert words, f"{figure.name}: no text"
        lost = sorted(w for w in words if w not in report_text)
        if len(lost) > 0.05 * len(words):
            missing[figure.name] = lost[:5]
    assert not missing, f"figure words not found as text in the PDF: {missing}"
    # No bitmap on the report's pages is figure-sized (formulas and colour bars are small).
    largest = max(_bitmap_areas_in2(pdfimages, pdf), default=0.0)
    assert largest < 0.5 * min(placed_in2), f"a {largest:.1f}-in2 bitmap on a page"


def test_pdf_text_is_extractable(pdf):
    """The text is text (searchable, copyable): every section title of the HTML is found
    in pdftotext's output, in order."""
    text = " ".join(_run(_poppler("pdftotext"), pdf, "-").split())
    page = pdf.with_suffix(".html").read_text(encoding="utf-8")
    headings = [html_lib.unescape(h) for h in re.findall(r"<h2[^>]*>([^<]+)</h2>", page)]
    assert len(headings) >= 10
    positions = []
    for heading in headings:
        words = " ".join(heading.split()[:4])
        assert words in text, f"heading {heading!r} not in the PDF's text"
        positions.append(text.index(words))
    assert positions == sorted(positions)
    assert len(text) > 20_000
