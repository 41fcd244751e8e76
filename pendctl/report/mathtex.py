"""LaTeX from sympy rendered offline with matplotlib's mathtext (SVG for HTML, text for PDF).

sympy's ``latex()`` output is almost entirely inside the subset of TeX that mathtext
parses; :func:`to_mathtext` rewrites the few constructs it does not (``matrix``
environments, ``\\underbrace``, ``\\tag``), and :func:`is_renderable` tells whether the
result parses, so a caller can fall back to showing the source instead of failing.

Examples
--------
>>> to_mathtext(r"\\left[\\begin{matrix}0 & 0\\end{matrix}\\right]")
'\\\\left[0,\\\\ 0\\\\right]'
>>> is_renderable(r"\\frac{a}{b}"), is_renderable(r"\\frac{a}{")
(True, False)
>>> svg_data_uri(r"\\alpha^2").startswith("data:image/svg+xml;base64,")
True
"""

from __future__ import annotations

import base64
import contextlib
import functools
import hashlib
import io
import re
from pathlib import Path

__all__ = [
    "to_mathtext",
    "is_renderable",
    "render_svg",
    "render_png",
    "svg_data_uri",
    "disk_cache",
    "split_inline_math",
    "MATH_FONTSET",
]

#: Computer Modern glyphs: the equations look like the paper's.
MATH_FONTSET = "cm"

_MATRIX = re.compile(r"\\begin\{[pbv]?matrix\}(.*?)\\end\{[pbv]?matrix\}", re.S)
_TAG = re.compile(r"\\tag\{[^}]*\}")


def _matching_brace(text: str, start: int) -> int:
    """Index of the ``}`` closing the ``{`` at ``text[start]``."""
    depth = 0
    for i in range(start, len(text)):
        if text[i] == "{":
            depth += 1
        elif text[i] == "}":
            depth -= 1
            if depth == 0:
                return i
    raise ValueError(f"latex: unbalanced braces in {text[:60]!r}")


def _drop_underbraces(tex: str) -> str:
    r"""``\underbrace{X}_{L}`` -> ``X`` (mathtext has no under-braces; the caller labels)."""
    key = r"\underbrace"
    while (i := tex.find(key)) >= 0:
        open_brace = tex.index("{", i)
        close = _matching_brace(tex, open_brace)
        body = tex[open_brace + 1 : close]
        rest = tex[close + 1 :]
        if rest.startswith("_{"):
            rest = rest[_matching_brace(rest, 1) + 1 :]
        tex = tex[:i] + body + rest
    return tex


def to_mathtext(tex: str) -> str:
    """Rewrite sympy LaTeX into the mathtext subset (matrices as comma lists, no tags)."""

    def matrix(m):
        rows = [r.strip() for r in m.group(1).split(r"\\")]
        return r";\ ".join(r",\ ".join(c.strip() for c in row.split("&")) for row in rows)

    tex = _MATRIX.sub(matrix, tex)
    tex = _TAG.sub("", tex)
    return _drop_underbraces(tex).strip()


_DISK_CACHE: list[Path | None] = [None]


@contextlib.contextmanager
def disk_cache(folder):
    """Keep rendered formulas in ``folder`` (parsing one takes tens of milliseconds).

    Inside the context, :func:`render_svg`, :func:`render_png` and :func:`is_renderable`
    read and write ``folder/<sha256>.svg|.png|.fail``; a rebuild then parses nothing.
    """
    previous = _DISK_CACHE[0]
    _DISK_CACHE[0] = Path(folder)
    try:
        yield
    finally:
        _DISK_CACHE[0] = previous


def _render(tex: str, size_pt: float, fmt: str, dpi: float | None) -> bytes:
    from matplotlib import __version__ as mpl_version
    from matplotlib import rc_context
    from matplotlib.font_manager import FontProperties
    from matplotlib.mathtext import math_to_image

    folder = _DISK_CACHE[0]
    path = None
    if folder is not None:
        digest = hashlib.sha256(
            f"{tex}|{size_pt}|{fmt}|{dpi}|{MATH_FONTSET}|{mpl_version}".encode()
        ).hexdigest()[:32]
        path = folder / f"{digest}.{fmt}"
        cached = _read_cached(path)
        if cached is not None:
            return cached
        if _read_cached(path.with_suffix(".fail")) is not None:
            raise ValueError(f"mathtext cannot parse {tex[:60]!r} (cached)")
    buf = io.BytesIO()
    try:
        with rc_context(
            {"mathtext.fontset": MATH_FONTSET, "svg.fonttype": "path", "svg.hashsalt": "pendctl"}
        ):
            math_to_image(f"${tex}$", buf, prop=FontProperties(size=size_pt), dpi=dpi, format=fmt)
    except ValueError:
        if path is not None:
            _write_cached(path.with_suffix(".fail"), b"")
        raise
    data = buf.getvalue()
    if fmt == "svg":  # drop the metadata (creation date): the same formula, the same bytes
        data = re.sub(rb"<metadata>.*?</metadata>", b"", data, flags=re.S)
    if path is not None:
        _write_cached(path, data)
    return data


def _read_cached(path: Path) -> bytes | None:
    """A verified cache file's content; None when absent or failing its hash (then removed)."""
    from .cache import CacheEntryError, read_verified, remove_entry

    if not (path.exists() or path.is_symlink()):
        return None
    try:
        return read_verified(path)
    except CacheEntryError:
        remove_entry(path)
        return None


def _write_cached(path: Path, data: bytes) -> None:
    """Keep ``data`` with its hash; a cache that cannot be written is simply not used."""
    from .cache import write_verified

    try:
        write_verified(path, data)
    except OSError:
        pass


@functools.lru_cache(maxsize=4096)
def render_svg(tex: str, size_pt: float = 12.0) -> bytes:
    """SVG of one formula (tightly cropped, glyphs as paths so no font is needed to view it).

    Raises
    ------
    ValueError
        If mathtext cannot parse ``tex``.
    """
    return _render(tex, size_pt, "svg", None)


@functools.lru_cache(maxsize=4096)
def render_png(tex: str, size_pt: float = 12.0, dpi: float = 250.0) -> bytes:
    """PNG of one formula at ``dpi`` (its size in inches is pixels / dpi).

    Raises
    ------
    ValueError
        If mathtext cannot parse ``tex``.
    """
    return _render(tex, size_pt, "png", dpi)


@functools.lru_cache(maxsize=4096)
def is_renderable(tex: str) -> bool:
    """Whether mathtext parses ``tex`` (without the surrounding dollars)."""
    try:
        render_svg(tex, 12.0)
    except ValueError:
        return False
    return True


def svg_data_uri(tex: str, size_pt: float = 12.0) -> str:
    """``data:`` URI of :func:`render_svg`, for an ``<img>`` in a self-contained page."""
    data = base64.b64encode(render_svg(tex, size_pt)).decode("ascii")
    return f"data:image/svg+xml;base64,{data}"


def split_inline_math(text: str) -> list[tuple[str, bool]]:
    """Split Markdown-style ``text $math$ text`` into ``(piece, is_math)`` pairs.

    Examples
    --------
    >>> split_inline_math("a $x^2$ b")
    [('a ', False), ('x^2', True), (' b', False)]
    """
    out = []
    for i, piece in enumerate(re.split(r"(?<!\\)\$", text)):
        if piece:
            out.append((piece, i % 2 == 1))
    return out
