"""The docs site builds with ``mkdocs build --strict`` and covers every page and public name."""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"

yaml = pytest.importorskip("yaml")
pytest.importorskip("mkdocs")
pytest.importorskip("material")


def nav_pages(nav: object) -> list[str]:
    if isinstance(nav, str):
        return [nav]
    if isinstance(nav, list):
        return [p for item in nav for p in nav_pages(item)]
    if isinstance(nav, dict):
        return [p for v in nav.values() for p in nav_pages(v)]
    return []


def config() -> dict:
    class Loader(yaml.SafeLoader):
        pass

    # mkdocs.yml may use !!python/name tags; they name nothing this test needs
    Loader.add_multi_constructor("tag:yaml.org,2002:python/", lambda *_: None)
    return yaml.load((ROOT / "mkdocs.yml").read_text(), Loader=Loader)


def test_strict_build(tmp_path):
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir",
                           str(tmp_path / "site")], cwd=ROOT, capture_output=True, text=True,
                          timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "site" / "index.html").is_file()
    assert (tmp_path / "site" / "cli" / "index.html").is_file()
    # the site renders offline: MathJax comes with it, no page loads a script from elsewhere
    assert (tmp_path / "site" / "javascripts" / "vendor" / "mathjax" / "tex-svg.js").is_file()
    for page in (tmp_path / "site").rglob("*.html"):
        html = page.read_text(encoding="utf-8")
        loaded = re.findall(r'<script[^>]+src="([^"]+)"', html) + \
            re.findall(r'<link[^>]+rel="(?:stylesheet|preconnect)"[^>]+href="([^"]+)"', html)
        remote = [s for s in loaded if s.startswith(("http:", "https:", "//"))]
        assert not remote, f"{page.relative_to(tmp_path)} loads {remote}"


def test_nav_lists_every_page():
    pages = nav_pages(config()["nav"])
    assert len(pages) == len(set(pages))
    on_disk = sorted(str(p.relative_to(DOCS)) for p in DOCS.rglob("*.md"))
    assert sorted(pages) == on_disk
    assert pages[0] == "index.md"


def test_quick_start_matches_readme():
    """The docs' quick start shows exactly the README's two commands."""
    fence = re.compile(r"```sh\n(make demo.*?)```", re.S)
    readme = fence.search((ROOT / "README.md").read_text())
    index = fence.search((DOCS / "index.md").read_text())
    assert readme and index
    assert index.group(1) == readme.group(1)
    assert [ln.split()[:2] for ln in index.group(1).splitlines()] == [["make", "demo"],
                                                                     ["make", "test"]]


API_MODULES = [
    "pymoo_hmobbpso",
    "pymoo_hmobbpso.scenario",
    "pymoo_hmobbpso.problem",
    "pymoo_hmobbpso.model",
    "pymoo_hmobbpso.swarm.algorithms",
    "pymoo_hmobbpso.registry",
    "pymoo_hmobbpso.indicators",
    "pymoo_hmobbpso.planners",
    "pymoo_hmobbpso.study",
    "pymoo_hmobbpso.study.report",
    "pymoo_hmobbpso.plotting",
    "pymoo_hmobbpso.app.gui",
    "pymoo_hmobbpso.app.cli",
    "pymoo_hmobbpso.app.output",
    "pymoo_hmobbpso.app.progress",
    "pymoo_hmobbpso.app.arguments",
    "pymoo_hmobbpso.app.commands",
    "pymoo_hmobbpso.swarm.engine",
    "pymoo_hmobbpso.swarm.updates",
    "pymoo_hmobbpso.swarm.repair",
    "pymoo_hmobbpso.swarm.archives",
    "pymoo_hmobbpso.swarm.domination",
    "pymoo_hmobbpso.geometry",
    "pymoo_hmobbpso.optimise",
    "pymoo_hmobbpso.errors",
    "pymoo_hmobbpso.checks",
]


@pytest.mark.parametrize("module", API_MODULES)
def test_api_page_names_every_public_name(module):
    text = (DOCS / "api.md").read_text()
    documented = set(re.findall(r"[A-Za-z_][A-Za-z_0-9]*", text))
    names = set(importlib.import_module(module).__all__)
    missing = sorted(names - documented)
    assert not missing, f"docs/api.md does not name {module}.{missing}"
    assert f"`{module}`" in text or module == "pymoo_hmobbpso"


def test_cli_page_covers_every_command_and_option():
    from pymoo_hmobbpso.app.cli import build_parser

    text = (DOCS / "cli.md").read_text()
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, p in sub.choices.items():
        assert f"`{name}`" in text or f"## {name}" in text, name
        if name in ("study", "report"):
            continue  # documented on study.md
        for action in p._actions:
            for opt in action.option_strings:
                if opt not in ("-h", "--help"):
                    assert opt in text, f"cli.md does not mention {name} {opt}"
    study = (DOCS / "study.md").read_text()
    for action in sub.choices["study"]._actions:
        long = [o for o in action.option_strings if o.startswith("--") and o != "--help"]
        for opt in long:
            assert opt in study, f"study.md does not mention study {opt}"
