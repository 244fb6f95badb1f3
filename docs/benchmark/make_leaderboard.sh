#!/usr/bin/env bash
# Regenerate the committed leaderboards (docs/benchmark/<task>/) on the 10 test seeds (7001-7010).
# Episodes are cached in <task>/episodes/ (git-ignored), so the run can be split over
# processes (--fly-only) and resumed; each call writes leaderboard.md/.csv and the plots.
# The cache key holds the task, controller, gains/policy and seed, not the code: after a change
# to the solvers, fly afresh (the default; RESUME=1 keeps the cached episodes).
# STAGES (default "3 5 10"): the first N test seeds of both tasks, then more: a run stopped
# early leaves the complete leaderboards of the last finished stage.
# Cost: ~10-35 s of CPU per 30 s episode on a free core; 6 baselines + the agents x 10 seeds per task.
# TASKS (default all three) selects tasks. HALE-LES-regular flies the laptop LES field of the
# regular case at $LES_FIELDS_ROOT/les_fields/regular_laptop/regular_les.h5 (default root: the
# repository root, where `les run les/configs/regular_laptop.toml` writes it; ~25 core-min).
set -euo pipefail
export LES_FIELDS_ROOT="${LES_FIELDS_ROOT:-$PWD}"
tasks="${TASKS:-HALE-VK-regular HALE-Kaimal-severe HALE-LES-regular}"
if [ "${RESUME:-0}" != 1 ]; then for t in $tasks; do rm -rf "docs/benchmark/$t/episodes"; done; fi
export OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
for n in ${STAGES:-3 5 10}; do
  for task in $tasks; do
    ctrl="none,pitch_damper,load_feedback,load_feedback@k_oop=2,preview,lqg"
    # every shipped agent on every task (an agent trained on another task tests transfer)
    for p in training/policies/*/*/; do [ -f "$p/model.zip" ] && ctrl="$ctrl,${p%/}"; done
    nice -n 10 gustenv benchmark --task "$task" --controllers "$ctrl" --episodes "$n" \
        --workers "${WORKERS:-1}" -o "docs/benchmark/$task"
  done
done
