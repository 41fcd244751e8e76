"""pendctl.report.cache: every entry is verified on read; a bad one is dropped with a note.

The four corruptions of a report cache: an altered number, a junk table, a truncated
figure and malformed entries. Each must be detected, removed and reported in one line, and
none may raise or let a changed number through.
"""

import json
import pickle

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from pendctl.report.cache import (  # noqa: E402
    CacheEntryError,
    ResultCache,
    read_verified,
    write_verified,
)
from pendctl.report.mathtex import disk_cache, render_svg  # noqa: E402

NUMBERS = {"table2": {"CN_alpha": {"estimate": 0.40123456789}}, "count": 3}
BLOCKS = [
    {"kind": "figure", "name": "demo", "png": "figures/demo.png", "svg": "figures/demo.svg"},
    {"kind": "table", "name": "demo_table", "csv": "tables/demo_table.csv"},
]


@pytest.fixture(scope="module")
def figure_files(tmp_path_factory):
    """A small figure as PNG and SVG bytes (drawn once)."""
    folder = tmp_path_factory.mktemp("figure")
    fig, ax = plt.subplots(figsize=(2, 1.5))
    ax.plot([0, 1], [0, 1])
    fig.savefig(folder / "demo.png", dpi=50)
    fig.savefig(folder / "demo.svg")
    plt.close(fig)
    return {ext: (folder / f"demo.{ext}").read_bytes() for ext in ("png", "svg")}


@pytest.fixture
def stored(tmp_path, figure_files):
    """A section entry (a PNG, an SVG, a CSV) as a build stores it, and its paths."""
    out = tmp_path / "out"
    (out / "figures").mkdir(parents=True)
    (out / "tables").mkdir()
    for ext, data in figure_files.items():
        (out / "figures" / f"demo.{ext}").write_bytes(data)
    (out / "tables" / "demo_table.csv").write_text("parameter,estimate\nCN_alpha,0.40123456789\n")
    cache = ResultCache(tmp_path / "cache")
    key = cache.key("demo", {"n": 1})
    assert cache.store_section("demo", key, BLOCKS, NUMBERS, out)
    folder = cache.root / "sections" / f"demo-{key}"
    return cache, key, folder, tmp_path / "restored"


def _load(cache, key, target):
    notes = []
    entry = cache.load_section("demo", key, target, note=notes.append)
    return entry, notes


def test_a_sound_entry_is_restored_byte_for_byte(stored, tmp_path):
    cache, key, folder, target = stored
    entry, notes = _load(cache, key, target)
    assert notes == []
    assert entry["numbers"] == NUMBERS and entry["blocks"] == BLOCKS
    for rel in ("figures/demo.png", "figures/demo.svg", "tables/demo_table.csv"):
        assert (target / rel).read_bytes() == (tmp_path / "out" / rel).read_bytes()


def _assert_dropped(cache, key, folder, target, reason):
    entry, notes = _load(cache, key, target)
    assert entry is None
    assert len(notes) == 1 and "\n" not in notes[0], notes
    assert notes[0].startswith("cache: dropped sections/demo-") and reason in notes[0]
    assert notes[0].endswith("; recomputing")
    assert not folder.exists()  # removed: the next store writes a fresh one
    assert not (target / "tables" / "demo_table.csv").exists()  # nothing half-restored


def test_an_altered_number_is_dropped(stored):
    cache, key, folder, target = stored
    index = folder / "section.json"
    raw = index.read_bytes()
    assert raw.count(b"0.40123456789") == 1
    index.write_bytes(raw.replace(b"0.40123456789", b"0.50123456789"))
    _assert_dropped(cache, key, folder, target, "does not match its hash")


def test_an_entry_rewritten_without_its_hash_is_dropped(stored):
    # e.g. an entry of the earlier, unverified layout, or one edited by hand
    cache, key, folder, target = stored
    entry = json.loads(read_verified(folder / "section.json"))
    entry["numbers"]["count"] = 4
    (folder / "section.json").write_text(json.dumps(entry))
    _assert_dropped(cache, key, folder, target, "not a pendctl cache file")


