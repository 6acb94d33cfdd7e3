#!/bin/sh
# Install the system packages sph-run needs to build and test, when they are missing.
# As root it uses apt-get; otherwise it prints the exact command to run and fails.
# Called by `make run`, `make test` and .ci/run; does nothing when everything is present.
# --fuzz (make fuzz): also clang with libFuzzer and its OpenMP runtime (docs/development.md).
# --slurm (make test-slurm): also Slurm's daemons and client, and munge (docs/batch.md).
set -u
fuzz=0 slurm=0
for a in "$@"; do
	case $a in
	--fuzz) fuzz=1 ;;
	--slurm) slurm=1 ;;
	*) echo "tools/setup.sh: unknown option $a (--fuzz, --slurm)" >&2; exit 2 ;;
	esac
done

# package:probe pairs; a probe is a pkg-config module, or cmd:NAME for a program.
need=""
check() {
	pkg=$1 probe=$2
	case $probe in
	cmd:*) command -v "${probe#cmd:}" >/dev/null 2>&1 || need="$need $pkg" ;;
	*) pkg-config --exists "$probe" 2>/dev/null || need="$need $pkg" ;;
	esac
}

command -v pkg-config >/dev/null 2>&1 || need="$need pkg-config"
command -v gcc >/dev/null 2>&1 || need="$need gcc" # the Makefile's CC (cc may be clang)
command -v make >/dev/null 2>&1 || need="$need make"
check libhdf5-dev hdf5
check libyaml-dev yaml-0.1
check libcmocka-dev cmocka
check hdf5-tools cmd:h5diff
check python3 cmd:python3
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need="$need python3-venv"

# make fuzz: clang 14 (Debian 12's), its libFuzzer and sanitizer runtimes, its OpenMP. Each
# is probed by building with it, since the packages put them in version-numbered folders.
if [ $fuzz = 1 ]; then
	if ! command -v clang-14 >/dev/null 2>&1; then
		need="$need clang-14 libclang-rt-14-dev libomp-14-dev"
	else
		probe=$(mktemp -d) || exit 1
		echo 'int LLVMFuzzerTestOneInput(const char *d, unsigned long n) { return d && n; }' \
			>"$probe/f.c"
		clang-14 -fsanitize=fuzzer,address,undefined -o "$probe/f" "$probe/f.c" \
			>/dev/null 2>&1 || need="$need libclang-rt-14-dev"
		printf '#include <omp.h>\nint main(void) { return omp_get_max_threads() < 1; }\n' \
			>"$probe/o.c"
		clang-14 -fopenmp -o "$probe/o" "$probe/o.c" >/dev/null 2>&1 ||
			need="$need libomp-14-dev"
		rm -rf "$probe"
	fi
fi

# make test-slurm: a one-node Slurm cluster of its own (tests/test_slurm.sh).
if [ $slurm = 1 ]; then
	check slurmctld cmd:slurmctld
	check slurmd cmd:slurmd
	check slurm-client cmd:sbatch
	check munge cmd:munged
fi

[ -z "$need" ] && exit 0

echo "sph-run setup: missing packages:$need"
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
	export DEBIAN_FRONTEND=noninteractive
	apt-get update -qq && apt-get install -y -qq --no-install-recommends $need >/dev/null ||
		{ echo "sph-run setup: apt-get install$need failed" >&2; exit 1; }
	echo "sph-run setup: installed$need"
	exit 0
fi
echo "sph-run setup: please run, as root:" >&2
echo "    apt-get install -y$need" >&2
exit 1
