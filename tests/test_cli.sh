#!/bin/sh
# test_cli.sh: the sph-run command line as a user meets it: help, exit codes, config errors that
# write nothing, --check, a short run, refusal to overwrite, and the generated config reference.
set -u
BIN=${SPH_RUN:-bin/sph-run}
T=$(mktemp -d "${TMPDIR:-/tmp}/sph-cli-XXXXXX")
trap 'rm -rf "$T"' EXIT
pass=0 fail=0

ok() { pass=$((pass + 1)); echo "  ok   $1"; }
bad() { fail=$((fail + 1)); echo "  FAIL $1"; }
# expect CODE NAME CMD...: run CMD, compare its exit code
expect() {
	want=$1 name=$2
	shift 2
	"$@" >"$T/out" 2>"$T/err"
	got=$?
	if [ "$got" = "$want" ]; then ok "$name"; else bad "$name (exit $got, want $want)"; cat "$T/err"; fi
}
contains() { # FILE TEXT NAME
	if grep -qF -- "$2" "$1"; then ok "$3"; else bad "$3: no '$2' in:"; cat "$1"; fi
}

echo "== tests/test_cli.sh ($BIN)"
expect 0 "--help exits 0" "$BIN" --help
contains "$T/out" "Exit codes:" "--help lists the exit codes"
contains "$T/out" "4  numerical failure" "--help documents the numerical-failure code"
expect 0 "--version exits 0" "$BIN" --version
contains "$T/out" "sph-run" "--version names the program"
expect 2 "no config is a usage error" "$BIN"
expect 2 "unknown option is a usage error" "$BIN" --frobnicate configs/dam_break_2d.yaml
expect 2 "bad --threads is a usage error" "$BIN" --threads zero configs/dam_break_2d.yaml
expect 2 "missing config file" "$BIN" "$T/nope.yaml"
contains "$T/err" "nope.yaml" "missing file is named"

# A typo'd key: file:line:col with a hint, exit 2, nothing written.
sed 's/    sound_speed: 60/    sound_sped: 60/' configs/dam_break_2d.yaml >"$T/typo.yaml"
line=$(grep -n 'sound_sped' "$T/typo.yaml" | cut -d: -f1)
expect 2 "typo'd key is a config error" "$BIN" --output "$T/typo_out" "$T/typo.yaml"
contains "$T/err" "$T/typo.yaml:$line:5: error: unknown key 'sound_sped'" "typo reported as file:line:col"
contains "$T/err" "did you mean 'sound_speed'" "typo gets a hint"
if [ -e "$T/typo_out" ]; then bad "config error wrote output"; else ok "config error writes nothing"; fi

# A bad --set value is validated like the file.
expect 2 "bad --set value" "$BIN" --check --set time.end=soon configs/dam_break_2d.yaml
contains "$T/err" "time.end=soon" "bad --set is named"

# --check: resolved config and an estimate, nothing written.
expect 0 "--check exits 0" "$BIN" --check --output "$T/check_out" configs/dam_break_3d.yaml
contains "$T/out" "# particles:" "--check estimates the particle count"
contains "$T/out" "# memory estimate:" "--check estimates memory"
contains "$T/out" "support_factor:" "--check prints the resolved config"
if [ -e "$T/check_out" ]; then bad "--check wrote output"; else ok "--check writes nothing"; fi
expect 0 "--check of a scene with gauges" "$BIN" --check configs/dam_break_2d.yaml
contains "$T/out" "# gauges: 1 pressure, 2 height, into gauges.csv every 0.005 s" "--check lists the gauges"

