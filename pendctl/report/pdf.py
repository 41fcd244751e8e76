"""The report as a PDF, typeset with matplotlib alone (no LaTeX, no system libraries).

:func:`write_pdf` flows the blocks of a :class:`~pendctl.report.document.Report` down A4
pages drawn as matplotlib figures and collected by ``PdfPages``: headings and wrapped
paragraphs as text, formulas with mathtext (scaled down to the text width when they are
wider), figures as vectors (each figure's own PDF placed in its box afterwards,
:mod:`pendctl.report.pdfvector`; a figure without one as its PNG, embedded at its full
resolution) with the caption below,
tables as a grid (font shrunk to fit) or, for wide text tables, one record per row. A block
never straddles a page, except a table, which continues with its header repeated.
"""

from __future__ import annotations

import io
import textwrap
from datetime import date
from pathlib import Path

import matplotlib.image as mpimg
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from .mathtex import MATH_FONTSET, is_renderable, render_png, split_inline_math, to_mathtext
from .pdfvector import Placement, figure_size_pt, place_figures

__all__ = ["write_pdf"]

PAGE_W_IN, PAGE_H_IN = 8.27, 11.69  # A4
MARGIN_X_IN, MARGIN_TOP_IN, MARGIN_BOTTOM_IN = 0.8, 0.75, 0.8
TEXT_W_IN = PAGE_W_IN - 2 * MARGIN_X_IN
BODY_PT = 9.5
LEADING = 1.38
#: Formulas are rendered once at this size and resolution, then scaled.
_MATH_PT, _MATH_DPI = 12.0, 300.0
#: Least resolution of a bitmap on the page [pixels per inch]. Bitmaps are embedded with
#: their own pixels (``interpolation="none"``), not resampled to the page's 100 dpi; a
#: figure's PNG is made wide enough for this at the text width (``Report.figure``).
MIN_PRINT_PPI = 200.0


def _escape_dollars(text: str) -> str:
    """Plain text for matplotlib: a dollar sign is a dollar, not the start of a formula."""
    return text.replace(r"\$", "$").replace("$", r"\$")


def _math_or_source(tex: str) -> str:
    """``$tex$`` if mathtext parses it, else the source as plain text."""
    tex = to_mathtext(tex)
    return f"${tex}$" if is_renderable(tex) else _escape_dollars(tex)


