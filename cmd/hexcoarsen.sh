#!/bin/sh
# hexcoarsen - localized coarsening in one command: pillow, layout, predict, collapse, extract,
# smooth, as many direction passes as the target needs.  A stage like every other: the
# coarsened mesh on stdout (or -o FILE), the hexquality report on request (-v, --report, --json).
usage() {
	echo "usage: hexcoarsen (--box X0,Y0,Z0,X1,Y1,Z1 | --sphere CX,CY,CZ,R | --set NAME) [--ratio R]"
	echo "                  [--woodbury] [--passes N] [--along-boundary] [--fill] [--offset F]"
	echo "                  [--min-quality Q] [--layers N] [--no-check]"
	echo "                  [--report FILE] [--json FILE] [-v] [-o FILE] [FILE]"
}
prog=hexcoarsen
die() { echo "$prog: $2" >&2; exit "$1"; }
# say CMD...: CMD's output on stdout; a stdout that cannot take it (a full disk, a closed
# pipe) fails the run in one line, as the C tools do.  cat writes, and reports its errno.
say() {
	err=""
	{ err=$("$@" 2> /dev/null | cat 2>&1 >&3); } 2> /dev/null 3>&1 || die 1 "<stdout>: write error${err:+: ${err##*: }}"
}
# The stages are this script's siblings: find them beside it before anything on PATH.
case "$0" in */*) PATH="$(cd "$(dirname "$0")" && pwd):$PATH" ;; esac

select=""    # the hexpillow shrink-set option of the first pass (two words)
ratio=0.5    # --ratio R: target region coarsening
mode=--all   # --woodbury: greedy layout, no prediction
passes=8     # --passes N: at most N direction passes (one pillow each)
along=""     # --along-boundary: passed to hexpillow
fill=""      # --fill: passed to hexpillow
minq=""      # --min-quality Q: hexlayout look-ahead floor (8 candidates) and the pass floor
offset=""    # --offset F: passed to hexpillow (its default when not given)
check=1      # --no-check: no validity gates (input, every pass)
report=""    # --report FILE: the text report into FILE ("-": stdout)
json=""      # --json FILE: the JSON report into FILE ("-": stdout)
out=""       # -o FILE: the coarsened mesh into FILE (atomic) instead of stdout
verbose=""   # -v: one line per pass and the text report on stderr
layers=2     # --layers N: hexsmooth --layers after each pass, and the look-ahead's rings
pass=""      # the pass running (its stages' messages say which)
need() { [ "$2" -ge 2 ] || die 2 "$1 needs an argument"; }
while [ $# -gt 0 ]; do
	case "$1" in
	--box | --sphere | --set)
		need "$1" $#
		[ -z "$select" ] || die 2 "give one of --box, --sphere, --set"
		selopt=$1 selarg=$2 select=1; shift 2 ;;
	--ratio) need "$1" $#; ratio=$2; shift 2 ;;
	--passes) need "$1" $#; passes=$2; shift 2 ;;
	--woodbury) mode=--woodbury; shift ;;
	--along-boundary) along=--along-boundary; shift ;;
	--fill) fill=--fill; shift ;;
	--min-quality) need "$1" $#; minq=$2; shift 2 ;;
	--layers) need "$1" $#; layers=$2; shift 2 ;;
	--offset) need "$1" $#; offset=$2; shift 2 ;;
	--no-check) check=""; shift ;;
	--report) need "$1" $#; report=$2; shift 2 ;;
	--json) need "$1" $#; json=$2; shift 2 ;;
	-v) verbose=1; shift ;;
	-o) need "$1" $#; out=$2; shift 2 ;;
	-h | --help) say usage; exit 0 ;;
	--version) say echo "hexcoarsen $(hexlayout --version | cut -d' ' -f2)"; exit 0 ;;
	--) shift; break ;;
	-*) die 2 "unknown option '$1' (see $prog --help)" ;;
	*) break ;;
	esac
done
[ $# -le 1 ] || die 2 "unexpected operand '$2'"
[ -n "$select" ] || die 2 "give the region: --box, --sphere or --set"
case "$passes" in '' | *[!0-9]*) die 2 "bad passes '$passes'" ;; esac
[ "$passes" -ge 1 ] || die 2 "bad passes '$passes'"
case "$layers" in '' | *[!0-9]*) die 2 "bad layers '$layers'" ;; esac
awk -v r="$ratio" 'BEGIN { exit !(r ~ /^[0-9.eE+-]+$/ && r + 0 > 0 && r + 0 < 1) }' ||
	die 2 "bad ratio '$ratio' (want 0 < R < 1)"
[ -z "$minq" ] || awk -v q="$minq" 'BEGIN { exit !(q ~ /^[0-9.eE+-]+$/ && q + 0 <= 1) }' ||
	die 2 "bad min-quality '$minq' (want a number up to 1)"
[ -z "$out" ] || [ "$out" != - ] || out=""
in=${1:--}
[ "$in" = - ] || [ -r "$in" ] || die 1 "$in: cannot read"
name=$in
[ "$in" != - ] || name="<stdin>"
# The name as a sed replacement (|, & and \ are special there).
sedname=$(printf '%s\n' "$name" | sed 's/[|&\\]/\\&/g')

tmp=$(mktemp -d) || die 1 "cannot make a temporary directory"
# Temporary files go on every exit, a signal included (the EXIT trap runs on exit).
trap 'rm -rf "$tmp"' EXIT
trap 'exit 129' HUP
trap 'exit 130' INT
trap 'exit 143' TERM

# A stage's one-line message, told as this tool's: the first stage reads the input as it
# is, so its locations name the input; a later stage's message says which pass and stage it
# comes from (its ids are those of that pass's pillowed mesh), "hexcoarsen: FILE: pass 1,
# hexlayout: ...".  The failing stage's message is the last line (hexpillow may have said
# before it how it classified the boundary or adjusted the region).
fail() {
	tail -n 1 "$tmp/err" | sed -e "s|^hexpillow: <stdin>|$prog: $sedname|" -e t \
		-e "s|^\(hex[a-z]*\): <stdin>: |$prog: $sedname: ${pass:+pass $pass, }\1: |" -e t -e "s|^|$prog: |" >&2
	exit 1
}
# jnum KEY FILE: a number of hexquality --json; jmin FILE: the minimum scaled Jacobian.
jnum() { sed -n "s/.*\"$1\": *\([-0-9.eE+]*\).*/\1/p" "$2"; }
jmin() { sed -n 's/.*"scaled_jacobian": {"min": \([-0-9.eE+]*\),.*/\1/p' "$1"; }

