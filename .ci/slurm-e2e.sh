#!/usr/bin/env bash
# End to end on a real (local, single-node) Slurm, started by .ci/slurm-local.sh: a 4-shard
# `sweep --emit-slurm` array in which shard 3 dies on its first attempt (between its part and
# its sidecar, as a preempted task would); merge must refuse and name it; submitting again runs
# only shard 3 (the others skip, --resume); the merged CSV equals the unsharded sweep byte for
# byte.
set -euo pipefail
cd "$(dirname "$0")/.."
STATE=${RIDELAB_SLURM_STATE:-/tmp/ridelab-slurm}
# shellcheck disable=SC1091
source "$STATE/env"
B=${RIDELAB:-$PWD/target/release/ridelab}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
say() { echo "slurm-e2e: $*"; }
fail() { say "FAILED: $*"; for f in "$work"/s/logs/*.log; do echo "--- $f"; tail -5 "$f"; done; exit 1; }
wait_for_jobs() {
  for _ in $(seq 1 240); do
    [ -z "$(squeue -h -o %i 2>/dev/null)" ] && return 0
    sleep 0.5
  done
  squeue; fail "jobs still queued after 120 s"
}

V=(--vary half_car.front.damping_n_s_per_m=800:2400:20
   --vary half_car.rear.spring_stiffness_n_per_m=15000:25000:10 --metrics peaks,rms)
"$B" sweep "${V[@]}" --out "$work/ref.csv" 2>/dev/null
"$B" sweep "${V[@]}" --emit-slurm "$work/s" --tasks 4 --cpus-per-task 1 --time 00:10:00 >/dev/null

say "first submission, shard 3 killed after its part"
"$work/s/submit.sh" --export=ALL,RIDELAB_TEST_KILL_AFTER_PART=3
wait_for_jobs
[ -f "$work/s/part-3-of-4.csv" ] || fail "shard 3 should have left its part (without sidecar)"
[ ! -f "$work/s/part-3-of-4.csv.done" ] || fail "shard 3 must not have a sidecar"
for k in 1 2 4; do [ -f "$work/s/part-$k-of-4.csv.done" ] || fail "shard $k did not finish"; done
[ ! -f "$work/s/all.csv" ] || fail "the merge job ran although a shard failed"
if "$B" sweep merge "$work/s" 2>"$work/merge.err"; then fail "merge accepted an incomplete part"; fi
grep -q "part 3 of 4 (part-3-of-4.csv): incomplete" "$work/merge.err" || fail "merge did not name part 3: $(cat "$work/merge.err")"
grep -q "sbatch --array=3" "$work/merge.err" || fail "no re-run command for part 3"

say "second submission (resume)"
"$work/s/submit.sh"
wait_for_jobs
for k in 1 2 4; do
  grep -q "part $k of 4 .* is complete .* skipped (--resume)" "$work/s/logs/part-$k-of-4.log" \
    || fail "shard $k ran again: $(cat "$work/s/logs/part-$k-of-4.log")"
done
grep -q "wrote .*part-3-of-4.csv" "$work/s/logs/part-3-of-4.log" || fail "shard 3 did not run again"
[ -f "$work/s/all.csv" ] || fail "the merge job did not run: $(cat "$work/s/logs/merge.log" 2>/dev/null)"
cmp "$work/s/all.csv" "$work/ref.csv" || fail "merged output differs from the unsharded sweep"
say "ok: 4 shards on Slurm, one killed and resumed, merged = unsharded ($(wc -l < "$work/ref.csv") lines)"
