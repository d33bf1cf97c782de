"""Map and scenario loaders: every format, the reference's reading (``checker``, tests/reference_geometry.py),
and every user mistake."""

from __future__ import annotations

import struct
import zlib
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import cv2
import numpy as np
import pytest
from conftest import EXTERNAL_DIR

from habc_gym.errors import InputError, MapError
from habc_gym.grid import GridMap, load_map, load_scen, save_map_png

REPO_ROOT = Path(__file__).resolve().parents[2]
MAPS = REPO_ROOT / "maps"
EXTERNAL_MAPS = EXTERNAL_DIR / "maps" if EXTERNAL_DIR else Path("/nonexistent")
LOADABLE = (".map", ".png", ".pgm", ".yaml", ".npy")

_skip_without_sources = pytest.mark.skipif(not EXTERNAL_MAPS.is_dir(),
                                           reason=f"source maps folder {EXTERNAL_MAPS} is absent")


def needs_external(test: Callable) -> Callable:
    """Mark a test that reads the external source maps: ``external``, skipped where they are absent."""
    return pytest.mark.external(_skip_without_sources(test))


def _loadable(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.suffix in LOADABLE) if folder.is_dir() else []


SHIPPED = _loadable(MAPS) + _loadable(EXTERNAL_MAPS)


def assert_map_error(exc: pytest.ExceptionInfo[MapError], path: Path, *fragments: str) -> None:
    """The message is one line, names the file and says each fragment."""
    message = str(exc.value)
    assert "\n" not in message and "\r" not in message, message
    assert path.name in message, message
    for fragment in fragments:
        assert fragment in message, message


def write_pgm(path: Path, image: np.ndarray, maxval: int = 255) -> Path:
    """A binary P5 PGM (8-bit samples)."""
    h, w = image.shape
    path.write_bytes(f"P5\n{w} {h}\n{maxval}\n".encode() + image.astype(np.uint8).tobytes())
    return path


def write_movingai(
    path: Path,
    rows: list[str],
    newline: str = "\n",
    height: int | None = None,
    width: int | None = None,
    trailing: bool = True,
) -> Path:
    """A Moving AI octile map."""
    h = len(rows) if height is None else height
    w = len(rows[0]) if width is None else width
    text = newline.join(["type octile", f"height {h}", f"width {w}", "map", *rows])
    path.write_bytes((text + (newline if trailing else "")).encode("latin-1"))
    return path


# --------------------------------------------------------------------------------------------------
# Agreement with the independent reader (the suite's reference)


@pytest.mark.parametrize("unknown", ["occupied", "free"])
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_loader_equals_checker_on_shipped_maps(path: Path, unknown: str, checker: ModuleType) -> None:
    grid = load_map(path, unknown=unknown)
    reference = checker.load_grid(path, unknown_occupied=unknown == "occupied")
    assert grid.occupied.shape == reference.shape
    assert np.array_equal(grid.occupied, reference)


def test_shipped_maps_are_there() -> None:
    names = {p.name for p in MAPS.iterdir()}
    expected = {
        "A_irregular.png",
        "B_street.png",
        "C_forest.png",
        "D_indoor.png",
        "E_laser_intel.png",
        "F_laser_willow.png",
        "maze512-1-0.map",
        "random512-10-0.map.scen",
        "willow-2010-02-18-0.10.pgm",
        "willow-2010-02-18-0.10.yaml",
        "turtlebot3_world.pgm",
        "turtlebot3_world.yaml",
        "darkforest.map",
        "Berlin_0_512.map",
        "8room_000.map",
        "intel.pgm",
    }
    assert expected <= names


# --------------------------------------------------------------------------------------------------
# Shapes and counts of the real maps


def test_turtlebot3_yaml_counts_and_metadata() -> None:
    grid = load_map(MAPS / "turtlebot3_world.yaml")
    assert grid.shape == (384, 384)
    assert grid.resolution == pytest.approx(0.05)
    assert grid.origin == pytest.approx((-10.0, -10.0, 0.0))
    assert grid.unknown.mean() == pytest.approx(0.941, abs=5e-4)
    free = ~grid.occupied
    assert free.mean() == pytest.approx(0.054, abs=5e-4)
    assert (grid.occupied & ~grid.unknown).mean() == pytest.approx(0.006, abs=5e-4)
    assert grid.occupied[grid.unknown].all()
    opened = load_map(MAPS / "turtlebot3_world.yaml", unknown="free")
    assert np.array_equal(opened.unknown, grid.unknown)
    assert not opened.occupied[grid.unknown].any()