cat -- "$in" > "$tmp/mesh" || exit 1
# The input as given: each pass's result is judged against it (hexquality --check --since), so
# a defect the input has where no pass goes is kept, never one added.
cp "$tmp/mesh" "$tmp/input" || exit 1
nocheck=""
[ -n "$check" ] || nocheck=--no-check
# The first pass's pillow untangles folded hexes where it goes (a user's mesh whose inverted
# hexes lie in reach of the region), saying so; the result is judged against the input.
untangle=--untangle
[ -n "$check" ] || untangle=""
# The quality a coarsening promises by default: the minimum scaled Jacobian stays at least
# min(0.3, the input's) (issue 8's done-when), --min-quality's default.  A pass that falls
# below it is run again from its layout with the look-ahead (which ranks layouts by the
# quality of their carried-out and smoothed pass; it costs several passes, so only then), and
# rolled back if that falls below it too.  With --no-check there is no floor unless
# --min-quality is given: the user takes the result as it comes.
auto=""
[ -n "$minq" ] || [ -z "$check" ] || auto=1
look=""
[ -z "$minq" ] || [ "$mode" != --all ] || look="--lookahead 8 --min-quality $minq"
# The pass floor: no pass may leave the minimum scaled Jacobian below --min-quality, or below
# the input's own minimum when that is lower already (a pass cannot raise what it leaves alone).
# Set once the first pass has read the input (a bad input is its stages' to name).
floor=""
set_floor() {
	hexquality --json < "$tmp/input" > "$tmp/q0" 2> "$tmp/err" || fail
	m0=$(jmin "$tmp/q0")
	[ -z "$auto" ] || minq=$(awk -v m="$m0" 'BEGIN { q = 0.3; if (m != "" && m + 0 < q) q = m + 0; printf "%.6g", q }')
	floor=$(awk -v q="$minq" -v m="$m0" 'BEGIN { print (m != "" && m + 0 < q + 0) ? m : q }')
}
# from_layout LOOK: the pass from its layout on (LOOK: hexlayout's look-ahead options), the
# pillowed $tmp/p into $tmp/next.  Its collapse and extraction run without their gates: a
# collapse may fold hexes that the extraction and the smoothing (--untangle) of the same pass
# unfold; the pass's result is what is checked (judge).
from_layout() {
	hexlayout $mode $1 --smooth-layers "$layers" --ratio "$ratio" --no-check < "$tmp/p" > "$tmp/l" &&
		{ [ "$pass" -eq 1 ] || grep -q '^@collapse' "$tmp/l"; } &&
		if [ "$mode" = --all ]; then hexpredict --no-check < "$tmp/l" > "$tmp/q"; else mv "$tmp/l" "$tmp/q"; fi &&
		hexcollapse --no-check < "$tmp/q" > "$tmp/c" && hexextract --no-check < "$tmp/c" > "$tmp/e" &&
		hexsmooth ${check:+--untangle} $nocheck --layers "$layers" < "$tmp/e" > "$tmp/next"
}
# judge: why the pass's result must be rolled back (empty: it stands); low=1 when for the floor.
judge() {
	why="" low=""
	[ -n "$floor" ] || [ -z "$minq$auto" ] || set_floor
	if [ -n "$check" ] && ! hexquality --check --since "$tmp/input" "$tmp/next" 2> "$tmp/err"; then
		why=$(sed 's/^hexquality: [^:]*: //' "$tmp/err" | head -n 1)
	elif [ -n "$floor" ]; then
		hexquality --json "$tmp/next" > "$tmp/qn" 2> "$tmp/err" || fail
		mn=$(jmin "$tmp/qn")
		awk -v m="$mn" -v f="$floor" 'BEGIN { exit !(m + 0 < f + 0) }' && low=1 &&
			why="with a minimum scaled Jacobian of $(awk -v m="$mn" 'BEGIN { printf "%.3f", m }'), below the floor $floor (--min-quality)"
	fi
}
# attempt HEXPILLOW-OPTION...: one pass, pillow to judgement; 0 when its result stands (in
# $tmp/next), 1 when a stage after the pillow failed (its message last in $tmp/err), 3 when
# the pillow did, 2 when rolled back ($why).  What hexpillow said is in $tmp/perr.
attempt() {
	if ! hexpillow "$@" $along $fill ${offset:+--offset "$offset"} $nocheck $untangle < "$tmp/mesh" > "$tmp/p" 2> "$tmp/perr"; then
		cp "$tmp/perr" "$tmp/err"
		return 3
	fi
	# A shaped set some earlier size gave already (closures of prefixes of one order are nested,
	# so the same size is the same set) has had its layout: 4, skipped.
	if [ "$pass" -eq 1 ]; then
		key=$(sed -n 's/^hexpillow: <stdin>: \(shaped\|adjusted\) the region[^:]*: //p' "$tmp/perr" | tr '\n' ' ')
		if [ -n "$key" ]; then
			grep -qxF -- "$key" "$tmp/seen" 2> /dev/null && return 4
			printf '%s\n' "$key" >> "$tmp/seen"
		fi
		# another size's set must stay about the size asked: 0.6-1.5 times the selection's
		case "$*" in *--size*)
			echo "$key" | awk '$2 == "->" && $1 > 0 && ($3 > 1.5 * $1 || $3 < 0.6 * $1) { exit 1 }' || return 4 ;;
		esac
	fi
	from_layout "$look" 2> "$tmp/err" || return 1
	judge
	if [ -n "$low" ] && [ -n "$auto" ] && [ "$mode" = --all ]; then
		[ -z "$verbose" ] || echo "$prog: pass $pass: $why; again with the look-ahead" >&2
		from_layout "--lookahead 8 --min-quality $minq" 2> "$tmp/err" && judge
	fi
	[ -z "$why" ] || return 2
}
# coarsen SIZE: the passes from the input, the first pass's set shaped at SIZE times the
# selection's size (1: as hexpillow shapes it); the result in $tmp/mesh, its region
# coarsening in $got, what the first pass's hexpillow said in $tmp/perr1.  0: a result; else
# the first pass failed: 1 a stage after the pillow, 3 the pillow (the message last in
# $tmp/err), 2 rolled back ($why), 4 skipped (the same shaped set as an earlier size, or
# one outside 0.6-1.5 times the selection's size).
coarsen() {
	cp "$tmp/start" "$tmp/mesh" || exit 1
	zopt=""
	[ "$1" = 1 ] || zopt="--size $1"
	pass=1 got=0
	# shellcheck disable=SC2086 # $zopt is an option and its value, or nothing
	set -- "$selopt" "$selarg" $zopt
	while [ "$pass" -le "$passes" ]; do
		attempt "$@"
		st=$?
		[ "$pass" -gt 1 ] || [ "$st" -eq 3 ] || cp "$tmp/perr" "$tmp/perr1"
		if [ "$st" -ne 0 ]; then
			# The first pass must succeed; a later pass that cannot pillow, find or carry out
			# a layout, or is rolled back, leaves the previous pass's mesh as the result (its
			# reason on stderr with -v).
			[ "$pass" -gt 1 ] || return "$st"
			if [ -n "$verbose" ]; then
				if [ "$st" -eq 2 ]; then
					echo "$prog: pass $pass rolled back: $why" >&2
				else
					sed "s/^/$prog: pass $pass stopped: /" "$tmp/err" >&2
				fi
			fi
			break
		fi
		mv "$tmp/next" "$tmp/mesh"
		hexquality --json "$tmp/mesh" > "$tmp/qj" 2> "$tmp/err" || fail
		got=$(jnum region_coarsening "$tmp/qj")
		[ -z "$verbose" ] || printf '%s: pass %s: region coarsening %s\n' "$prog" "$pass" \
			"$(awk -v x="$got" 'BEGIN { printf "%.1f%%", 100 * x }')" >&2
		# Done when within half a point of the target.
		awk -v a="$got" -v t="$ratio" 'BEGIN { exit !(a + 0.005 >= t) }' && break
		pass=$((pass + 1))
		set -- --set region
	done
	return 0
}
# The shaped set fixes which pillow columns a layout can pair, and a slightly smaller or
# larger one often lets the layouts remove more than the pillow adds where the first does
# not.  So when the coarsening with the set hexpillow shapes fails, or falls short of half
# the target (the least the done-when of issue 8 accepts), it is run again with the set
# shaped at 0.8, 1.25, 0.7 and 1.5 times the selection's size (around the same centre),
# until one reaches half the target; the result with the most region coarsening is kept,
# and one line says which set and why the first was not.  Not when hexpillow refuses the
# selection itself (the user's to change; it tries smaller shaped sets itself already).
# When none gives a result, the first refusal is reported.
sizes=1
case "$selopt" in --box | --sphere) [ -n "$fill" ] || sizes="1 0.8 1.25 0.7 1.5" ;; esac
first="" why1="" bestz="" bestgot="" r1="" besta="" angle=""
cp "$tmp/input" "$tmp/start" || exit 1
# try_sizes: the coarsening at each size from $tmp/start (the boundary classified at $angle
# degrees, or as the input says or hexpillow classifies it when empty); the best so far in
# $tmp/best ($bestz, $bestgot, $besta), the first refusal in $first, $why1, $tmp/err1.
try_sizes() {
rm -f "$tmp/seen"
for z in $sizes; do
	coarsen "$z"
	st=$?
	if [ -n "$verbose" ] && [ "$sizes" != 1 ]; then
		case $st in
		0) echo "$prog: the region shaped at ${z}x the selection's size: region coarsening $(awk -v x="$got" 'BEGIN { printf "%.1f%%", 100 * x }')" ;;
		2) echo "$prog: the region shaped at ${z}x the selection's size: pass 1 rolled back: $why" ;;
		4) echo "$prog: the region shaped at ${z}x the selection's size: skipped (the set of an earlier size, or not 0.6-1.5 times the selection's)" ;;
		*) echo "$prog: the region shaped at ${z}x the selection's size: $(tail -n 1 "$tmp/err" | sed -e 's/^\(hex[a-z]*\): <stdin>: /\1: /' | cut -d';' -f1)" ;;
		esac >&2
	fi
	if [ "$st" -eq 0 ]; then
		if [ -z "$bestz" ] || awk -v a="$got" -v b="$bestgot" 'BEGIN { exit !(a + 0 > b + 0) }'; then
			bestz=$z bestgot=$got besta=$angle
			cp "$tmp/mesh" "$tmp/best" && cp "$tmp/perr1" "$tmp/bestperr" || exit 1
		fi
		[ "$z" != 1 ] || r1="region coarsening $(awk -v x="$got" 'BEGIN { printf "%.1f%%", 100 * x }'), short of half the target"
		awk -v a="$got" -v t="$ratio" 'BEGIN { exit !(a + 0 >= t / 2) }' && break
		continue
	fi
	[ "$st" -ne 4 ] || continue
	if [ -z "$first" ]; then
		first=$st why1=$why
		cp "$tmp/err" "$tmp/err1" || exit 1
		[ "$st" -eq 3 ] || cp "$tmp/perr1" "$tmp/notes" || exit 1
	fi
	if [ "$z" = 1 ]; then
		r1=$why
		[ "$st" -eq 2 ] || r1=$(tail -n 1 "$tmp/err" | sed -e 's/^\(hex[a-z]*\): <stdin>: /\1: /' | cut -d';' -f1)
	fi
	[ "$z" != 1 ] || [ "$st" -ne 3 ] || break
