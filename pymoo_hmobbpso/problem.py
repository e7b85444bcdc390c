"""The path-planning problem of the paper (section III) with its exact Pareto front.

:class:`PathPlanning` is the model of :mod:`pymoo_hmobbpso.model` (encoding, objectives,
constraint, compiled evaluation) plus pymoo's ``pareto_front()``/``pareto_set()`` hooks, which
the exact planners of :mod:`pymoo_hmobbpso.planners.front` answer (imported when first
asked). The planners import only the model, so this module sits above both.
"""

from __future__ import annotations

from pymoo_hmobbpso.model import OBJECTIVES, PathModel

__all__ = ["PathPlanning", "OBJECTIVES"]


class PathPlanning(PathModel):
    """Tri-objective robot path planning on a :class:`~pymoo_hmobbpso.Scenario`, with its
    exact Pareto front (see :class:`~pymoo_hmobbpso.model.PathModel` for the parameters)."""

    # ------------------------------------------------------------------ Pareto front
    def _calc_pareto_front(self, *args, **kwargs):
        """pymoo's hook: the exact three-objective front of the encoding (cached on disk).

        ``problem.pareto_front()`` (and so pymoo's ``IGD``, ``IGDPlus``, ``GD``, ``HV``)
        returns :func:`pymoo_hmobbpso.planners.pareto_front_of` ``(self).F``; keyword
        arguments (``resolution=``, ``objectives=``, ...) are passed on. pymoo caches the
        first answer per problem: pass ``use_cache=False`` to get another resolution.
        Raises :class:`~pymoo_hmobbpso.errors.NoPathError` on a map without a path.
        """
        from pymoo_hmobbpso.planners.front import pareto_front_of  # scipy etc. only when asked

        return pareto_front_of(self, *args, **kwargs).F

    def _calc_pareto_set(self, *args, **kwargs):
        """The decision vectors of :meth:`_calc_pareto_front`, row for row."""
        from pymoo_hmobbpso.planners.front import pareto_front_of

        return pareto_front_of(self, *args, **kwargs).X
