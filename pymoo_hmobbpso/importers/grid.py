"""Occupancy grids in: ROS ``map_server`` YAML + image, or an image file, to polygons.

Coordinates follow ``map_server``: ``origin`` is the world position of the *lower-left
corner* of the lower-left pixel, y points up, image row 0 is the top of the map, and a
cell is ``resolution`` units wide. Cell (row ``r``, column ``c``) of an ``H``-row image is
the square ``[ox + c res, ox + (c+1) res] x [oy + (H-1-r) res, oy + (H-r) res]``.

Polygons are the exact union of the blocked cells (occupied, and unknown unless
``unknown="free"``), then optionally simplified on the *blocked* side:

- ``tolerance = t > 0``: buffer out by t/2 (mitred corners reach at most 0.71 t), simplify
  by t/4 (topology kept), union with the exact cells. Every blocked cell stays inside an
  obstacle; every point farther than t from all blocked cells stays outside all of them.
- ``tolerance = 0``: exactly the cells (only collinear vertices removed).

Specks (connected blocked regions smaller than ``min_speck_area``, in world units²) are
dropped only when the user asks (default 0: every occupied cell is kept).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Polygon

from pymoo_hmobbpso.errors import ScenarioError
from pymoo_hmobbpso.importers._common import (
    COORD_LIMIT,
    finite_number,
    read_bytes,
    read_text,
)

__all__ = ["OccupancyGrid", "read_occupancy_grid", "grid_polygons", "scenario_args_from_grid",
           "write_occupancy_grid", "MODES", "MAX_YAML_BYTES", "MAX_GRID_CELLS", "MAX_GRID_BOXES"]

#: The ``mode`` values of map_server.
MODES = ("trinary", "scale", "raw")
#: Largest map YAML read (bytes); map_server files are a few hundred bytes.
MAX_YAML_BYTES = 2**20
#: Largest image read (pixels).
MAX_GRID_CELLS = 64_000_000
#: Largest image file read (bytes).
MAX_IMAGE_BYTES = 512 * 2**20
#: Most runs of blocked cells along the rows (bounds the memory of merging them).
MAX_GRID_RUNS = 4_000_000
#: Most rectangles the blocked cells may form: their union takes about 0.5 s per 1,000 on a
#: realistic map and grows faster on noise (a checkerboard of 400 x 400 cells: 150 s).
MAX_GRID_BOXES = 50_000

#: Pillow formats never read as a map image (EPS: Pillow runs Ghostscript on it).
NO_IMAGE_FORMATS = ("EPS",)

#: Pixel values ``map_saver`` writes (and :func:`write_occupancy_grid` writes).
OCCUPIED_PIXEL, FREE_PIXEL, UNKNOWN_PIXEL = 0, 254, 205


@dataclass
class OccupancyGrid:
    """A classified occupancy grid in world coordinates (row 0 is the top of the map).

    Attributes
    ----------
    occupied, unknown : (H, W) bool
        Cell classes; a cell neither occupied nor unknown is free.
    resolution : float
        Cell side in world units.
    origin : (x, y)
        World position of the lower-left corner of the lower-left cell.
    source : str
        The file it came from (for messages).
    """

    occupied: np.ndarray
    unknown: np.ndarray
    resolution: float
    origin: tuple[float, float]
    source: str = "occupancy grid"

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupied.shape  # type: ignore[return-value]

    @property
    def free(self) -> np.ndarray:
        return ~(self.occupied | self.unknown)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the whole grid."""
        h, w = self.shape
        ox, oy = self.origin
        return (ox, oy, ox + w * self.resolution, oy + h * self.resolution)

    def blocked(self, unknown: str = "occupied") -> np.ndarray:
        """Cells a path may not cross: occupied, and unknown unless ``unknown="free"``."""
        return self.occupied | self.unknown if unknown == "occupied" else self.occupied.copy()

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        """(row, column) of the cell holding world point (x, y), None outside the grid."""
        h, w = self.shape
        c = int(np.floor((x - self.origin[0]) / self.resolution))
        r = h - 1 - int(np.floor((y - self.origin[1]) / self.resolution))
        if 0 <= r < h and 0 <= c < w:
            return r, c
        return None

    def image(self) -> np.ndarray:
        """The grid as map_saver pixels: 0 occupied, 254 free, 205 unknown (uint8)."""
        img = np.full(self.shape, FREE_PIXEL, dtype=np.uint8)
        img[self.unknown] = UNKNOWN_PIXEL
        img[self.occupied] = OCCUPIED_PIXEL
        return img


