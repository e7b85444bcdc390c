"""The one registry of algorithms by name, used by the study runner and the command line.

The swarms come from :mod:`pymoo_hmobbpso.algorithms` and are imported only when one is
built; ``nsga2`` is pymoo's NSGA-II, a drop-in peer that takes no DE variant.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from pymoo.core.algorithm import Algorithm

from pymoo_hmobbpso.repair import VARIANTS as _REPAIR_VARIANTS

__all__ = ["ALGORITHMS", "SWARMS", "VARIANTS", "DISPLAY_NAMES", "make_algorithm",
           "uses_variant", "check_algorithm", "check_variant"]

#: The DE mutation operators of the swarms (paper, section IV.D), from the repair itself.
VARIANTS = tuple(_REPAIR_VARIANTS)

#: Registry name -> class name in :mod:`pymoo_hmobbpso.algorithms`.
SWARMS = {"hmobbpso": "HMOBBPSO", "mocpso": "MOCPSO", "molpso": "MOLPSO", "moltpso": "MOLTPSO"}

#: Registry name -> name used in tables and figures.
DISPLAY_NAMES = {**SWARMS, "nsga2": "NSGA-II"}


def _swarm(class_name: str) -> Callable[..., Algorithm]:
    def factory(variant: str | None, F: float, pop_size: int) -> Algorithm:
        cls = getattr(importlib.import_module("pymoo_hmobbpso.algorithms"), class_name)
        kwargs = {"pop_size": pop_size, "F": F}
        if variant is not None:
            kwargs["variant"] = variant
        return cls(**kwargs)
    factory.__doc__ = f"pymoo_hmobbpso.algorithms.{class_name}(pop_size, variant, F)"
    return factory


def _nsga2(variant: str | None, F: float, pop_size: int) -> Algorithm:
    """pymoo's NSGA2(pop_size) with its default operators."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    return NSGA2(pop_size=pop_size)


_FACTORIES: dict[str, Callable[..., Algorithm]] = {
    **{name: _swarm(cls) for name, cls in SWARMS.items()},
    "nsga2": _nsga2,
}

#: All registry names, in the order of the paper's tables (NSGA-II last).
ALGORITHMS = ("hmobbpso", "molpso", "moltpso", "mocpso", "nsga2")


def uses_variant(name: str) -> bool:
    """True when the algorithm takes a DE variant and F (the swarms), False for NSGA-II."""
    return check_algorithm(name) in SWARMS


def check_algorithm(name: str) -> str:
    """``name`` normalised to lower case; ``ValueError`` naming the known ones otherwise."""
    key = str(name).strip().lower()
    if key not in _FACTORIES:
        raise ValueError(f"unknown algorithm {name!r}; known: {', '.join(ALGORITHMS)}")
    return key


def check_variant(variant: str) -> str:
    """``variant`` if it is a known DE variant; ``ValueError`` naming the known ones otherwise."""
    v = str(variant).strip()
    if v not in VARIANTS:
        raise ValueError(f"unknown DE variant {variant!r}; known: {', '.join(VARIANTS)}")
    return v


def make_algorithm(name: str, variant: str | None = None, F: float = 0.5,
                   pop_size: int = 50) -> Algorithm:
    """A fresh algorithm by registry name.

    ``variant`` and ``F`` (the DE scale factor) apply to the swarms; ``variant=None`` keeps
    the swarm's default. NSGA-II takes neither and raises ``ValueError`` if given a variant.
    """
    key = check_algorithm(name)
    if isinstance(pop_size, bool) or int(pop_size) != pop_size or pop_size < 2:
        raise ValueError(f"pop_size must be an integer >= 2, got {pop_size!r}")
    if key in SWARMS:
        if variant is not None:
            variant = check_variant(variant)
        F = float(F)
        if not 0.0 < F <= 2.0:
            raise ValueError(f"the DE scale factor F must be in (0, 2], got {F!r}")
    elif variant is not None:
        raise ValueError(f"{DISPLAY_NAMES[key]} takes no DE variant (got {variant!r})")
    return _FACTORIES[key](variant, F, int(pop_size))