done
}
try_sizes
# A mesh without a geometry section has its boundary classified by hexclassify's default
# feature angle (30 degrees), a guess: on a coarse mesh of a smooth free-form shape it makes
# creases of the facets between neighbouring boundary quads (the HexDom fertility: 118 curves
# and 264 vertices), and a collapse may not merge nodes of two different curves, so every
# layout that removes more than the pillow adds can be refused for them.  When no size gives
# half the target then, the whole is tried again with the boundary classified at 45 degrees
# (its creases of 45 degrees or more stay), and one line says so when that result is kept.
# Not when the first refusal is the pillow's (the selection is the user's to change).
if ! hexinfo "$tmp/input" 2> /dev/null | grep -q '^ *@geometry ' && [ "${first:-0}" -ne 3 ] &&
	{ [ -z "$bestz" ] || awk -v a="$bestgot" -v t="$ratio" 'BEGIN { exit !(a + 0 < t / 2) }'; } &&
	hexclassify --angle 45 --force --no-check < "$tmp/input" > "$tmp/start" 2> /dev/null; then
	r30=$r1
	[ -z "$bestz" ] || r30="region coarsening $(awk -v x="$bestgot" 'BEGIN { printf "%.1f%%", 100 * x }')"
	angle=45
	[ -z "$verbose" ] || echo "$prog: no size reaches half the target with the boundary classified at 30 degrees; again at 45" >&2
	try_sizes