def test_willow_grey_walls_are_unknown() -> None:
    grid = load_map(MAPS / "willow-2010-02-18-0.10.yaml")
    assert grid.shape == (608, 566)
    assert (grid.width, grid.height) == (566, 608)
    assert grid.resolution == pytest.approx(0.1)
    assert (~grid.occupied).mean() == pytest.approx(0.317, abs=5e-4)
    assert grid.unknown.mean() == pytest.approx(0.681, abs=5e-4)
    assert (grid.occupied & ~grid.unknown).mean() == pytest.approx(0.002, abs=5e-4)


def test_maze_counts() -> None:
    grid = load_map(MAPS / "maze512-1-0.map")
    assert grid.shape == (512, 512)
    assert int(grid.occupied.sum()) == 131073
    assert not grid.unknown.any()
    assert grid.resolution == 1.0


@pytest.mark.parametrize(
    "name, free_pct",
    [
        ("A_irregular.png", 91.12),
        ("B_street.png", 75.56),
        ("C_forest.png", 39.90),
        ("D_indoor.png", 81.39),
        ("E_laser_intel.png", 30.36),
        ("F_laser_willow.png", 25.54),
    ],
)
def test_built_maps_are_500_square(name: str, free_pct: float) -> None:
    grid = load_map(MAPS / name)
    assert grid.shape == (500, 500)
    assert 100 * (~grid.occupied).mean() == pytest.approx(free_pct, abs=0.005)


@needs_external
def test_berlin_crlf_loads() -> None:
    path = EXTERNAL_MAPS / "Berlin_0_512.map"
    assert b"\r\n" in path.read_bytes()[:40]
    grid = load_map(path)
    assert grid.shape == (512, 512)
    assert int(grid.occupied.sum()) == 65477


@needs_external
def test_darkforest_trees_and_water_block() -> None:
    grid = load_map(EXTERNAL_MAPS / "darkforest.map")
    text = (EXTERNAL_MAPS / "darkforest.map").read_text().splitlines()[4:]
    chars = np.array([list(row) for row in text])
    assert grid.shape == (512, 512)
    assert grid.occupied[chars == "T"].all() and int((chars == "T").sum()) == 62568
    assert grid.occupied[chars == "W"].all()
    assert not grid.occupied[chars == "."].any()
    assert int(grid.occupied.sum()) == 91134 + 62568 + 8683


@needs_external
def test_intel_bare_pgm() -> None:
    grid = load_map(EXTERNAL_MAPS / "intel.pgm")
    assert grid.shape == (848, 888)
    assert grid.unknown.mean() == pytest.approx(0.700, abs=5e-4)
    assert (~grid.occupied).mean() == pytest.approx(0.283, abs=5e-4)


# --------------------------------------------------------------------------------------------------
# Image rule


def test_grey_205_is_unknown_and_thresholds_are_strict(tmp_path: Path) -> None:
    # p = (255 - v) / 255: 205 -> 0.19608 (> 0.196, unknown), 206 -> 0.1922 (free),
    # 89 -> 0.651 (> 0.65, occupied), 90 -> 0.647 (unknown), 0 occupied, 254 free.
    values = np.array([[205, 206, 89, 90, 0, 254]])
    path = write_pgm(tmp_path / "g.pgm", values)
    grid = load_map(path)
    assert grid.unknown.tolist() == [[True, False, False, True, False, False]]
    assert grid.occupied.tolist() == [[True, False, True, True, True, False]]
    free_mode = load_map(path, unknown="free")
    assert free_mode.occupied.tolist() == [[False, False, True, False, True, False]]


