"""A small self-contained HTML report: sections of text, figures (PNG embedded, SVG beside
it) and tables (also written as CSV). No network access is needed to view it."""

from __future__ import annotations

import base64
import csv
import html
import io
from pathlib import Path

from .._io import atomic_write_text

__all__ = ["Report"]

_STYLE = """
body { font-family: sans-serif; max-width: 60em; margin: 2em auto; line-height: 1.45; }
h1 { border-bottom: 2px solid #333; } h2 { border-bottom: 1px solid #aaa; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; } td, th { border: 1px solid #bbb;
padding: 0.2em 0.6em; text-align: right; } th { background: #eee; }
figure { margin: 1.5em 0; } figcaption { font-size: 0.9em; color: #333; }
img { max-width: 100%; } code, pre { background: #f4f4f4; }
"""


class Report:
    """Collects sections, writes ``<out>/<name>.html`` and the figure/table files beside it.

    Parameters
    ----------
    out_dir : path
        Output folder (created).
    title : str
    """

    def __init__(self, out_dir, title: str):
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.title = title
        self._parts: list[str] = []
        self.figures: dict[str, Path] = {}
        self.tables: dict[str, Path] = {}

    def section(self, title: str, text: str = ""):
        self._parts.append(f"<h2>{html.escape(title)}</h2>")
        if text:
            self.paragraph(text)

    def paragraph(self, text: str):
        self._parts.append(f"<p>{html.escape(text)}</p>")

    def raw_html(self, fragment: str):
        self._parts.append(fragment)

    def figure(self, fig, name: str, caption: str):
        """Save ``fig`` as PNG and SVG under ``figures/`` and embed the PNG."""
        fig_dir = self.out_dir / "figures"
        fig_dir.mkdir(exist_ok=True)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=130, bbox_inches="tight")
        png = buf.getvalue()
        (fig_dir / f"{name}.png").write_bytes(png)
        fig.savefig(fig_dir / f"{name}.svg", bbox_inches="tight")
        self.figures[name] = fig_dir / f"{name}.png"
        data = base64.b64encode(png).decode("ascii")
        self._parts.append(
            f'<figure><img alt="{html.escape(name)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )

    def table(self, rows: list[dict], name: str, caption: str, fmt: str = "{:.6g}"):
        """Render ``rows`` (dicts with the same keys) and write ``tables/<name>.csv``."""
        if not rows:
            raise ValueError(f"table {name}: no rows")
        tab_dir = self.out_dir / "tables"
        tab_dir.mkdir(exist_ok=True)
        keys = list(rows[0])
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
        atomic_write_text(tab_dir / f"{name}.csv", buf.getvalue())
        self.tables[name] = tab_dir / f"{name}.csv"

        def cell(v):
            return fmt.format(v) if isinstance(v, float) else html.escape(str(v))

        head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
        body = "".join(
            "<tr>" + "".join(f"<td>{cell(r[k])}</td>" for k in keys) + "</tr>" for r in rows
        )
        self._parts.append(
            f"<table><caption>{html.escape(caption)}</caption><tr>{head}</tr>{body}</table>"
        )

    def to_html(self) -> str:
        return (
            "<!DOCTYPE html><html><head><meta charset='utf-8'>"
            f"<title>{html.escape(self.title)}</title><style>{_STYLE}</style></head><body>"
            f"<h1>{html.escape(self.title)}</h1>" + "\n".join(self._parts) + "</body></html>"
        )

    def write(self, name: str = "pendulum_report") -> Path:
        path = self.out_dir / f"{name}.html"
        atomic_write_text(path, self.to_html())
        return path
