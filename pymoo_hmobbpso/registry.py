"""The one registry of algorithms by name, used by the study, the command line and the window.

The swarms come from :mod:`pymoo_hmobbpso.swarm` and are imported only when one is built;
``hmobbpso2`` is this package's improved swarm (:class:`~pymoo_hmobbpso.HMOBBPSO2`, beyond
the paper) and ``nsga2`` pymoo's NSGA-II; neither takes a DE variant.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from pymoo.core.algorithm import Algorithm

from pymoo_hmobbpso.checks import check_choice, check_int
from pymoo_hmobbpso.errors import HMOBBPSOError
from pymoo_hmobbpso.swarm.repair import VARIANTS as _REPAIR_VARIANTS
from pymoo_hmobbpso.swarm.repair import check_scale_factor
from pymoo_hmobbpso.swarm.repair import check_variant as _check_variant

__all__ = ["ALGORITHMS", "PAPER_ALGORITHMS", "SWARMS", "VARIANTS", "DISPLAY_NAMES",
           "make_algorithm", "uses_variant", "check_algorithm", "check_variant", "display_name"]

#: The DE mutation operators of the swarms (paper, section IV.D), from the repair itself.
VARIANTS = tuple(_REPAIR_VARIANTS)

#: Registry name -> class name in :mod:`pymoo_hmobbpso.swarm.algorithms`.
SWARMS = {"hmobbpso": "HMOBBPSO", "mocpso": "MOCPSO", "molpso": "MOLPSO", "moltpso": "MOLTPSO"}

#: Registry name -> name used in tables and figures.
DISPLAY_NAMES = {**SWARMS, "hmobbpso2": "HMOBBPSO2", "nsga2": "NSGA-II"}


def _swarm(class_name: str) -> Callable[..., Algorithm]:
    def factory(variant: str | None, F: float, pop_size: int) -> Algorithm:
        cls = getattr(importlib.import_module("pymoo_hmobbpso.swarm.algorithms"), class_name)
        kwargs = {"pop_size": pop_size, "F": F}
        if variant is not None:
            kwargs["variant"] = variant
        return cls(**kwargs)
    factory.__doc__ = f"pymoo_hmobbpso.swarm.{class_name}(pop_size, variant, F)"
    return factory


def _nsga2(variant: str | None, F: float, pop_size: int) -> Algorithm:
    """pymoo's NSGA2(pop_size) with its default operators."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    return NSGA2(pop_size=pop_size)


def _hmobbpso2(variant: str | None, F: float, pop_size: int) -> Algorithm:
    """pymoo_hmobbpso.swarm.HMOBBPSO2(pop_size) with its defaults."""
    from pymoo_hmobbpso.swarm.hmobbpso2 import HMOBBPSO2
    return HMOBBPSO2(pop_size=pop_size)


_FACTORIES: dict[str, Callable[..., Algorithm]] = {
    **{name: _swarm(cls) for name, cls in SWARMS.items()},
    "hmobbpso2": _hmobbpso2,
    "nsga2": _nsga2,
}

#: All registry names: the paper's four swarms in the order of its tables, NSGA-II, then
#: this package's HMOBBPSO2 (last, so the paper's names keep their places).
ALGORITHMS = ("hmobbpso", "molpso", "moltpso", "mocpso", "nsga2", "hmobbpso2")

#: The paper's design (the study's default): its four swarms and the NSGA-II peer.
PAPER_ALGORITHMS = tuple(a for a in ALGORITHMS if a != "hmobbpso2")


def check_algorithm(name: object) -> str:
    """``name`` normalised to lower case (``"HMOBBPSO"`` -> ``"hmobbpso"``); else an error."""
    return check_choice(name, "algorithm", ALGORITHMS, normalise=True)


def check_variant(variant: object) -> str:
    """``variant`` if it is a known DE variant (the repair's own check)."""
    return _check_variant(variant)


def uses_variant(name: str) -> bool:
    """True when the algorithm takes a DE variant and F (the paper's swarms); False for
    HMOBBPSO2 and NSGA-II."""
    return check_algorithm(name) in SWARMS


def display_name(name: str, variant: str | None = None) -> str:
    """The name in tables, titles and figures: ``"HMOBBPSO (rand/1)"``, ``"NSGA-II"``."""
    label = DISPLAY_NAMES.get(check_algorithm(name), name)
    return f"{label} ({variant})" if variant else label


def make_algorithm(name: str, variant: str | None = None, F: float = 0.5,
                   pop_size: int = 50) -> Algorithm:
    """A fresh algorithm by registry name.

    ``variant`` and ``F`` (the DE scale factor) apply to the paper's swarms; ``variant=None``
    keeps the swarm's default. HMOBBPSO2 and NSGA-II take neither and raise an error if
    given a variant.
    """
    key = check_algorithm(name)
    pop_size = check_int(pop_size, "pop_size", 2)
    if key in SWARMS:
        if variant is not None:
            variant = check_variant(variant)
        F = check_scale_factor(F)
    elif variant is not None:
        raise HMOBBPSOError(f"{DISPLAY_NAMES[key]} takes no DE variant (got {variant!r})")
    return _FACTORIES[key](variant, F, pop_size)