def test_threshold_and_negate_overrides(tmp_path: Path) -> None:
    path = write_pgm(tmp_path / "g.pgm", np.array([[205, 0, 254, 100]]))
    assert load_map(path).occupied.tolist() == [[True, True, False, True]]
    assert load_map(path, free_thresh=0.2).occupied.tolist() == [[False, True, False, True]]
    # negate: p = v / 255, so 254 and 205 are obstacles, 0 is free, 100 (p 0.39) unknown
    assert load_map(path, negate=True).occupied.tolist() == [[True, False, True, True]]
    assert load_map(path, negate=1, unknown="free").occupied.tolist() == [[True, False, True, False]]
    assert load_map(path, occupied_thresh=0.99, free_thresh=0.0, unknown="free").occupied.tolist() == [
        [False, True, False, False]
    ]


def test_yaml_negate_mode_and_relative_image(tmp_path: Path) -> None:
    sub = tmp_path / "img"
    sub.mkdir()
    write_pgm(sub / "m.pgm", np.array([[0, 254]]))
    yml = tmp_path / "m.yaml"
    yml.write_text(
        "image: img/m.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\nnegate: 1\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: scale\n"
    )
    grid = load_map(yml)
    assert grid.occupied.tolist() == [[False, True]]
    assert grid.resolution == 0.5 and grid.origin == (1.0, 2.0, 0.0)
    assert load_map(yml, negate=False).occupied.tolist() == [[True, False]]


def test_colour_channels_are_averaged_alpha_dropped(tmp_path: Path) -> None:
    # (R, G, B) = (255, 150, 255): mean 220 -> p 0.137 free; luma ~193 would be unknown.
    bgr = np.zeros((1, 2, 3), dtype=np.uint8)
    bgr[0, 0] = (255, 150, 255)
    bgr[0, 1] = (0, 0, 0)
    cv2.imwrite(str(tmp_path / "c.png"), bgr)
    assert load_map(tmp_path / "c.png").occupied.tolist() == [[False, True]]
    bgra = np.concatenate([bgr, np.zeros((1, 2, 1), np.uint8)], axis=2)  # alpha 0 everywhere
    cv2.imwrite(str(tmp_path / "a.png"), bgra)
    assert load_map(tmp_path / "a.png").occupied.tolist() == [[False, True]]
    for suffix in (".bmp", ".ppm"):
        cv2.imwrite(str(tmp_path / f"c{suffix}"), bgr)
        assert load_map(tmp_path / f"c{suffix}").occupied.tolist() == [[False, True]]


def test_jpeg_loads(tmp_path: Path) -> None:
    image = np.full((16, 24), 254, np.uint8)
    image[4:12, 8:16] = 0
    cv2.imwrite(str(tmp_path / "m.jpg"), image, [cv2.IMWRITE_JPEG_QUALITY, 100])
    grid = load_map(tmp_path / "m.jpg")
    assert grid.shape == (16, 24)
    assert grid.occupied[6:10, 10:14].all() and not grid.occupied[:2].any()
    # the frame header (size) after more than 64 KiB of metadata segments is still found
    data = (tmp_path / "m.jpg").read_bytes()
    app1 = b"\xff\xe1" + struct.pack(">H", 65535) + bytes(65533)
    (tmp_path / "exif.jpg").write_bytes(data[:2] + app1 + app1 + data[2:])
    assert np.array_equal(load_map(tmp_path / "exif.jpg").occupied, grid.occupied)


def test_sixteen_bit_and_maxval_are_scaled(tmp_path: Path) -> None:
    cv2.imwrite(str(tmp_path / "w.png"), np.array([[0, 205 * 257, 65535]], dtype=np.uint16))
    grid = load_map(tmp_path / "w.png")
    assert grid.unknown.tolist() == [[False, True, False]]
    assert grid.occupied.tolist() == [[True, True, False]]
    # maxval 100: 100 is white (free), 0 black, 80 -> 204 -> p 0.2 (unknown)
    write_pgm(tmp_path / "m.pgm", np.array([[100, 0, 80]]), maxval=100)
    grid = load_map(tmp_path / "m.pgm")
    assert grid.unknown.tolist() == [[False, False, True]]
    assert grid.occupied.tolist() == [[False, True, True]]


def test_ascii_pgm(tmp_path: Path) -> None:
    (tmp_path / "a.pgm").write_text("P2\n# a comment\n3 1\n255\n0 205 254\n")
    grid = load_map(tmp_path / "a.pgm")
    assert grid.occupied.tolist() == [[True, True, False]]
    assert grid.unknown.tolist() == [[False, True, False]]


# --------------------------------------------------------------------------------------------------
# save_map_png


