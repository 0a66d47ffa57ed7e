#!/usr/bin/env bash
# The docs/batch.md recipes on a small manifest: GNU parallel (then again with a fresh joblog:
# every job skipped by talkinghead itself), the Slurm array script and the Kubernetes Indexed
# Job's command with their index variables set in a loop, a removed output redone, and a bad-input
# job's exit code 2 matching the manifest's FailIndex rule.
#   batch_recipes.sh TALKINGHEAD SOURCE_DIR WORK_DIR DEFAULT_FACE
set -euo pipefail
th=$(realpath "$1")
src=$(realpath "$2")
work=$3
face=$(realpath "$4")
rm -rf "$work"
mkdir -p "$work"
cd "$work"
export TALKINGHEAD=$th
fail() {
  echo "batch_recipes: FAIL: $*" >&2
  exit 1
}
command -v parallel >/dev/null || fail "GNU parallel is not installed (Debian: parallel)"
fap=$src/content/faps/demo.fap
"$th" warp --model "$face" --out person >/dev/null
cat >jobs.jsonl <<JOBS
# four jobs: a fit with its own cache, PNG frames, speech, an MP4
{"kind": "fit", "args": {"input": "person/head.obj", "landmarks": "person/head.landmarks.json", "out": "fits/p", "cache-dir": "cache"}}
{"kind": "render", "args": {"fap": "$fap", "size": "64x64", "frames": "0:4", "out": "frames/a"}}
{"kind": "say", "args": {"text": "Hello, Bob.", "out": "speech/a"}}
{"kind": "render", "args": {"fap": "$fap", "size": "64x64", "frames": "0:9", "mp4": "videos/b.mp4"}}
JOBS

# GNU parallel.
bash "$src/docs/batch/parallel.sh" jobs.jsonl run1.joblog 2 2>run1.err || fail "parallel run: $(cat run1.err)"
for f in fits/p/face.json frames/a/frame_00004.png speech/a/speech.fap videos/b.mp4; do
  [ -e "$f" ] || fail "missing $f after the parallel recipe"
done
for f in fits/p frames/a speech/a videos/b.mp4; do
  [ -e "$f.job.json" ] || fail "no stamp beside $f"
done
[ "$(awk 'NR > 1 && $7 == 0' run1.joblog | wc -l)" = 4 ] || fail "joblog: $(cat run1.joblog)"
bash "$src/docs/batch/parallel.sh" jobs.jsonl run2.joblog 2 2>run2.err || fail "rerun: $(cat run2.err)"
[ "$(grep -c '"event":"skip"' run2.err)" = 4 ] || fail "rerun did not skip every job: $(cat run2.err)"

# Slurm array: every index, all skipped; then one removed output is redone.
rm -rf frames/a
for i in 0 1 2 3; do
  SLURM_ARRAY_TASK_ID=$i bash "$src/docs/batch/slurm-array.sh" jobs.jsonl 2>>slurm.err ||
    fail "slurm task $i: $(cat slurm.err)"
done
[ "$(grep -c '"event":"skip"' slurm.err)" = 3 ] || fail "slurm: $(cat slurm.err)"
[ "$(grep -c '"event":"done"' slurm.err)" = 1 ] || fail "slurm: $(cat slurm.err)"
[ -e frames/a/frame_00004.png ] || fail "slurm did not redo frames/a"

# Kubernetes Indexed Job: the manifest's own command, JOB_COMPLETION_INDEX set per index.
cmd=$(grep -E '^ +- exec talkinghead batch' "$src/docs/batch/k8s-indexed-job.yaml" | sed -E 's/^ +- //')
[ -n "$cmd" ] || fail "no command found in k8s-indexed-job.yaml"
cmd=${cmd//talkinghead batch/\"\$TALKINGHEAD\" batch}
cmd=${cmd//\/data\/jobs.jsonl/jobs.jsonl}
for i in 0 1 2 3; do
  JOB_COMPLETION_INDEX=$i sh -c "$cmd" 2>>k8s.err || fail "k8s index $i: $(cat k8s.err)"
done
[ "$(grep -c '"event":"skip"' k8s.err)" = 4 ] || fail "k8s: $(cat k8s.err)"

# A bad-input job exits 2, the code the manifest's podFailurePolicy turns into FailIndex.
grep -qE 'values: \[2\]' "$src/docs/batch/k8s-indexed-job.yaml" || fail "FailIndex rule not on exit code 2"
echo '{"kind": "fit", "args": {"input": "person/none.obj", "landmarks": "person/head.landmarks.json", "out": "fits/none"}}' >bad.jsonl
set +e
JOB_COMPLETION_INDEX=0 sh -c "${cmd//jobs.jsonl/bad.jsonl}" 2>bad.err
status=$?
set -e
[ "$status" = 2 ] || fail "a bad-input job exited $status, not 2: $(cat bad.err)"
[ ! -e fits/none ] || fail "a failed job left an output"
echo "batch_recipes: parallel, slurm array and k8s indexed job recipes OK"
