"""Progress of long computations: tqdm bars on stderr, drawn only where someone watches.

Every long entry point of pendctl (``identify``, ``diagnose``, ``run_gapbench``,
``run_montecarlo``, the report) takes a ``progress`` argument with the same meaning:

``"auto"`` (the default)
    a bar on stderr when stderr is a terminal; nothing in a log, a pipe or a test;
``True``
    a bar on stderr whatever it is connected to;
``False`` or ``None``
    nothing;
a callable
    no bar: ``progress(message)`` is called with one line per step (a caller that draws
    its own bar, such as the report, writes these lines under it).

Bars go to stderr only, never to stdout (which may carry a Markdown table or JSON).
"""

from __future__ import annotations

import sys

__all__ = ["AUTO", "Progress", "check_progress", "is_terminal", "progress_enabled", "tqdm_bar"]

#: The default of every ``progress`` argument: a bar when stderr is a terminal.
AUTO = "auto"


def is_terminal(stream) -> bool:
    """Whether ``stream`` is an interactive terminal (False for files, pipes, StringIO)."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed file
        return False


def check_progress(progress):
    """``progress`` if it is one of the accepted values (module notes), else ValueError."""
    if progress is None or progress is True or progress is False or callable(progress):
        return progress
    if isinstance(progress, str) and progress == AUTO:
        return progress
    raise ValueError(f"progress: expected 'auto', True, False or a callable, got {progress!r}")


def progress_enabled(progress, stream=None) -> bool:
    """Whether ``progress`` asks for a bar on ``stream`` (default ``sys.stderr``)."""
    progress = check_progress(progress)
    if progress is True:
        return True
    if isinstance(progress, str):  # "auto"
        return is_terminal(sys.stderr if stream is None else stream)
    return False


def tqdm_bar(total, *, desc: str, unit: str, stream=None, disable: bool = False, **options):
    """The one way pendctl makes a tqdm bar (on ``stream``, default ``sys.stderr``)."""
    from tqdm.auto import tqdm

    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        file=sys.stderr if stream is None else stream,
        disable=disable,
        dynamic_ncols=True,
        **options,
    )


class Progress:
    """Progress over ``total`` steps: a bar, the lines of a callable, or nothing.

    Parameters
    ----------
    total : int
        Number of steps (stages, candidates, cases); :meth:`extend` adds more.
    desc, unit : str
        The bar's label and the name of one step.
    progress : "auto", bool, None or callable
        See the module notes.
    stream : file, optional
        Where the bar goes (default ``sys.stderr``).

    Examples
    --------
    >>> import io
    >>> log = io.StringIO()
    >>> with Progress(2, desc="fit", unit="stage", progress=True, stream=log) as bar:
    ...     bar.advance("stage 1/2", short="0-10 s")
    ...     bar.advance("stage 2/2", short="0-20 s")
    >>> "2/2" in log.getvalue()
    True
    >>> with Progress(2, desc="fit", unit="stage", progress=print) as bar:
    ...     bar.advance("stage 1/2")
    stage 1/2
    """

    def __init__(self, total: int, *, desc: str, unit: str, progress=AUTO, stream=None):
        progress = check_progress(progress)
        self._say = progress if callable(progress) else None
        self._bar = None
        if self._say is None and progress_enabled(progress, stream):
            self._bar = tqdm_bar(int(total), desc=desc, unit=unit, stream=stream)

    def status(self, short: str, message: str | None = None) -> None:
        """What is being done now: ``short`` on the bar, ``message`` (if any) to a callable."""
        if self._say is not None:
            if message:
                self._say(message)
        elif self._bar is not None:
            self._bar.set_postfix_str(short)

    def advance(self, message: str | None = None, short: str | None = None) -> None:
        """One step done; ``message`` says how it ended (a line, or the bar's postfix)."""
        if self._say is not None:
            if message:
                self._say(message)
        elif self._bar is not None:
            if message or short:
                self._bar.set_postfix_str(short or message, refresh=False)
            self._bar.update(1)

    def extend(self, n: int) -> None:
        """``n`` more steps than announced (found on the way)."""
        if self._bar is not None and n:
            self._bar.total += int(n)
            self._bar.refresh()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