def random_grid(unknown: str, seed: int = 7) -> GridMap:
    """Obstacles plus unknown cells, occupied or not as the ``unknown`` policy says."""
    rng = np.random.default_rng(seed)
    obstacle = rng.random((37, 53)) < 0.2
    unknown_mask = (rng.random((37, 53)) < 0.3) & ~obstacle
    occupied = obstacle | unknown_mask if unknown == "occupied" else obstacle
    return GridMap(occupied, unknown=unknown_mask)


@pytest.mark.parametrize("unknown", ["occupied", "free"])
def test_save_png_round_trip(tmp_path: Path, unknown: str) -> None:
    grid = random_grid(unknown)
    path = tmp_path / "r.png"
    save_map_png(grid, path)
    raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert raw.dtype == np.uint8 and raw.ndim == 2
    assert set(np.unique(raw).tolist()) == {0, 205, 254}
    back = load_map(path, unknown=unknown)
    assert np.array_equal(back.occupied, grid.occupied)
    assert np.array_equal(back.unknown, grid.unknown)


@pytest.mark.parametrize("unknown", ["occupied", "free"])
def test_saved_png_reads_the_same_in_checker(tmp_path: Path, unknown: str, checker: ModuleType) -> None:
    grid = random_grid(unknown)
    save_map_png(grid, tmp_path / "r.png")
    assert np.array_equal(checker.load_grid(tmp_path / "r.png", unknown_occupied=unknown == "occupied"), grid.occupied)


def test_save_png_rejects_other_suffix(tmp_path: Path) -> None:
    with pytest.raises(InputError):
        save_map_png(GridMap(np.zeros((2, 2), bool)), tmp_path / "x.pgm")


# --------------------------------------------------------------------------------------------------
# Moving AI


def test_movingai_lf_crlf_and_no_final_newline(tmp_path: Path) -> None:
    rows = [".@G", "STW", "O.."]
    expected = [[False, True, False], [False, True, True], [True, False, False]]
    for i, (newline, trailing) in enumerate([("\n", True), ("\r\n", True), ("\r\n", False), ("\n", False)]):
        grid = load_map(write_movingai(tmp_path / f"m{i}.map", rows, newline, trailing=trailing))
        assert grid.occupied.tolist() == expected
        assert grid.shape == (3, 3)


def test_movingai_rectangular(tmp_path: Path) -> None:
    grid = load_map(write_movingai(tmp_path / "r.map", ["....", "@@@@"]))
    assert grid.shape == (2, 4) and (grid.width, grid.height) == (4, 2)


@pytest.mark.parametrize(
    "rows, kwargs, fragments",
    [
        (["..", ".x"], {}, ("row 1, column 1", "'x'")),
        (["..", ". "], {}, ("row 1, column 1", "' '")),
        (["..", "..."], {}, ("map row 1", "3 characters", "width 2")),
        (["..", ".."], {"height": 3}, ("2 map rows", "height 3")),
        (["..", "..", ".."], {"height": 2}, ("after the 2 map rows",)),
        (["..", ".."], {"width": 0}, ("empty map",)),
    ],
)
def test_movingai_corrupt(tmp_path: Path, rows: list[str], kwargs: dict, fragments: tuple[str, ...]) -> None:
    path = write_movingai(tmp_path / "bad.map", rows, **kwargs)
    with pytest.raises(MapError) as exc:
        load_map(path)
    assert_map_error(exc, path, *fragments)


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("", "empty file"),
        ("\n\n", "empty file"),
        ("typo octile\nheight 1\nwidth 1\nmap\n.\n", "expected 'type octile'"),
        ("type hex\nheight 1\nwidth 1\nmap\n.\n", "'hex'"),
        ("type octile\nheight one\nwidth 1\nmap\n.\n", "'one'"),
        ("type octile\nheight 1\nmap\n.\n", "no 'width'"),
        ("type octile\nheight 1\nwidth 1\n", "without a 'map' line"),
        ("type octile\nheight 1\nwidth 1\nsize 3\nmap\n.\n", "'size 3'"),
    ],
)
def test_movingai_bad_header(tmp_path: Path, text: str, fragment: str) -> None:
    path = tmp_path / "h.map"
    path.write_text(text)
    with pytest.raises(MapError) as exc:
        load_map(path)
    assert_map_error(exc, path, fragment)


