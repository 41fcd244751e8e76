"""The strict JSON parser of the tests: NaN, Infinity and -Infinity are refused.

Python's :func:`json.loads` accepts those tokens, which JavaScript, jq, Go and Rust
parsers reject; every test that reads a ``--json`` output parses it with
:func:`strict_loads` (docs/cli.md, common behaviour).
"""

from __future__ import annotations

import json
from pathlib import Path


def _refuse(token: str):
    raise ValueError(f"non-standard JSON token {token!r}")


def strict_loads(text: str):
    """``json.loads`` that raises ValueError on NaN, Infinity and -Infinity."""
    return json.loads(text, parse_constant=_refuse)


def strict_load(path) -> object:
    """:func:`strict_loads` of a file's text."""
    return strict_loads(Path(path).read_text(encoding="utf-8"))