def test_a_junk_table_is_dropped(stored):
    cache, key, folder, target = stored
    (folder / "files" / "tables" / "demo_table.csv").write_bytes(b"\x00junk,,,\n\xff")
    _assert_dropped(cache, key, folder, target, "tables/demo_table.csv does not match its hash")


def test_a_truncated_png_is_dropped(stored):
    cache, key, folder, target = stored
    png = folder / "files" / "figures" / "demo.png"
    png.write_bytes(png.read_bytes()[:100])
    _assert_dropped(cache, key, folder, target, "figures/demo.png does not match its hash")


@pytest.mark.parametrize(
    "damage, reason",
    [
        (lambda f: (f / "section.json").unlink(), "unreadable"),
        (lambda f: (f / "section.json").write_bytes(b""), "not a pendctl cache file"),
        (lambda f: write_verified(f / "section.json", b"{not json"), "not JSON"),
        (lambda f: write_verified(f / "section.json", b"[1, 2]"), "lacks its blocks"),
        (
            lambda f: write_verified(
                f / "section.json",
                json.dumps({"blocks": [], "numbers": {}, "files": {"../x.csv": "0"}}).encode(),
            ),
            "bad file entry",
        ),
        (lambda f: (f / "files" / "figures" / "demo.svg").unlink(), "figures/demo.svg is missing"),
    ],
    ids=["no-index", "empty-index", "not-json", "json-list", "escaping-path", "missing-file"],
)
def test_malformed_section_entries_are_dropped(stored, damage, reason):
    cache, key, folder, target = stored
    damage(folder)
    _assert_dropped(cache, key, folder, target, reason)


def test_a_section_entry_that_is_a_file_is_dropped(stored):
    cache, key, folder, target = stored
    import shutil

    shutil.rmtree(folder)
    folder.write_bytes(b"junk")
    _assert_dropped(cache, key, folder, target, "unreadable")


@pytest.mark.parametrize(
    "damage, reason",
    [
        (lambda p: p.write_bytes(p.read_bytes()[:-3]), "does not match its hash"),
        (lambda p: p.write_bytes(pickle.dumps({"x": 0.5})), "not a pendctl cache file"),
        (lambda p: write_verified(p, b"not a pickle"), "cannot be unpickled"),
        (lambda p: (p.unlink(), p.mkdir()), "unreadable"),
    ],
    ids=["truncated", "unverified-pickle", "junk-pickle", "directory"],
)
def test_bad_result_entries_are_dropped_and_recomputed(tmp_path, damage, reason):
    cache = ResultCache(tmp_path / "cache")
    key = cache.key("demo", {"n": 2})
    assert cache.store_result("demo", key, {"x": 0.25})
    path = cache.root / "results" / f"demo-{key}.pkl"
    damage(path)
    notes = []
    assert cache.load_result("demo", key, note=notes.append) is None
    assert len(notes) == 1 and reason in notes[0] and not path.exists()
    # the recomputed value is stored again and read back
    assert cache.store_result("demo", key, {"x": 0.25})
    assert cache.load_result("demo", key) == {"x": 0.25}


def test_verified_file_detects_any_change(tmp_path):
    path = tmp_path / "x.bin"
    write_verified(path, b"abc")
    assert read_verified(path) == b"abc"
    raw = path.read_bytes()
    for i in range(len(raw)):
        damaged = bytearray(raw)
        damaged[i] ^= 0x01
        path.write_bytes(bytes(damaged))
        with pytest.raises(CacheEntryError):
            read_verified(path)


def test_a_corrupted_formula_is_rendered_again(tmp_path):
    folder = tmp_path / "math"
    tex = r"\alpha_{o} + 17"
    with disk_cache(folder):
        good = render_svg.__wrapped__(tex, 11.0)
        (entry,) = folder.glob("*.svg")
        entry.write_bytes(entry.read_bytes()[:-40])  # truncated
        again = render_svg.__wrapped__(tex, 11.0)
    assert again == good and again.rstrip().endswith(b"</svg>")
