#!/usr/bin/env bash
# tools/test_fresh.sh: the README's two commands on a fresh Debian machine (issue 15).
#
# A minimal Debian root (debootstrap --variant=minbase: no compiler, no pkg-config, no
# libraries, no python3) is built once and cached as a tarball; each run unpacks a new copy,
# clones the committed HEAD of this repository into it, installs only `make` (what the README
# says a machine without make needs first) and then runs, as root in a chroot:
#     make run      then      make test
# Everything else must be installed by the project itself (tools/setup.sh, run by both).
# Logs: build/fresh/make-run.log, build/fresh/make-test.log (kept). See docs/development.md.
#
# Usage: tools/test_fresh.sh [--keep] [--suite NAME] [--mirror URL] [--rebuild-base]
#   --keep          leave build/fresh/rootfs for inspection (chroot build/fresh/rootfs)
#   --suite NAME    Debian suite (default bookworm; or FRESH_SUITE)
#   --mirror URL    Debian mirror (default: the host's own apt sources; or FRESH_MIRROR)
#   --rebuild-base  build the cached base root again
# FRESH_DIR (default build/fresh) is where the base, the root and the logs go; FRESH_BASE_DIR
# (default FRESH_DIR) where the base tarball is kept.
# Needs root (debootstrap, chroot, mounts); installs debootstrap with apt-get when missing.
set -eu -o pipefail

usage() { sed -n '2,/^set -eu/{/^set -eu/d;s/^# \{0,1\}//;p}' "$0"; }
die() { echo "test_fresh: $*" >&2; exit 2; }
say() { echo "test_fresh: $*"; }

here=$(cd "$(dirname "$0")" && pwd)
repo=$(git -C "$here" rev-parse --show-toplevel 2>/dev/null) || die "not inside a git clone"
suite=${FRESH_SUITE:-bookworm}
mirror=${FRESH_MIRROR:-}
dir=${FRESH_DIR:-$repo/build/fresh}
keep=0
rebuild=0
while [ $# -gt 0 ]; do
	case $1 in
	--keep) keep=1 ;;
	--suite) [ $# -ge 2 ] || die "--suite needs a name"; suite=$2; shift ;;
	--suite=*) suite=${1#*=} ;;
	--mirror) [ $# -ge 2 ] || die "--mirror needs a URL"; mirror=$2; shift ;;
	--mirror=*) mirror=${1#*=} ;;
	--rebuild-base) rebuild=1 ;;
	-h | --help) usage; exit 0 ;;
	*) die "unknown argument '$1' (see --help)" ;;
	esac
	shift
