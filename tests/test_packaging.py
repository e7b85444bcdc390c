"""The wheel ships the built-in maps, and they load from an installed copy."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(out), str(ROOT)],
        check=True, capture_output=True,
    )
    (whl,) = out.glob("pymoo_hmobbpso-*.whl")
    return whl


def test_wheel_contains_every_map(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    shipped = {Path(n).name for n in names if n.startswith("pymoo_hmobbpso/problems/")}
    assert "paper-exp1.json" in shipped
    assert shipped == {p.name for p in (ROOT / "problems").iterdir() if p.suffix in
                       (".json", ".yaml", ".pgm")}
    assert {"floor-plan.yaml", "floor-plan.pgm"} <= shipped
    assert any(n.endswith(".dist-info/entry_points.txt") for n in names)


def test_builtin_maps_load_from_an_installed_wheel(wheel, tmp_path):
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(target), str(wheel)], check=True, capture_output=True)
    code = (
        "import pymoo_hmobbpso, pathlib; from pymoo_hmobbpso import Scenario;"
        "assert pathlib.Path(pymoo_hmobbpso.__file__).is_relative_to(pathlib.Path.cwd());"
        "print(','.join(Scenario.builtin_names())); print(Scenario.builtin('paper-exp1').name);"
        "assert Scenario.builtin('floor-plan').grid is not None;"
        "assert 'floor-plan' in Scenario.builtin_names(grids=True)"
    )
    env = dict(os.environ, PYTHONPATH=str(target))
    res = subprocess.run([sys.executable, "-c", code], cwd=target, env=env, check=True,
                         capture_output=True, text=True)
    names, first = res.stdout.strip().splitlines()
    assert "paper-exp1" in names.split(",") and first == "paper-exp1"
