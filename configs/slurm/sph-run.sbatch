#!/bin/bash
# Slurm job for a long sph-run: asks for a signal before the wall-time limit, checkpoints on
# it, and requeues itself until the run is done. Submit from the repository root:
#
#     sbatch configs/slurm/sph-run.sbatch configs/dam_break_3d.yaml [OUTPUT_DIR]
#
# What ends how (docs/batch.md, "Slurm"):
#   the time-limit warning (SIGUSR1)  checkpoint, requeue; the next job continues from it
#   scancel JOB (SIGTERM)             checkpoint, the job ends; resubmit to continue
#   a node failure, kill -9           Slurm requeues (--requeue); the job continues from the
#                                     newest checkpoint, or starts the run again if there is none
# Exit codes of sph-run (sph-run --help): 0 done, 5 stopped with a checkpoint, anything else is
# an error that a resubmission would not fix.
#SBATCH --job-name=sph-run
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=16
#SBATCH --time=04:00:00
# SIGUSR1 to the batch shell 10 minutes before the limit ("B:"): the shell forwards it. Slurm
# checks limits every 30 s and may send it up to that much earlier.
#SBATCH --signal=B:USR1@600
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=sph-run-%j.log

set -u
config=${1:?usage: sbatch configs/slurm/sph-run.sbatch CONFIG.yaml [OUTPUT_DIR]}
out=${2:-}
bin=${SPH_RUN:-bin/sph-run}
# A wall-clock checkpoint every this many minutes when the config asks for no periodic one,
# so that a node failure loses at most this much (0: only what the config asks for).
every=${SPH_RUN_CHECKPOINT_MINUTES:-30}
# Threads: sph-run reads SLURM_CPUS_PER_TASK itself; results do not depend on the count.

# The signals first, so that one arriving while sph-run starts is not lost. Which one came
# decides what happens after the checkpoint: the limit's warning requeues, a cancel does not.
pid='' why=''
trap 'why=limit; [ -n "$pid" ] && kill -USR1 "$pid" 2>/dev/null' USR1
trap 'why=cancel; [ -n "$pid" ] && kill -TERM "$pid" 2>/dev/null' TERM

outopt=()
[ -n "$out" ] && outopt=(--output "$out")
resolved=$("$bin" --check "${outopt[@]}" "$config") || {
	rc=$?
	echo "sph-run: the config does not check (exit $rc); not run"
	exit $rc
}
dir=$(printf '%s\n' "$resolved" | sed -n 's/^  dir: //p' | head -n 1 | tr -d '"')
# Checkpoint triggers of the resolved config (its "checkpoint:" section).
periodic=$(printf '%s\n' "$resolved" | awk '/^[a-z]/ { in_ckpt = ($1 == "checkpoint:") }
	in_ckpt && $1 ~ /^(every_steps|interval|every_wall_minutes):$/ && $2 != 0 { n++ }
	END { print n + 0 }')
setopt=()
[ "$periodic" = 0 ] && [ "$every" != 0 ] && setopt=(--set "checkpoint.every_wall_minutes=$every")

# A restart needs a checkpoint; the first job starts fresh. If the output folder holds one we
# continue from the newest. A folder without one that holds a start of this same run (a job
# killed before its first checkpoint) is started over by sph-run itself.
if ls "$dir"/checkpoint_*.h5 >/dev/null 2>&1; then
	cmd=("$bin" --restart latest "${outopt[@]}" "${setopt[@]}" "$config")
else
	cmd=("$bin" "${outopt[@]}" "${setopt[@]}" "$config")
fi
echo "sph-run job ${SLURM_JOB_ID:-?} (restart count ${SLURM_RESTART_COUNT:-0}): ${cmd[*]}"

# Run in the background so that this shell can pass the queue's signals on to it.
"${cmd[@]}" &
pid=$!
# (a signal that came before sph-run started was recorded, not yet passed on)
case $why in limit) kill -USR1 "$pid" ;; cancel) kill -TERM "$pid" ;; esac
while :; do
	wait "$pid"
	rc=$?
	# wait returns > 128 when a trapped signal interrupted it; sph-run is still writing its
	# checkpoint, so wait again.
	kill -0 "$pid" 2>/dev/null || break
done

if [ "$rc" = 5 ] && [ "$why" = cancel ]; then
	# SIGTERM also comes from Slurm itself at the time limit when no warning came first:
	# the job then has no time left, and requeues like after a warning.
	left=$(squeue -h -j "${SLURM_JOB_ID:-0}" -o %L 2>/dev/null)
	case $left in INVALID | 0:00) why=limit ;; esac
fi
case $rc in
0) echo "sph-run: run complete" ;;
5)
	if [ "$why" = cancel ]; then
		echo "sph-run: cancelled (SIGTERM); stopped with a checkpoint, not requeued." \
			"Resubmit the same command to continue from it."
	else
		echo "sph-run: checkpointed before the limit; requeueing"
		scontrol requeue "${SLURM_JOB_ID}"
	fi
	;;
*)
	[ "$rc" -gt 128 ] && echo "sph-run: killed by signal $((rc - 128)) (out of memory? kill -9?)"
	echo "sph-run: failed with exit code $rc; not requeued (see the log above)"
	;;
esac
exit "$rc"
