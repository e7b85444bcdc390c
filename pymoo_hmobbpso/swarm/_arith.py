"""Small compiled arithmetic the path moves' kernels share (inlined where they are called)."""

from __future__ import annotations

from pymoo_hmobbpso.compiled import cached_njit

__all__: list[str] = []


@cached_njit(nogil=True, inline="always")
def _atan(x):  # pragma: no cover - compiled
    """arctan(x) as Cephes computes it (within an ulp): inlined, it is a quarter of the
    evened descent's time cheaper than the library call."""
    neg = x < 0.0
    a = -x if neg else x
    y, tail = 0.0, 0.0
    if a > 2.41421356237309504880:  # tan(3 pi / 8)
        y, tail, a = 1.5707963267948966, 6.123233995736765886130e-17, -1.0 / a
    elif a > 0.66:
        y, tail, a = 0.7853981633974483, 3.061616997868382943065e-17, (a - 1.0) / (a + 1.0)
    z = a * a
    p = ((((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z
           - 7.500855792314704667340e1) * z - 1.228866684490136173410e2) * z
         - 6.485021904942025371773e1)
    q = (((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z
           + 4.328810604912902668951e2) * z + 4.853903996359136964868e2) * z
         + 1.945506571482613964425e2)
    y += a * (z * p / q) + a + tail
    return -y if neg else y


@cached_njit(nogil=True, inline="always")
def _ipow(base, e):  # pragma: no cover - compiled
    """base ** e for a whole e >= 0, by repeated squaring."""
    acc = 1.0
    while e > 0:
        if e & 1:
            acc *= base
        base *= base
        e >>= 1
    return acc