fi
pass=1
# What the stages said about the input (the classification they computed) is this tool's.
notes() {
	sed -n "s|^hexpillow: <stdin>: \(no geometry section: .*\)|$prog: $sedname: \1|p
		s|^hexpillow: <stdin>: \(left to the operation .*\)|$prog: $sedname: \1|p
		s|^hexpillow: <stdin>: \(untangled .*\)|$prog: $sedname: \1|p" "$1" >&2
}
if [ -z "$bestz" ]; then
	cp "$tmp/err1" "$tmp/err" || exit 1
	[ "$first" -ne 1 ] || fail
	[ "$first" -ne 3 ] || fail
	notes "$tmp/notes"
	die 1 "$name: pass 1 rolled back: it leaves the mesh $why1; nothing written"
fi
mv "$tmp/best" "$tmp/mesh" || exit 1
notes "$tmp/bestperr"
[ -z "$besta" ] || echo "$prog: $name: no geometry section: classified the boundary with a feature angle of $besta degrees (hexclassify --angle $besta; at its default 30: $r30)" >&2
# Which shaped set was kept, when not the first, and why the first was not (one line).
if [ "$bestz" != 1 ]; then
	shaped=$(sed -n "s/^hexpillow: <stdin>: shaped the region .*: \([0-9]*\) -> \([0-9]*\) hexes.*/\1 \2/p" "$tmp/bestperr")
	ratio_note=$(echo "$shaped" | awk 'NF == 2 && $1 > 0 { printf ", %d hexes, %.2fx the selection'"'"'s %d", $2, $2 / $1, $1 }')
	echo "$prog: $name: pass 1: the region shaped at ${bestz}x the selection's size$ratio_note (at 1x: $r1)" >&2
