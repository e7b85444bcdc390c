"""The paper's whole experiment as one resumable study: design, store, runner, report.

The folder layout and the file formats are in ``docs/study.md``.
"""

from pymoo_hmobbpso.errors import CorruptRunFile, ReportError, StudyError
from pymoo_hmobbpso.study.design import (
    DEFAULT_F,
    DEFAULT_MAPS,
    PAPER_F,
    RunSpec,
    plan_study,
    variant_slug,
)
from pymoo_hmobbpso.study.report import make_report
from pymoo_hmobbpso.study.runner import (
    StudyInterrupted,
    StudySummary,
    default_jobs,
    execute_run,
    run_study,
)
from pymoo_hmobbpso.study.store import load_manifest, load_run, scenario_digest, write_run

__all__ = [
    "CorruptRunFile", "DEFAULT_F", "DEFAULT_MAPS", "PAPER_F", "ReportError", "RunSpec",
    "StudyError", "StudyInterrupted", "StudySummary", "default_jobs", "execute_run",
    "load_manifest", "load_run", "make_report", "plan_study", "run_study", "scenario_digest",
    "variant_slug", "write_run",
]