done
[ "$(id -u)" = 0 ] || die "needs root (debootstrap, chroot and mounts); run it with sudo"
case $dir in /*) ;; *) dir=$PWD/$dir ;; esac

# Every mount this script makes lives in a private mount namespace: the host never sees them,
# so nothing can be left mounted on the host (a killed run included), and `rm -rf build`
# cannot reach through build/fresh/rootfs/dev into the host's /dev. The trap below unmounts
# them in any case.
if [ "${FRESH_IN_NS:-}" != 1 ]; then
	if unshare --mount --propagation private true 2>/dev/null; then
		args=(--suite "$suite")
		[ -z "$mirror" ] || args+=(--mirror "$mirror")
		[ $keep = 0 ] || args+=(--keep)
		[ $rebuild = 0 ] || args+=(--rebuild-base)
		FRESH_IN_NS=1 exec unshare --mount --propagation private -- bash "$0" "${args[@]}"
	fi
	say "note: unshare --mount is unavailable; mounts are made on the host (unmounted on exit)"
fi

mkdir -p "$dir"
exec 9>"$dir/lock"
flock -n 9 || die "another test_fresh.sh is running on $dir"

now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }
t_start=$(now)

# ---- mounts: undone by unmount_under (deepest first) ----------------------------------------
# Mount points at or below $1, as /proc/self/mounts lists them (octal escapes decoded).
mounts_under() {
	local d=$1
	awk -v d="$d" '{ m = $2; gsub(/\\040/, " ", m); if (m == d || index(m, d "/") == 1) print m }' \
		/proc/self/mounts | sort -r
}
unmount_under() {
	local m
	for m in $(mounts_under "$1"); do
		umount "$m" 2>/dev/null || umount -l "$m" 2>/dev/null || say "could not unmount $m"
	done
}
# Processes whose root is inside $1 (a make still running there after an interrupt): started
# by this script, so it ends them (TERM, then KILL after 5 s) before unmounting.
pids_inside() {
	local root=$1 p r
	for p in /proc/[0-9]*; do
		r=$(readlink "$p/root" 2>/dev/null) || continue
		case $r in "$root" | "$root"/*) echo "${p#/proc/}" ;; esac
	done
}
kill_inside() {
	local pids
	pids=$(pids_inside "$1")
	[ -n "$pids" ] || return 0
	say "ending what still runs in the root: ${pids//$'\n'/ }"
	# shellcheck disable=SC2086 # one word per process id
	kill -TERM $pids 2>/dev/null || true
	for _ in 1 2 3 4 5 6 7 8 9 10; do
		sleep 0.5
		pids=$(pids_inside "$1")
		[ -n "$pids" ] || return 0
	done
	# shellcheck disable=SC2086
	kill -KILL $pids 2>/dev/null || true
	sleep 0.5
}
# rm -rf, refused while anything is mounted below the folder; never crosses a file system.
remove_tree() {
	local d=$1
	[ -e "$d" ] || return 0
	unmount_under "$d"
	[ -z "$(mounts_under "$d")" ] || die "still mounted below $d; not removing it"
	rm -rf --one-file-system "$d"
}

root=$dir/rootfs
cleanup() {
	local rc=$?
	trap - EXIT INT TERM
	if [ -d "$root" ]; then
		kill_inside "$root"
		unmount_under "$root"
		if [ "$keep" = 1 ]; then
			say "kept $root (chroot $root /bin/bash)"
		else
			remove_tree "$root" || true
		fi
	fi
	unmount_under "$dir/base.tmp"
	remove_tree "$dir/base.tmp" || true
	exit "$rc"
}
trap cleanup EXIT
trap 'say "interrupted"; exit 130' INT TERM

# ---- the host's apt sources: "URI SUITE COMPONENTS..." lines ------------------------------
host_sources() {
	local f
	for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
		[ -f "$f" ] || continue
		awk '$1 == "deb" {
			i = 2
			if ($i ~ /^\[/) { while (i <= NF && $i !~ /\]$/) i++; i++ }
			line = $i " " $(i + 1)
			for (j = i + 2; j <= NF && $j !~ /^#/; j++) line = line " " $j
			print line
		}' "$f"
	done
	for f in /etc/apt/sources.list.d/*.sources; do
		[ -f "$f" ] || continue
		awk 'function flush(  n, m, a, b, U, S) {
			if (types ~ /(^| )deb( |$)/ && tolower(enabled) != "no") {
				n = split(uris, U, /[ \t]+/); m = split(suites, S, /[ \t]+/)
				for (a = 1; a <= n; a++) for (b = 1; b <= m; b++)
					if (U[a] != "" && S[b] != "") print U[a], S[b], comps
			}
			types = uris = suites = comps = enabled = key = ""
		}
		/^#/ { next }
		/^[ \t]*$/ { flush(); next }
		/^[ \t]/ { v = $0; sub(/^[ \t]+/, "", v)
			if (key == "uris") uris = uris " " v; else if (key == "suites") suites = suites " " v
			else if (key == "components") comps = comps " " v
			next }
		{ k = tolower($0); sub(/:.*/, "", k); v = $0; sub(/^[^:]*:[ \t]*/, "", v); key = k
			if (k == "types") types = v; else if (k == "uris") uris = v
			else if (k == "suites") suites = v; else if (k == "components") comps = v
			else if (k == "enabled") enabled = v }
		END { flush() }' "$f"
	done
}
sources=$(host_sources)
if [ -z "$mirror" ]; then
	# the host's entry for this suite; else the host's main Debian archive (not -security)
	mirror=$(printf '%s\n' "$sources" | awk -v s="$suite" '$2 == s { print $1; exit }')
	[ -n "$mirror" ] || mirror=$(printf '%s\n' "$sources" |
		awk '$2 !~ /-security$/ && $2 !~ /-updates$/ && $1 ~ /debian\/?$/ { print $1; exit }')
	[ -n "$mirror" ] || die "no Debian mirror in the host's /etc/apt sources; give --mirror URL"
