"""Vector figures in the report's PDF: each figure's own PDF placed on its page as a form.

matplotlib's ``PdfPages`` cannot take another PDF, so :mod:`pendctl.report.pdf` leaves a
box for every figure and :func:`place_figures` fills the boxes afterwards: the single page
of the figure's PDF (``Figure.savefig(..., format="pdf")``) becomes a Form XObject of the
report page, drawn scaled into the box. The figure's content stream is copied as it is
(still compressed, never parsed), so placing a figure costs about as much as copying its
bytes; its fonts and images come along as the form's resources. Lines, text and markers
thus stay vectors: sharp at any zoom, and the figure's labels are text a reader can find.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

__all__ = ["Placement", "figure_size_pt", "place_figures"]


@dataclass(frozen=True)
class Placement:
    """Where one figure goes: the page (from 0) and the box, in points from the page's
    lower left corner."""

    page: int
    x_pt: float
    y_pt: float
    width_pt: float
    height_pt: float
    pdf_path: Path


def figure_size_pt(pdf_path) -> tuple[float, float]:
    """Width and height of the first page of ``pdf_path``, points."""
    from pypdf import PdfReader

    box = PdfReader(pdf_path).pages[0].mediabox
    return float(box.width), float(box.height)


def place_figures(path, placements) -> None:
    """Draw every figure of ``placements`` into its box of the PDF at ``path`` (rewritten
    in place, through a temporary file)."""
    from pypdf import PdfReader, PdfWriter
    from pypdf.generic import ArrayObject, DictionaryObject, NameObject

    path = Path(path)
    writer = PdfWriter(clone_from=PdfReader(path))
    for k, placement in enumerate(placements):
        page = writer.pages[placement.page]
        name = NameObject(f"/PendctlFig{k}")
        form = _form_xobject(writer, placement.pdf_path)
        resources = page.setdefault(NameObject("/Resources"), DictionaryObject()).get_object()
        xobjects = resources.setdefault(NameObject("/XObject"), DictionaryObject()).get_object()
        xobjects[name] = form
        box = form.get_object()["/BBox"]
        left, bottom, right, top = (float(v) for v in box)
        scale = min(placement.width_pt / (right - left), placement.height_pt / (top - bottom))
        x = placement.x_pt - scale * left
        y = placement.y_pt - scale * bottom
        draw = _stream(writer, f"q {scale:.6f} 0 0 {scale:.6f} {x:.4f} {y:.4f} cm {name} Do Q")
        contents = page.get(NameObject("/Contents"))
        if contents is None:
            parts = []
        elif isinstance(contents.get_object(), ArrayObject):
            parts = list(contents.get_object())
        else:
            parts = [contents]
        page[NameObject("/Contents")] = ArrayObject([*parts, draw])
    tmp = path.with_name(path.name + ".vec")
    with open(tmp, "wb") as handle:
        writer.write(handle)
    tmp.replace(path)


def _form_xobject(writer, pdf_path):
    """The first page of ``pdf_path`` as a Form XObject of ``writer`` (indirect)."""
    from pypdf import PdfReader
    from pypdf.generic import ArrayObject, FloatObject, NameObject

    page = PdfReader(pdf_path).pages[0]
    contents = page["/Contents"].get_object()
    if isinstance(contents, list):  # matplotlib writes one stream; join several if not
        data = b"\n".join(part.get_object().get_data() for part in contents)
        form = _stream(writer, data).get_object()
    else:
        form = contents.clone(writer, force_duplicate=True)
    form[NameObject("/Type")] = NameObject("/XObject")
    form[NameObject("/Subtype")] = NameObject("/Form")
    form[NameObject("/BBox")] = ArrayObject(FloatObject(float(v)) for v in page.mediabox)
    form[NameObject("/Resources")] = page["/Resources"].get_object().clone(writer)
    return form.indirect_reference or writer._add_object(form)


def _stream(writer, data):
    """A new (compressed) content stream in ``writer``, indirect."""
    from pypdf.generic import DecodedStreamObject

    stream = DecodedStreamObject()
    stream.set_data(data.encode("ascii") if isinstance(data, str) else data)
    return writer._add_object(stream.flate_encode())
