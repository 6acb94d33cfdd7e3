#!/bin/sh
# tests/test_build.sh: the build reads pkg-config only after setup has installed the
# packages (issue 15: on a fresh machine the first `make run` compiled without HDF5's include
# path, because the Makefile expanded pkg-config when parsed, before tools/setup.sh ran).
#
# A stand-in pkg-config on PATH knows no module until a stand-in setup (SETUP=) has created
# its marker file; `make -n run` and `make -n test` must then show compile commands with the
# stand-in's flags. Nothing is compiled (-n) and the build folder is a temporary one.
set -u
cd "$(dirname "$0")/.."
# a make that runs this test passes its goals' variables down (SPH_SETUP_DONE=1 among them):
# these makes start afresh, as a user's would
unset MAKEFLAGS MFLAGS MAKELEVEL SPH_SETUP_DONE
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/bin"
cat >"$tmp/bin/pkg-config" <<'STUB'
#!/bin/sh
[ -f "$SPH_FAKE_MARK" ] || exit 1
case $1 in
--cflags) echo "-I/sph-fake-installed/include" ;;
--libs) echo "-lsph_fake_installed" ;;
esac
exit 0
STUB
chmod +x "$tmp/bin/pkg-config"
fail=0
pass=0
for goal in run test; do
	mark="$tmp/installed-$goal"
	out=$(PATH="$tmp/bin:$PATH" SPH_FAKE_MARK="$mark" make -n SETUP="touch $mark" \
		BUILD="$tmp/build-$goal" BIN_FROM="$tmp/bin-from" "$goal" 2>&1)
	if [ ! -f "$mark" ]; then
		echo "FAIL make $goal: the setup step did not run"
		fail=$((fail + 1))
	elif ! printf '%s\n' "$out" | grep -- '-c src/output.c' | grep -q -- '-I/sph-fake-installed/include'; then
		echo "FAIL make $goal: src/output.c compiled without the flags pkg-config gives after setup:"
		printf '%s\n' "$out" | grep -m1 -- '-c src/output.c'
		fail=$((fail + 1))
	else
		pass=$((pass + 1))
	fi
done
# Without setup a plain build must stop before compiling, saying what to run.
out=$(PATH="$tmp/bin:$PATH" SPH_FAKE_MARK="$tmp/never" make BUILD="$tmp/build-plain" \
	BIN_FROM="$tmp/bin-from" "$tmp/build-plain/cells.o" 2>&1)
if [ $? -ne 0 ] && printf '%s\n' "$out" | grep -q "make setup"; then
	pass=$((pass + 1))
else
	echo "FAIL plain make without the packages: no clear stop ($out)"
	fail=$((fail + 1))
fi
echo "test_build: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