fi
mirror=${mirror%/}
# The chroot's sources: the host's entries for SUITE, SUITE-updates and SUITE-security, as a
# fresh install of that suite has them; the mirror alone when the host has none of them.
chroot_sources=$(printf '%s\n' "$sources" | awk -v s="$suite" \
	'$2 == s || $2 == s "-updates" || $2 == s "-security" {
		c = ""; for (i = 3; i <= NF; i++) c = c " " $i; if (c == "") c = " main"
		l = "deb " $1 " " $2 c; if (!(l in seen)) { seen[l] = 1; print l } }')
[ -n "$chroot_sources" ] || chroot_sources="deb $mirror $suite main"

# Network settings of this host that apt, pip and wget inside need to reach the same mirrors
# (a proxy, date checks of a snapshot mirror); nothing about packages.
apt_net_conf() {
	apt-config dump 2>/dev/null | grep -E '^Acquire::(([a-z]+::)?Proxy|Check-Valid-Until|Check-Date|[a-z]+::Proxy::)' || true
}
proxy_env=()
for v in http_proxy https_proxy ftp_proxy no_proxy HTTP_PROXY HTTPS_PROXY FTP_PROXY NO_PROXY; do
	[ -n "${!v:-}" ] && proxy_env+=("$v=${!v}")
done
pip_env=()
while IFS='=' read -r k _; do
	case $k in PIP_*) pip_env+=("$k=${!k}") ;; esac
done < <(env)

# ---- 1. the base root, once ----------------------------------------------------------------
arch=$(dpkg --print-architecture)
# FRESH_BASE_DIR: where the base tarball is kept (default FRESH_DIR); .ci/run keeps it outside
# the clone, so that a later CI run on the same machine reuses it
base_dir=${FRESH_BASE_DIR:-$dir}
mkdir -p "$base_dir"
base=$base_dir/base-$suite-$arch.tar
base_id="suite=$suite arch=$arch variant=minbase mirror=$mirror"
t0=$(now)
if [ $rebuild = 1 ] || [ ! -s "$base" ] || [ "$(cat "$base.id" 2>/dev/null)" != "$base_id" ]; then
	if ! command -v debootstrap >/dev/null 2>&1; then
		say "installing debootstrap (apt-get)"
		DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null 2>&1 ||
			{ apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null; } ||
			die "could not install debootstrap"
	fi
	say "building the base root: debootstrap --variant=minbase $suite $mirror (log: $dir/debootstrap.log)"
	remove_tree "$dir/base.tmp"
	rm -f "$base" "$base.id"
	if ! env "${proxy_env[@]}" debootstrap --variant=minbase --arch="$arch" "$suite" \
		"$dir/base.tmp" "$mirror" >"$dir/debootstrap.log" 2>&1; then
		tail -n 30 "$dir/debootstrap.log" >&2
		die "debootstrap failed (log: $dir/debootstrap.log)"
	fi
	unmount_under "$dir/base.tmp"
	tar -C "$dir/base.tmp" --numeric-owner --one-file-system -cf "$base.part" .
	mv "$base.part" "$base"
	echo "$base_id" >"$base.id"
	remove_tree "$dir/base.tmp"
	t_base=$(secs "$t0" "$(now)")
	say "base root built in ${t_base} s: $base ($(du -h "$base" | cut -f1))"
else
	say "base root cached: $base ($base_id)"
fi