class _Layout:
    """A cursor moving down pages; every method places one thing and advances it."""

    def __init__(self, pdf: PdfPages, footer: str):
        self.pdf = pdf
        self.footer = footer
        self.page_number = 0
        self.placements = []  # the vector figures, placed once the pages are written
        self.fig = None
        self.y = 0.0  # inches from the top of the page
        self._char_w = {}
        self._new_page()

    # ---------------------------------------------------------------- pages
    def _new_page(self):
        self._flush()
        self.fig = Figure(figsize=(PAGE_W_IN, PAGE_H_IN))
        FigureCanvasAgg(self.fig)
        self.renderer = self.fig.canvas.get_renderer()
        self.page_number += 1
        self.y = MARGIN_TOP_IN

    def _flush(self):
        if self.fig is None:
            return
        self.fig.text(
            0.5,
            0.35 / PAGE_H_IN,
            f"{self.footer}  ·  {self.page_number}",
            ha="center",
            va="bottom",
            fontsize=7,
            color="0.4",
        )
        self.pdf.savefig(self.fig)
        self.fig = None

    def close(self):
        self._flush()

    def _room(self) -> float:
        return PAGE_H_IN - MARGIN_BOTTOM_IN - self.y

    def _ensure(self, height_in: float):
        if height_in > self._room() and self.y > MARGIN_TOP_IN + 1e-9:
            self._new_page()

    # ---------------------------------------------------------------- measuring
    def _fy(self, y_in: float) -> float:
        return 1.0 - y_in / PAGE_H_IN

    def _fx(self, x_in: float) -> float:
        return x_in / PAGE_W_IN

    def _text(self, x_in, y_in, s, **kw):
        kw.setdefault("fontsize", BODY_PT)
        return self.fig.text(self._fx(x_in), self._fy(y_in), s, va="top", **kw)

    def _extent_in(self, artist) -> tuple[float, float]:
        bb = artist.get_window_extent(self.renderer)
        return bb.width / self.fig.dpi, bb.height / self.fig.dpi

    def _chars_per_line(self, size_pt, width_in, family="sans-serif", style="normal"):
        key = (size_pt, family, style)
        if key not in self._char_w:
            sample = "the quick brown fox jumps over the lazy dog THETA 0.1234, (rad/s) "
            t = self._text(0, 0, sample * 2, fontsize=size_pt, family=family, style=style)
            self._char_w[key] = self._extent_in(t)[0] / len(sample * 2)
            t.remove()
        return max(20, int(width_in / self._char_w[key] * 0.97))

    def _line_h(self, size_pt) -> float:
        return size_pt * LEADING / 72.0

    # ---------------------------------------------------------------- blocks
    def title(self, title: str, subtitle: str):
        for line in textwrap.wrap(
            title, self._chars_per_line(17, TEXT_W_IN, style="normal") * 9 // 10
        ):  # bold is wider
            self._text(MARGIN_X_IN, self.y, line, fontsize=17, weight="bold")
            self.y += self._line_h(17)
        self.y += 0.12
        if subtitle:
            for line in textwrap.wrap(subtitle, self._chars_per_line(10, TEXT_W_IN)):
                self._text(MARGIN_X_IN, self.y, line, fontsize=10, color="0.25")
                self.y += self._line_h(10)
        self._text(
            MARGIN_X_IN, self.y, f"built {date.today().isoformat()}", fontsize=8, color="0.4"
        )
        self.y += 0.35

    def heading(self, text: str, level: int):
        size = 13.5 if level == 2 else 11
        if level == 2 and self.y > MARGIN_TOP_IN + 4.0:
            self._new_page()  # main sections start on a fresh page unless it is nearly empty
        self._ensure(self._line_h(size) + 1.2)  # keep a heading with what follows
        self.y += 0.12 if level == 2 else 0.06
        self._text(MARGIN_X_IN, self.y, text, fontsize=size, weight="bold")
        self.y += self._line_h(size) + 0.06

    def _wrapped(self, text, size_pt, indent_in=0.0, width_in=None, **kw):
        """Lines of ``text``: plain parts wrapped, ``$...$`` parts placed whole."""
        width_in = (TEXT_W_IN - indent_in) if width_in is None else width_in
        lines = []
        for piece, is_math in split_inline_math(text):
            if is_math:
                lines.append(("math", piece))
                continue
            n = self._chars_per_line(
                size_pt, width_in, kw.get("family", "sans-serif"), kw.get("style", "normal")
            )
            for paragraph in piece.split("\n"):
                lines += [("text", s) for s in textwrap.wrap(paragraph, n) if s.strip()]
        return lines

    def _place_lines(self, lines, size_pt, x_in, width_in, **kw):
        for kind, s in lines:
            if kind == "math":
                self._formula(s, size_pt + 0.5, x_in, width_in)
                continue
            self._ensure(self._line_h(size_pt))
            self._text(x_in, self.y, _escape_dollars(s), fontsize=size_pt, **kw)
            self.y += self._line_h(size_pt)

    def paragraph(self, text: str, size_pt=BODY_PT, indent_in=0.0, **kw):
        lines = self._wrapped(text, size_pt, indent_in, **kw)
        if len(lines) <= 4:
            self._ensure(len(lines) * self._line_h(size_pt))
        self._place_lines(lines, size_pt, MARGIN_X_IN + indent_in, TEXT_W_IN - indent_in, **kw)
        self.y += 0.08

    def bullets(self, items):
        for item in items:
            lines = self._wrapped(item, BODY_PT, 0.25)
            self._ensure(self._line_h(BODY_PT))
            self._text(MARGIN_X_IN + 0.08, self.y, "•", fontsize=BODY_PT)
            self._place_lines(lines, BODY_PT, MARGIN_X_IN + 0.25, TEXT_W_IN - 0.25)
        self.y += 0.08

    def code(self, text: str):
        size = 7.8
        lines = text.splitlines() or [""]
        height = len(lines) * self._line_h(size) + 0.12
        self._ensure(min(height, self._room()))
        n = self._chars_per_line(size, TEXT_W_IN - 0.2, "monospace")
        for raw in lines:
            for line in textwrap.wrap(raw, n, subsequent_indent="    ") or [""]:
                self._ensure(self._line_h(size))
                self.fig.patches.append(
                    Rectangle(
                        (self._fx(MARGIN_X_IN), self._fy(self.y + self._line_h(size))),
                        TEXT_W_IN / PAGE_W_IN,
                        self._line_h(size) / PAGE_H_IN,
                        transform=self.fig.transFigure,
                        color="0.95",
                        zorder=0,
                    )
                )
                self._text(
                    MARGIN_X_IN + 0.1,
                    self.y,
                    _escape_dollars(line),
                    fontsize=size,
                    family="monospace",
                )
                self.y += self._line_h(size)
        self.y += 0.12

    def _formula(self, tex: str, size_pt: float, x_in: float, width_in: float, center=False):
        """A formula as the PNG that mathtext renders once per formula (disk-cached)."""
        tex = to_mathtext(tex)
        if not is_renderable(tex):
            lines = textwrap.wrap(tex, self._chars_per_line(size_pt - 1, width_in, "monospace"))
            self._place_lines(
                [("text", s) for s in lines], size_pt - 1, x_in, width_in, family="monospace"
            )
            return
        img = mpimg.imread(io.BytesIO(render_png(tex, _MATH_PT, _MATH_DPI)), format="png")
        h_px, w_px = img.shape[:2]
        scale = size_pt / _MATH_PT
        w, h = w_px / _MATH_DPI * scale, h_px / _MATH_DPI * scale
        if w > width_in:
            w, h = width_in, h * width_in / w
        self._ensure(h + 0.04)
        x0 = x_in + (max(0.0, (width_in - w) / 2) if center else 0.0)
        ax = self.fig.add_axes((self._fx(x0), self._fy(self.y + h), w / PAGE_W_IN, h / PAGE_H_IN))
        ax.imshow(img, interpolation="none")
        ax.set_axis_off()
        self.y += h + 0.06

    def equation(self, latex: str, label: str = ""):
        self.y += 0.04
        if label:
            self._ensure(self._line_h(8.5) + 0.4)
            self._text(MARGIN_X_IN + 0.2, self.y, label, fontsize=8.5, color="0.35")
            self.y += self._line_h(8.5)
        self._formula(latex, 12.0, MARGIN_X_IN + 0.2, TEXT_W_IN - 0.2, center=True)
        self.y += 0.06

    def figure(self, png_path: Path, caption: str, pdf_path: Path | None = None):
        """A figure across the text width, its caption below: the vectors of ``pdf_path``
        (placed by :func:`~pendctl.report.pdfvector.place_figures`) or the PNG's pixels."""
        if pdf_path is not None:
            img = None
            w_pt, h_pt = figure_size_pt(pdf_path)
            aspect = h_pt / w_pt
        else:
            img = mpimg.imread(png_path)
            aspect = img.shape[0] / img.shape[1]
        width = TEXT_W_IN
        height = width * aspect
        max_h = (PAGE_H_IN - MARGIN_TOP_IN - MARGIN_BOTTOM_IN) * 0.78
        if height > max_h:
            width, height = width * max_h / height, max_h
        cap_lines = self._wrapped(caption, 8.5, width_in=TEXT_W_IN)
        self._ensure(height + 0.1 + len(cap_lines) * self._line_h(8.5))
        x0 = MARGIN_X_IN + (TEXT_W_IN - width) / 2
        if img is None:
            bottom_in = PAGE_H_IN - self.y - height
            self.placements.append(
                Placement(self.page_number - 1, 72 * x0, 72 * bottom_in, 72 * width,
                          72 * height, pdf_path)
            )  # fmt: skip
        else:
            ax = self.fig.add_axes(
                (self._fx(x0), self._fy(self.y + height), width / PAGE_W_IN, height / PAGE_H_IN)
            )
            ax.imshow(img, interpolation="none")
            ax.set_axis_off()
        self.y += height + 0.1
        self._place_lines(cap_lines, 8.5, MARGIN_X_IN, TEXT_W_IN, color="0.15")
        self.y += 0.18

    # ---------------------------------------------------------------- tables
    def _cell_text(self, text, is_math_col):
        if not is_math_col:
            return _escape_dollars(text)
        out = []
        for piece, is_math in split_inline_math(text):
            out.append(_math_or_source(piece) if is_math else _escape_dollars(piece))
        return "".join(out)

    def table(self, block: dict):
        caption_lines = self._wrapped(block["caption"], 8.5)
        if block.get("layout") == "records" or not self._grid(block, caption_lines):
            self._records(block, caption_lines)

    def _grid(self, block, caption_lines) -> bool:
        keys, rows = block["columns"], block["cells"]
        math_cols = set(block.get("math_columns", ()))
        texts = [[_wrap_header(self._cell_text(k, False)) for k in keys]] + [
            [self._cell_text(c, k in math_cols) for k, c in zip(keys, r, strict=True)] for r in rows
        ]
        size = 8.0
        widths = [0.0] * len(keys)
        for r, row in enumerate(texts):
            for j, s in enumerate(row):
                t = self._text(
                    0,
                    0,
                    s,
                    fontsize=size,
                    weight="bold" if r == 0 else "normal",
                    math_fontfamily=MATH_FONTSET,
                )
                widths[j] = max(widths[j], self._extent_in(t)[0])
                t.remove()
        pad = 0.12
        total = sum(widths) + pad * len(keys)
        if total > TEXT_W_IN:
            scale = (TEXT_W_IN - pad * len(keys)) / sum(widths)
            if size * scale < 5.5:
                return False
            size *= scale
            widths = [w * scale for w in widths]
            total = TEXT_W_IN
        row_h = self._line_h(size) + 0.05
        header_lines = max(t.count("\n") + 1 for t in texts[0])
        head_row_h = header_lines * self._line_h(size) + 0.05
        head_h = len(caption_lines) * self._line_h(8.5) + row_h * min(len(texts), 4)
        self._ensure(head_h)
        self._place_lines(caption_lines, 8.5, MARGIN_X_IN, TEXT_W_IN, color="0.15")
        self.y += 0.04

        def draw_row(row, header):
            x = MARGIN_X_IN
            height = head_row_h if header else row_h
            if header:
                self.fig.patches.append(
                    Rectangle(
                        (self._fx(x), self._fy(self.y + height)),
                        total / PAGE_W_IN,
                        height / PAGE_H_IN,
                        transform=self.fig.transFigure,
                        color="0.9",
                        zorder=0,
                    )
                )
            for j, s in enumerate(row):
                self._text(
                    x + pad / 2,
                    self.y + 0.03,
                    s,
                    fontsize=size,
                    weight="bold" if header else "normal",
                    math_fontfamily=MATH_FONTSET,
                )
                x += widths[j] + pad
            self.y += height
            self.fig.add_artist(_hline(self, MARGIN_X_IN, MARGIN_X_IN + total, self.y))

        self.fig.add_artist(_hline(self, MARGIN_X_IN, MARGIN_X_IN + total, self.y))
        draw_row(texts[0], True)
        for row in texts[1:]:
            if row_h > self._room():  # continue on the next page, header repeated
                self._new_page()
                self.fig.add_artist(_hline(self, MARGIN_X_IN, MARGIN_X_IN + total, self.y))
                draw_row(texts[0], True)
            draw_row(row, False)
        self.y += 0.2
        return True

    def _records(self, block, caption_lines):
        """One record per row: the first two cells as a bold line, then ``key: value``."""
        keys, rows = block["columns"], block["cells"]
        math_cols = set(block.get("math_columns", ()))
        self._ensure(len(caption_lines) * self._line_h(8.5) + 0.8)
        self._place_lines(caption_lines, 8.5, MARGIN_X_IN, TEXT_W_IN, color="0.15")
        self.y += 0.05
        size = 8.0
        label_w = 0.0
        for key in keys[2:]:
            t = self._text(0, 0, f"{key}:", fontsize=size, weight="bold")
            label_w = max(label_w, self._extent_in(t)[0])
            t.remove()
        indent = 0.15
        value_x = MARGIN_X_IN + indent + label_w + 0.1
        value_w = MARGIN_X_IN + TEXT_W_IN - value_x
        for row in rows:
            self._ensure(3 * self._line_h(size))
            head = "   ".join(row[:2])
            self._text(
                MARGIN_X_IN, self.y, _escape_dollars(head), fontsize=size + 0.5, weight="bold"
            )
            self.y += self._line_h(size + 0.5)
            for key, text in zip(keys[2:], row[2:], strict=True):
                if not text or text == "–":
                    continue
                self._ensure(self._line_h(size))
                self._text(
                    MARGIN_X_IN + indent,
                    self.y,
                    f"{key}:",
                    fontsize=size,
                    weight="bold",
                    color="0.3",
                )
                if key not in math_cols:
                    text = text.replace("$", "")
                lines = self._wrapped(text, size, width_in=value_w)
                self._place_lines(lines, size, value_x, value_w)
            self.y += 0.1
        self.y += 0.15


