"""Generated maps for HMOBBPSO2: random clutter, slaloms of walls, U-traps, narrow doors.

Fixed seeds, so every family is the same on every machine; a map on which the encoding has
no collision-free path is re-drawn from the next sub-seed. Three families of the same
generator kinds, with disjoint seeds (``FAMILIES``):

- ``seen``: seeds 1-3, the first "held-out" family. Its results were looked at while
  HMOBBPSO2 was designed, so it is no longer held out; it is reported, labelled as seen.
- ``design``: seeds 101-103, the maps the path-specific mechanisms may be tuned on
  (``benchmarks/ablation.py --maps design``).
- ``heldout``: seeds 201-203, run once, after the design is frozen
  (``benchmarks/compare.py --part heldout --family heldout``); never used while designing.
  It showed a failure (slalom-203: no collision-free path in 10 of 10 runs), so it has been
  seen since; the unblocking moves that answer it were designed on slaloms 101 and
  104-112 (``make("slalom", seed)``), not on it.
- ``fresh``: seeds 301-303, the held-out family of the design with the unblocking and
  bottleneck moves: run once, after that design was frozen.

    python benchmarks/mapgen.py out/ [family]    # writes a family's maps as scenario JSON
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # this checkout's package
from pymoo_hmobbpso.errors import HMOBBPSOError  # noqa: E402
from pymoo_hmobbpso.scenario import Scenario  # noqa: E402

KINDS = ("clutter", "slalom", "utrap", "door")


def _box(cx, cy, w, h, angle=0.0):
    c, s = np.cos(angle), np.sin(angle)
    pts = np.array([[-w, -h], [w, -h], [w, h], [-w, h]]) / 2.0
    return (pts @ np.array([[c, s], [-s, c]]) + [cx, cy]).round(3).tolist()


def _clutter(rng):
    obs = []
    for _ in range(rng.integers(9, 15)):
        cx, cy = rng.uniform(22, 78), rng.uniform(10, 90)
        obs.append(_box(cx, cy, rng.uniform(4, 12), rng.uniform(4, 12), rng.uniform(0, np.pi)))
    return obs


def _slalom(rng):
    obs, n = [], int(rng.integers(3, 5))
    xs = np.linspace(28, 72, n)
    for k, x in enumerate(xs):
        gap = rng.uniform(8, 16)
        if k % 2 == 0:  # from the bottom, gap at the top
            obs.append(_box(x, (100 - gap) / 2 - 5, 4, 100 - gap - 10))
        else:
            obs.append(_box(x, 100 - (100 - gap) / 2 + 5, 4, 100 - gap - 10))
    return obs


def _utrap(rng):
    cx, cy = rng.uniform(45, 60), rng.uniform(42, 58)
    w, h, t = rng.uniform(14, 22), rng.uniform(24, 40), 3.0
    # a U open toward the start (left): back wall on the right, two arms to the left
    u = [[cx - w, cy + h / 2], [cx + t, cy + h / 2], [cx + t, cy - h / 2], [cx - w, cy - h / 2],
         [cx - w, cy - h / 2 + t], [cx, cy - h / 2 + t], [cx, cy + h / 2 - t],
         [cx - w, cy + h / 2 - t]]
    obs = [np.round(u, 3).tolist()]
    for _ in range(rng.integers(2, 5)):
        x, y = rng.uniform(25, 80), rng.choice([rng.uniform(8, 25), rng.uniform(75, 92)])
        obs.append(_box(x, y, rng.uniform(4, 9), rng.uniform(4, 9), rng.uniform(0, np.pi)))
    return obs


def _door(rng):
    obs = []
    for x in sorted(rng.uniform(30, 70, size=int(rng.integers(1, 3)))):
        door, width = rng.uniform(15, 85), rng.uniform(3, 6)
        lo, hi = door - width / 2, door + width / 2
        obs.append(_box(x, lo / 2, 3, lo))
        obs.append(_box(x, (hi + 100) / 2, 3, 100 - hi))
    return obs


_MAKERS = {"clutter": _clutter, "slalom": _slalom, "utrap": _utrap, "door": _door}


def make(kind: str, seed: int) -> Scenario:
    """One map of ``kind`` from ``seed`` (re-drawn with seed + 1000 k until it has a path)."""
    from pymoo_hmobbpso.planners import shortest_encoded_path
    from pymoo_hmobbpso.problem import PathPlanning

    for attempt in range(50):
        rng = np.random.default_rng([KINDS.index(kind), seed, attempt])
        start = [10.0, float(rng.uniform(35, 65))]
        target = [90.0, float(rng.uniform(35, 65))]
        try:
            sc = Scenario(start, target, _MAKERS[kind](rng), name=f"{kind}-{seed}",
                          description=f"benchmarks/mapgen.py {kind} seed {seed}")
            shortest_encoded_path(PathPlanning(sc))
        except HMOBBPSOError:
            continue
        return sc
    raise RuntimeError(f"no valid {kind} map from seed {seed}")


#: family -> seeds of each kind (disjoint between families)
FAMILIES = {"seen": (1, 2, 3), "design": (101, 102, 103), "heldout": (201, 202, 203),
            "fresh": (301, 302, 303)}


def names(which: str = "seen") -> list[str]:
    """The map names of a family (``kind-seed``), in kind order."""
    if which not in FAMILIES:
        raise ValueError(f"family must be one of {sorted(FAMILIES)}, got {which!r}")
    return [f"{kind}-{seed}" for kind in KINDS for seed in FAMILIES[which]]


def from_name(name: str) -> Scenario:
    """The map of a ``kind-seed`` name (as :func:`names` gives)."""
    kind, seed = name.rsplit("-", 1)
    return make(kind, int(seed))


def family(which: str = "seen") -> list[Scenario]:
    """The maps of a family (see ``FAMILIES``)."""
    return [from_name(n) for n in names(which)]


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "mapgen-out")
    out.mkdir(parents=True, exist_ok=True)
    for sc in family(sys.argv[2] if len(sys.argv) > 2 else "seen"):
        (out / f"{sc.name}.json").write_text(json.dumps(sc.to_dict(), indent=1))
        print(sc.name)