fi
pass="" # (a failure from here on is no pass's)
# Reports first (they can fail), then the mesh.
if [ -n "$report" ] || [ -n "$verbose" ]; then
	hexquality < "$tmp/mesh" > "$tmp/report" 2> "$tmp/err" || fail
fi
[ -z "$json" ] || hexquality --json < "$tmp/mesh" > "$tmp/json" 2> "$tmp/err" || fail
[ -z "$verbose" ] || cat "$tmp/report" >&2
# put SRC DEST: DEST "-" is stdout.  A regular file is written beside and renamed (atomic),
# keeping the old file's mode; a symbolic link is written through to its target; anything
# else that exists (a device, a fifo) is written directly, never replaced.
put() {
	if [ "$2" = - ]; then
		cat "$1" || die 1 "<stdout>: write error"
		return
	fi
	dest=$2
	[ ! -L "$dest" ] || dest=$(readlink -f -- "$dest") || die 1 "$2: cannot resolve the link"
	[ ! -d "$dest" ] || die 1 "$2: is a directory"
	if [ -e "$dest" ] && [ ! -f "$dest" ]; then
		cat "$1" > "$dest" || die 1 "$2: cannot write"
		return
	fi
	cp "$1" "$dest.tmp$$" 2> /dev/null &&
		{ [ ! -e "$dest" ] || chmod --reference="$dest" "$dest.tmp$$"; } &&
		mv -f "$dest.tmp$$" "$dest" 2> /dev/null || {
		rm -f "$dest.tmp$$"
		die 1 "$2: cannot write"
	}
}
[ -z "$report" ] || put "$tmp/report" "$report"
[ -z "$json" ] || put "$tmp/json" "$json"
if [ -n "$out" ]; then
	put "$tmp/mesh" "$out"
elif [ "$report" != - ] && [ "$json" != - ]; then
	put "$tmp/mesh" -
fi
