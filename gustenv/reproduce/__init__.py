"""Reproduction of the seed paper end to end: its simulation matrix, figures and claims.

Stages wind -> les -> fly -> analyse -> report, each resumable by key
(:mod:`gustenv.reproduce.tasks`), run by :func:`run_stages` on a :class:`Plan` made by
:func:`make_plan`; the ``gustenv reproduce`` command (:mod:`gustenv.reproduce.command`)
drives them. The matrix and the claims are data in :mod:`gustenv.analysis.paper` and
:mod:`gustenv.analysis.claims`.
"""

from gustenv.reproduce.runner import STAGES, Plan, describe, make_plan, run_stages
from gustenv.reproduce.tasks import FlightTask, Settings, WindTask, task_key

__all__ = ["STAGES", "Plan", "make_plan", "run_stages", "describe", "Settings", "FlightTask",
           "WindTask", "task_key"]