# Cross-key checks of the physics modules.
expect 2 "sound speed 0 without max_speed" "$BIN" --check --set physics.eos.sound_speed=0 configs/dam_break_2d.yaml
contains "$T/err" "physics.eos.max_speed, but that is 0 too" "derived sound speed needs max_speed"
expect 0 "sound speed derived from max_speed" "$BIN" --check --set physics.eos.sound_speed=0 --set physics.eos.max_speed=6.3 configs/dam_break_2d.yaml
expect 2 "periodic z in 2D" "$BIN" --check --set domain.periodic=z configs/dam_break_2d.yaml
contains "$T/err" "axis z cannot be periodic in 2D" "periodic z in 2D is explained"
expect 2 "continuity with the fused loop" "$BIN" --check --set physics.density.method=continuity --set solver.loop=fused configs/dam_break_2d.yaml
contains "$T/err" "continuity already needs one pass" "continuity + fused: the reason is given"
expect 2 "density diffusion without continuity" "$BIN" --check --set physics.density.diffusion=molteni configs/dam_break_2d.yaml
expect 2 "XSPH and shifting together" "$BIN" --check --set physics.xsph.epsilon=0.5 --set physics.shifting.coefficient=2 configs/dam_break_2d.yaml
expect 0 "continuity with Fourtakas diffusion" "$BIN" --check --set physics.density.method=continuity --set physics.density.diffusion=fourtakas configs/dam_break_2d.yaml
expect 2 "periodic axis shorter than 3 supports" "$BIN" --check --set domain.periodic=y --set particles.support_factor=6 --set domain.max=[4.06,0.2] configs/dam_break_2d.yaml
contains "$T/err" "less than 3 kernel supports" "short periodic axis is explained"
# The transport velocity needs a flow without a free surface: refused before anything is
# written, with the reason and the first such particle.
expect 2 "transport velocity with a free surface" "$BIN" --quiet --output "$T/tv_out" --set physics.transport_velocity.background_pressure=1e5 tests/data/tiny_dam_2d.yaml
contains "$T/err" "physics.transport_velocity is for flows without a free surface" "free surface with the transport velocity is explained"
if [ -e "$T/tv_out" ]; then bad "transport velocity refusal wrote output"; else ok "transport velocity refusal writes nothing"; fi
expect 2 "transport velocity with shifting" "$BIN" --check --set physics.transport_velocity.background_pressure=1e5 configs/taylor_green_2d.yaml
expect 0 "Verlet lists with periodic axes" "$BIN" --check --set solver.verlet_skin=0.2 configs/taylor_green_2d.yaml
expect 2 "periodic axis shorter than 3 supports with the Verlet skin" "$BIN" --check --set domain.periodic=y --set particles.support_factor=4 --set domain.max=[4.06,0.2] --set solver.verlet_skin=0.5 configs/dam_break_2d.yaml
contains "$T/err" "less than 3 kernel supports with the Verlet skin (0.36)" "short periodic axis with lists is explained"
expect 2 "Verlet skin above 1" "$BIN" --check --set solver.verlet_skin=1.5 configs/dam_break_2d.yaml
expect 0 "Verlet lists" "$BIN" --check --set solver.verlet_skin=0.2 configs/dam_break_2d.yaml

# Zero fluid particles: a fluid block entirely inside an earlier solid block.
cat >"$T/nofluid.yaml" <<'YAML'
dimension: 2
domain: {min: [0, 0], max: [1, 1]}
particles: {spacing: 0.05}
time: {end: 0.1}
blocks:
  - {kind: solid, shape: box, min: [0, 0], max: [1, 0.5]}
  - {kind: fluid, shape: box, min: [0.2, 0.1], max: [0.4, 0.3]}
YAML
expect 2 "no fluid particle is a config error" "$BIN" --check "$T/nofluid.yaml"
contains "$T/err" "hold no fluid particle" "no fluid particle is explained"

# A short run, then a refused second run that leaves the first untouched.
short="--set time.end=0.02"
tiny=tests/data/tiny_dam_2d.yaml
# shellcheck disable=SC2086
expect 0 "short dam break runs" "$BIN" --quiet --threads 2 $short --output "$T/run" $tiny
for f in snapshot_0000.h5 snapshot_0001.h5 snapshot_0002.h5 snapshots.xmf diagnostics.csv config.resolved.yaml; do
	if [ -f "$T/run/$f" ]; then ok "run wrote $f"; else bad "run did not write $f"; fi