def _wrap_header(text: str, width: int = 14) -> str:
    """A long column header on two or more lines (tables are narrow, headers wordy)."""
    return "\n".join(textwrap.wrap(text, max(width, max(map(len, text.split()), default=1))))


def _hline(layout: _Layout, x0_in, x1_in, y_in):
    from matplotlib.lines import Line2D

    y = layout._fy(y_in)
    return Line2D(
        [layout._fx(x0_in), layout._fx(x1_in)],
        [y, y],
        lw=0.5,
        color="0.55",
        transform=layout.fig.transFigure,
    )


def write_pdf(report, path) -> Path:
    """Typeset ``report`` (a :class:`~pendctl.report.document.Report`) into ``path``.

    Returns
    -------
    Path
    """
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    with PdfPages(tmp, metadata={"Title": report.title, "Creator": "pendctl"}) as pdf:
        layout = _Layout(pdf, report.title)
        layout.title(report.title, report.subtitle)
        for block in report.blocks:
            kind = block["kind"]
            if kind == "heading":
                layout.heading(block["text"], block["level"])
            elif kind == "paragraph":
                layout.paragraph(block["text"])
            elif kind == "bullets":
                layout.bullets(block["items"])
            elif kind == "code":
                layout.code(block["text"])
            elif kind == "html":
                if block.get("text"):
                    layout.paragraph(block["text"])
            elif kind == "equation":
                layout.equation(block["latex"], block.get("label", ""))
            elif kind == "figure":
                vector = report.out_dir / block["pdf"] if block.get("pdf") else None
                if vector is not None and not vector.is_file():
                    vector = None
                layout.figure(report.out_dir / block["png"], block["caption"], vector)
            elif kind == "table":
                layout.table(block)
            else:
                raise ValueError(f"block kind: unknown {kind!r}")
        layout.close()
    if layout.placements:
        place_figures(tmp, layout.placements)
    tmp.replace(path)
    return path
