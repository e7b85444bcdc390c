"""The paper's four swarms are the reproduction: their seeded runs must never change.

The pinned digests were taken from the first release (before the package layout moved);
any change to the engine, the operators or the evaluator that alters one seeded run of
HMOBBPSO, MOCPSO, MOLPSO or MOLTPSO fails here.
"""

from __future__ import annotations

import hashlib
import warnings

import numpy as np
import pytest
from pymoo.optimize import minimize

from pymoo_hmobbpso import HMOBBPSO, MOCPSO, MOLPSO, MOLTPSO, PathPlanning, Scenario

CLASSES = {"HMOBBPSO": HMOBBPSO, "MOCPSO": MOCPSO, "MOLPSO": MOLPSO, "MOLTPSO": MOLTPSO}

#: (map, class) -> (digest of the rounded [X | F] of the final front, front size, n_eval)
PINNED = {
    ("paper-exp1", "HMOBBPSO"): ("2aface0bd7ab9a9a77e4", 9, 2611),
    ("paper-exp1", "MOCPSO"): ("f0cb15fc7221b5d739a6", 10, 2861),
    ("paper-exp1", "MOLPSO"): ("e8b285fa7d1d1d4afe6a", 10, 2929),
    ("paper-exp1", "MOLTPSO"): ("f4346e8c49238a67056f", 8, 2615),
    ("paper-exp2", "HMOBBPSO"): ("608f1be166bc39e826bc", 10, 2147),
    ("paper-exp2", "MOCPSO"): ("3bb22a0014ea6b67995e", 10, 2844),
    ("paper-exp2", "MOLPSO"): ("3cd201c50607db859803", 10, 2970),
    ("paper-exp2", "MOLTPSO"): ("04ea7e6370444da1473e", 10, 2910),
}


def _digest(res) -> tuple[str, int, int]:
    XF = np.hstack([np.atleast_2d(res.X), np.atleast_2d(res.F)])
    return (hashlib.sha256(np.round(XF, 9).tobytes()).hexdigest()[:20], len(XF),
            int(res.algorithm.evaluator.n_eval))


@pytest.mark.parametrize(("name", "cls"), sorted(PINNED))
def test_seeded_runs_of_the_paper_swarms_are_bit_identical(name, cls):
    problem = PathPlanning(Scenario.builtin(name))
    variant = "rand/2" if name == "paper-exp2" else "rand/1"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = minimize(problem, CLASSES[cls](pop_size=30, variant=variant), ("n_gen", 60),
                       seed=7)
    assert _digest(res) == PINNED[(name, cls)]
