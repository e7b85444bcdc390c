"""Position updates (paper Step 3): the only part in which the four swarms differ.

- :class:`BareBonesUpdate`: HMOBBPSO, eq. 13 (Kennedy's bare-bones "BBExp" rule);
- :class:`ConstrictionUpdate`: MOCPSO, w = 0.729, c1 = c2 = 1.49 (Table 1);
- :class:`LinearInertiaUpdate`: MOLPSO, w 0.9 -> 0.4 linearly, c1 = c2 = 2;
- :class:`TimeVaryingUpdate`: MOLTPSO, w 0.9 -> 0.4, c1 2.5 -> 0.5, c2 0.5 -> 2.5.

Every update is ``do(X, V, P, G, xl, xu, progress, random_state) -> (X', V')`` on arrays
(n, n_var): positions, velocities (None for bare bones), personal bests, global bests, the
bounds and ``progress`` in [0, 1], the share of the run already done (0 at the first
update, 1 at the last). The engine computes ``progress`` from the termination; only an
update whose ``needs_run_length`` is True makes a known run length mandatory.

Velocity rule: ``v <- w v + c1 r1 (P - X) + c2 r2 (G - X)``, r1, r2 ~ U(0, 1) per
dimension; ``|v_d| <= velocity_clamp * (xu_d - xl_d)`` (default 0.5, as in SMPSO); a
coordinate that leaves the box is put on the bound and its velocity reversed.
"""

from __future__ import annotations

from numbers import Real

import numpy as np

from pymoo_hmobbpso.errors import HMOBBPSOError

__all__ = [
    "PositionUpdate",
    "BareBonesUpdate",
    "VelocityUpdate",
    "ConstrictionUpdate",
    "LinearInertiaUpdate",
    "TimeVaryingUpdate",
    "linear_schedule",
]

Coefficient = float | tuple[float, float]


def linear_schedule(value: Coefficient, progress: float) -> float:
    """A coefficient at ``progress`` in [0, 1]: constant, or ``(start, end)`` interpolated linearly.

    This is Shi-Eberhart's ``w(t) = (w_max - w_min) (T - t) / T + w_min`` and Ratnaweera's
    ``c(t) = (c_f - c_i) t / T + c_i`` with ``progress = t / T``.
    """
    if isinstance(value, tuple):
        start, end = value
        return float(start + (end - start) * progress)
    return float(value)