# ---- 2. this run's root and a clean clone --------------------------------------------------
remove_tree "$root"
rm -f "$dir/prepare.log" "$dir/make-run.log" "$dir/make-test.log"
t0=$(now)
mkdir -p "$root"
tar -C "$root" --numeric-owner -xf "$base"
git clone -q --no-hardlinks "$repo" "$root/src/sph-run"
head=$(git -C "$root/src/sph-run" rev-parse HEAD)
say "root unpacked and ${head:0:7} cloned in $(secs "$t0" "$(now)") s"
printf '%s\n' "$chroot_sources" >"$root/etc/apt/sources.list"
rm -f "$root"/etc/apt/sources.list.d/*.list "$root"/etc/apt/sources.list.d/*.sources
apt_net_conf >"$root/etc/apt/apt.conf.d/99host-network"
[ -s "$root/etc/apt/apt.conf.d/99host-network" ] || rm -f "$root/etc/apt/apt.conf.d/99host-network"
cp -L /etc/resolv.conf "$root/etc/resolv.conf"
[ -s "$root/etc/hosts" ] || cp /etc/hosts "$root/etc/hosts"
# This host's own certificate authorities (a TLS-inspecting proxy's, say), where Debian's
# ca-certificates takes local ones: they count once the project has installed that package.
copied=()
if compgen -G "/usr/local/share/ca-certificates/*" >/dev/null; then
	mkdir -p "$root/usr/local/share/ca-certificates"
	cp -a /usr/local/share/ca-certificates/. "$root/usr/local/share/ca-certificates/"
	copied+=("local CAs (/usr/local/share/ca-certificates)")
fi
# This host's pip configuration (index, find-links, certificate file): files and PIP_* vars.
for f in /etc/pip.conf /etc/xdg/pip/pip.conf /root/.pip/pip.conf /root/.config/pip/pip.conf; do
	if [ -f "$f" ]; then
		mkdir -p "$root$(dirname "$f")"
		cp "$f" "$root$f"
		copied+=("$f")
	fi
done
for kv in "${pip_env[@]}"; do
	case $kv in
	PIP_FIND_LINKS=/* | PIP_FIND_LINKS=file:*)
		for p in ${kv#PIP_FIND_LINKS=}; do
			p=${p#file://}
			[ -d "$p" ] && mkdir -p "$root$p" && cp -a "$p/." "$root$p/"
		done ;;
	esac
done
[ ${#pip_env[@]} -eq 0 ] || copied+=("${pip_env[*]%%=*}")
[ ${#proxy_env[@]} -eq 0 ] || copied+=("${proxy_env[*]%%=*}")
[ ! -f "$root/etc/apt/apt.conf.d/99host-network" ] || copied+=("apt Acquire settings")
[ ${#copied[@]} -eq 0 ] || say "host network configuration copied in: ${copied[*]}"

mount -t proc proc "$root/proc"
mount -t sysfs sysfs "$root/sys"
mount --bind /dev "$root/dev"
mount --bind /dev/pts "$root/dev/pts"
[ ! -d "$root/dev/shm" ] || mount -t tmpfs -o mode=1777 tmpfs "$root/dev/shm"

# The long commands run in the background and are waited for: a signal to this script is then
# handled at once (bash runs a trap only when the foreground command has ended).
run_logged() { # run_logged LOG COMMAND: in_root COMMAND into LOG; its exit status
	in_root "$2" >"$1" 2>&1 &
	wait $!
}
in_root() { # in_root COMMAND: a login-like root shell in the clone, the host's env left out
	chroot "$root" /usr/bin/env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
		LANG=C.UTF-8 TERM=dumb "${proxy_env[@]}" "${pip_env[@]}" \
		/bin/sh -c "cd /src/sph-run && $1"
}

# ---- 3. what the README asks for before the two commands: make ------------------------------
prep=$dir/prepare.log
say "installing make (the README: apt-get install -y make; log: $prep)"
t0=$(now)
if ! run_logged "$prep" 'export DEBIAN_FRONTEND=noninteractive; apt-get update && apt-get install -y make'; then
	tail -n 30 "$prep" >&2
	die "apt-get install make failed in the fresh root (log: $prep)"
fi
say "make installed in $(secs "$t0" "$(now)") s"
# shellcheck disable=SC2016 # expanded in the root
missing=$(in_root 'for c in cc gcc pkg-config python3 h5diff; do command -v $c >/dev/null && echo $c; done; true')
[ -z "$missing" ] || die "the fresh root already has: $missing (not a fresh machine)"

# ---- 4. the two commands -------------------------------------------------------------------
pass=0
fail=0
times=""
for goal in run test; do
	log=$dir/make-$goal.log
	say "make $goal (log: $log)"
	t0=$(now)
	if run_logged "$log" "make $goal"; then rc=0; else rc=$?; fi
	t=$(secs "$t0" "$(now)")
	if [ $goal = run ] && [ $rc = 0 ] && [ ! -s "$root/src/sph-run/out/dam_break_2d/diagnostics.csv" ]; then
		echo "test_fresh: make run exited 0 but wrote no out/dam_break_2d/diagnostics.csv" >>"$log"
		rc=1
	fi
	times="$times${times:+, }make $goal ${t} s"
	if [ $rc = 0 ]; then
		pass=$((pass + 1))
		say "make $goal passed in ${t} s"
	else
		fail=$((fail + 1))
		say "make $goal FAILED (exit $rc) after ${t} s; the end of $log:"
		tail -n 40 "$log" | sed 's/^/    /'
	fi
done
say "commit $head, suite $suite: $times; total $(secs "$t_start" "$(now)") s"
echo "test_fresh: $pass passed, $fail failed"
[ $fail = 0 ]
