#!/bin/bash
# Slurm job for a long sph-run: asks for a signal before the wall-time limit, checkpoints on
# it, and requeues itself until the run is done. Submit from the repository root:
#
#     sbatch configs/slurm/sph-run.sbatch configs/dam_break_3d.yaml
#
# Exit codes of sph-run (sph-run --help, docs/batch.md): 0 done, 5 stopped with a checkpoint
# (resubmit), anything else is an error that a resubmission would not fix.
#SBATCH --job-name=sph-run
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=16
#SBATCH --time=04:00:00
# SIGUSR1 to the batch shell 10 minutes before the limit ("B:"): the shell forwards it.
#SBATCH --signal=B:USR1@600
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=sph-run-%j.log

set -u
config=${1:?usage: sbatch configs/slurm/sph-run.sbatch CONFIG.yaml [OUTPUT_DIR]}
out=${2:-}
bin=${SPH_RUN:-bin/sph-run}
# Threads: sph-run reads SLURM_CPUS_PER_TASK itself; results do not depend on the count.
outopt=()
[ -n "$out" ] && outopt=(--output "$out")

# A restart needs a checkpoint; the first job starts fresh. sph-run decides which: if the
# output folder holds a checkpoint we continue from the newest, else we start the run.
dir=$out
[ -z "$dir" ] && dir=$("$bin" --check "$config" | sed -n 's/^  dir: //p' | head -n 1 | tr -d '"')
if ls "$dir"/checkpoint_*.h5 >/dev/null 2>&1; then
	cmd=("$bin" --restart latest "${outopt[@]}" "$config")
else
	cmd=("$bin" "${outopt[@]}" "$config")
fi
echo "sph-run job ${SLURM_JOB_ID:-?} (restart count ${SLURM_RESTART_COUNT:-0}): ${cmd[*]}"

# Run in the background so that this shell can pass the queue's signal on to it.
"${cmd[@]}" &
pid=$!
trap 'kill -USR1 $pid 2>/dev/null' USR1 TERM
while :; do
	wait $pid
	rc=$?
	# wait returns > 128 when a trapped signal interrupted it; sph-run is still writing its
	# checkpoint, so wait again.
	kill -0 $pid 2>/dev/null || break
done

case $rc in
0) echo "sph-run: run complete" ;;
5)
	echo "sph-run: checkpointed before the limit; requeueing"
	scontrol requeue "${SLURM_JOB_ID}"
	;;
*) echo "sph-run: failed with exit code $rc; not requeued (see the log above)" ;;
esac
exit $rc
