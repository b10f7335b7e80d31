"""Occupancy grid maths and the map_server format."""

from __future__ import annotations

import struct
import time
import zlib
from pathlib import Path

import numpy as np
import pytest

from attendant.errors import InputFileError, shorten_path
from attendant.types import Pose2D
from attendant.world.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid, load_map, save_map


def _grid() -> OccupancyGrid:
    data = np.zeros((40, 60), dtype=np.int8)
    data[0, :] = OCCUPIED
    data[:, 59] = OCCUPIED
    data[20:25, 30:35] = UNKNOWN
    return OccupancyGrid(data, 0.05, Pose2D(-1.0, 2.0, 0.0))


def test_cell_round_trip_and_extent() -> None:
    grid = _grid()
    assert grid.extent_m == pytest.approx((-1.0, 2.0, 2.0, 4.0))
    cells = np.array([[0, 0], [59, 39], [10, 5]])
    centres = grid.cell_to_world(cells)
    assert centres[0] == pytest.approx([-0.975, 2.025])
    np.testing.assert_array_equal(grid.world_to_cell(centres), cells)


def test_distance_transform_is_metric() -> None:
    grid = _grid()
    # a cell at row 10 is 10 cells above the occupied bottom row: 0.5 m
    xy = grid.cell_to_world(np.array([[5, 10]]))
    assert grid.clearance_m(xy)[0] == pytest.approx(0.5)
    assert not grid.is_free(np.array([[-5.0, 0.0]]))[0]
    assert grid.clearance_m(np.array([[-5.0, 0.0]]))[0] == 0.0


def test_save_load_round_trip(tmp_path: Path) -> None:
    grid = _grid()
    path = save_map(grid, tmp_path / "m.yaml")
    back = load_map(path)
    np.testing.assert_array_equal(back.data, grid.data)
    assert back.resolution_m == grid.resolution_m
    assert back.origin == grid.origin
    assert set(np.unique(back.data)) == {FREE, OCCUPIED, UNKNOWN}


@pytest.mark.parametrize(
    ("yaml_text", "field"),
    [
        ("resolution: 0.05\norigin: [0, 0, 0]\n", "image"),
        ("image: m.pgm\norigin: [0, 0, 0]\n", "resolution"),
        ("image: m.pgm\nresolution: -1\norigin: [0, 0, 0]\n", "resolution"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0]\n", "origin"),
        ("image: missing.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", "image"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0.5]\n", "origin"),
    ],
)
def test_bad_map_names_file_and_field(tmp_path: Path, yaml_text: str, field: str) -> None:
    save_map(_grid(), tmp_path / "m.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml_text)
    with pytest.raises(InputFileError) as info:
        load_map(bad)
    assert info.value.field == field
    assert str(bad) in str(info.value)


def test_corrupt_image_is_named(tmp_path: Path) -> None:
    (tmp_path / "m.pgm").write_bytes(b"P5 garbage")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(InputFileError, match="not a readable image"):
        load_map(tmp_path / "m.yaml")


def _png_header(width: int, height: int) -> bytes:
    """The first bytes of a greyscale PNG of ``width`` x ``height`` pixels: its header, an empty data chunk."""
    ihdr = b"IHDR" + struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    chunks = struct.pack(">I", 13) + ihdr + struct.pack(">I", zlib.crc32(ihdr))
    return b"\x89PNG\r\n\x1a\n" + chunks + struct.pack(">I", 0) + b"IDAT" + struct.pack(">I", zlib.crc32(b"IDAT"))


@pytest.mark.parametrize(
    ("image", "message"),
    [
        (b"P5\n100000 100000\n255\n", "is over the limit of 25 megapixels"),  # Pillow's own bomb limit
        (b"P5\n6000 5000\n255\n", "is 6000 x 5000 pixels, over the limit of 25 megapixels"),  # Pillow only warns
        (_png_header(100_000, 100_000), "is over the limit of 25 megapixels"),
        (_png_header(5001, 5000), "is 5001 x 5000 pixels, over the limit of 25 megapixels"),
    ],
)
def test_an_image_over_the_pixel_budget_is_refused_before_decoding(
    tmp_path: Path, recwarn: pytest.WarningsRecorder, image: bytes, message: str
) -> None:
    (tmp_path / "m.pgm").write_bytes(image)
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    start = time.perf_counter()
    with pytest.raises(InputFileError) as info:
        load_map(tmp_path / "m.yaml")
    assert time.perf_counter() - start < 1.0
    assert info.value.field == "image"
    assert (
        str(info.value) == f"{tmp_path / 'm.yaml'}: field 'image': image {shorten_path(tmp_path / 'm.pgm')} {message}"
    )
    assert not recwarn.list  # no DecompressionBombWarning on stderr beside the one line


@pytest.mark.parametrize(
    ("line", "field", "message"),
    [
        ("negate: maybe", "negate", "expected 0 or 1 (or false or true), got 'maybe'"),
        ("negate: 2", "negate", "expected 0 or 1 (or false or true), got 2"),
        ("mode: grey", "mode", "expected one of trinary, scale, raw, got 'grey'"),
        ("occupied_thres: 0.5", "occupied_thres", "unknown field (allowed: free_thresh, image, mode, negate, "),
        ("free_thresh: .nan", "free_thresh", "expected a number in [0, 1], got nan"),
        ("resolution: 1e300", "resolution", "must be in [0.001, 10] m, got 1e+300"),
    ],
)
def test_a_bad_map_field_is_one_line(tmp_path: Path, line: str, field: str, message: str) -> None:
    save_map(_grid(), tmp_path / "m.yaml")
    bad = tmp_path / "bad.yaml"
    fields = {"image": "m.pgm", "resolution": "0.05", "origin": "[0, 0, 0]"}
    key, value = line.split(": ")
    fields[key] = value
    bad.write_text("".join(f"{k}: {v}\n" for k, v in fields.items()))
    with pytest.raises(InputFileError) as info:
        load_map(bad)
    assert info.value.field == field
    assert str(info.value).startswith(f"{bad}: field '{field}': {message}")


def test_negate_accepts_booleans(tmp_path: Path) -> None:
    path = save_map(_grid(), tmp_path / "m.yaml")
    path.write_text(path.read_text().replace("negate: 0", "negate: true"))
    assert (load_map(path).data == FREE).sum() == (_grid().data == OCCUPIED).sum()