# ---------------------------------------------------------------------- reading
#: Plain scalars such as ``5e-2`` or ``1.0e8``: floats in YAML 1.2 and for map_server's
#: yaml-cpp, text for PyYAML's YAML 1.1 rules (which want a dot and a signed exponent).
_EXPONENT_FLOAT = r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"


class _NoAliasLoader:
    """A PyYAML safe loader that refuses anchors and aliases (no billion-laughs) and a key
    given twice in one mapping (PyYAML would keep the last one silently, another reader may
    keep the first), and reads ``5e-2`` as a number, as map_server does."""

    @staticmethod
    def make():
        import re

        import yaml

        class Loader(yaml.SafeLoader):
            def compose_node(self, parent, index):  # noqa: D401
                if self.check_event(yaml.AliasEvent):
                    raise ScenarioError("YAML aliases (*name) are not accepted in a map file")
                return super().compose_node(parent, index)

            def construct_mapping(self, node, deep=False):  # noqa: D401
                if isinstance(node, yaml.MappingNode):
                    seen: dict[Any, int] = {}
                    for key_node, _ in node.value:
                        if key_node.tag == "tag:yaml.org,2002:merge":
                            continue
                        key = self.construct_object(key_node, deep=True)
                        line = key_node.start_mark.line + 1
                        try:
                            if key in seen:
                                raise ScenarioError(
                                    f"key {str(key)[:60]!r} is given twice (lines "
                                    f"{seen[key]} and {line}); keep one")
                            seen[key] = line
                        except TypeError:  # an unhashable key: PyYAML's own error follows
                            continue
                return super().construct_mapping(node, deep=deep)

        Loader.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(_EXPONENT_FLOAT),
                                     list("-+0123456789."))
        return Loader


def _read_yaml(path: Path) -> dict[str, Any]:
    import yaml

    text = read_text(path, "map YAML file", MAX_YAML_BYTES)
    try:
        data = yaml.load(text, Loader=_NoAliasLoader.make())  # noqa: S506 - a safe loader
    except ScenarioError as exc:
        raise ScenarioError(f"{path}: {exc}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML ({' '.join(str(exc).split())})") from None
    except RecursionError:
        raise ScenarioError(f"{path}: not a usable YAML file (nested too deeply)") from None
    except (ValueError, OverflowError) as exc:  # e.g. an integer of 5,000 digits
        raise ScenarioError(f"{path}: not a usable YAML file ({str(exc)[:120]})") from None
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: a map YAML must be a mapping with an 'image' key")
    return data


def _image_beside(yaml_path: Path, name: str) -> Path:
    """The image a map YAML names: a regular file in the YAML's folder or below it (a map
    from elsewhere must not read ``/home/...`` or ``../../x`` into a scenario)."""
    src = str(yaml_path)
    image = yaml_path.parent / name
    try:
        folder = yaml_path.parent.resolve()
        real = image.resolve()
    except (OSError, RuntimeError, ValueError):  # a link loop, a NUL byte
        raise ScenarioError(f"{src}: image file {name[:80]!r} cannot be resolved") from None
    if Path(name).is_absolute() or not real.is_relative_to(folder):
        raise ScenarioError(f"{src}: image {name[:80]!r} is outside the YAML's folder "
                            f"{str(folder)!r}; put the image next to the YAML and name it "
                            f"relative to it")
    if not image.is_file():
        raise ScenarioError(f"{src}: image file {str(image)!r} not found")
    return image


def _number(value: Any, what: str, source: str, low: float = -COORD_LIMIT,
            high: float = COORD_LIMIT, low_open: bool = False) -> float:
    x = float(value) if finite_number(value) else float("nan")
    if not np.isfinite(x) or x > high or (x <= low if low_open else x < low):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}]"
        raise ScenarioError(f"{source}: {what} must be a number in {interval}, got "
                            f"{str(value)[:60]!r}")
    return x


#: TIFF tags that say how a sample is stored and which end of it is black.
_TIFF_BITS, _TIFF_FORMAT, _TIFF_PHOTOMETRIC = 258, 339, 262