done
if [ -e "$T/run/snapshot_0003.h5" ]; then bad "an extra snapshot was written"; else ok "snapshots at 0, 0.01, 0.02 s"; fi
sum=$(cat "$T/run"/* | cksum)
# shellcheck disable=SC2086
expect 2 "existing output is refused" "$BIN" --quiet $short --output "$T/run" $tiny
if [ "$(cat "$T/run"/* | cksum)" = "$sum" ]; then ok "refused run left the output untouched"; else bad "refused run changed the output"; fi
# shellcheck disable=SC2086
expect 0 "--overwrite replaces it" "$BIN" --quiet --overwrite $short --output "$T/run" $tiny
# A start of the same run that stopped before its first checkpoint (kill -9, a node failure;
# the queue then runs the same command again) starts over without --overwrite and ends as an
# uninterrupted run; another config in the folder, or a finished run, is still refused.
nock="--set checkpoint.at_end=false --set time.end=3"
killed_start() { # killed_start DIR [--set ...]: start the run, kill -9 it after 20 rows
	dir=$1
	shift
	# shellcheck disable=SC2086
	"$BIN" --quiet $nock "$@" --output "$dir" $tiny &
	kpid=$!
	i=0
	while [ "$(cat "$dir/diagnostics.csv" 2>/dev/null | wc -l)" -lt 20 ] && [ $i -lt 600 ]; do
		sleep 0.05
		i=$((i + 1))
	done
	kill -9 $kpid
	wait $kpid 2>/dev/null
}
# (the uninterrupted run in the same folder name: the resolved config names it)
# shellcheck disable=SC2086
"$BIN" --quiet $nock --output "$T/again" $tiny
mv "$T/again" "$T/whole"
killed_start "$T/again"
if [ -e "$T/again/diagnostics.csv" ] && ! ls "$T/again"/checkpoint_* >/dev/null 2>&1; then ok "a start killed before its first checkpoint left output and no checkpoint"; else bad "the killed start left no output, or a checkpoint"; fi
# shellcheck disable=SC2086
expect 0 "the same command again starts the run over without --overwrite" "$BIN" $nock --output "$T/again" $tiny
contains "$T/err" "holds a start of this same run that stopped before its first checkpoint" "the start-over is logged"
n=$(ls "$T/whole" | wc -l)
if [ "$n" -gt 300 ] && (cd "$T/whole" && for f in *; do cmp -s "$f" "$T/again/$f" || exit 1; done) && [ "$(ls "$T/again" | wc -l)" = "$n" ]; then ok "and ends with the $n files of an uninterrupted run, byte for byte"; else bad "the started-over run differs from an uninterrupted one"; fi
# shellcheck disable=SC2086
expect 2 "a finished run without a checkpoint is refused" "$BIN" --quiet $nock --output "$T/again" $tiny
killed_start "$T/other"
sum=$(cat "$T/other"/* | cksum)
# shellcheck disable=SC2086
expect 2 "a killed start of another config is refused" "$BIN" --quiet $nock --set time.end=2.5 --output "$T/other" $tiny
if [ "$(cat "$T/other"/* | cksum)" = "$sum" ]; then ok "and left untouched"; else bad "the refused run changed the folder"; fi
rm -rf "$T/whole" "$T/again" "$T/other"

# The resolved config is itself a valid config that gives the same run.
expect 0 "resolved config loads back" "$BIN" --check "$T/run/config.resolved.yaml"
if command -v h5dump >/dev/null 2>&1; then
	h5dump -a /Header/Time "$T/run/snapshot_0002.h5" >"$T/h5" 2>&1
	contains "$T/h5" "0.02" "last snapshot is at t = 0.02 s"
fi

# 1 and 2 threads give identical snapshots (datasets compared by h5diff).
if command -v h5diff >/dev/null 2>&1; then
	# shellcheck disable=SC2086
	"$BIN" --quiet --threads 1 $short --output "$T/run1" $tiny
	if h5diff "$T/run/snapshot_0002.h5" "$T/run1/snapshot_0002.h5" /PartType0 >/dev/null; then
		ok "1 and 2 threads: identical fluid arrays"
	else
		bad "1 and 2 threads differ"
	fi
fi

# Stability at the extremes: a fixed dt far beyond the stability limit stops at once with
# the numerical-failure code, the cause and a final snapshot; safety 1 stays stable.
rm -rf "$T/w"
# shellcheck disable=SC2086
expect 4 "fixed dt beyond the stability limit: exit 4" "$BIN" --quiet --set time.dt=0.01 --set time.end=1 --output "$T/w" $tiny
contains "$T/err" "exceeds the stability limit" "the cause is named"
if [ -f "$T/w/snapshot_0001.h5" ]; then ok "a final snapshot was written for inspection"; else bad "no final snapshot after the failure"; fi
rm -rf "$T/w"
# shellcheck disable=SC2086
expect 0 "adaptive dt at safety 1 runs" "$BIN" --quiet --set time.safety=1 --set time.dt_max=1 --set time.end=1 --output "$T/w" $tiny
lost=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "lost") c = i } END { print $c }' "$T/w/diagnostics.csv")
if [ "$lost" = 0 ]; then ok "safety 1: no particle lost"; else bad "safety 1: $lost particles lost"; fi
rm -rf "$T/w"
# The per-step guard names the particle, its position and the cause, writes a final snapshot
# and exits 4: here a block thrown at 3000 m/s, beyond 50 x c0 = 2250 m/s, at step 0.
# shellcheck disable=SC2086
expect 4 "guard: a particle beyond 50 c0 stops with exit 4" "$BIN" --quiet --set "blocks.0.velocity=[3000,0]" --output "$T/w" $tiny
contains "$T/err" "moves faster than 50 x the sound speed: x = (" "guard: the cause and the position are named"
if grep -qE "particle [0-9]+ moves faster" "$T/err"; then ok "guard: the particle id is named"; else bad "guard: no particle id in:"; cat "$T/err"; fi
if [ -f "$T/w/snapshot_0000.h5" ]; then ok "guard: a final snapshot was written"; else bad "guard: no final snapshot"; fi
rm -rf "$T/w"
# Kernel support at its upper bound with the Muller kernels: warned (pairing instability).
# shellcheck disable=SC2086
expect 0 "support_factor 6: --check passes" "$BIN" --check --set particles.support_factor=6 $tiny
contains "$T/err" "(pairing instability)" "support_factor 6 with muller kernels is warned"
# physics.gravity_ramp: a length of time, validated like every key.
# shellcheck disable=SC2086
expect 2 "negative gravity_ramp is a config error" "$BIN" --check --set physics.gravity_ramp=-1 $tiny
contains "$T/err" "physics.gravity_ramp" "negative gravity_ramp is named"

# ---- checkpoint and restart (docs/batch.md) ----
# (with two gauges, so that gauges.csv is checked too)
gauges="--set output.gauges.0.type=pressure --set output.gauges.0.point=[0.2,0.05] --set output.gauges.1.type=height --set output.gauges.1.point=[1,0]"
plain_long="--set time.end=1.5 --set output.snapshot_interval=0.1 --set checkpoint.every_steps=200"
long="$plain_long $gauges"
# The uninterrupted reference run. Every run below writes to the same folder name ($T/w, then
# moved aside), because the resolved config in each file names its output folder.
# shellcheck disable=SC2086
expect 0 "uninterrupted reference run" "$BIN" --quiet --threads 2 $long --output "$T/w" $tiny
mv "$T/w" "$T/ref"
# The same run, stopped by SIGTERM part-way (retried with an earlier signal if it finished
# first), then restarted from its newest checkpoint with another thread count.
stopped=""
for delay in 0.5 0.2 0.1 0.05; do
	rm -rf "$T/w"
	# shellcheck disable=SC2086
	"$BIN" --quiet --threads 2 $long --output "$T/w" $tiny 2>"$T/sig.err" &
	pid=$!
	sleep $delay
	kill -TERM $pid 2>/dev/null
	wait $pid
	rc=$?
	if [ $rc = 5 ]; then stopped=yes; break; fi
done
if [ -n "$stopped" ]; then ok "SIGTERM: checkpoint written, exit 5"; else bad "SIGTERM did not stop the run with exit 5 (last exit $rc)"; fi
contains "$T/sig.err" "resubmit with --restart latest" "SIGTERM: the log says how to resume"
expect 0 "--restart latest continues the run" "$BIN" --quiet --threads 1 --restart latest --output "$T/w"
mv "$T/w" "$T/sig"
same=yes
for f in "$T/ref"/snapshot_*.h5 "$T/ref"/diagnostics.csv "$T/ref"/gauges.csv; do
	cmp -s "$f" "$T/sig/$(basename "$f")" || { same=""; echo "    differs: $(basename "$f")"; }
done
if [ -n "$same" ]; then ok "stopped + restarted run: every snapshot, diagnostics.csv and gauges.csv byte for byte as uninterrupted"; else bad "restarted run differs from the uninterrupted one"; fi
if command -v h5diff >/dev/null 2>&1; then
	last=$(ls "$T/ref"/snapshot_*.h5 | tail -n 1)
	if h5diff "$last" "$T/sig/$(basename "$last")" >/dev/null; then ok "h5diff: final snapshots identical"; else bad "h5diff: final snapshots differ"; fi
fi

# With the Adami walls and Akinci surface tension on: a restart (1 thread) from the first of
# the checkpoints of a 2-thread run rewrites every later snapshot and diagnostics.csv byte for
# byte (their passes keep no state but what the checkpoint holds).
mods="--set physics.wall.model=adami --set physics.surface_tension.model=akinci --set time.end=0.3 --set output.snapshot_interval=0.05 --set checkpoint.every_steps=150 --set checkpoint.keep=10 $gauges --set output.gauges_interval=0.007"
rm -rf "$T/w"
# shellcheck disable=SC2086
expect 0 "adami + akinci reference run" "$BIN" --quiet --threads 2 $mods --output "$T/w" $tiny
cp -r "$T/w" "$T/mref"
ls "$T/w"/checkpoint_*.h5 | tail -n +2 | xargs rm -f
expect 0 "adami + akinci: restart from the first checkpoint" "$BIN" --quiet --threads 1 --restart latest --output "$T/w"
same=yes
for f in "$T/mref"/snapshot_*.h5 "$T/mref"/diagnostics.csv "$T/mref"/gauges.csv; do
	cmp -s "$f" "$T/w/$(basename "$f")" || { same=""; echo "    differs: $(basename "$f")"; }
done
if [ -n "$same" ]; then ok "adami + akinci: restarted run byte for byte as uninterrupted"; else bad "adami + akinci: restarted run differs"; fi

# kill -9 at any moment (here: checkpoints every step, so likely mid-write) leaves a folder
# that restarts and ends exactly like the reference.
# (checkpoint.* may change between restarts and never changes the trajectory.)
rm -rf "$T/w"
# shellcheck disable=SC2086
"$BIN" --quiet --threads 2 $long --set checkpoint.every_steps=1 --output "$T/w" $tiny 2>/dev/null &
pid=$!
sleep 0.4
kill -KILL $pid 2>/dev/null
wait $pid 2>/dev/null
# shellcheck disable=SC2086
expect 0 "after kill -9: --restart latest" "$BIN" --quiet --restart latest $long --output "$T/w" $tiny
last=$(ls "$T/ref"/snapshot_*.h5 | tail -n 1)
if cmp -s "$last" "$T/w/$(basename "$last")" && cmp -s "$T/ref/gauges.csv" "$T/w/gauges.csv"; then ok "after kill -9: final snapshot and gauges.csv byte for byte"; else bad "after kill -9: final snapshot or gauges.csv differs"; fi
rm -rf "$T/w"

# A config that changes the scene is refused, naming each changed key; nothing is written.
sed 's/sound_speed: 45/sound_speed: 50/' $tiny >"$T/changed.yaml"
ls -l "$T/sig" >"$T/before"
# shellcheck disable=SC2086
expect 2 "restart with a changed scene is refused" "$BIN" --restart latest $long --output "$T/sig" "$T/changed.yaml"
contains "$T/err" "physics.eos.sound_speed" "the changed key is named"
ls -l "$T/sig" >"$T/after"
if cmp -s "$T/before" "$T/after"; then ok "refused restart wrote nothing"; else bad "refused restart changed the folder"; fi
# A restartable key may change: a longer run continues from the end.
# shellcheck disable=SC2086
expect 0 "restart may extend time.end" "$BIN" --quiet --restart latest --output "$T/sig" --set time.end=1.6
expect 2 "--restart latest without a folder" "$BIN" --restart latest
contains "$T/err" "needs the output folder" "--restart latest explains what it needs"
printf 'not a checkpoint' >"$T/sig/checkpoint_9999.h5.bad"
expect 2 "--restart of a file that is not a checkpoint" "$BIN" --restart "$T/sig/checkpoint_9999.h5.bad"
contains "$T/err" "not a checkpoint" "bad checkpoint is named with its problem"

# The Slurm example (configs/slurm/sph-run.sbatch) with stub scontrol and squeue; make
# test-slurm runs it under a real Slurm. The queue's early signal (SIGUSR1 to the batch shell)
# makes the job checkpoint and requeue itself; the requeued job continues from the newest
# checkpoint and completes. A cancel (SIGTERM) checkpoints and does not requeue.
mkdir -p "$T/slurm"
printf '#!/bin/sh\necho "$@" >>"%s/slurm/requeued"\n' "$T" >"$T/slurm/scontrol"
printf '#!/bin/sh\necho "$SQUEUE_LEFT"\n' >"$T/slurm/squeue"
chmod +x "$T/slurm/scontrol" "$T/slurm/squeue"
# shellcheck disable=SC2086
sed 's/^  end: 0.02/  end: 6/' $tiny >"$T/slurm/scene.yaml"
slurm_job() { # slurm_job LOG SIGNAL [LEFT]: run the job script, send SIGNAL after 0.5 s (none:
	# -); the stub squeue says LEFT is the job's time left
	rm -f "$T/slurm/requeued"
	SQUEUE_LEFT=${3:-9:30} PATH="$T/slurm:$PATH" SLURM_JOB_ID=42 SPH_RUN=$BIN bash configs/slurm/sph-run.sbatch \
		"$T/slurm/scene.yaml" "$T/w" >"$T/slurm/$1" 2>&1 &
	pid=$!
	[ "$2" != - ] && { sleep 0.5; kill -"$2" $pid; }
	wait $pid
}
rm -rf "$T/w"
slurm_job log1 USR1
rc=$?
if [ $rc = 5 ] && grep -q "requeue 42" "$T/slurm/requeued" 2>/dev/null; then ok "slurm job: early signal -> checkpoint -> requeue"; else bad "slurm job did not checkpoint and requeue (exit $rc)"; cat "$T/slurm/log1"; fi
grep -q -- "--set checkpoint.every_wall_minutes=30" "$T/slurm/log1" && ok "slurm job: a wall-clock checkpoint every 30 min when the config has no periodic one" || bad "slurm job does not add a periodic checkpoint"
slurm_job log2 TERM
rc=$?
if [ $rc = 5 ] && [ ! -e "$T/slurm/requeued" ] && grep -q "cancelled" "$T/slurm/log2" && grep -q -- "--restart latest" "$T/slurm/log2"; then ok "slurm job: a cancel (SIGTERM) continues from the checkpoint, checkpoints again and is not requeued"; else bad "slurm job after SIGTERM (exit $rc)"; cat "$T/slurm/log2"; fi
slurm_job log3 TERM INVALID
rc=$?
if [ $rc = 5 ] && grep -q "requeue 42" "$T/slurm/requeued" 2>/dev/null; then ok "slurm job: Slurm's SIGTERM at the time limit (no time left) requeues"; else bad "slurm job at the time limit did not requeue (exit $rc)"; cat "$T/slurm/log3"; fi
slurm_job log4 -
rc=$?
if [ $rc = 0 ] && grep -q -- "--restart latest" "$T/slurm/log4"; then ok "slurm job: the requeued job restarts from the newest checkpoint and completes"; else bad "requeued slurm job failed (exit $rc)"; cat "$T/slurm/log4"; fi
rm -rf "$T/w"

# A queue's signal during start-up (the scene being built, a checkpoint being read: minutes
# for a large run) is honoured after the first step, not fatal: the handlers are installed
# before the scene is built. Watched through /proc: when the process first catches SIGUSR1,
# it has not yet logged its particle count (the end of the set-up).
rm -rf "$T/w"
"$BIN" --output "$T/w" --set particles.spacing=0.003 --set time.end=1 configs/dam_break_2d.yaml >"$T/startup" 2>&1 &
spid=$!
i=0 caught=0
while [ $i -lt 2000 ] && kill -0 $spid 2>/dev/null; do
	# SigCgt is a hex mask; SIGUSR1 (10) is bit 9: the third hex digit from the right has 2 set
	d=$(awk '/^SigCgt:/ { print substr($2, length($2) - 2, 1) }' /proc/$spid/status 2>/dev/null)
	case $d in [2367abefABEF]) caught=1 && break ;; esac
	i=$((i + 1))
done
grep -q "fluid +" "$T/startup" && early=0 || early=1
kill -USR1 $spid 2>/dev/null
wait $spid
rc=$?
if [ $caught = 1 ] && [ $early = 1 ]; then ok "SIGUSR1 is caught before the scene is built"; else bad "SIGUSR1 is caught only after the set-up (caught $caught)"; cat "$T/startup"; fi
if [ $rc = 5 ] && [ -e "$T/w/checkpoint_0000.h5" ]; then ok "a signal during start-up: a checkpoint after the first step, exit 5"; else bad "a signal during start-up: exit $rc"; cat "$T/startup"; fi
rm -rf "$T/w"

# A full disk during a checkpoint: reported, exit 3, the previous checkpoints intact and
# restartable. Needs root to mount a small tmpfs; skipped (and said so) otherwise. The tmpfs
# holds the first snapshot, one checkpoint and half of the next, measured on a short run of
# the same scene (no gauges, and no snapshots between the first and the last: only the
# checkpoints grow), so that it fills during the second checkpoint whatever their size.
mkdir -p "$T/full"
# shellcheck disable=SC2086
"$BIN" --quiet $plain_long --set checkpoint.every_steps=100 --set output.snapshot_interval=0 --set time.end=0.02 --output "$T/probe" $tiny 2>/dev/null
full_kib=$(( ($(stat -c %s "$T/probe/snapshot_0000.h5") + 3 * $(stat -c %s "$T/probe/checkpoint_0000.h5") / 2) / 1024 + 16 ))
rm -rf "$T/probe"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=${full_kib}k tmpfs "$T/full" 2>/dev/null; then
	# shellcheck disable=SC2086
	expect 3 "disk full during a checkpoint: I/O exit code" "$BIN" --quiet $plain_long --set checkpoint.every_steps=100 --set output.snapshot_interval=0 --output "$T/full/run" $tiny
	contains "$T/err" "No space left on device" "disk full: the cause is named"
	contains "$T/err" "previous checkpoints are intact" "disk full: says the earlier checkpoints are kept"
	if ls "$T/full/run"/*.tmp >/dev/null 2>&1; then bad "disk full: a .tmp file was left"; else ok "disk full: no .tmp file left"; fi
	expect 0 "disk full: --check of the newest checkpoint" "$BIN" --check --restart latest --output "$T/full/run"
	umount "$T/full"
else
	echo "  skip disk-full test (needs root and tmpfs)"
fi

# A file size limit (`ulimit -f`, as batch queues set it) during a checkpoint: the write past
# it fails with EFBIG (SIGXFSZ is ignored, or it would kill the run with a core), reported as
# a full disk is: exit 3, the cause named, no .tmp file left, the checkpoint before it intact.
# Runs without root. The limit lies halfway between a snapshot's size and a checkpoint's.
# shellcheck disable=SC2086
"$BIN" --quiet $plain_long --set checkpoint.every_steps=100 --set output.snapshot_interval=0 --set time.end=0.02 --output "$T/fsz" $tiny 2>/dev/null
limit_kib=$(( ($(stat -c %s "$T/fsz/snapshot_0000.h5") + $(stat -c %s "$T/fsz/checkpoint_0000.h5")) / 2048 ))
cp "$T/fsz/checkpoint_0000.h5" "$T/fsz.before"
(ulimit -f "$limit_kib" && exec "$BIN" --quiet --restart latest --output "$T/fsz" --set time.end=0.05) >"$T/out" 2>"$T/err"
rc=$?
if [ $rc = 3 ]; then ok "file size limit during a checkpoint: I/O exit code"; else bad "file size limit: exit $rc, want 3"; cat "$T/err"; fi
contains "$T/err" "File too large" "file size limit: the cause is named"
contains "$T/err" "previous checkpoints are intact" "file size limit: says the earlier checkpoints are kept"
if ls "$T/fsz"/*.tmp >/dev/null 2>&1; then bad "file size limit: a .tmp file was left"; else ok "file size limit: no .tmp file left"; fi
if cmp -s "$T/fsz.before" "$T/fsz/checkpoint_0000.h5"; then ok "file size limit: the earlier checkpoint unchanged"; else bad "file size limit: the earlier checkpoint changed"; fi
expect 0 "file size limit: --check of the earlier checkpoint" "$BIN" --check --restart latest --output "$T/fsz"
rm -rf "$T/fsz" "$T/fsz.before"

# docs/config.md is generated from the schema tables and must not be stale.
"$BIN" --config-reference >"$T/config.md"
if cmp -s "$T/config.md" docs/config.md; then ok "docs/config.md is current"; else bad "docs/config.md is stale: run 'make docs'"; fi

echo "cli: $pass passed, $fail failed"
[ "$fail" = 0 ]