def test_movingai_huge_header_rejected_before_reading_rows(tmp_path: Path) -> None:
    path = tmp_path / "huge.map"
    path.write_text("type octile\nheight 100000\nwidth 100000\nmap\n...\n")
    with pytest.raises(MapError) as exc:
        load_map(path)
    assert_map_error(exc, path, "10000000000 cells", "max_cells=25000000")
    small = write_movingai(tmp_path / "small.map", ["....", "...."])
    with pytest.raises(MapError) as exc:
        load_map(small, max_cells=7)
    assert_map_error(exc, small, "max_cells=7")
    assert load_map(small, max_cells=8).shape == (2, 4)
    bulky = tmp_path / "bulky.map"  # far more bytes than any map within max_cells could take
    bulky.write_bytes(b"type octile\nheight 1\nwidth 1\nmap\n." + b"\n" * 70000)
    with pytest.raises(MapError) as exc:
        load_map(bulky, max_cells=1)
    assert_map_error(exc, bulky, "too large for max_cells=1")


# --------------------------------------------------------------------------------------------------
# .npy


def test_npy_bool_and_binary_numbers(tmp_path: Path) -> None:
    arr = np.array([[True, False], [False, True]])
    for dtype in (bool, np.uint8, np.int64, np.float32):
        np.save(tmp_path / "a.npy", arr.astype(dtype))
        grid = load_map(tmp_path / "a.npy")
        assert grid.occupied.tolist() == arr.tolist()


@pytest.mark.parametrize(
    "array, fragment",
    [
        (np.zeros((2, 2, 2), bool), "shape (2, 2, 2)"),
        (np.zeros(4, bool), "shape (4,)"),
        (np.array([[0.0, np.nan]]), "nan"),
        (np.array([[0.0, np.inf]]), "inf"),
        (np.array([[0, 2]]), "only 0 (free) and 1"),
        (np.array([[0.5, 1.0]]), "0.5"),
        (np.zeros((0, 3), bool), "empty map"),
        (np.array([["a", "b"]]), "dtype <U1"),
        (np.array([[1 + 0j]]), "complex128"),
    ],
)
def test_npy_rejected(tmp_path: Path, array: np.ndarray, fragment: str) -> None:
    path = tmp_path / "bad.npy"
    np.save(path, array)
    with pytest.raises(MapError) as exc:
        load_map(path)
    assert_map_error(exc, path, fragment)


def test_npy_object_and_huge_and_corrupt(tmp_path: Path) -> None:
    path = tmp_path / "obj.npy"
    np.save(path, np.array([[None, 1]], dtype=object), allow_pickle=True)
    with pytest.raises(MapError) as exc:
        load_map(path)
    assert_map_error(exc, path, "object")
    huge = tmp_path / "huge.npy"
    with huge.open("wb") as fh:  # a header promising 10^10 cells and no data
        np.lib.format.write_array_header_1_0(fh, {"descr": "|b1", "fortran_order": False, "shape": (100000, 100000)})
    with pytest.raises(MapError) as exc:
        load_map(huge)
    assert_map_error(exc, huge, "max_cells")
    cut = tmp_path / "cut.npy"
    np.save(cut, np.zeros((50, 50), bool))
    cut.write_bytes(cut.read_bytes()[:-100])
    with pytest.raises(MapError) as exc:
        load_map(cut)
    assert_map_error(exc, cut)
    junk = tmp_path / "junk.npy"
    junk.write_bytes(b"not numpy at all")
    with pytest.raises(MapError) as exc:
        load_map(junk)
    assert_map_error(exc, junk, "not a valid .npy")


# --------------------------------------------------------------------------------------------------
# Files and images that are wrong


def _png_ihdr(width: int, height: int) -> bytes:
    body = b"IHDR" + struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + body + struct.pack(">I", zlib.crc32(body))


def test_missing_directory_and_extension(tmp_path: Path) -> None:
    with pytest.raises(MapError) as exc:
        load_map(tmp_path / "nope.png")
    assert_map_error(exc, tmp_path / "nope.png", "no such file")
    folder = tmp_path / "folder.map"
    folder.mkdir()
    with pytest.raises(MapError) as exc:
        load_map(folder)
    assert_map_error(exc, folder, "is a directory")
    other = tmp_path / "notes.txt"
    other.write_text("hello")
    with pytest.raises(MapError) as exc:
        load_map(other)
    assert_map_error(exc, other, "'.txt'", ".map")


