"""``python -m pendctl.derivation``: print the errata page (``> docs/errata.md``)."""

from .errata import render_errata_markdown

if __name__ == "__main__":  # pragma: no cover - regeneration entry point
    print(render_errata_markdown(), end="")
