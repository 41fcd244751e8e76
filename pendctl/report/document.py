"""A small self-contained report document: sections of text, equations, figures and tables.

A :class:`Report` is a list of plain blocks (JSON-ready dicts) with two renderings: a
self-contained HTML page (:meth:`Report.write`; PNG figures and SVG equations embedded, so
it opens offline and needs no network access) and a PDF (:meth:`Report.write_pdf`, drawn
with matplotlib, see :mod:`pendctl.report.pdf`). Figures are also written as PNG, SVG and
PDF (the PDF report's vectors) under ``figures/`` and tables as CSV under ``tables/``
beside the page.

Examples
--------
>>> import tempfile, matplotlib
>>> matplotlib.use("Agg")
>>> import matplotlib.pyplot as plt
>>> rep = Report(tempfile.mkdtemp(), "Example")
>>> rep.section("Numbers", "One table and one equation.")
>>> rep.equation(r"\\ddot\\theta + b \\dot\\theta + k_1 \\theta = 0")
>>> rep.table([{"name": "b", "value": -0.42}], "coefficients", "Eq. 19 coefficients.")
>>> fig, ax = plt.subplots()
>>> _ = ax.plot([0, 1], [0, 1])
>>> rep.figure(fig, "line", "A line.")
>>> plt.close(fig)
>>> rep.write().name, sorted(rep.figures), sorted(rep.tables)
('pendulum_report.html', ['line'], ['coefficients'])
"""

from __future__ import annotations

import base64
import copy
import csv
import html
import io
import math
import re
from pathlib import Path

from matplotlib import rcParams

from ..core.atomicio import atomic_write_text
from .mathtex import is_renderable, split_inline_math, svg_data_uri, to_mathtext

__all__ = ["Report", "format_cell"]

_STYLE = """
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; max-width: 62em;
margin: 2em auto; padding: 0 1em; line-height: 1.45; color: #111; }
h1 { border-bottom: 2px solid #333; margin-bottom: 0.2em; } .subtitle { color: #444; }
h2 { border-bottom: 1px solid #aaa; margin-top: 2.2em; } h3 { margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.6em 0 1.4em 0; font-size: 0.9em; }
div.table { overflow-x: auto; max-width: 100%; }
td, th { border: 1px solid #bbb; padding: 0.2em 0.6em; text-align: right;
vertical-align: middle; } th { background: #eee; }
td.text { text-align: left; } caption { caption-side: top; text-align: left;
font-size: 0.95em; padding-bottom: 0.3em; }
figure { margin: 1.5em 0; } figcaption { font-size: 0.9em; color: #222; }
figure img { max-width: 100%; } img.math { vertical-align: middle; }
div.equation { margin: 0.8em 0 0.8em 1.5em; overflow-x: auto; }
div.equation .label { color: #555; font-size: 0.85em; margin-right: 1em; }
code, pre { background: #f4f4f4; } pre { padding: 0.6em; overflow-x: auto; }
nav.toc { background: #fafafa; border: 1px solid #ddd; padding: 0.4em 1.2em; }
"""


def _png(fig, dpi: float) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight", metadata={"Software": None})
    return buf.getvalue()


def _print_sharp_png(fig, dpi: float) -> bytes:
    """PNG of ``fig`` at ``dpi`` or more: wide enough to be printed across the PDF's text
    width at :data:`~pendctl.report.pdf.MIN_PRINT_PPI` (the width is that of the tight crop,
    padding aside; a second try only if the crop came out narrower)."""
    from .pdf import MIN_PRINT_PPI, TEXT_W_IN

    needed_px = MIN_PRINT_PPI * TEXT_W_IN
    tight_w_in = fig.get_tightbbox().width
    dpi = max(dpi, 1.01 * needed_px / tight_w_in)
    png = _png(fig, dpi)
    width_px = int.from_bytes(png[16:20], "big")  # IHDR: the width follows the signature
    if width_px < needed_px:
        png = _png(fig, 1.02 * dpi * needed_px / width_px)
    return png


def _raster_dpi(width_in: float) -> float:
    """Resolution of the rasterised parts of a vector figure (a colour bar's gradient):
    :data:`~pendctl.report.pdf.MIN_PRINT_PPI` or more once the figure, ``width_in`` wide, is
    scaled to the PDF's text width."""
    from .pdf import MIN_PRINT_PPI, TEXT_W_IN

    return max(300.0, 1.05 * MIN_PRINT_PPI * TEXT_W_IN / width_in)


