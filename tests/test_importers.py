"""Occupancy grids, GeoJSON and WKT in: coordinates, conservative polygons, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from pymoo_hmobbpso import Scenario, ScenarioError
from pymoo_hmobbpso.app import cli
from pymoo_hmobbpso.importers import (
    OccupancyGrid,
    floor_plan,
    grid_polygons,
    read_occupancy_grid,
    write_occupancy_grid,
)


def _write_map(tmp_path, pixels, name="m", **yaml_keys):
    img = tmp_path / f"{name}.pgm"
    Image.fromarray(np.asarray(pixels, dtype=np.uint8)).save(img)
    doc = {"image": img.name, "resolution": 0.5, "origin": [-2.0, 1.0, 0.0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196, **yaml_keys}
    y = tmp_path / f"{name}.yaml"
    y.write_text("\n".join(f"{k}: {json.dumps(v)}" for k, v in doc.items()) + "\n")
    return y


# ---------------------------------------------------------------------- coordinates
def test_map_server_coordinates(tmp_path):
    px = np.full((4, 6), 254)
    px[0, 0] = 0  # top-left pixel occupied
    px[3, 5] = 205  # bottom-right unknown
    grid, _ = read_occupancy_grid(_write_map(tmp_path, px))
    assert grid.extent == (-2.0, 1.0, 1.0, 3.0)
    assert grid.occupied[0, 0] and grid.unknown[3, 5] and grid.free.sum() == 22
    polys = grid_polygons(grid, tolerance=0)
    boxes = sorted(tuple(p.bounds) for p in polys)
    # row 0 is the top: the cell spans y in [1 + 3 * 0.5, 1 + 4 * 0.5]
    assert boxes == [(-2.0, 2.5, -1.5, 3.0), (0.5, 1.0, 1.0, 1.5)]
    assert grid.cell_of(-1.9, 2.9) == (0, 0) and grid.cell_of(0.9, 1.1) == (3, 5)
    assert len(grid_polygons(grid, unknown="free", tolerance=0)) == 1


def test_negate_thresholds_and_modes(tmp_path):
    px = np.array([[0, 100, 128, 200, 254, 255]])
    g, _ = read_occupancy_grid(_write_map(tmp_path, px))
    # occ = (255 - p) / 255: 1.0, 0.61, 0.50, 0.22, 0.004, 0
    assert g.occupied[0].tolist() == [True, False, False, False, False, False]
    assert g.unknown[0].tolist() == [False, True, True, True, False, False]
    g, _ = read_occupancy_grid(_write_map(tmp_path, px, negate=1))
    assert g.occupied[0].tolist() == [False, False, False, True, True, True]  # occ = p / 255
    g, _ = read_occupancy_grid(_write_map(tmp_path, px, mode="scale"))
    assert g.occupied[0].tolist() == [True, False, False, False, False, False]
    raw = np.array([[0, 10, 50, 70, 100, 255]])
    g, _ = read_occupancy_grid(_write_map(tmp_path, raw, mode="raw"))
    assert g.occupied[0].tolist() == [False, False, False, True, True, False]
    assert g.unknown[0].tolist() == [False, False, True, False, False, True]


def test_16_bit_and_float_images_use_their_whole_range(tmp_path):
    y = _write_map(tmp_path, np.full((1, 4), 254))
    px = np.array([[0, 254, 32768, 65535]])  # 254 of 65535 is nearly black, not white
    (tmp_path / "m.pgm").write_bytes(b"P5 4 1 65535\n" + px.astype(">u2").tobytes())
    Image.fromarray(px.astype(np.uint16)).save(tmp_path / "m16.png")  # Pillow mode I;16
    for path in (y, tmp_path / "m16.png"):
        g, _ = read_occupancy_grid(path)  # occ = 1 - p / 65535: 1, 0.996, 0.5, 0
        assert g.occupied[0].tolist() == [True, True, False, False], path
        assert g.unknown[0].tolist() == [False, False, True, False], path
    dark = np.array([[0, 100, 254, 255]])  # a 16-bit PGM below 256 was read as 8-bit
    (tmp_path / "m.pgm").write_bytes(b"P5 4 1 65535\n" + dark.astype(">u2").tobytes())
    assert read_occupancy_grid(y)[0].occupied.all()
    f = tmp_path / "f.tif"
    Image.fromarray(np.array([[0.0, 0.3, 0.5, 1.0]], dtype=np.float32)).save(f)
    g, _ = read_occupancy_grid(f)  # occ = 1 - p: 1, 0.7, 0.5, 0 (all were nearly black)
    assert g.occupied[0].tolist() == [True, True, False, False]
    assert g.unknown[0].tolist() == [False, False, True, False]
    g, _ = read_occupancy_grid(f, negate=1)
    assert g.occupied[0].tolist() == [False, False, False, True]


def _tiff(path, samples, bits, sample_format=1, photometric=1):
    """A one-row grayscale TIFF with the given tags (Pillow writes only some of these)."""
    import struct

    samples = np.asarray(samples)
    if bits == 12:  # packed, most significant bits first
        data = int("".join(f"{int(v):012b}" for v in samples), 2).to_bytes(
            (12 * len(samples) + 7) // 8, "big")
    else:
        code = {1: "u", 2: "i"}[sample_format]
        data = samples.astype(f"<{code}{bits // 8}").tobytes()
    tags = sorted([(256, 3, len(samples)), (257, 3, 1), (258, 3, bits), (259, 3, 1),
                   (262, 3, photometric), (273, 4, 0), (277, 3, 1), (278, 3, 1),
                   (279, 4, len(data)), (339, 3, sample_format)])
    start = 8 + 2 + 12 * len(tags) + 4
    ifd = b"".join(struct.pack("<HHIHH", t, 3, 1, v, 0) if typ == 3 else
                   struct.pack("<HHII", t, 4, 1, start if t == 273 else v)
                   for t, typ, v in tags)
    path.write_bytes(b"II*\x00" + struct.pack("<IH", 8, len(tags)) + ifd + b"\0" * 4 + data)
    return path


def _fits(path, samples, bits=32):
    """A one-row signed integer FITS image of ``bits`` (16 or 32) bits."""
    cards = ["SIMPLE  =                    T", f"BITPIX  = {bits:>20}",
             "NAXIS   =                    2", f"NAXIS1  = {len(samples):>20}",
             "NAXIS2  =                    1", "END"]
    head = "".join(c.ljust(80) for c in cards).ljust(2880).encode()
    data = np.asarray(samples, dtype=f">i{bits // 8}").tobytes()
    path.write_bytes(head + data.ljust(2880, b"\0"))
    return path


def test_wide_integer_images_are_scaled_by_their_own_depth(tmp_path):
    # each image: black, nearly black, mid grey, white at its depth (occ 1, ~1, 0.5, 0);
    # a 32-bit image was scaled by 65535 (refused, or its top bit read as a sign), a 12-bit
    # or signed 16-bit image read at half scale or less, a WhiteIsZero image inverted
    images = {
        "int32": tmp_path / "i32.tif",  # Pillow writes mode I as signed 32-bit
        "uint32": _tiff(tmp_path / "u32.tif", [0, 70_000, 2**31, 2**32 - 1], 32),
        "int16": _tiff(tmp_path / "s16.tif", [0, 254, 16384, 32767], 16, sample_format=2),
        "uint12": _tiff(tmp_path / "u12.tif", [0, 254, 2048, 4095], 12),
        "white is zero": _tiff(tmp_path / "w16.tif", [65535, 65281, 32768, 0], 16,
                               photometric=0),
        "pgm 1023": tmp_path / "p1023.pgm", "plain pgm 4095": tmp_path / "p4095.pgm",
        "pgm 100": tmp_path / "p100.pgm",
    }
    Image.fromarray(np.array([[0, 70_000, 2**30, 2**31 - 1]], dtype=np.int32)).save(
        images["int32"])
    # Pillow scales a PGM's samples from its maxval to the full 8 or 16 bits
    images["pgm 1023"].write_bytes(b"P5 4 1 1023\n" + np.array([0, 1, 512, 1023], ">u2").tobytes())
    images["plain pgm 4095"].write_bytes(b"P2 4 1 4095\n0 16 2048 4095\n")
    images["pgm 100"].write_bytes(b"P5 4 1 100\n" + bytes([0, 1, 50, 100]))
    for what, path in images.items():
        g, _ = read_occupancy_grid(path)
        assert g.occupied[0].tolist() == [True, True, False, False], what
        assert g.unknown[0].tolist() == [False, False, True, False], what
    g, _ = read_occupancy_grid(images["uint32"], negate=1)
    assert g.occupied[0].tolist() == [False, False, False, True]


def test_wide_images_of_unknown_depth_or_out_of_range_are_refused(tmp_path):
    with pytest.raises(ScenarioError, match=r"f.fits: a 32-bit integer FITS image .*not "
                                            r"supported: its white level is unknown"):
        read_occupancy_grid(_fits(tmp_path / "f.fits", [0, 100]))  # was read as 16-bit
    # FITS samples are signed: Pillow gives their bits as unsigned (-100 read as 65436)
    with pytest.raises(ScenarioError, match=r"f16.fits: a 16-bit integer FITS image .*not "
                                            r"supported: its white level is unknown"):
        read_occupancy_grid(_fits(tmp_path / "f16.fits", [-100, 0, 100, 32767], 16))
    with pytest.raises(ScenarioError, match=r"s16.tif: a 16-bit signed integer image has "
                                            r"pixel values from -1 to 5; .* \[0, 32767\]"):
        read_occupancy_grid(_tiff(tmp_path / "s16.tif", [-1, 5], 16, sample_format=2))
    with pytest.raises(ScenarioError, match=r"s8.tif: an 8-bit signed integer image has "
                                            r"pixel values from -1 to 0; .* \[0, 127\]"):
        read_occupancy_grid(_tiff(tmp_path / "s8.tif", [-1, 0], 8, sample_format=2))


@pytest.mark.parametrize("pixels, message", [
    (np.array([[0.0, 1.0, 2.0]], dtype=np.float32),
     r"f.tif: a floating-point image has pixel values from 0 to 2; they must lie in \[0, 1\]"),
    (np.array([[0.0, np.nan, 1.0]], dtype=np.float32), r"f.tif: .* non-finite pixel value"),
    (np.array([[0.0, 254.0]], dtype=np.float32), r"from 0 to 254; .* \[0, 1\]"),
    (np.array([[-1, 100]], dtype=np.int32),
     r"f.tif: a 32-bit signed integer image has pixel values from -1 to 100; .* "
     r"\[0, 2147483647\] \(0 black, 2147483647 white\)"),
])
def test_images_outside_their_range_are_refused(tmp_path, pixels, message):
    f = tmp_path / "f.tif"
    Image.fromarray(pixels).save(f)
    with pytest.raises(ScenarioError, match=message):
        read_occupancy_grid(f)


def test_bare_image_and_png_with_resolution(tmp_path):
    px = np.full((10, 10), 254, dtype=np.uint8)
    px[4:6, 4:6] = 0
    p = tmp_path / "m.png"
    Image.fromarray(px).save(p)
    sc = Scenario.from_occupancy_grid(p, start=(1, 1), target=(9, 9), resolution=1.0,
                                      tolerance=0)
    assert sc.bounds == (0.0, 0.0, 10.0, 10.0)
    assert shapely.box(4, 4, 6, 6).equals(sc.polygons[0])
    sc = Scenario.load(str(p), start=(0.1, 0.1), target=(0.9, 0.9), resolution=0.1,
                       origin=(0, 0))
    assert sc.bounds == (0.0, 0.0, 1.0, 1.0) and sc.grid is not None


# ---------------------------------------------------------------------- conservative polygons
@st.composite
def grids(draw):
    h, w = draw(st.integers(3, 14)), draw(st.integers(3, 14))
    cells = draw(st.lists(st.sampled_from([0, 0, 0, 1, 2]), min_size=h * w, max_size=h * w))
    a = np.array(cells).reshape(h, w)
    res = draw(st.sampled_from([1.0, 0.05, 0.3]))
    return OccupancyGrid(a == 1, a == 2, res, (draw(st.sampled_from([0.0, -3.7, 12.25])), 1.5))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(grid=grids(), tol_cells=st.sampled_from([0.0, 0.3, 0.5, 1.0, 2.0]),
       unknown=st.sampled_from(["occupied", "free"]))
def test_conversion_is_conservative_and_within_tolerance(grid, tol_cells, unknown):
    tol = tol_cells * grid.resolution
    polys = grid_polygons(grid, unknown=unknown, tolerance=tol)
    union = shapely.union_all(polys) if polys else shapely.Polygon()
    blocked = grid.blocked(unknown)
    h, w = blocked.shape
    ox, oy, r = grid.origin[0], grid.origin[1], grid.resolution
    cells = [shapely.box(ox + c * r, oy + (h - 1 - k) * r, ox + (c + 1) * r, oy + (h - k) * r)
             for k in range(h) for c in range(w) if blocked[k, c]]
    for cell in cells:  # every blocked cell lies inside an obstacle
        assert union.buffer(1e-9 * r).contains(cell)
    exact = shapely.union_all(cells) if cells else shapely.Polygon()
    # every point farther than tol from all blocked cells is outside every obstacle
    assert union.difference(exact.buffer(tol + 1e-9 * r, quad_segs=32)).area <= 1e-12 * r * r
    if tol == 0:
        assert union.symmetric_difference(exact).area <= 1e-12 * r * r
    # sample the centres of free cells farther than tol from blocked ones
    for k in range(h):
        for c in range(w):
            pt = shapely.Point(ox + (c + 0.5) * r, oy + (h - k - 0.5) * r)
            if not blocked[k, c] and exact.distance(pt) > tol:
                assert not union.intersects(pt)


def test_specks_are_kept_unless_asked(tmp_path):
    occ = np.zeros((20, 20), dtype=bool)
    occ[2, 2] = True  # a one-cell speck
    occ[10:15, 10:15] = True
    g = OccupancyGrid(occ, np.zeros_like(occ), 0.1, (0.0, 0.0))
    assert len(grid_polygons(g)) == 2
    assert len(grid_polygons(g, min_speck_area=0.02)) == 1  # 0.01 m^2 speck dropped


# ---------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda y: y.write_text("resolution: 0.1\norigin: [0, 0, 0]\n"), r"missing key 'image'"),
        (lambda y: y.write_text("image: nope.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n"),
         r"image file .*nope.pgm.* not found"),
        (lambda y: ((y.parent / "t.pgm").write_text("hello"), y.write_text(
            "image: t.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n")), r"not an image file"),
        (lambda y: y.write_text(y.read_text() + "mode: fancy\n"), r"unsupported mode 'fancy'"),
        (lambda y: y.write_text(y.read_text().replace("0.5", "-1")), r"resolution must be"),
        (lambda y: y.write_text("a: &x [1]\nb: *x\n"), r"aliases"),
        (lambda y: y.write_bytes(b"image: \xff\xfe\n"), r"not a UTF-8 text file"),
        (lambda y: y.write_text("image: [unclosed\n"), r"not valid YAML"),
        (lambda y: y.write_text("- 1\n- 2\n"), r"must be a mapping"),
        (lambda y: y.write_text(y.read_text().replace("[-2.0, 1.0, 0.0]", "[0, 0, 0.5]")),
         r"yaw"),
    ],
)
def test_bad_map_files_name_the_item(tmp_path, mutate, message):
    px = np.full((8, 8), 254)
    y = _write_map(tmp_path, px, name="bad")
    mutate(y)
    with pytest.raises(ScenarioError, match=message) as exc:
        Scenario.from_occupancy_grid(y, start=(-1, 2), target=(1, 4))
    assert "bad.yaml" in str(exc.value) or "t.pgm" in str(exc.value)


def test_a_map_yaml_reads_only_images_in_its_folder(tmp_path):
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    Image.fromarray(np.full((8, 8), 254, dtype=np.uint8)).save(outside / "secret.pgm")
    maps = tmp_path / "maps"
    (maps / "sub").mkdir(parents=True)
    y = _write_map(maps / "sub", np.full((8, 8), 254))
    (maps / "sub" / "link.pgm").symlink_to(outside / "secret.pgm")
    for name in (str(outside / "secret.pgm"), "../../elsewhere/secret.pgm", "link.pgm"):
        y.write_text(y.read_text().replace("image: ", f"image: {json.dumps(name)}\n#"))
        with pytest.raises(ScenarioError, match=r"m.yaml: image .* is outside the YAML's "
                           r"folder"):
            Scenario.from_occupancy_grid(y, start=(-1, 2), target=(1, 4))
    y.write_text(y.read_text().replace("image: ", "image: sub/m.pgm\n#"))
    (maps / "top.yaml").write_text(y.read_text())
    assert Scenario.from_occupancy_grid(maps / "top.yaml", start=(-1, 2), target=(1, 4))


def test_huge_yaml_is_refused(tmp_path):
    y = tmp_path / "big.yaml"
    y.write_text("image: x.pgm\n" + "#" * (2**20 + 10) + "\n")
    with pytest.raises(ScenarioError, match=r"big.yaml.*over the limit"):
        Scenario.from_occupancy_grid(y, start=(0, 0), target=(1, 1))


def test_endpoints_in_blocked_cells_and_no_free_cell(tmp_path):
    px = np.full((8, 8), 254)
    px[0:2, 0:2] = 0
    px[6:8, 6:8] = 205
    y = _write_map(tmp_path, px)  # origin (-2, 1), 0.5 per cell: x in [-2, 2], y in [1, 5]
    with pytest.raises(ScenarioError, match=r"m.yaml: start \(-1.9, 4.9\) is in an occupied "
                       r"cell \(row 0, column 0\)"):
        Scenario.from_occupancy_grid(y, start=(-1.9, 4.9), target=(0, 3))
    with pytest.raises(ScenarioError, match=r"target \(1.9, 1.1\) is in an unknown cell"):
        Scenario.from_occupancy_grid(y, start=(0, 3), target=(1.9, 1.1))
    sc = Scenario.from_occupancy_grid(y, start=(0, 3), target=(1.9, 1.1), unknown="free")
    assert sc.n_obstacles == 1
    with pytest.raises(ScenarioError, match=r"target \(9.0, 9.0\) is outside the map"):
        Scenario.from_occupancy_grid(y, start=(0, 3), target=(9, 9))
    with pytest.raises(ScenarioError, match=r"no start given"):
        Scenario.from_occupancy_grid(y)
    full = _write_map(tmp_path, np.zeros((4, 4)), name="full")
    with pytest.raises(ScenarioError, match=r"full.yaml: the grid has no free cell"):
        Scenario.from_occupancy_grid(full, start=(0, 2), target=(1, 2))


@pytest.mark.parametrize("line, message", [
    ("start: [.nan, 3]", r"start must be a pair of finite numbers"),
    ("start: [.inf, 3]", r"start must be a pair of finite numbers"),
    ("start: '03'", r"start must be a pair of finite numbers"),  # not (0, 3)
    ("start: [true, true]", r"start must be a pair of finite numbers"),
    ("start: {0: a, 3: b}", r"start must be a pair of finite numbers"),
    ("robot_radius: '0.1'", r"robot_radius must be a number"),
    ("robot_radius: true", r"robot_radius must be a number"),
    ("name: {a: 1}", r"'name' must be a string"),
    ("free_thresh: 1" + "0" * 5000, r"not a usable YAML file"),
])
def test_bad_values_in_a_map_yaml_name_the_key(tmp_path, line, message):
    y = _write_map(tmp_path, np.full((8, 8), 254), target=[1, 4])
    key = line.split(":")[0]  # replaced, not given twice (that is refused)
    kept = [s for s in y.read_text().splitlines(True) if not s.startswith(f"{key}:")]
    y.write_text("".join(kept) + line + "\n")
    if not line.startswith("start"):
        y.write_text(y.read_text() + "start: [0, 3]\n")
    with pytest.raises(ScenarioError, match=message) as exc:
        Scenario.load(str(y))
    assert "m.yaml" in str(exc.value)


def test_a_key_given_twice_in_a_map_yaml_is_refused(tmp_path):
    y = _write_map(tmp_path, np.full((8, 8), 254))  # resolution 0.5 on line 2
    y.write_text(y.read_text() + "resolution: 5\n")  # PyYAML took the last one silently
    with pytest.raises(ScenarioError, match=r"m.yaml: key 'resolution' is given twice "
                       r"\(lines 2 and 7\)"):
        read_occupancy_grid(y)
    y.write_text("{image: m.pgm, resolution: 0.5, origin: [0, 0], image: m.pgm}\n")
    with pytest.raises(ScenarioError, match=r"m.yaml: key 'image' is given twice"):
        read_occupancy_grid(y)


def test_exponent_numbers_in_a_map_yaml_are_numbers_as_for_map_server(tmp_path):
    y = _write_map(tmp_path, np.full((8, 8), 254))
    ref, _ = read_occupancy_grid(y)
    y.write_text(y.read_text().replace("resolution: 0.5", "resolution: 5e-1")
                 .replace("[-2.0, 1.0, 0.0]", "[-2e0, 1E+0, 0e0]"))
    grid, _ = read_occupancy_grid(y)  # PyYAML alone reads 5e-1 as the text '5e-1'
    assert grid.resolution == 0.5 and grid.origin == ref.origin == (-2.0, 1.0)
    y.write_text(y.read_text().replace("5e-1", "'5e-1'"))
    with pytest.raises(ScenarioError, match=r"resolution must be a number"):
        read_occupancy_grid(y)  # a quoted value stays text


def test_the_robot_radius_of_a_map_yaml_is_used_unless_overridden(tmp_path):
    y = _write_map(tmp_path, np.full((8, 8), 254), start=[0, 3], target=[1, 4],
                   robot_radius=0.25)
    assert Scenario.load(str(y)).robot_radius == 0.25
    assert Scenario.from_occupancy_grid(y).robot_radius == 0.25
    assert Scenario.from_occupancy_grid(y, robot_radius=0.0).robot_radius == 0.0


def test_grid_polygon_options_must_be_numbers():
    g = OccupancyGrid(np.eye(4, dtype=bool), np.zeros((4, 4), bool), 1.0, (0.0, 0.0))
    for key in ("tolerance", "min_speck_area"):
        with pytest.raises(ScenarioError, match=rf"{key} must be a number >= 0"):
            grid_polygons(g, **{key: "1"})


def test_a_noisy_grid_is_refused_before_the_union_of_its_cells(tmp_path):
    from pymoo_hmobbpso.importers.grid import MAX_GRID_BOXES

    n = 320  # a checkerboard: 51,200 one-cell rectangles (the union took over a minute)
    assert n * n // 2 > MAX_GRID_BOXES
    px = np.where(np.add.outer(np.arange(n), np.arange(n)) % 2, 0, 254)
    y = _write_map(tmp_path, px, name="noise")
    with pytest.raises(ScenarioError, match=r"noise.yaml: the blocked cells form 51,200 "
                       r"rectangles, over the limit"):
        Scenario.from_occupancy_grid(y, start=(-1.25, 1.25), target=(-0.25, 1.25))


# ---------------------------------------------------------------------- floor plan
def test_floor_plan_is_deterministic_and_ships_as_a_builtin(tmp_path):
    g = floor_plan()
    assert g.shape == (400, 600) and 0.07 < g.occupied.mean() < 0.12
    assert np.array_equal(floor_plan().occupied, g.occupied)
    sc = Scenario.builtin("floor-plan")
    assert sc.grid is not None and np.array_equal(sc.grid.occupied, g.occupied)
    assert any(sc.holes)  # the walls are one polygon whose holes are the rooms
    y, img = write_occupancy_grid(g, tmp_path / "fp.yaml", {"start": [2.5, 17.0],
                                                            "target": [27.0, 3.0]})
    again = Scenario.from_occupancy_grid(y)
    assert again.to_dict()["obstacles"] == sc.to_dict()["obstacles"]


def test_floor_plan_shortest_path_goes_through_doors():
    from pymoo_hmobbpso.planners import shortest_path

    sc = Scenario.builtin("floor-plan")
    p = shortest_path(sc)
    assert 30 < p.length < 35  # room to corridor to room, not through walls
    from pymoo_hmobbpso.geometry import path_collisions_and_clearance

    W = p.waypoints.copy()
    # the corners it bends at touch obstacles; the polyline crosses none
    cv, _ = path_collisions_and_clearance(W[None], sc.parts, tol=-1.0)
    assert cv[0] == 0


# ---------------------------------------------------------------------- GeoJSON and WKT
SQ = [[40, 40], [60, 40], [60, 60], [40, 60], [40, 40]]
HOLE = [[45, 45], [55, 45], [55, 55], [45, 55], [45, 45]]


def test_geojson_polygons_holes_and_round_trip(tmp_path):
    fc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon",
                                                           "coordinates": [SQ, HOLE]}},
        {"type": "Feature", "properties": {}, "geometry": {"type": "MultiPolygon",
         "coordinates": [[[[10, 10], [20, 10], [20, 20], [10, 10]]],
                         [[[70, 70], [80, 70], [80, 80], [70, 70]]]]}}]}
    p = tmp_path / "m.geojson"
    p.write_text(json.dumps(fc))
    sc = Scenario.load(str(p), start=(50, 50), target=(95, 5))  # start inside the hole
    assert sc.n_obstacles == 3 and len(sc.holes[0]) == 1
    assert sc.bounds[0] < 10 and sc.bounds[2] >= 95
    back = Scenario.from_geojson(sc.to_geojson())
    assert back.to_dict()["obstacles"] == sc.to_dict()["obstacles"]
    assert back.bounds == sc.bounds and back.start.tolist() == [50, 50]
    q = tmp_path / "again.json"  # a .json holding GeoJSON is read as GeoJSON
    q.write_text(json.dumps(sc.to_geojson()))
    assert Scenario.load(str(q)).n_obstacles == 3


def test_geojson_longitude_latitude_is_refused():
    lonlat = {"type": "Polygon", "coordinates": [[[13.40, 52.52], [13.401, 52.52],
                                                  [13.401, 52.521], [13.40, 52.52]]]}
    with pytest.raises(ScenarioError, match=r"look like longitude/latitude.*project"):
        Scenario.from_geojson(lonlat, start=(13.3995, 52.5195), target=(13.4015, 52.5215))
    crs = {"type": "FeatureCollection", "crs": {"type": "name", "properties": {
        "name": "urn:ogc:def:crs:OGC:1.3:CRS84"}}, "features": []}
    with pytest.raises(ScenarioError, match=r"longitude/latitude \(crs"):
        Scenario.from_geojson(crs, start=(0, 0), target=(1, 1))
    small = {"type": "Polygon", "coordinates": [[[0.1, 0.1], [0.5, 0.1], [0.5, 0.5], [0.1, 0.1]]]}
    with pytest.raises(ScenarioError, match=r"look like longitude/latitude"):
        Scenario.from_geojson(small, start=(0.05, 0.05), target=(0.2, 0.6))
    sc = Scenario.from_geojson(small, start=(0.05, 0.05), target=(0.2, 0.6), coordinates="planar")
    assert sc.n_obstacles == 1


@pytest.mark.parametrize("geo, message", [
    ({"type": "LineString", "coordinates": [[0, 0], [1, 1]]}, r"LineString.*not supported"),
    ({"type": "Polygon", "coordinates": [[[0, 0], [1, 1]]]}, r"closed ring of at least 4"),
    ({"type": "Polygon", "coordinates": [[[0, 0], [1, "a"], [1, 1], [0, 0]]]},
     r"position 1 must be"),
    ({"type": "FeatureCollection", "features": {}}, r"'features' must be a list"),
    ({"foo": 1}, r"not a GeoJSON object"),
])
def test_bad_geojson(geo, message):
    with pytest.raises(ScenarioError, match=message):
        Scenario.from_geojson(geo, start=(0, 0), target=(1, 1))


_SQUARE = [[[2, 2], [4, 2], [4, 4], [2, 4], [2, 2]]]


def _collection(start=(1, 1), target=(9, 9), bbox=(0, 0, 10, 10), **props):
    feats = [{"type": "Feature", "properties": {},
              "geometry": {"type": "Polygon", "coordinates": _SQUARE}}]
    for role, c in (("start", start), ("target", target)):
        feats.append({"type": "Feature", "properties": {"role": role},
                      "geometry": {"type": "Point", "coordinates": list(c)}})
    return {"type": "FeatureCollection", "bbox": list(bbox), "features": feats,
            "properties": props}


@pytest.mark.parametrize("text, message", [
    # strings and booleans were read as numbers: "1" -> 1.0, true -> 1.0
    (json.dumps(_collection(start=("1", "1"))), r"feature 1: a Point's coordinates must be"),
    (json.dumps(_collection(start=(True, True))), r"feature 1: a Point's coordinates must be"),
    (json.dumps(_collection(bbox=("0", "0", "10", "10"))), r"'bbox' must be 4 finite"),
    (json.dumps(_collection(robot_radius="0.5")), r"robot_radius must be a number"),
    (json.dumps(_collection(robot_radius=True)), r"robot_radius must be a number"),
    # an integer beyond a float raised OverflowError from numpy
    (json.dumps(_collection(start=(10**400, 1))), r"feature 1: a Point's coordinates must be"),
    (json.dumps(_collection()).replace("[4, 2]", "[4" + "0" * 400 + ", 2]"),
     r"feature 0 ring 0 position 1 must be \[x, y\] finite"),
    # NaN was blamed on the bounds
    (json.dumps(_collection()).replace("[4, 2]", "[NaN, 2]"), r"ring 0 position 1 must be"),
])
def test_geojson_values_of_the_wrong_type_name_the_item(tmp_path, text, message):
    p = tmp_path / "m.geojson"
    p.write_text(text)
    with pytest.raises(ScenarioError, match=message) as exc:
        Scenario.load(str(p))
    assert "m.geojson" in str(exc.value)


def test_wkt_numbers_beyond_a_float_name_the_polygon():
    with pytest.raises(ScenarioError, match=r"WKT: polygon 0 has a non-finite coordinate"):
        Scenario.from_wkt("POLYGON ((1e400 0, 1 0, 1 1, 1e400 0))", start=(5, 5),
                          target=(6, 6))


def test_wkt(tmp_path):
    wkt = "POLYGON ((40 40, 60 40, 60 60, 40 60, 40 40), (45 45, 55 45, 55 55, 45 55, 45 45))"
    sc = Scenario.from_wkt(wkt, start=(10, 10), target=(50, 50), bounds=(0, 0, 100, 100))
    assert len(sc.holes[0]) == 1
    p = tmp_path / "m.wkt"
    p.write_text("MULTIPOLYGON (((0 0, 5 0, 5 5, 0 0)), ((20 20, 30 20, 30 30, 20 20)))")
    assert Scenario.load(str(p), start=(50, 50), target=(60, 60)).n_obstacles == 2
    with pytest.raises(ScenarioError, match=r"not valid WKT"):
        Scenario.from_wkt("POLYGON ((1 2", start=(0, 0), target=(1, 1))
    with pytest.raises(ScenarioError, match=r"LineString is not an obstacle"):
        Scenario.from_wkt("LINESTRING (0 0, 1 1)", start=(0, 0), target=(1, 1))


@pytest.mark.parametrize("wkt", [
    "POLYGON Z ((40 40 1, 60 40 1, 60 60 2, 40 60 2, 40 40 1), (45 45 0, 55 45 0, 55 55 0, "
    "45 55 0, 45 45 0))",
    "MULTIPOLYGON Z (((40 40 1, 60 40 1, 60 60 2, 40 60 2, 40 40 1), (45 45 0, 55 45 0, "
    "55 55 0, 45 55 0, 45 45 0)))",
    "POLYGON M ((40 40 7, 60 40 7, 60 60 7, 40 60 7, 40 40 7), (45 45 7, 55 45 7, 55 55 7, "
    "45 55 7, 45 45 7))",
    "POLYGON ZM ((40 40 1 7, 60 40 1 7, 60 60 1 7, 40 60 1 7, 40 40 1 7), (45 45 1 7, "
    "55 45 1 7, 55 55 1 7, 45 55 1 7, 45 45 1 7))",
])
def test_wkt_z_and_m_are_dropped_as_geojson_z(wkt):
    flat = Scenario.from_wkt("POLYGON ((40 40, 60 40, 60 60, 40 60, 40 40), (45 45, 55 45, "
                             "55 55, 45 55, 45 45))", start=(10, 10), target=(50, 50),
                             bounds=(0, 0, 100, 100))
    geo = Scenario.from_geojson({"type": "Polygon", "coordinates": [
        [[40, 40, 1], [60, 40, 1], [60, 60, 2], [40, 60, 2], [40, 40, 1]],
        [[45, 45, 0], [55, 45, 0], [55, 55, 0], [45, 55, 0], [45, 45, 0]]]},
        start=(10, 10), target=(50, 50), bounds=(0, 0, 100, 100))
    sc = Scenario.from_wkt(wkt, start=(10, 10), target=(50, 50), bounds=(0, 0, 100, 100))
    assert sc.to_dict()["obstacles"] == flat.to_dict()["obstacles"] == geo.to_dict()["obstacles"]


@pytest.mark.parametrize("wkt, what", [
    ("POLYGON Z ((40 40 1, 60 40 NaN, 60 60 2, 40 40 1))", "z"),
    ("POLYGON M ((40 40 1, 60 40 1, 60 60 inf, 40 40 1))", "m"),
])
def test_wkt_z_and_m_must_be_numbers_as_in_geojson(wkt, what):
    with pytest.raises(ScenarioError, match=rf"a vertex has a non-finite {what} value"):
        Scenario.from_wkt(wkt, start=(10, 10), target=(90, 90), bounds=(0, 0, 100, 100))
    with pytest.raises(ScenarioError, match=r"finite numbers"):  # GeoJSON's rule
        Scenario.from_geojson({"type": "Polygon", "coordinates": [
            [[40, 40, 1], [60, 40, float("nan")], [60, 60, 2], [40, 40, 1]]]},
            start=(10, 10), target=(90, 90), bounds=(0, 0, 100, 100))


def test_the_obstacle_limit_holds_for_scenarios_built_in_python_too():
    tri = [(1, 1), (2, 1), (1, 2)]
    with pytest.raises(ScenarioError, match=r"Scenario: 50,001 obstacles, over the limit"):
        Scenario((5, 5), (9, 9), (tri for _ in range(50_001)), bounds=(0, 0, 10, 10))
    assert Scenario((5, 5), (9, 9), (tri for _ in range(2)), bounds=(0, 0, 10, 10)) \
        .n_obstacles == 2  # a generator is read once


# ---------------------------------------------------------------------- command line
def test_import_show_and_run_on_a_grid(tmp_path, capsys):
    px = np.full((40, 60), 254)
    px[5:35, 28:32] = 0  # a wall with gaps above and below
    y = _write_map(tmp_path, px, name="wall")  # x in [-2, 28], y in [1, 21]
    out = tmp_path / "wall.json"
    assert cli.main(["import", str(y), "--start", "0", "10", "--target", "25", "10",
                     "-o", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    sc = Scenario.from_file(out)
    assert sc.n_obstacles == 1 and sc.bounds == (-2.0, 1.0, 28.0, 21.0)
    png = tmp_path / "wall.png"
    assert cli.main(["show", str(y), "--start", "0", "10", "--target", "25", "10",
                     "-o", str(png)]) == 0
    assert png.stat().st_size > 1000
    assert cli.main(["run", "-s", str(y), "--start", "0", "10", "--target", "25", "10",
                     "--n-gen", "5", "--pop-size", "10", "-q", "-o", str(tmp_path / "r")]) in (0, 3)
    assert cli.main(["import", str(y), "-o", str(out)]) == 1
    assert "no start given" in capsys.readouterr().err


def _many(kind, n):
    """A file of ``n`` zero-area triangles (each would be refused as such): scenario JSON,
    GeoJSON (a MultiPolygon in a collection) or WKT."""
    if kind == "json":
        return json.dumps({"start": [1, 1], "target": [9, 9], "obstacles": [[[5, 5]] * 3] * n})
    if kind == "geojson":
        multi = {"type": "MultiPolygon", "coordinates": [[[[5, 5]] * 4]] * (n - 1)}
        return json.dumps({"type": "GeometryCollection", "geometries": [
            multi, {"type": "Polygon", "coordinates": [[[5, 5]] * 4]}],
            "properties": {"coordinates": "planar"}})
    return ("GEOMETRYCOLLECTION (MULTIPOLYGON (" + ", ".join(["((5 5, 5 5, 5 5, 5 5))"] * (n - 1))
            + "), POLYGON ((5 5, 5 5, 5 5, 5 5)))")


@pytest.mark.parametrize("kind", ["json", "geojson", "wkt"])
def test_more_obstacles_than_the_limit_are_refused_before_checking_them(tmp_path, kind):
    p = tmp_path / f"many.{kind}"
    p.write_text(_many(kind, 50_001))  # 1.6 million took over 10 minutes
    with pytest.raises(ScenarioError, match=rf"many.{kind}: 50,001 obstacles, over the limit "
                       r"of 50,000"):
        Scenario.load(str(p), start=(1, 1), target=(9, 9))
    p.write_text(_many(kind, 3))
    with pytest.raises(ScenarioError, match=r"zero area|distinct vertices"):
        Scenario.load(str(p), start=(1, 1), target=(9, 9))


def test_deeply_nested_wkt_is_refused_before_parsing(tmp_path):
    p = tmp_path / "deep.wkt"
    p.write_text("GEOMETRYCOLLECTION (" * 100_000 + "POINT (0 0)" + ")" * 100_000)
    with pytest.raises(ScenarioError, match=r"deep.wkt: not usable WKT \(parentheses nested"):
        Scenario.load(str(p), start=(0, 0), target=(1, 1))  # GEOS overflowed the C stack


def test_an_eps_map_image_is_not_handed_to_ghostscript(tmp_path, monkeypatch):
    from PIL import EpsImagePlugin

    calls = []
    monkeypatch.setattr(EpsImagePlugin, "has_ghostscript", lambda: True)
    monkeypatch.setattr(EpsImagePlugin, "Ghostscript", lambda *a, **k: calls.append(a))
    y = _write_map(tmp_path, np.full((4, 4), 254))
    (tmp_path / "m.pgm").write_bytes(b"%!PS-Adobe-3.0 EPSF-3.0\n%%BoundingBox: 0 0 4 4\n"
                                     b"showpage\n")
    with pytest.raises(ScenarioError, match=r"m.pgm: not an image file Pillow can read"):
        Scenario.from_occupancy_grid(y, start=(-1, 2), target=(1, 4))
    assert calls == []


def test_reading_an_8_bit_image_takes_memory_in_proportion_to_its_pixels(tmp_path):
    import tracemalloc

    p = tmp_path / "m.png"  # 4 MB of RGBA pixels in a file of a few kB
    Image.new("RGBA", (1000, 1000), (254, 254, 254, 255)).save(p)
    read_occupancy_grid(p)  # imports done
    tracemalloc.start()
    try:
        grid, _ = read_occupancy_grid(p)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert grid.free.all()
    assert peak < 40e6  # float copies of every channel took 74 MB, a 512 MiB read buffer more