def _tiff_tag(img: Any, tag: int, default: int) -> int:
    """A TIFF tag's first value (Pillow gives per-sample tags as tuples)."""
    value = img.tag_v2.get(tag, default)
    return int(value[0] if isinstance(value, tuple) and value else value)


def _a(bits: int) -> str:
    """The article of "<bits>-bit" ("an 8-bit", "an 11-bit", "a 16-bit")."""
    return "an" if bits in (8, 11, 18) else "a"


def _g(x: float) -> str:
    """A pixel value for a message: integers in full (2147483647, not 2.14748e+09)."""
    return f"{x:.0f}" if float(x).is_integer() and abs(x) < 2**53 else f"{x:g}"


def _wide_samples(img: Any, path: Path) -> tuple[np.ndarray, float, str, bool]:
    """(values, white level, what the image is, whether 0 is white) of a one-channel image
    whose samples are wider than 8 bits, or signed: the white level the file itself
    declares, so that no value is read at another depth's scale.

    - float (``F``): 1.0;
    - TIFF: from its BitsPerSample and SampleFormat tags, ``2**bits - 1`` unsigned and
      ``2**(bits-1) - 1`` signed (a 32-bit unsigned TIFF comes out of Pillow as int32, its
      bits are read back as uint32; a 12-bit TIFF stays 0..4095); its PhotometricInterpretation
      0 (WhiteIsZero) makes 0 white, which Pillow leaves as it is above 8 bits;
    - PNG and PGM: 65535 (a PNG's only depth above 8; Pillow scales a PGM's samples from its
      maxval to 0..65535, ``pillow>=9.1``), and any other format's 16-bit mode;
    - any other 32-bit integer image (FITS, IM, McIdas), and a 16-bit FITS image (signed,
      offset by a BZERO Pillow does not apply): its white level is unknown, a ScenarioError.
    """
    mode, fmt = img.mode, img.format
    if fmt == "TIFF":
        bits = _tiff_tag(img, _TIFF_BITS, 1)
        signed = _tiff_tag(img, _TIFF_FORMAT, 1) == 2
        white_is_zero = _tiff_tag(img, _TIFF_PHOTOMETRIC, 1) == 0  # only when the tag says so
    else:
        bits, signed, white_is_zero = (32 if mode in ("I", "F") else 16), False, False
    if mode == "F":
        return np.asarray(img, dtype=float), 1.0, "a floating-point image", white_is_zero
    raw = np.asarray(img)
    if fmt == "TIFF" and signed and 2 <= bits <= 32:
        values = raw.view(np.int8) if raw.dtype == np.uint8 else raw  # Pillow: raw bytes
        return (values.astype(float), float(2 ** (bits - 1) - 1),
                f"{_a(bits)} {bits}-bit signed integer image", white_is_zero)
    if fmt == "TIFF" and 1 <= bits <= 32:
        values = raw.view(np.uint32) if bits == 32 and raw.dtype == np.int32 else raw
        kind = "a 16-bit image" if bits == 16 else f"{_a(bits)} {bits}-bit integer image"
        return values.astype(float), float(2**bits - 1), kind, white_is_zero
    if (mode.startswith("I;16") and fmt != "FITS") or (mode == "I" and fmt in ("PNG", "PPM")):
        # a FITS image's samples are signed, with an offset (BZERO) Pillow does not apply
        return raw.astype(float), 65535.0, "a 16-bit image", False
    raise ScenarioError(f"{path}: {_a(bits)} {bits}-bit integer {fmt} image (Pillow mode "
                        f"{mode}) is not supported: its white level is unknown; save the map "
                        f"as an 8-bit or 16-bit grayscale PNG or PGM")


