#!/bin/sh
# test_install.sh: make install and make uninstall (docs/install.md), as an HPC centre uses
# them: a staged install (DESTDIR + PREFIX) with its file list checked, the installed binary
# and tools run from an unrelated folder, the man page rendered, a reinstall over an "older
# version" whose manifest lists a file this one no longer ships, then uninstall, which must
# remove all of ours and nothing else. A second, unstaged install checks that the directories
# install created above PREFIX go too, and a crafted manifest that uninstall refuses it.
#
# Run by `make test-install` (which builds the binary and man page first); SPH_MAKE is the
# make to call, with the caller's variables (BUILD, BIN, ...) passed on through MAKEFLAGS.
set -u
MAKE=${SPH_MAKE:-make}
SRC=$(pwd)
T=$(mktemp -d "${TMPDIR:-/tmp}/sph-install-test-XXXXXX")
trap 'rm -rf "$T"' EXIT
pass=0 fail=0

ok() { pass=$((pass + 1)); echo "  ok   $1"; }
bad() { fail=$((fail + 1)); echo "  FAIL $1"; }
check() { # NAME CMD...: ok if CMD succeeds
	name=$1
	shift
	if "$@" >"$T/out" 2>&1; then ok "$name"; else bad "$name"; sed 's/^/       /' "$T/out"; fi
}
# files DIR: every file and link under DIR, relative, sorted
files() { (cd "$1" && find . ! -type d | sed 's:^\./::' | LC_ALL=C sort); }

echo "== tests/test_install.sh"
STAGE=$T/stage
PREFIX=/opt/apps/sph-run/9.9
ROOT=$STAGE$PREFIX
# Something of someone else's beside the tree, which nothing may touch.
mkdir -p "$STAGE/opt/apps/other/1.0"
echo keep >"$STAGE/opt/apps/other/1.0/notes.txt"

check "make install DESTDIR=... PREFIX=$PREFIX" \
	"$MAKE" --no-print-directory install DESTDIR="$STAGE" PREFIX="$PREFIX"