@pytest.mark.parametrize(
    "name, data, fragment",
    [
        ("empty.png", b"", "empty file"),
        ("text.png", b"this is not an image", "unrecognised image data"),
        ("sig.png", b"\x89PNG\r\n\x1a\n" + b"\x00" * 40, "no IHDR"),
        ("cut.png", _png_ihdr(10, 10) + b"\x00\x00", "corrupt PNG"),
        ("zero.png", _png_ihdr(0, 10), "empty map"),
        ("huge.png", _png_ihdr(100000, 100000), "max_cells"),
        ("head.pgm", b"P5\n", "corrupt PNM header"),
        ("short.pgm", b"P5\n4 4\n255\n\x00\x00", "corrupt PNM"),
        ("huge.pgm", b"P5\n60000 60000\n255\n", "3600000000 cells"),
        ("bad.jpg", b"\xff\xd8\xff\xe0\x00\x10JFIF", "corrupt JPEG"),
        ("bad.bmp", b"BM" + b"\x00" * 10, "corrupt BMP"),
    ],
)
def test_corrupt_images(tmp_path: Path, name: str, data: bytes, fragment: str) -> None:
    path = tmp_path / name
    path.write_bytes(data)
    with pytest.raises(MapError) as exc:
        load_map(path)
    assert_map_error(exc, path, fragment)


def test_real_png_truncated(tmp_path: Path) -> None:
    good = tmp_path / "good.png"
    rng = np.random.default_rng(0)
    cv2.imwrite(str(good), (rng.random((64, 64)) * 255).astype(np.uint8))
    cut = tmp_path / "cut.png"
    cut.write_bytes(good.read_bytes()[: len(good.read_bytes()) // 2])
    with pytest.raises(MapError) as exc:
        load_map(cut)
    assert_map_error(exc, cut, "corrupt PNG")


# --------------------------------------------------------------------------------------------------
# ROS YAML mistakes


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("resolution: 0.05\n", "no 'image' key"),
        ("", "empty YAML"),
        ("- image: m.pgm\n", "holds a list"),
        ("image: [m.pgm]\n", "expected a non-empty file name"),
        ("image: m.pgm\nresolution: fast\n", "resolution 'fast'"),
        ("image: m.pgm\nresolution: -1\n", "resolution -1"),
        ("image: m.pgm\norigin: [0, 0, zero]\n", "origin"),
        ("image: m.pgm\nnegate: 2\n", "negate 2"),
        ("image: m.pgm\noccupied_thresh: 1.5\n", "occupied_thresh 1.5"),
        ("image: m.pgm\nfree_thresh: -0.1\n", "free_thresh -0.1"),
        ("image: m.pgm\nfree_thresh: '0.2'\n", "free_thresh '0.2'"),
        ("image: m.pgm\nfree_thresh: 0.7\n", "free_thresh 0.7 > occupied_thresh 0.65"),
        ("image: m.pgm\nmode: fancy\n", "mode 'fancy'"),
        ("image: m.pgm\nresolution: [\n", "invalid YAML at line"),
        ("image: missing.pgm\n", "missing.pgm' not found"),
        ("image: sub\n", "is a directory"),
        ("image: other.map\n", "'.map'"),
    ],
)
def test_bad_yaml(tmp_path: Path, text: str, fragment: str) -> None:
    write_pgm(tmp_path / "m.pgm", np.array([[0, 254]]))
    write_movingai(tmp_path / "other.map", [".."])
    (tmp_path / "sub").mkdir()
    path = tmp_path / "m.yaml"
    path.write_text(text)
    with pytest.raises(MapError) as exc:
        load_map(path)
    assert_map_error(exc, path, fragment)


def test_yaml_unsafe_tags_are_not_executed(tmp_path: Path) -> None:
    path = tmp_path / "evil.yaml"
    path.write_text("image: !!python/object/apply:os.system ['echo hi']\n")
    with pytest.raises(MapError) as exc:
        load_map(path)
    assert_map_error(exc, path, "invalid YAML")


