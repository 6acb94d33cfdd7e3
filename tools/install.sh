#!/bin/sh
# install.sh: what `make install` and `make uninstall` do (docs/install.md).
#
#   sh tools/install.sh install   --prefix P [--destdir D] --bin BIN --man PAGE [--version V]
#   sh tools/install.sh uninstall --prefix P [--destdir D]
#
# Run from the repository root. Files go to D/P (D empty unless staging): bin/sph-run,
# bin/sph (the Python tools' entry point), share/man/man1/sph-run.1, share/sph-run/tools/,
# share/sph-run/configs/, share/doc/sph-run/. The one list of what is installed is ship()
# below.
#
# Install writes D/P/share/sph-run/install-manifest.txt first, then the files: one line per
# file it installs ("f PATH") and per directory it creates ("d PATH"), paths relative to P,
# ".." for a directory above P. An earlier install's entries are kept (a reinstall over an
# older version adds; nothing is removed), so uninstall removes every file any install put
# there, also those a later version no longer ships. Install refuses to overwrite a file that
# the manifest does not list (another package's bin/sph, say), so that uninstall can never
# remove one.
#
# Uninstall removes exactly the files the manifest lists, then the directories it lists
# where they are empty (deepest first), then nothing else. A manifest entry that is absolute
# or leads out of P (a "..") makes it refuse, having removed nothing.
set -eu

die() {
	echo "sph-run install: error: $*" >&2
	exit 2
}

MANIFEST_REL=share/sph-run/install-manifest.txt
HEADER="# sph-run install manifest"

action=${1:-}
[ $# -gt 0 ] && shift
prefix="" destdir="" bin="" man="" version=unknown
while [ $# -gt 0 ]; do
	[ $# -ge 2 ] || die "$1 needs a value"
	case $1 in
	--prefix) prefix=$2 ;;
	--destdir) destdir=$2 ;;
	--bin) bin=$2 ;;
	--man) man=$2 ;;
	--version) version=$2 ;;
	*) die "unknown option $1" ;;
	esac
	shift 2
done

