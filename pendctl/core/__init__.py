"""Bottom layer of pendctl: helpers every other module may use; imports nothing from pendctl.

Submodules
----------
arguments
    Keyword hygiene of the public API: deprecated spellings, unknown keywords.
atomicio
    Atomic file writes (a file holds its old or its complete new content).
jsonsafe
    Conversion of results to strict JSON (no NaN/Infinity) and atomic JSON output.
oscillation
    Oscillation metrics of a sampled signal: zero crossings, periods, amplitude,
    turning points, dominant frequency.
plotting
    The plotting convention of every ``.plot()``: ``ax=`` in, ``control.ControlPlot`` out.
progress
    The ``progress=`` convention: tqdm bars on stderr when it is a terminal.
validation
    Argument checks raising one-line ``ValueError`` messages that name the parameter.
"""
