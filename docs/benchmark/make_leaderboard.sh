#!/usr/bin/env bash
# Regenerate the committed leaderboards (docs/benchmark/<task>/) on all 10 test seeds (7001-7010).
# Episodes are cached in <task>/episodes/ (git-ignored), so the run can be split over
# processes (--fly-only) and resumed; the final call writes leaderboard.md/.csv and the plots.
# The cache key holds the task, controller, gains/policy and seed, not the code: after a change
# to the solvers, fly afresh (the default; RESUME=1 keeps the cached episodes).
# Cost: ~10-35 s of CPU per 30 s episode on a free core; 6 baselines + the agents x 10 seeds per task.
set -euo pipefail
if [ "${RESUME:-0}" != 1 ]; then rm -rf docs/benchmark/HALE-*/episodes; fi
export OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
for task in HALE-VK-regular HALE-Kaimal-severe; do
  # the best tuned baselines, then every shipped agent on every task (an agent trained on
  # another task tests transfer), then the other baselines: a run stopped early has the
  # leaderboard's key rows
  ctrl="none,load_feedback,preview"
  for p in training/policies/*/*/; do [ -f "$p/model.zip" ] && ctrl="$ctrl,${p%/}"; done
  ctrl="$ctrl,load_feedback@k_oop=2,pitch_damper,lqg"
  nice -n 10 gustenv benchmark --task "$task" --controllers "$ctrl" --episodes 10 \
      --workers "${WORKERS:-1}" -o "docs/benchmark/$task"
done