# The file list: what the source tree says should be there.
{
	printf '%s\n' bin/sph-run bin/sph share/man/man1/sph-run.1 \
		share/sph-run/install-manifest.txt share/sph-run/tools/sph \
		share/sph-run/tools/sphio.py share/sph-run/tools/requirements.txt \
		share/doc/sph-run/README.md
	for f in docs/*.md; do echo "share/doc/sph-run/${f#docs/}"; done
	find docs/img -type f ! -name '.*' ! -name '*~' | sed 's:^docs/:share/doc/sph-run/:'
	find configs -type f ! -name '.*' ! -name '*~' | sed 's:^:share/sph-run/:'
} | LC_ALL=C sort >"$T/want"
files "$ROOT" >"$T/got"
if diff "$T/want" "$T/got" >"$T/diff"; then
	ok "installed files are exactly the expected $(wc -l <"$T/want") files"
else
	bad "installed file list (< expected, > installed):"
	cat "$T/diff"
fi
M=$ROOT/share/sph-run/install-manifest.txt
sed -n 's/^f //p' "$M" | LC_ALL=C sort >"$T/listed"
if diff "$T/got" "$T/listed" >"$T/diff"; then ok "the manifest lists every installed file"; else
	bad "manifest vs installed files:"
	cat "$T/diff"
fi
if grep -qx 'd \.' "$M" && ! grep -q '^d \.\.' "$M"; then
	ok "staged: the manifest records PREFIX as created, nothing above it (the staging tree)"
else bad "staged: the manifest's directories:"; grep '^d ' "$M"; fi
modes=$(cd "$ROOT" && stat -c '%a %n' bin/sph-run bin/sph share/sph-run/tools/sph \
	share/sph-run/tools/sphio.py share/man/man1/sph-run.1 share/doc/sph-run/README.md | tr '\n' ' ')
if [ "$modes" = "755 bin/sph-run 755 bin/sph 755 share/sph-run/tools/sph 644 share/sph-run/tools/sphio.py 644 share/man/man1/sph-run.1 644 share/doc/sph-run/README.md " ]; then
	ok "modes: programs 755, data 644"
else bad "modes: $modes"; fi

# The installed programs, from a folder that is not the source tree.
mkdir -p "$T/work"
cd "$T/work" || exit 2
check "installed sph-run --help (from another folder)" "$ROOT/bin/sph-run" --help
grep -q "Exit codes:" "$T/out" && ok "--help lists the exit codes" || bad "--help: no 'Exit codes:'"
check "installed sph-run --version" "$ROOT/bin/sph-run" --version
cp "$ROOT/share/sph-run/configs/dam_break_2d.yaml" "$SRC/tests/data/tiny_dam_2d.yaml" .
check "a shipped config, copied out of share/sph-run/configs, validates (--check)" \
	"$ROOT/bin/sph-run" --check dam_break_2d.yaml
check "a shipped config runs (dam_break_2d, time.end=0.001)" "$ROOT/bin/sph-run" --quiet \
	--set time.end=0.001 --output "$T/work/out_dam" dam_break_2d.yaml
check "tests/data/tiny_dam_2d.yaml runs (time.end=0.001)" "$ROOT/bin/sph-run" --quiet \
	--set time.end=0.001 --output "$T/work/out_tiny" tiny_dam_2d.yaml
if [ -f out_tiny/snapshot_0000.h5 ] && [ -f out_tiny/diagnostics.csv ] &&
	[ -f out_dam/snapshots.xmf ]; then ok "the runs wrote snapshots, diagnostics and the XDMF file"
else bad "run output missing:"; ls -l out_tiny out_dam; fi
# bin/sph needs numpy, h5py and matplotlib: the build's venv (make venv) if there is one.
if [ -x "$SRC/build/venv/bin/python3" ]; then
	check "installed sph info (the Python tools, under the venv's python3)" \
		env PATH="$SRC/build/venv/bin:$PATH" "$ROOT/bin/sph" info out_tiny
	grep -q "snapshot" "$T/out" && ok "sph info describes the run" || bad "sph info: no snapshots"
	if [ -z "$(find "$ROOT" -name __pycache__)" ]; then ok "running sph wrote no __pycache__ into the tree"
	else bad "sph wrote bytecode into the installed tree"; fi
else
	echo "  skip sph info: no build/venv (make venv)"
fi
cd "$SRC" || exit 2

# The man page: renders, and with no warnings from whichever checker is here.
MAN=$ROOT/share/man/man1/sph-run.1
if command -v groff >/dev/null 2>&1; then
	if groff -man -Tutf8 -ww -z "$MAN" >"$T/out" 2>&1 && [ ! -s "$T/out" ]; then ok "man page: groff -man -ww, no warnings"
	else bad "man page: groff warnings:"; cat "$T/out"; fi
	groff -man -Tascii -P-cbou "$MAN" 2>/dev/null >"$T/man.txt"
	for s in NAME SYNOPSIS DESCRIPTION OPTIONS "EXIT STATUS" FILES "SEE ALSO"; do
		grep -qx "$s" "$T/man.txt" || bad "man page: no section $s"
	done
	grep -q -- "--restart FILE" "$T/man.txt" && grep -q "numerical failure" "$T/man.txt" &&
		ok "man page: the sections, options and exit codes of --help" ||
		bad "man page: an option or exit code of --help is missing"
else
	echo "  skip groff: not installed"
fi
if command -v mandoc >/dev/null 2>&1; then
	check "man page: mandoc -Tlint, no messages" mandoc -Tlint "$MAN"
else
	echo "  skip mandoc -Tlint: not installed (apt-get install mandoc)"
fi
if command -v man >/dev/null 2>&1 && man -l "$MAN" >/dev/null 2>&1; then
	MANWIDTH=80 man -l "$MAN" 2>&1 | grep -q "sph-run - Smoothed Particle Hydrodynamics" &&
		ok "man -l renders the page" || bad "man -l: no NAME line"
fi

# A reinstall over an "older version" that shipped a file this one does not: the manifest
# keeps it, so that uninstall removes it.
echo old >"$ROOT/share/sph-run/tools/retired.py"
echo "f share/sph-run/tools/retired.py" >>"$M"
check "reinstall over an existing install" \
	"$MAKE" --no-print-directory install DESTDIR="$STAGE" PREFIX="$PREFIX"
grep -qx "f share/sph-run/tools/retired.py" "$M" &&
	[ "$(grep -c '^f bin/sph-run$' "$M")" = 1 ] &&
	ok "reinstall: the manifest keeps the older version's file, no entry twice" ||
	bad "reinstall manifest"
# A file someone else put into the tree after the install.
echo mine >"$ROOT/share/doc/sph-run/site-notes.txt"

check "make uninstall DESTDIR=... PREFIX=$PREFIX" \
	"$MAKE" --no-print-directory uninstall DESTDIR="$STAGE" PREFIX="$PREFIX"
files "$STAGE" >"$T/left"
printf '%s\n' opt/apps/other/1.0/notes.txt "opt/apps/sph-run/9.9/share/doc/sph-run/site-notes.txt" \
	>"$T/want"
if diff "$T/want" "$T/left" >"$T/diff"; then
	ok "uninstall removed all of ours (the retired file too) and kept the others' two files"
else bad "files left after uninstall (< expected, > found):"; cat "$T/diff"; fi
dirs=$(cd "$STAGE" && find . -type d | LC_ALL=C sort | tr '\n' ' ')
want_dirs=". ./opt ./opt/apps ./opt/apps/other ./opt/apps/other/1.0 ./opt/apps/sph-run \
./opt/apps/sph-run/9.9 ./opt/apps/sph-run/9.9/share ./opt/apps/sph-run/9.9/share/doc \
./opt/apps/sph-run/9.9/share/doc/sph-run "
if [ "$dirs" = "$want_dirs" ]; then
	ok "uninstall removed the empty directories, kept those holding a file, and the staging tree"
else bad "directories left: $dirs"; fi
grep -q "^kept" "$T/out" && grep -q "share/doc/sph-run$" "$T/out" &&
	ok "uninstall says which directories it kept" || bad "uninstall did not report the kept directories"
check "uninstall again: refused (no manifest), exit non-zero" \
	sh -c "! $MAKE --no-print-directory uninstall DESTDIR='$STAGE' PREFIX='$PREFIX'"

# Unstaged, into a new tree: the directories install created above PREFIX go as well.
P2=$T/plain/apps/sph-run/1.0
mkdir -p "$T/plain"
check "make install PREFIX=<new tree> (no DESTDIR)" "$MAKE" --no-print-directory install PREFIX="$P2"
check "make uninstall PREFIX=<new tree>" "$MAKE" --no-print-directory uninstall PREFIX="$P2"
if [ -d "$T/plain" ] && [ -z "$(ls -A "$T/plain")" ]; then
	ok "unstaged uninstall removed every directory it had created, up to the existing one"
else bad "left under $T/plain:"; find "$T/plain"; fi

# A file there that is not ours is never overwritten (uninstall would then remove it).
P3=$T/shared
mkdir -p "$P3/bin"
echo "someone else's sph" >"$P3/bin/sph"
check "install refuses to overwrite a file it did not install (bin/sph), exit non-zero" \
	sh -c "! $MAKE --no-print-directory install PREFIX='$P3'"
[ "$(cat "$P3/bin/sph")" = "someone else's sph" ] && [ ! -e "$P3/bin/sph-run" ] &&
	[ ! -e "$P3/share" ] && ok "... and wrote nothing" || bad "a refused install wrote files"

# A manifest that leads out of PREFIX: uninstall refuses and removes nothing.
P4=$T/crafted
mkdir -p "$P4/share/sph-run" "$T/victim"
echo precious >"$T/victim/file"
echo precious >"$P4/mine"
printf '# sph-run install manifest\nf mine\nf ../victim/file\n' >"$P4/share/sph-run/install-manifest.txt"
check "uninstall refuses a manifest entry outside PREFIX, exit non-zero" \
	sh -c "! $MAKE --no-print-directory uninstall PREFIX='$P4'"
[ -f "$T/victim/file" ] && [ -f "$P4/mine" ] && ok "... and removed nothing" ||
	bad "a refused uninstall removed files"

echo "test_install: $pass passed, $fail failed"
[ "$fail" = 0 ]