def _read_image(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """(luminance 0..255, alpha 0..255 or None) of an image file: uint8 for 8-bit images
    (an eighth of the memory of floats), float for wider, signed and float images.

    A wider integer image holds 0 (black) .. its white level (:func:`_wide_samples`: 65535
    for a 16-bit PNG or PGM of any maxval, ``2**bits - 1`` for a TIFF) and is scaled by
    255 over that level; a float image holds 0 (black) .. 1 (white). Values outside that
    range, or NaN/inf, are a ScenarioError naming the file: map_server's rule would read
    them as all black or white.
    """
    from PIL import Image, UnidentifiedImageError

    data = read_bytes(path, "map image", MAX_IMAGE_BYTES)
    import io

    Image.init()
    # EPS is rendered by running Ghostscript on the file: a map must not run a program
    formats = [f for f in Image.OPEN if f not in NO_IMAGE_FORMATS]
    try:
        img = Image.open(io.BytesIO(data), formats=formats)
        w, h = img.size
        if w * h > MAX_GRID_CELLS:
            raise ScenarioError(f"{path}: the image has {w * h:,} pixels, over the limit of "
                                f"{MAX_GRID_CELLS:,}")
        img.load()
    except UnidentifiedImageError:
        raise ScenarioError(f"{path}: not an image file Pillow can read (PGM, PNG, ...)"
                            ) from None
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as exc:
        raise ScenarioError(f"{path}: cannot read the image ({exc})") from None
    if w == 0 or h == 0:
        raise ScenarioError(f"{path}: the image is empty")
    mode = img.mode
    signed_bytes = mode == "L" and img.format == "TIFF" and _tiff_tag(img, _TIFF_FORMAT, 1) == 2
    if mode in ("I", "F") or mode.startswith("I;16") or signed_bytes:
        arr, top, kind, white_is_zero = _wide_samples(img, path)
        if mode == "F" and not np.isfinite(arr).all():
            raise ScenarioError(f"{path}: {kind} has a non-finite pixel value (NaN or "
                                f"inf); its values must lie in [0, 1] (0 black, 1 white)")
        lo, hi = float(arr.min()), float(arr.max())
        black, white = (top, 0.0) if white_is_zero else (0.0, top)
        if lo < 0.0 or hi > top:
            raise ScenarioError(
                f"{path}: {kind} has pixel values from {_g(lo)} to {_g(hi)}; they must lie "
                f"in [0, {_g(top)}] ({_g(black)} black, {_g(white)} white): rescale the image "
                f"or save it as an 8-bit grayscale image")
        if white_is_zero:
            arr = top - arr
        return arr * (255.0 / top), None
    if mode == "1":
        return np.asarray(img.convert("L"), dtype=np.uint8), None
    if mode == "P":
        img = img.convert("RGBA" if "transparency" in img.info else "RGB")
        mode = img.mode
    if mode in ("LA", "RGBA", "PA"):
        arr = np.asarray(img, dtype=np.uint8)
        return arr[..., :-1], arr[..., -1]
    if mode not in ("L", "RGB"):
        img = img.convert("RGB")
    return np.asarray(img, dtype=np.uint8), None


def _classify(lum: np.ndarray, alpha: np.ndarray | None, negate: bool, occ_th: float,
              free_th: float, mode: str) -> tuple[np.ndarray, np.ndarray]:
    """map_server's rule: occupied / unknown masks of the image (``lum`` and ``alpha``
    uint8 or float; the arithmetic is in float, exact for 8-bit values)."""
    if lum.ndim == 3:  # colour: the mean of the colour channels (and alpha in trinary)
        chans = [lum[..., k] for k in range(lum.shape[2])]
        if alpha is not None and mode == "trinary":
            chans.append(alpha)
        avg = np.mean(chans, axis=0, dtype=float)
    elif alpha is not None and mode == "trinary":
        avg = (lum.astype(float) + alpha) / 2.0
    else:
        avg = lum.astype(float, copy=False)
    if negate:
        avg = 255.0 - avg
    if mode == "raw":  # the value is the occupancy in percent; above 100 unknown
        occupied = (avg > 100.0 * occ_th) & (avg <= 100.0)
        free = avg < 100.0 * free_th
        return occupied, ~(occupied | free)
    occ = (255.0 - avg) / 255.0
    occupied = occ > occ_th
    free = occ < free_th
    # between the thresholds: unknown (trinary) or a probability (scale): neither is free
    return occupied, ~(occupied | free)


def read_occupancy_grid(path: str | Path, resolution: float | None = None,
                        origin: Sequence[float] | None = None, negate: bool | None = None,
                        occupied_thresh: float | None = None,
                        free_thresh: float | None = None,
                        mode: str | None = None) -> tuple[OccupancyGrid, dict[str, Any]]:
    """Read a map_server YAML (with its image) or an image file.

    Arguments given here override the YAML's. For a bare image ``resolution`` defaults to
    1 and ``origin`` to (0, 0). Returns the grid and the YAML's other keys (``start``,
    ``target``, ``name``, ``description``, ``robot_radius`` are used by
    :func:`scenario_args_from_grid`).
    """
    p = Path(path)
    src = str(p)
    meta: dict[str, Any] = {}
    if p.suffix.lower() in (".yaml", ".yml"):
        meta = _read_yaml(p)
        if "image" not in meta:
            raise ScenarioError(f"{src}: missing key 'image' (the map's image file)")
        if not isinstance(meta["image"], str) or not meta["image"]:
            raise ScenarioError(f"{src}: 'image' must be a file name, got {meta['image']!r}")
        image = _image_beside(p, meta["image"])
        for key in ("resolution", "origin"):
            if key not in meta and (resolution if key == "resolution" else origin) is None:
                raise ScenarioError(f"{src}: missing key {key!r}")
    else:
        image = p
        if not p.is_file():
            raise ScenarioError(f"cannot read map image {src!r}: no such file")
    res = _number(resolution if resolution is not None else meta.get("resolution", 1.0),
                  "resolution", src, 0.0, COORD_LIMIT, low_open=True)
    org = origin if origin is not None else meta.get("origin", (0.0, 0.0, 0.0))
    if not isinstance(org, (list, tuple)) or len(org) not in (2, 3):
        raise ScenarioError(f"{src}: 'origin' must be [x, y] or [x, y, yaw], got {org!r}")
    ox, oy = (_number(v, "origin", src) for v in org[:2])
    if len(org) == 3 and _number(org[2], "origin yaw", src) != 0.0:
        raise ScenarioError(f"{src}: origin yaw {org[2]} is not supported (only 0: rotate "
                            f"the image instead)")
    neg = negate if negate is not None else meta.get("negate", 0)
    if neg not in (0, 1, True, False):
        raise ScenarioError(f"{src}: 'negate' must be 0 or 1, got {neg!r}")
    occ_th = _number(occupied_thresh if occupied_thresh is not None
                     else meta.get("occupied_thresh", 0.65), "occupied_thresh", src, 0.0, 1.0)
    free_th = _number(free_thresh if free_thresh is not None
                      else meta.get("free_thresh", 0.196), "free_thresh", src, 0.0, 1.0)
    if free_th > occ_th:
        raise ScenarioError(f"{src}: free_thresh {free_th:g} is above occupied_thresh "
                            f"{occ_th:g}")
    md = mode if mode is not None else meta.get("mode", "trinary")
    if not isinstance(md, str) or md.strip().lower() not in MODES:
        raise ScenarioError(f"{src}: unsupported mode {md!r}; known: {', '.join(MODES)}")
    lum, alpha = _read_image(image)
    occupied, unknown = _classify(lum, alpha, bool(neg), occ_th, free_th, md.strip().lower())
    h, w = occupied.shape
    if max(abs(ox), abs(oy), abs(ox + w * res), abs(oy + h * res)) > COORD_LIMIT:
        raise ScenarioError(f"{src}: the map reaches beyond +-{COORD_LIMIT:g}")
    grid = OccupancyGrid(occupied, unknown, res, (ox, oy), src)
    return grid, meta


# ---------------------------------------------------------------------- polygons
def _too_busy(source: str, count: int, what: str, limit: int) -> ScenarioError:
    return ScenarioError(
        f"{source}: the blocked cells form {count:,} {what}, over the limit of {limit:,}; "
        f"the map is too noisy to turn into polygons: clean its specks, crop it or lower "
        f"its resolution first")


def _cell_union(mask: np.ndarray, source: str = "occupancy grid") -> shapely.Geometry:
    """The exact union of the True cells, in cell units (x = column, y = H - row); a
    ScenarioError naming ``source`` when they form more than :data:`MAX_GRID_RUNS` runs or
    :data:`MAX_GRID_BOXES` rectangles."""
    h, w = mask.shape
    pad = np.zeros((h, w + 2), dtype=np.int8)
    pad[:, 1:-1] = mask
    d = np.diff(pad, axis=1)
    n_runs = int(np.count_nonzero(d == 1))
    if n_runs > MAX_GRID_RUNS:
        raise _too_busy(source, n_runs, "runs along the rows", MAX_GRID_RUNS)
    r0, c0 = np.nonzero(d == 1)
    r1, c1 = np.nonzero(d == -1)  # same rows, same order: runs [c0, c1) per row
    # merge runs identical in consecutive rows into taller rectangles
    order = np.lexsort((r0, c1, c0))
    r0, c0, c1 = r0[order], c0[order], c1[order]
    new = np.ones(len(r0), dtype=bool)
    if len(r0) > 1:
        new[1:] = (c0[1:] != c0[:-1]) | (c1[1:] != c1[:-1]) | (r0[1:] != r0[:-1] + 1)
    n_boxes = int(np.count_nonzero(new))
    if n_boxes > MAX_GRID_BOXES:
        raise _too_busy(source, n_boxes, "rectangles", MAX_GRID_BOXES)
    grp = np.cumsum(new) - 1
    top = r0[new]
    bottom = np.zeros(new.sum(), dtype=np.int64)
    np.maximum.at(bottom, grp, r0)
    boxes = shapely.box(c0[new], h - 1 - bottom, c1[new], h - top)
    if len(boxes) == 0:
        return Polygon()
    return shapely.union_all(boxes)


def _polygons(g: shapely.Geometry) -> list[Polygon]:
    if g.is_empty:
        return []
    if isinstance(g, Polygon):
        return [g]
    return [p for p in shapely.get_parts(g) if isinstance(p, Polygon) and not p.is_empty]


def grid_polygons(grid: OccupancyGrid, unknown: str = "occupied", tolerance: float = 0.0,
                  min_speck_area: float = 0.0) -> list[Polygon]:
    """Obstacle polygons (holes allowed) of the blocked cells, in world coordinates.

    ``tolerance`` (world units) and ``min_speck_area`` (world units²) as in the module
    docstring: simplification never frees a blocked cell; specks are dropped only when
    ``min_speck_area > 0``.
    """
    if unknown not in ("occupied", "free"):
        raise ScenarioError(f"unknown must be 'occupied' or 'free', got {unknown!r}")
    for what, v in (("tolerance", tolerance), ("min_speck_area", min_speck_area)):
        ok = isinstance(v, (int, float, np.number)) and not isinstance(v, (bool, np.bool_))
        if not (ok and np.isfinite(v) and v >= 0):
            raise ScenarioError(f"{what} must be a number >= 0, got {v!r}")
    raw = _cell_union(grid.blocked(unknown), grid.source)
    raw = shapely.simplify(raw, 0.0)  # drops only collinear vertices: exact
    res = grid.resolution
    parts = _polygons(raw)
    if min_speck_area > 0:
        parts = [p for p in parts if p.area * res * res >= min_speck_area]
    if tolerance > 0 and parts:
        t = tolerance / res  # in cell units
        exact = shapely.union_all(parts) if len(parts) > 1 else parts[0]
        grown = shapely.buffer(exact, t / 2, join_style="mitre", mitre_limit=2.0)
        simple = shapely.simplify(grown, t / 4, preserve_topology=True)
        parts = _polygons(shapely.union(simple, exact))
    ox, oy = grid.origin
    out = []
    for p in parts:
        q = shapely.transform(p, lambda xy: xy * res + np.array([ox, oy]))
        out.append(shapely.orient_polygons(q) if hasattr(shapely, "orient_polygons") else q)
    return out


# ---------------------------------------------------------------------- scenarios
def _endpoint(value: Any, what: str, grid: OccupancyGrid, unknown: str) -> tuple[float, float]:
    """A start or target as (x, y): two finite numbers (not a string, not booleans) in a
    free cell of the grid."""
    ok = isinstance(value, (list, tuple, np.ndarray)) and len(value) == 2
    try:
        x, y = (float(v) for v in value) if ok else (0.0, 0.0)
    except (TypeError, ValueError, OverflowError):
        ok = False
    ok = ok and not any(isinstance(v, (bool, np.bool_, str, bytes)) for v in value)
    if not ok or not (np.isfinite(x) and np.isfinite(y)):
        raise ScenarioError(f"{grid.source}: {what} must be a pair of finite numbers (x, y), "
                            f"got {str(value)[:60]!r}")
    cell = grid.cell_of(x, y)
    if cell is None:
        raise ScenarioError(f"{grid.source}: {what} ({x}, {y}) is outside the map "
                            f"{tuple(float(v) for v in grid.extent)}")
    r, c = cell
    if grid.occupied[r, c]:
        raise ScenarioError(f"{grid.source}: {what} ({x}, {y}) is in an occupied cell (row "
                            f"{r}, column {c})")
    if grid.unknown[r, c] and unknown == "occupied":
        raise ScenarioError(f"{grid.source}: {what} ({x}, {y}) is in an unknown cell (row "
                            f"{r}, column {c}); pass unknown='free' to plan through unknown "
                            f"space")
    return x, y


def scenario_args_from_grid(path: str | Path | OccupancyGrid,
                            start: Sequence[float] | None = None,
                            target: Sequence[float] | None = None,
                            robot_radius: float | None = None, unknown: str = "occupied",
                            tolerance: float | None = None, min_speck_area: float = 0.0,
                            name: str | None = None, **read_options: Any
                            ) -> tuple[dict[str, Any], OccupancyGrid]:
    """The :class:`~pymoo_hmobbpso.Scenario` arguments of an occupancy grid file (or grid),
    and the grid: what :meth:`Scenario.from_occupancy_grid` builds its scenario from.

    Parameters
    ----------
    path
        A map_server YAML, an image (PGM, PNG, ...), or an :class:`OccupancyGrid`.
    start, target
        World ``(x, y)``; from the YAML's ``start``/``target`` keys when omitted.
    unknown
        ``"occupied"`` (default) or ``"free"``: how unknown cells count.
    tolerance
        Simplification tolerance in world units (default: half a cell); 0 keeps the exact
        cells.
    min_speck_area
        Drop blocked regions smaller than this (world units²); default 0 keeps all.
    read_options
        ``resolution``, ``origin``, ``negate``, ``occupied_thresh``, ``free_thresh``,
        ``mode``, as in :func:`read_occupancy_grid`.

    The workspace bounds are the grid's extent.
    """
    if isinstance(path, OccupancyGrid):
        grid, meta = path, {}
    else:
        grid, meta = read_occupancy_grid(path, **read_options)
    src = grid.source
    if not grid.free.any() and not (unknown == "free" and grid.unknown.any()):
        raise ScenarioError(f"{src}: the grid has no free cell")
    for key, given in (("start", start), ("target", target)):
        if given is None and key not in meta:
            raise ScenarioError(f"{src}: no {key} given (and the file has no {key!r} key)")
    s = _endpoint(start if start is not None else meta["start"], "start", grid, unknown)
    t = _endpoint(target if target is not None else meta["target"], "target", grid, unknown)
    tol = 0.5 * grid.resolution if tolerance is None else tolerance
    polys = grid_polygons(grid, unknown, tol, min_speck_area)
    if robot_radius is not None:
        r = robot_radius
    else:
        r = _number(meta.get("robot_radius", 0.0), "robot_radius", src, 0.0)
    for key in ("name", "description"):
        if meta.get(key) is not None and not isinstance(meta[key], str):
            raise ScenarioError(f"{src}: {key!r} must be a string, got {str(meta[key])[:60]!r}")
    nm = name if name is not None else meta.get("name", Path(src).stem)
    desc = meta.get("description")
    if desc is None:
        h, w = grid.shape
        desc = (f"occupancy grid {Path(src).name}: {w} x {h} cells of {grid.resolution:g}, "
                f"unknown as {unknown}, tolerance {tol:g}")
    return dict(start=s, target=t, obstacles=polys, bounds=grid.extent, robot_radius=r,
                name=nm, description=str(desc)), grid


def write_occupancy_grid(grid: OccupancyGrid, yaml_path: str | Path,
                         extra: dict[str, Any] | None = None) -> tuple[Path, Path]:
    """Write ``grid`` as a map_server YAML and a binary PGM next to it (map_saver's pixel
    values: 0 occupied, 254 free, 205 unknown); ``extra`` keys go into the YAML."""
    import yaml

    yp = Path(yaml_path)
    img = yp.with_suffix(".pgm")
    h, w = grid.shape
    img.write_bytes(f"P5\n{w} {h}\n255\n".encode() + grid.image().tobytes())
    doc = {"image": img.name, "mode": "trinary", "resolution": float(grid.resolution),
           "origin": [float(grid.origin[0]), float(grid.origin[1]), 0.0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196, **(extra or {})}
    yp.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return yp, img