def format_cell(value, fmt: str = "{:.6g}") -> str:
    """Text of one table cell: floats with ``fmt``, booleans yes/no, None and NaN a dash."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return fmt.format(value)
    return str(value)


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"


def _math_html(tex: str, size_pt: float = 12.0) -> str:
    """An inline SVG image of ``tex``, or its source in <code> if mathtext cannot parse it."""
    tex = to_mathtext(tex)
    if not is_renderable(tex):
        return f'<code class="tex">{html.escape(tex)}</code>'
    return f'<img class="math" alt="{html.escape(tex)}" src="{svg_data_uri(tex, size_pt)}">'


def _rich_html(text: str) -> str:
    """Escape ``text``, rendering its ``$...$`` pieces as formulas."""
    return "".join(
        _math_html(piece) if is_math else html.escape(piece.replace(r"\$", "$"))
        for piece, is_math in split_inline_math(text)
    )


class Report:
    """Collects blocks; writes ``<out>/<name>.html``, the PDF, and figure/table files.

    Parameters
    ----------
    out_dir : path
        Output folder (created).
    title : str
    subtitle : str, optional

    Attributes
    ----------
    blocks : list of dict
        The document, one JSON-ready dict per block (``kind`` says which).
    figures, tables : dict of str to Path
        PNG of each figure and CSV of each table, by name.
    figure_dpi : int
        Resolution of the PNG figures (130), raised where the PDF needs more.
    """

    def __init__(self, out_dir, title: str, subtitle: str = ""):
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.title = title
        self.subtitle = subtitle
        self.blocks: list[dict] = []
        self.figure_dpi = 130
        self.figures: dict[str, Path] = {}
        self.tables: dict[str, Path] = {}

    # ------------------------------------------------------------------ text
    def section(self, title: str, text: str = ""):
        """A numbered-in-reading-order section heading, with an optional first paragraph."""
        self.blocks.append({"kind": "heading", "level": 2, "text": title})
        if text:
            self.paragraph(text)

    def subsection(self, title: str, text: str = ""):
        self.blocks.append({"kind": "heading", "level": 3, "text": title})
        if text:
            self.paragraph(text)

    def paragraph(self, text: str):
        """Plain text; ``$...$`` pieces are rendered as formulas."""
        self.blocks.append({"kind": "paragraph", "text": text})

    def bullets(self, items):
        self.blocks.append({"kind": "bullets", "items": [str(i) for i in items]})

    def code(self, text: str):
        """Preformatted text (commands, listings)."""
        self.blocks.append({"kind": "code", "text": text})

    def raw_html(self, fragment: str, text: str = ""):
        """An HTML fragment; ``text`` is what the PDF shows in its place (nothing if empty)."""
        self.blocks.append({"kind": "html", "html": fragment, "text": text})

    def equation(self, latex: str, label: str = ""):
        """A display formula from (sympy) LaTeX, e.g. ``sympy.latex(expr)``."""
        self.blocks.append({"kind": "equation", "latex": latex, "label": label})

    # ------------------------------------------------------------------ figures, tables
    def figure(self, fig, name: str, caption: str, dpi: int | None = None):
        """Save ``fig`` as PNG (``dpi``, default :attr:`figure_dpi`, raised where needed for
        200 ppi across the PDF's text width), SVG and PDF under ``figures/``; the page embeds
        the PNG, the PDF report the figure's PDF (vectors)."""
        dpi = self.figure_dpi if dpi is None else dpi
        fig_dir = self.out_dir / "figures"
        fig_dir.mkdir(exist_ok=True)
        png, svg = fig_dir / f"{name}.png", fig_dir / f"{name}.svg"
        png.write_bytes(_print_sharp_png(fig, dpi))
        # One tight box for both vector files: "tight" would lay the figure out twice more.
        box = fig.get_tightbbox().padded(rcParams["savefig.pad_inches"])
        fig.savefig(svg, format="svg", bbox_inches=box, metadata={"Date": None})
        vector = fig_dir / f"{name}.pdf"
        fig.savefig(
            vector, format="pdf", bbox_inches=box, dpi=_raster_dpi(box.width),
            metadata={"CreationDate": None},
        )  # fmt: skip
        self.figures[name] = png
        self.blocks.append(
            {
                "kind": "figure",
                "name": name,
                "caption": caption,
                "png": f"figures/{name}.png",
                "svg": f"figures/{name}.svg",
                "pdf": f"figures/{name}.pdf",
            }
        )

    def table(
        self,
        rows: list[dict],
        name: str,
        caption: str,
        fmt: str = "{:.6g}",
        *,
        formats: dict | None = None,
        math_columns=(),
        layout: str = "grid",
    ):
        """Render ``rows`` (dicts with the same keys) and write ``tables/<name>.csv``.

        Parameters
        ----------
        rows : list of dict
        name, caption : str
        fmt : str
            Format of float cells on the page (the CSV keeps full precision).
        formats : dict, optional
            Per-column formats overriding ``fmt``.
        math_columns : sequence of str
            Columns whose ``$...$`` pieces are formulas.
        layout : {"grid", "records"}
            How the PDF draws it: a grid, or one record per row (for wide text tables).
        """
        if not rows:
            raise ValueError(f"table {name}: no rows")
        if layout not in ("grid", "records"):
            raise ValueError(f"layout: must be 'grid' or 'records', got {layout!r}")
        keys = list(rows[0])
        tab_dir = self.out_dir / "tables"
        tab_dir.mkdir(exist_ok=True)
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        atomic_write_text(tab_dir / f"{name}.csv", buf.getvalue())
        self.tables[name] = tab_dir / f"{name}.csv"
        formats = formats or {}
        cells = [[format_cell(r[k], formats.get(k, fmt)) for k in keys] for r in rows]
        self.blocks.append(
            {
                "kind": "table",
                "name": name,
                "caption": caption,
                "columns": keys,
                "cells": cells,
                "math_columns": [k for k in keys if k in set(math_columns)],
                "layout": layout,
                "csv": f"tables/{name}.csv",
            }
        )

    # ------------------------------------------------------------------ replay
    def extend(self, blocks: list[dict]):
        """Append blocks recorded earlier (their figure/table files must be in ``out_dir``)."""
        for block in blocks:
            block = copy.deepcopy(block)
            if block["kind"] == "figure":
                self.figures[block["name"]] = self.out_dir / block["png"]
            elif block["kind"] == "table":
                self.tables[block["name"]] = self.out_dir / block["csv"]
            self.blocks.append(block)

    # ------------------------------------------------------------------ HTML
    def _block_html(self, block: dict) -> str:
        kind = block["kind"]
        if kind == "heading":
            level, text = block["level"], block["text"]
            return f'<h{level} id="{_slug(text)}">{html.escape(text)}</h{level}>'
        if kind == "paragraph":
            return f"<p>{_rich_html(block['text'])}</p>"
        if kind == "bullets":
            return "<ul>" + "".join(f"<li>{_rich_html(i)}</li>" for i in block["items"]) + "</ul>"
        if kind == "code":
            return f"<pre><code>{html.escape(block['text'])}</code></pre>"
        if kind == "html":
            return block["html"]
        if kind == "equation":
            label = block.get("label") or ""
            tag = f'<span class="label">{html.escape(label)}</span>' if label else ""
            return f'<div class="equation">{tag}{_math_html(block["latex"])}</div>'
        if kind == "figure":
            data = base64.b64encode((self.out_dir / block["png"]).read_bytes()).decode("ascii")
            name = html.escape(block["name"])
            return (
                f'<figure id="{name}"><img alt="{name}" src="data:image/png;base64,{data}">'
                f"<figcaption>{_rich_html(block['caption'])} "
                f'<a href="{html.escape(block["svg"])}">[SVG]</a></figcaption></figure>'
            )
        if kind == "table":
            math_cols = set(block.get("math_columns", ()))
            keys = block["columns"]
            head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)

            def cell(key, text):
                numeric = re.fullmatch(r"[-+−]?[\d.,eE+−%]+|–|yes|no", text) is not None
                klass = "" if numeric else ' class="text"'
                body = _rich_html(text) if key in math_cols else html.escape(text)
                return f"<td{klass}>{body}</td>"

            body = "".join(
                "<tr>" + "".join(cell(k, t) for k, t in zip(keys, row, strict=True)) + "</tr>"
                for row in block["cells"]
            )
            caption = (
                f'{_rich_html(block["caption"])} <a href="{html.escape(block["csv"])}">[CSV]</a>'
            )
            # A table wider than the window scrolls in its own box, not the page.
            return (
                f'<div class="table"><table id="{html.escape(block["name"])}">'
                f"<caption>{caption}</caption><tr>{head}</tr>{body}</table></div>"
            )
        raise ValueError(f"block kind: unknown {kind!r}")

    def to_html(self) -> str:
        """The whole page (figures and formulas embedded)."""
        toc = "".join(
            f'<li><a href="#{_slug(b["text"])}">{html.escape(b["text"])}</a></li>'
            for b in self.blocks
            if b["kind"] == "heading" and b["level"] == 2
        )
        subtitle = f'<p class="subtitle">{html.escape(self.subtitle)}</p>' if self.subtitle else ""
        return (
            "<!DOCTYPE html><html><head><meta charset='utf-8'>"
            f"<title>{html.escape(self.title)}</title><style>{_STYLE}</style></head><body>"
            f"<h1>{html.escape(self.title)}</h1>{subtitle}"
            f'<nav class="toc"><b>Contents</b><ol>{toc}</ol></nav>\n'
            + "\n".join(self._block_html(b) for b in self.blocks)
            + "</body></html>"
        )

    def write(self, name: str = "pendulum_report") -> Path:
        """Write ``<out>/<name>.html`` and return its path."""
        path = self.out_dir / f"{name}.html"
        atomic_write_text(path, self.to_html())
        return path

    def write_pdf(self, name: str = "pendulum_report") -> Path:
        """Write ``<out>/<name>.pdf`` (matplotlib only) and return its path."""
        from .pdf import write_pdf

        return write_pdf(self, self.out_dir / f"{name}.pdf")
