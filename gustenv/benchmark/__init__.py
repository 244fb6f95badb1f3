"""The load-alleviation benchmark: tasks (seeds, episodes), metrics, controllers, leaderboard.

>>> from gustenv.benchmark import get_task, run_benchmark
>>> run_benchmark("HALE-VK-regular", ["none", "load_feedback"], episodes=2, output_dir="lb")

``gustenv benchmark`` (:func:`add_benchmark_command`) runs the same from the command line.
Sits on :mod:`gustenv.envs`.
"""

from gustenv.benchmark.cli import add_benchmark_command
from gustenv.benchmark.history import HistoryBuffer, ObservationHistory, history_index
from gustenv.benchmark.leaderboard import fly_episode, run_benchmark
from gustenv.benchmark.les_wind import (check_les_coverage, find_les_field, les_entries,
                                        les_env_options)
from gustenv.benchmark.metrics import (METRICS, EpisodeHistory, change_pct, episode_metrics,
                                       summarise)
from gustenv.benchmark.policies import (BASELINES, LQGBaseline, PolicyController,
                                        ResidualAction, SeedSchedule, make_baseline,
                                        resolve_controller)
from gustenv.benchmark.tasks import SPLITS, TASKS, Task, get_task, tuned_gains

__all__ = ["Task", "TASKS", "SPLITS", "get_task", "tuned_gains", "BASELINES", "SeedSchedule",
           "ResidualAction", "PolicyController", "LQGBaseline", "make_baseline",
           "resolve_controller", "ObservationHistory", "HistoryBuffer", "history_index",
           "run_benchmark", "fly_episode", "add_benchmark_command", "METRICS", "EpisodeHistory",
           "episode_metrics", "summarise", "change_pct", "find_les_field", "check_les_coverage",
           "les_entries", "les_env_options"]
