"""Quality indicators of the paper (section V) as pymoo :class:`~pymoo.core.indicator.Indicator` s.

- :class:`Spacing` -- Schott's spacing SP, the *sample* standard deviation of the
  nearest-neighbour L1 distances (pymoo's own ``SpacingIndicator`` divides by n, not n - 1).
- :class:`Coverage` -- Zitzler's C-metric: ``Coverage(B)(A)`` is C(A, B), the fraction of B
  weakly dominated by some member of A.

The hypervolume S(M, r) is pymoo's :class:`~pymoo.indicators.hv.HV`; :func:`normalised_hv`
applies it after the one normalisation the study report and the benchmarks share.

All objectives are minimised. Every indicator rejects NaN and infinite objective values with
a ``ValueError`` instead of returning NaN.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from pymoo.core.indicator import Indicator
from scipy.spatial import cKDTree

from pymoo_hmobbpso.compiled import cached_njit
from pymoo_hmobbpso.errors import HMOBBPSOError

__all__ = ["Spacing", "Coverage", "weakly_dominated", "normalised_hv"]


def _as_front(F: ArrayLike, what: str, n_obj: int | None = None) -> np.ndarray:
    """``F`` as a finite float array of shape (n, n_obj); a 1-D array is one point."""
    A = np.asarray(F, dtype=float)
    if A.ndim == 1:
        A = A.reshape(0, n_obj or 0) if A.size == 0 else A[None, :]
    if A.ndim != 2:
        raise HMOBBPSOError(f"{what} must be a 2-D array (n_points, n_obj), got shape {A.shape}")
    if A.shape[0] and not np.all(np.isfinite(A)):
        raise HMOBBPSOError(f"{what} contains NaN or infinite objective values")
    if n_obj is not None and A.shape[0] and A.shape[1] != n_obj:
        raise HMOBBPSOError(f"{what} has {A.shape[1]} objectives, expected {n_obj}")
    return A


class Spacing(Indicator):
    """Schott's spacing SP of a set of objective vectors (smaller is more even).

    d_i = min over j != i of sum_m |f_m(i) - f_m(j)| (L1),
    SP = sqrt( sum_i (mean(d) - d_i)^2 / (n - 1) ).

    Differences from pymoo's ``SpacingIndicator``: that one divides by n (a population
    standard deviation), this one by n - 1 as Schott (1995), Platypus and PlatEMO do; on
    n points the two differ by the factor sqrt(n / (n - 1)).

    Edge cases: fewer than two points give 0.0 (there is no spread to measure; Platypus and
    PlatEMO return 0 too), an empty set gives 0.0. Duplicate points are ordinary points at
    distance 0 from each other. Non-finite values raise ``ValueError``.

    Parameters
    ----------
    zero_to_one, ideal, nadir
        As in pymoo: with ``zero_to_one=True`` every objective is first mapped by
        (f - ideal) / (nadir - ideal), so that path length, degrees and the safety degree
        weigh alike (an objective with ideal == nadir is only shifted).
    """

    def __init__(self, zero_to_one: bool = False, ideal: ArrayLike | None = None,
                 nadir: ArrayLike | None = None) -> None:
        if zero_to_one and (ideal is None or nadir is None):
            raise HMOBBPSOError("Spacing(zero_to_one=True) needs both ideal and nadir")
        ideal = None if ideal is None else np.asarray(ideal, dtype=float)
        nadir = None if nadir is None else np.asarray(nadir, dtype=float)
        super().__init__(zero_to_one=zero_to_one, ideal=ideal, nadir=nadir)
        self.default_if_empty = 0.0

    def do(self, F: ArrayLike, *args, **kwargs) -> float:
        """SP of the objective vectors ``F`` (n, n_obj)."""
        return float(super().do(_as_front(F, "F"), *args, **kwargs))

    def _do(self, F: np.ndarray, *args, **kwargs) -> float:
        n = F.shape[0]
        if n < 2:
            return 0.0
        # the two nearest points in L1 of each point are itself (distance 0) and its
        # nearest other point (0 too for a duplicate), so the second distance is d_i
        d = cKDTree(F).query(F, k=2, p=1)[0][:, 1]
        return float(np.sqrt(np.sum((d.mean() - d) ** 2) / (n - 1)))


def weakly_dominated(A: ArrayLike, B: ArrayLike) -> np.ndarray:
    """Mask (len(B),): True where some a in A is <= b in every objective (minimisation)."""
    A = _as_front(A, "A")
    B = _as_front(B, "B")
    if A.shape[0] == 0 or B.shape[0] == 0:
        return np.zeros(B.shape[0], dtype=bool)
    if A.shape[1] != B.shape[1]:
        raise HMOBBPSOError(f"A has {A.shape[1]} objectives but B has {B.shape[1]}")
    out = np.empty(B.shape[0], dtype=bool)
    step = max(1, 2**22 // max(1, A.size))  # bound the (|A|, step, n_obj) temporary
    for k in range(0, B.shape[0], step):
        Bk = B[k:k + step]
        out[k:k + step] = np.any(np.all(A[:, None, :] <= Bk[None, :, :], axis=2), axis=0)
    return out


class Coverage(Indicator):
    """Zitzler's C-metric against a fixed set B: ``Coverage(B)(A)`` = C(A, B).

    C(A, B) = |{b in B : some a in A weakly dominates b}| / |B|, where a weakly dominates b
    when a is no worse than b in every (minimised) objective. C(A, B) = 1 means A covers all
    of B; C is not symmetric, so report both C(A, B) and C(B, A). Equal points cover each
    other, so C(A, A) = 1.

    Weak dominance is unchanged by any per-objective increasing rescaling, so there is no
    normalisation option. Edge cases: an empty B raises ``ValueError`` (C is 0/0); an empty
    A covers nothing and gives 0.0.
    """

    def __init__(self, B: ArrayLike) -> None:
        super().__init__()
        B = _as_front(B, "B")
        if B.shape[0] == 0:
            raise HMOBBPSOError("Coverage(B): B is empty, so C(A, B) = 0/0 is undefined")
        self.B = B
        self.default_if_empty = 0.0

    def do(self, F: ArrayLike, *args, **kwargs) -> float:
        """C(F, B) for the objective vectors ``F`` (n, n_obj)."""
        A = _as_front(F, "A", n_obj=self.B.shape[1])
        return float(super().do(A, *args, **kwargs))

    def _do(self, F: np.ndarray, *args, **kwargs) -> float:
        return float(weakly_dominated(F, self.B).mean())


def normalised_hv(F: ArrayLike, ideal: ArrayLike, nadir: ArrayLike, ref: float = 1.1) -> float:
    """Hypervolume S(M, r) of ``F`` in objectives normalised by ``ideal`` and ``nadir``.

    Each objective is mapped by (f - ideal) / (nadir - ideal) and the volume is taken with
    the reference point (ref, ..., ref) in those units (pymoo's ``HV``). The study report
    passes the ideal and nadir of the *union* of all fronts of a map (every algorithm,
    variant and run), so that all of them share one normalisation and one reference point.

    Zero range: an objective with ``nadir == ideal`` is only shifted (divided by 1, as
    :class:`Spacing` does), so every point of the union lies at 0 in it and it contributes
    the factor ``ref`` to the volume. An empty ``F`` has volume 0.0. Non-finite values, or
    ``nadir < ideal``, raise ``ValueError``.
    """
    from pymoo.indicators.hv import HV

    lo = _as_front(ideal, "ideal")
    hi = _as_front(nadir, "nadir", n_obj=lo.shape[1])
    if lo.shape[0] != 1 or hi.shape[0] != 1:
        raise HMOBBPSOError("ideal and nadir must each be one objective vector")
    if np.any(hi < lo):
        raise HMOBBPSOError("nadir must be >= ideal in every objective")
    A = _as_front(F, "F", n_obj=lo.shape[1])
    if A.shape[0] == 0:
        return 0.0
    scale = np.where(hi[0] > lo[0], hi[0] - lo[0], 1.0)
    return float(HV(ref_point=np.full(lo.shape[1], float(ref)))((A - lo[0]) / scale))


# ------------------------------------------------------------------ against a reference front
# Scores of a front against the exact front of the encoding (pymoo_hmobbpso.planners.
# pareto_front_of), in one fixed normalisation per map: the ideal and nadir of the reference.

__all__ += ["REFERENCE_POINT", "reference_normalisation", "hv_ratio", "igd_plus",
            "additive_epsilon", "front_quality"]

#: Reference point of :func:`hv_ratio` in every normalised objective.
REFERENCE_POINT = 1.1


def reference_normalisation(reference: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """(ideal, nadir) of a reference front; an objective with nadir == ideal gets nadir + 1."""
    R = _as_front(reference, "reference")
    if R.shape[0] == 0:
        raise HMOBBPSOError("the reference front is empty")
    ideal, nadir = R.min(axis=0), R.max(axis=0)
    return ideal, np.where(nadir > ideal, nadir, ideal + 1.0)


def _normalised(F: ArrayLike, reference: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    R = _as_front(reference, "reference")
    ideal, nadir = reference_normalisation(R)
    A = _as_front(F, "F", n_obj=R.shape[1])
    A = A.reshape(-1, R.shape[1])
    return (A - ideal) / (nadir - ideal), (R - ideal) / (nadir - ideal)


def hv_ratio(F: ArrayLike, reference: ArrayLike, ref_point: float = REFERENCE_POINT) -> float:
    """HV(F) / HV(reference), both normalised by the reference's ideal and nadir.

    The reference point is ``ref_point`` (default 1.1) in every normalised objective; points
    beyond it count nothing. 1 means F covers as much as the exact front; above 1 is only
    possible if F beats the reference. An empty F gives 0.
    """
    from pymoo.indicators.hv import HV

    A, R = _normalised(F, reference)
    hv = HV(ref_point=np.full(R.shape[1], float(ref_point)))
    return float(hv(A)) / _reference_hv(R, float(ref_point), hv) if len(A) else 0.0


_REFERENCE_HV: dict[tuple, float] = {}


def _reference_hv(R: np.ndarray, ref_point: float, hv) -> float:
    """HV of a normalised reference front, remembered by content: an exact front has up to
    tens of thousands of points, and a benchmark scores thousands of runs against it."""
    import hashlib

    key = (R.shape, hashlib.sha256(np.ascontiguousarray(R).tobytes()).hexdigest(), ref_point)
    if key not in _REFERENCE_HV:
        if len(_REFERENCE_HV) > 32:
            _REFERENCE_HV.clear()
        _REFERENCE_HV[key] = float(hv(R))
    return _REFERENCE_HV[key]


def igd_plus(F: ArrayLike, reference: ArrayLike) -> float:
    """IGD+ of F to the reference front, in the reference's normalisation.

    The mean over reference points r of min over f in F of ||max(f - r, 0)||_2 (Ishibuchi et
    al. 2015): 0 when F weakly dominates every reference point. An empty F gives inf.
    """
    A, R = _normalised(F, reference)
    if not len(A):
        return float("inf")
    return float(_igd_plus_kernel(np.ascontiguousarray(A), np.ascontiguousarray(R)))


@cached_njit(nogil=True)
def _igd_plus_kernel(A, R):  # pragma: no cover - compiled
    """Mean over rows r of R of min over rows a of A of ||max(a - r, 0)||."""
    total = 0.0
    for i in range(R.shape[0]):
        best = np.inf
        for j in range(A.shape[0]):
            d = 0.0
            for k in range(R.shape[1]):
                v = A[j, k] - R[i, k]
                if v > 0.0:
                    d += v * v
            if d < best:
                best = d
        total += np.sqrt(best)
    return total / R.shape[0]


@cached_njit(nogil=True)
def _epsilon_kernel(A, R):  # pragma: no cover - compiled
    """max over rows a of A of min over rows r of R of max_k (r_k - a_k); a row of A stops
    as soon as it cannot raise the maximum found so far."""
    out = -np.inf
    for j in range(A.shape[0]):
        low = np.inf
        for i in range(R.shape[0]):
            e = -np.inf
            for k in range(R.shape[1]):
                v = R[i, k] - A[j, k]
                if v > e:
                    e = v
            if e < low:
                low = e
                if low <= out:
                    break
        if low > out:
            out = low
    return out


def additive_epsilon(reference: ArrayLike, F: ArrayLike) -> float:
    """I_eps+(reference, F): how far F gets beyond the reference, normalised objectives.

    max over f in F of min over r of max_k (r_k - f_k): the smallest eps such that every f is
    weakly dominated by some r - eps. At most 0 when the reference weakly dominates all of F;
    a positive value is the largest amount by which a point of F beats the reference. An
    empty F gives -inf.
    """
    A, R = _normalised(F, reference)
    if not len(A):
        return float("-inf")
    return float(_epsilon_kernel(np.ascontiguousarray(A), np.ascontiguousarray(R)))


def front_quality(F: ArrayLike, reference: ArrayLike,
                  ref_point: float = REFERENCE_POINT) -> dict[str, float]:
    """``hv_ratio``, ``igd_plus`` and ``epsilon`` (= ``additive_epsilon(reference, F)``) of F."""
    return {"hv_ratio": hv_ratio(F, reference, ref_point), "igd_plus": igd_plus(F, reference),
            "epsilon": additive_epsilon(reference, F)}
