#!/usr/bin/env bash
# GNU parallel recipe: every job of a manifest as its own parallel task, logged and resumable.
#   docs/batch/parallel.sh JOBS.jsonl [JOBLOG] [K]
# A rerun with the same joblog retries only what failed (--resume-failed); jobs whose outputs
# are done with the same inputs are skipped by talkinghead itself, joblog or not. Exit codes:
# 2 = bad input (retrying will not help), 3 = environment (retry).
set -euo pipefail
manifest=$1
joblog=${2:-${manifest%.jsonl}.joblog}
k=${3:-$(nproc)}
th=${TALKINGHEAD:-talkinghead}
count=$("$th" batch "$manifest" --dry-run | wc -l)
seq 0 $((count - 1)) |
  parallel --joblog "$joblog" --resume-failed -j "$k" "$th" batch "$manifest" --index {}