@pytest.mark.parametrize(
    "kwargs",
    [{"unknown": "maybe"}, {"occupied_thresh": 2.0}, {"free_thresh": -1}, {"negate": 3}, {"max_cells": 0}],
)
def test_bad_arguments(kwargs: dict) -> None:
    with pytest.raises(InputError):
        load_map(MAPS / "turtlebot3_world.yaml", **kwargs)


# --------------------------------------------------------------------------------------------------
# .scen


def test_scen_shipped_random() -> None:
    scen = load_scen(MAPS / "random512-10-0.map.scen")
    assert len(scen) == 1780
    assert {s.bucket for s in scen} == set(range(178))
    first = scen[0]
    assert (first.bucket, first.map_name, first.width, first.height) == (0, "random512-10-0.map", 512, 512)
    assert first.start == (174.0, 10.0) and first.goal == (172.0, 9.0)
    assert first.optimal_length == pytest.approx(2.41421356)


def test_scen_version_formats(tmp_path: Path) -> None:
    new = tmp_path / "new.scen"
    new.write_text("version 1\n3\tm.map\t4\t3\t0\t0\t3\t2\t3.82842712\n1\tm.map\t4\t3\t1\t0\t1\t0\t0\n")
    old = tmp_path / "old.scen"
    old.write_bytes(
        b"version 1.0\r\n\r\n5 maps/x/m.map 4 3 0.00 0.00 3.00 2.00 3.83\r\n0 maps/x/m.map 4 3 1 0 1 0 0\r\n"
    )
    a, b = load_scen(new), load_scen(old)
    assert [s.bucket for s in a] == [3, 1] and [s.bucket for s in b] == [5, 0]
    assert a[0].map_name == "m.map" and b[0].map_name == "maps/x/m.map"
    assert a[0].start == b[0].start == (0.0, 0.0) and a[0].goal == b[0].goal == (3.0, 2.0)
    assert b[0].optimal_length == pytest.approx(3.83)


def test_scen_grid_filter(tmp_path: Path) -> None:
    grid = load_map(write_movingai(tmp_path / "m.map", ["..T.", "....", "@..."]))
    path = tmp_path / "m.scen"
    path.write_text("version 1\n0 m.map 4 3 0 0 3 2 1\n0 m.map 4 3 2 0 3 2 1\n0 m.map 4 3 0 1 0 2 1\n")
    assert len(load_scen(path)) == 3
    kept = load_scen(path, grid=grid)
    assert [(s.start, s.goal) for s in kept] == [((0.0, 0.0), (3.0, 2.0))]
    with pytest.raises(MapError) as exc:
        load_scen(path, grid=GridMap(np.zeros((5, 5), bool)))
    assert_map_error(exc, path, "4 x 3 map", "5 x 5")


@needs_external
def test_scen_darkforest_drops_15_tree_lines() -> None:
    grid = load_map(EXTERNAL_MAPS / "darkforest.map")
    path = EXTERNAL_MAPS / "darkforest.map.scen"
    assert len(load_scen(path)) == 1262
    assert len(load_scen(path, grid=grid)) == 1247


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("", "empty file"),
        ("0 m.map 4 3 0 0 3 2 1\n", "expected 'version 1'"),
        ("version 2\n0 m.map 4 3 0 0 3 2 1\n", "'version 2'"),
        ("version 1\n0 m.map 4 3 0 0 3 2\n", "line 2 has 8 fields"),
        ("version 1\n0 m.map 4 3 0 0 3 two 1\n", "line 2"),
        ("version 1\n0 m.map 4 3 0 0 9 2 1\n", "goal (9, 2) lies off the 4 x 3 map"),
        ("version 1\n0 m.map 4 3 0 0 3 2 nan\n", "non-negative finite"),
    ],
)
def test_scen_bad(tmp_path: Path, text: str, fragment: str) -> None:
    path = tmp_path / "bad.scen"
    path.write_text(text)
    with pytest.raises(MapError) as exc:
        load_scen(path)
    assert_map_error(exc, path, fragment)


def test_scen_missing(tmp_path: Path) -> None:
    with pytest.raises(MapError) as exc:
        load_scen(tmp_path / "none.scen")
    assert_map_error(exc, tmp_path / "none.scen", "no such file")