# PREFIX: absolute, no "." or ".." components (".." entries are resolved as text), no
# trailing or doubled slashes.
case $prefix in
/*) ;;
"") die "no PREFIX given (make install PREFIX=/opt/apps/sph-run/VERSION)" ;;
*) die "PREFIX must be an absolute path, not '$prefix'" ;;
esac
prefix=$(printf '%s\n' "$prefix" | sed 's://*:/:g; s:/$::')
case /$prefix/ in
*/./* | */../*) die "PREFIX must not contain '.' or '..' components: '$prefix'" ;;
esac
[ -n "$prefix" ] || die "PREFIX=/ is not supported (use /usr/local or /opt/...)"
if [ -n "$destdir" ]; then
	destdir=$(printf '%s\n' "$destdir" | sed 's://*:/:g; s:/$::')
	case $destdir in
	/*) ;;
	*) die "DESTDIR must be an absolute path, not '$destdir'" ;;
	esac
fi
root=$destdir$prefix
manifest=$root/$MANIFEST_REL

tmp=$(mktemp -d "${TMPDIR:-/tmp}/sph-install-XXXXXX")
trap 'rm -rf "$tmp"' EXIT

# check_entries FILE: every entry of a manifest well formed; dies naming the first that is not.
check_entries() {
	n=0
	while IFS= read -r line; do
		n=$((n + 1))
		case $line in
		"#"* | "") continue ;;
		"f "* | "d "*) p=${line#? } ;;
		*) die "$manifest:$n: not a manifest entry: '$line'" ;;
		esac
		case $line in
		"d ."*) # ".": PREFIX itself; "..", "../..": directories above it
			printf '%s\n' "$p" | grep -Eqx '\.|\.\.(/\.\.)*' && continue ;;
		esac
		case /$p/ in
		//* | */./* | */../* | *//*) die "$manifest:$n: a path outside PREFIX: '$p'" ;;
		esac
	done <"$1"
}

# path REL: the directory or file a manifest path names ("..": textual parent of root).
path() {
	case $1 in
	.) printf '%s\n' "$root" ;;
	..*)
		p=$root rest=$1
		while [ -n "$rest" ]; do
			p=$(dirname "$p")
			rest=${rest#..}
			rest=${rest#/}
		done
		printf '%s\n' "$p"
		;;
	*) printf '%s\n' "$root/$1" ;;
	esac
}

# The manifest there already: its entries, checked (an unreadable one stops everything).
old_entries() {
	: >"$tmp/old"
	[ -e "$manifest" ] || return 0
	head -n 1 "$manifest" | grep -qF "$HEADER" ||
		die "$manifest exists but is not an sph-run install manifest; not touching it"
	check_entries "$manifest"
	grep -E '^[fd] ' "$manifest" >"$tmp/old" || true
}

# ship: "MODE<tab>SOURCE<tab>DEST" for every file installed (DEST relative to PREFIX).
TAB=$(printf '\t')
ship() {
	printf '%s\t%s\t%s\n' 755 "$bin" bin/sph-run 755 "$tmp/sph" bin/sph \
		644 "$man" share/man/man1/sph-run.1 \
		755 tools/sph share/sph-run/tools/sph \
		644 tools/sphio.py share/sph-run/tools/sphio.py \
		644 tools/requirements.txt share/sph-run/tools/requirements.txt \
		644 README.md share/doc/sph-run/README.md
	for f in docs/*.md; do printf '644\t%s\tshare/doc/sph-run/%s\n' "$f" "${f#docs/}"; done
	# Every file of docs/img and configs, not editor leftovers (.*.swp, *~).
	find docs/img configs -type f ! -name '.*' ! -name '*~' | LC_ALL=C sort | while read -r f; do
		mode=644
		[ -x "$f" ] && mode=755
		case $f in
		docs/*) printf '%s\t%s\tshare/doc/sph-run/%s\n' $mode "$f" "${f#docs/}" ;;
		*) printf '%s\t%s\tshare/sph-run/%s\n' $mode "$f" "$f" ;;
		esac
	done
}

do_install() {
	[ -n "$bin" ] && [ -x "$bin" ] || die "no binary to install ('$bin'): run make install"
	[ -n "$man" ] && [ -f "$man" ] || die "no man page to install ('$man'): run make install"
	[ -f tools/sph ] && [ -d configs ] || die "run from the repository root"
	old_entries

	# bin/sph: finds the tools beside it, wherever the tree was installed or moved to.
	cat >"$tmp/sph" <<-'EOF'
		#!/bin/sh
		# sph: the sph-run postprocessing tools (share/sph-run/tools/sph; `sph --help`).
		# Installed by sph-run's make install. No bytecode caches are written into the tree.
		here=$(dirname "$(readlink -f "$0")")
		PYTHONDONTWRITEBYTECODE=1 exec "$here/../share/sph-run/tools/sph" "$@"
	EOF

	ship >"$tmp/ship"
	printf '644\t-\t%s\n' "$MANIFEST_REL" >>"$tmp/ship"
	while IFS=$TAB read -r mode src dst; do
		[ "$src" = - ] || [ -f "$src" ] || die "missing source file $src"
	done <"$tmp/ship"

	# A file there that no install of ours put there is refused, before anything is written.
	sed -n 's/^f //p' "$tmp/old" >"$tmp/old_files"
	: >"$tmp/foreign"
	while IFS=$TAB read -r mode src dst; do
		if [ -e "$root/$dst" ] || [ -L "$root/$dst" ]; then
			grep -Fxq -- "$dst" "$tmp/old_files" || echo "  $root/$dst" >>"$tmp/foreign"
		fi
	done <"$tmp/ship"
	if [ -s "$tmp/foreign" ]; then
		echo "sph-run install: error: these files exist and were not installed by sph-run:" >&2
		cat "$tmp/foreign" >&2
		die "nothing installed; move them away, or install to another PREFIX"
	fi

	# The directories this install creates: above PREFIX ("..", "../.."; not when staging into
	# DESTDIR, where they belong to the staging tree), PREFIX (".") and below it, parents first.
	: >"$tmp/newdirs"
	a=$root rel=.
	while [ ! -d "$a" ] && { [ "$rel" = . ] || [ -z "$destdir" ]; }; do
		[ -e "$a" ] && die "$a exists and is not a directory"
		echo "d $rel" >>"$tmp/up"
		a=$(dirname "$a")
		if [ "$rel" = . ]; then rel=..; else rel=../$rel; fi
	done
	[ -f "$tmp/up" ] && sort -r "$tmp/up" >>"$tmp/newdirs" # "../.." before ".." before "."
	while IFS=$TAB read -r mode src dst; do
		d=$(dirname "$dst")
		while [ "$d" != . ] && [ ! -d "$root/$d" ]; do
			echo "$d"
			d=$(dirname "$d")
		done
	done <"$tmp/ship" | LC_ALL=C sort -u | awk -F/ '{ print NF, $0 }' | sort -n -s -k1,1 |
		cut -d' ' -f2- | sed 's/^/d /' >>"$tmp/newdirs"

	# The manifest: the earlier entries that still exist, then the new ones.
	{
		echo "$HEADER: written by make install, read by make uninstall (docs/install.md)."
		echo "# f PATH: a file installed; d PATH: a directory install created (removed if empty)."
		echo "# Paths are relative to PREFIX=$prefix; '..' is the directory above it."
		echo "# Last install: sph-run $version."
		while read -r t p; do
			q=$(path "$p")
			if [ "$t" = d ] && [ -d "$q" ]; then echo "d $p"; fi
			if [ "$t" = f ] && { [ -e "$q" ] || [ -L "$q" ]; }; then echo "f $p"; fi
		done <"$tmp/old"
		cat "$tmp/newdirs"
		cut -f3 "$tmp/ship" | sed 's/^/f /'
	} | awk '!seen[$0]++' >"$tmp/manifest"
	install -m 644 -D "$tmp/manifest" "$manifest"

	n=0
	while IFS=$TAB read -r mode src dst; do
		[ "$src" = - ] && continue
		install -m "$mode" -D "$src" "$root/$dst"
		n=$((n + 1))
	done <"$tmp/ship"
	echo "sph-run $version: installed $((n + 1)) files under $root (list: $manifest)"
}

do_uninstall() {
	[ -f "$manifest" ] || die "no $manifest: nothing of sph-run is installed under $root"
	old_entries
	nf=0
	# Files first (the manifest itself last), then directories, deepest first.
	while read -r t p; do
		[ "$t" = f ] && [ "$p" != "$MANIFEST_REL" ] || continue
		q=$root/$p
		if [ -L "$q" ] || [ -f "$q" ]; then
			rm -f -- "$q"
			nf=$((nf + 1))
		elif [ -e "$q" ]; then
			echo "sph-run uninstall: $q is no longer a file; left in place" >&2
		fi
	done <"$tmp/old"
	rm -f -- "$manifest"
	nf=$((nf + 1))
	grep '^d ' "$tmp/old" | cut -c3- | awk '{ l[NR] = $0 } END { for (i = NR; i > 0; i--) print l[i] }' |
		while read -r p; do
			q=$(path "$p")
			[ -d "$q" ] || continue
			if rmdir -- "$q" 2>/dev/null; then echo "removed $q"; else echo "kept $q"; fi
		done >"$tmp/dirs"
	nd=$(grep -c '^removed ' "$tmp/dirs" || true)
	kept=$(sed -n 's/^kept /  /p' "$tmp/dirs")
	echo "sph-run: uninstalled $nf files and $nd directories from $root"
	if [ -n "$kept" ]; then
		echo "kept (they hold files sph-run did not install):"
		printf '%s\n' "$kept"
	fi
}

case $action in
install) do_install ;;
uninstall) do_uninstall ;;
*) die "usage: sh tools/install.sh install|uninstall --prefix P [--destdir D] ..." ;;
esac