class PositionUpdate:
    """Base class of the position updates; subclasses implement :meth:`do`."""

    #: whether the swarm keeps a velocity (key ``"V"``) for this update
    uses_velocity: bool = False

    @property
    def needs_run_length(self) -> bool:
        """True when a coefficient changes over the run, so the run length must be known."""
        return False

    def do(
        self,
        X: np.ndarray,
        V: np.ndarray | None,
        P: np.ndarray,
        G: np.ndarray,
        xl: np.ndarray,
        xu: np.ndarray,
        progress: float,
        random_state: np.random.Generator,
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Return the new positions and velocities (see the module docstring)."""
        raise NotImplementedError

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in vars(self).items())
        return f"{type(self).__name__}({args})"


class BareBonesUpdate(PositionUpdate):
    """Eq. 13: per dimension, with probability ``p_gauss`` draw N((P+G)/2, |P-G|), else keep P.

    No velocity. When P = G in a dimension the draw is exactly P (the paper's rule; the DE
    repair and the leader changes are what move such a particle). Coordinates outside the
    box are put on the bound.
    """

    def __init__(self, p_gauss: float = 0.5) -> None:
        if not isinstance(p_gauss, Real) or not 0.0 <= p_gauss <= 1.0:
            raise HMOBBPSOError(f"p_gauss must be a probability in [0, 1]; got {p_gauss!r}")
        self.p_gauss = float(p_gauss)

    def do(self, X, V, P, G, xl, xu, progress, random_state):  # noqa: D102
        gauss = random_state.random(P.shape) < self.p_gauss
        sample = random_state.normal((P + G) / 2.0, np.abs(P - G))
        return np.clip(np.where(gauss, sample, P), xl, xu), None


class VelocityUpdate(PositionUpdate):
    """Velocity PSO with inertia ``w`` and accelerations ``c1`` (own best), ``c2`` (leader).

    Each coefficient is a number or a ``(start, end)`` pair followed linearly over the run.
    ``velocity_clamp`` k bounds every velocity component by ``k (xu - xl)``.
    """

    uses_velocity = True

    def __init__(
        self,
        w: Coefficient = 0.729,
        c1: Coefficient = 1.49,
        c2: Coefficient = 1.49,
        velocity_clamp: float = 0.5,
    ) -> None:
        for name, value in (("w", w), ("c1", c1), ("c2", c2)):
            pair = isinstance(value, tuple)
            parts = value if pair else (value,)
            if (pair and len(value) != 2) or not all(
                isinstance(p, Real) and not isinstance(p, bool) and np.isfinite(p) for p in parts
            ):
                raise HMOBBPSOError(
                    f"{name} must be a finite number or a (start, end) pair; got {value!r}"
                )
        if not isinstance(velocity_clamp, Real) or not velocity_clamp > 0:
            raise HMOBBPSOError(
                f"velocity_clamp must be > 0 (a share of xu - xl); got {velocity_clamp!r}"
            )
        self.w, self.c1, self.c2 = w, c1, c2
        self.velocity_clamp = float(velocity_clamp)

    @property
    def needs_run_length(self) -> bool:  # noqa: D102
        return any(isinstance(c, tuple) for c in (self.w, self.c1, self.c2))

    def coefficients(self, progress: float) -> tuple[float, float, float]:
        """(w, c1, c2) at ``progress`` in [0, 1]."""
        return tuple(linear_schedule(c, progress) for c in (self.w, self.c1, self.c2))

    def do(self, X, V, P, G, xl, xu, progress, random_state):  # noqa: D102
        w, c1, c2 = self.coefficients(progress)
        if V is None:
            V = np.zeros_like(X)
        r1 = random_state.random(X.shape)
        r2 = random_state.random(X.shape)
        V = w * V + c1 * r1 * (P - X) + c2 * r2 * (G - X)
        vmax = self.velocity_clamp * (xu - xl)
        V = np.clip(V, -vmax, vmax)

        X = X + V
        outside = (X < xl) | (X > xu)
        X = np.clip(X, xl, xu)
        V = np.where(outside, -V, V)
        return X, V


class ConstrictionUpdate(VelocityUpdate):
    """MOCPSO: constant w = 0.729, c1 = c2 = 1.49 (Clerc's constriction in Eberhart-Shi form)."""

    def __init__(
        self, w: float = 0.729, c1: float = 1.49, c2: float = 1.49, velocity_clamp: float = 0.5
    ) -> None:
        super().__init__(w=w, c1=c1, c2=c2, velocity_clamp=velocity_clamp)


class LinearInertiaUpdate(VelocityUpdate):
    """MOLPSO: inertia decreasing linearly from 0.9 to 0.4, c1 = c2 = 2 (Shi-Eberhart)."""

    def __init__(
        self,
        w: Coefficient = (0.9, 0.4),
        c1: Coefficient = 2.0,
        c2: Coefficient = 2.0,
        velocity_clamp: float = 0.5,
    ) -> None:
        super().__init__(w=w, c1=c1, c2=c2, velocity_clamp=velocity_clamp)


class TimeVaryingUpdate(VelocityUpdate):
    """MOLTPSO: w 0.9 -> 0.4, c1 2.5 -> 0.5, c2 0.5 -> 2.5 (Ratnaweera's TVAC)."""

    def __init__(
        self,
        w: Coefficient = (0.9, 0.4),
        c1: Coefficient = (2.5, 0.5),
        c2: Coefficient = (0.5, 2.5),
        velocity_clamp: float = 0.5,
    ) -> None:
        super().__init__(w=w, c1=c1, c2=c2, velocity_clamp=velocity_clamp)
