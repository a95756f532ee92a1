#!/bin/sh
# hexcoarsen - localized coarsening in one command: pillow, layout, predict, collapse, extract,
# smooth, as many direction passes as the target needs, then the hexquality report.
usage() {
	echo "usage: hexcoarsen (--box X0,Y0,Z0,X1,Y1,Z1 | --sphere CX,CY,CZ,R | --set NAME) [--ratio R]"
	echo "                  [--woodbury] [--passes N] [--along-boundary] [--offset F] [--min-quality Q]"
	echo "                  [--layers N]"
	echo "                  [--json] [-v] [-o FILE] [FILE]"
}
prog=hexcoarsen
die() { echo "$prog: $2" >&2; exit "$1"; }
# The stages are this script's siblings: find them beside it before anything on PATH.
case "$0" in */*) PATH="$(cd "$(dirname "$0")" && pwd):$PATH" ;; esac

select=""    # the hexpillow shrink-set option of the first pass
ratio=0.5    # --ratio R: target region coarsening
mode=--all   # --woodbury: greedy layout, no prediction
passes=8     # --passes N: at most N direction passes (one pillow each)
along=""     # --along-boundary: passed to hexpillow
minq=""      # --min-quality Q: hexlayout look-ahead quality floor (8 candidates)
offset=""    # --offset F: passed to hexpillow (its default when not given)
report=""    # --json: hexquality --json instead of the text report
out=""       # -o FILE: also keep the coarsened mesh
verbose=""   # -v: one line per pass on stderr
layers=2     # --layers N: hexsmooth --layers after each pass, and the look-ahead's rings
while [ $# -gt 0 ]; do
	case "$1" in
	--box | --sphere | --set)
		[ $# -ge 2 ] || die 2 "$1 needs an argument"
		[ -z "$select" ] || die 2 "give one of --box, --sphere, --set"
		select="$1 $2"; shift 2 ;;
	--ratio) [ $# -ge 2 ] || die 2 "--ratio needs an argument"; ratio=$2; shift 2 ;;
	--passes) [ $# -ge 2 ] || die 2 "--passes needs an argument"; passes=$2; shift 2 ;;
	--woodbury) mode=--woodbury; shift ;;
	--along-boundary) along=--along-boundary; shift ;;
	--min-quality) [ $# -ge 2 ] || die 2 "--min-quality needs an argument"; minq="--lookahead 8 --min-quality $2"; shift 2 ;;
	--layers) [ $# -ge 2 ] || die 2 "--layers needs an argument"; layers=$2; shift 2 ;;
	--offset) [ $# -ge 2 ] || die 2 "--offset needs an argument"; offset="--offset $2"; shift 2 ;;
	--json) report=--json; shift ;;
	-v) verbose=1; shift ;;
	-o) [ $# -ge 2 ] || die 2 "-o needs an argument"; out=$2; shift 2 ;;
	-h | --help) usage; exit 0 ;;
	--version) echo "hexcoarsen $(hexlayout --version | cut -d' ' -f2)"; exit 0 ;;
	--) shift; break ;;
	-*) die 2 "unknown option '$1'" ;;
	*) break ;;
	esac
done
[ $# -le 1 ] || die 2 "unexpected operand '$2'"
[ -n "$select" ] || die 2 "give the region: --box, --sphere or --set"
case "$passes" in '' | *[!0-9]*) die 2 "bad passes '$passes'" ;; esac
[ "$passes" -ge 1 ] || die 2 "bad passes '$passes'"
case "$layers" in '' | *[!0-9]*) die 2 "bad layers '$layers'" ;; esac
[ "$mode" = --all ] || minq=""
in=${1:--}
[ "$in" = - ] || [ -r "$in" ] || die 1 "$in: cannot read"
name=$in
[ "$in" != - ] || name="<stdin>"
# A stage's one-line message, told as this tool's: the first stage reads the input as it
# is, so its locations name the input; later stages' messages keep the stage's name.  The
# failing stage's message is the last line (hexpillow may have said before it how it
# classified the boundary or adjusted the region).
fail() {
	tail -n 1 "$tmp/err" | sed -e "s|^hexpillow: <stdin>|$prog: $name|" -e t -e "s|^|$prog: |" >&2
	exit 1
}

tmp=$(mktemp -d) || die 1 "cannot make a temporary directory"
trap 'rm -rf "$tmp"' EXIT
# Each stage reads the previous file; a failing stage has printed its own one-line message.
cat "$in" > "$tmp/mesh" || exit 1
pass=1
sel=$select
while [ "$pass" -le "$passes" ]; do
	if [ "$pass" -gt 1 ]; then
		# A later pass that cannot pillow, find or carry out a layout leaves the previous
		# pass's mesh as the result (its reason goes to stderr with -v only: see hexcoarsen(1)).
		{ hexpillow $sel $along $offset < "$tmp/mesh" > "$tmp/p" &&
			hexlayout $mode $minq --smooth-layers "$layers" --ratio "$ratio" < "$tmp/p" > "$tmp/l" &&
			grep -q '^@collapse' "$tmp/l" &&
			if [ "$mode" = --all ]; then hexpredict < "$tmp/l" > "$tmp/q"; else mv "$tmp/l" "$tmp/q"; fi &&
			hexcollapse < "$tmp/q" > "$tmp/c" && hexextract < "$tmp/c" > "$tmp/e" &&
			hexsmooth --layers "$layers" < "$tmp/e" > "$tmp/next"; } 2> "$tmp/err" || {
			[ -z "$verbose" ] || sed "s/^/$prog: pass $pass stopped: /" "$tmp/err" >&2
			break
		}
		mv "$tmp/next" "$tmp/mesh"
	else
		{ hexpillow $sel $along $offset < "$tmp/mesh" > "$tmp/p" &&
			hexlayout $mode $minq --smooth-layers "$layers" --ratio "$ratio" < "$tmp/p" > "$tmp/l" &&
			if [ "$mode" = --all ]; then hexpredict < "$tmp/l" > "$tmp/q"; else mv "$tmp/l" "$tmp/q"; fi &&
			hexcollapse < "$tmp/q" > "$tmp/c" && hexextract < "$tmp/c" > "$tmp/e" &&
			hexsmooth --layers "$layers" < "$tmp/e" > "$tmp/mesh"; } 2> "$tmp/err" || fail
	fi
	[ -z "$verbose" ] || echo "$prog: pass $pass: $(hexquality "$tmp/mesh" | grep 'Actual coarsening')" >&2
	rc=$(hexquality --json "$tmp/mesh" | sed -n 's/.*"region_coarsening": *\([0-9.eE+-]*\).*/\1/p')
	# Done when within half a point of the target.
	awk -v a="$rc" -v t="$ratio" 'BEGIN { exit !(a + 0.005 >= t) }' && break
	pass=$((pass + 1))
	sel="--set region"
done
hexquality $report < "$tmp/mesh" > "$tmp/report" 2> "$tmp/err" || fail
if [ -n "$out" ]; then cp "$tmp/mesh" "$out" || die 1 "$out: cannot write"; fi
cat "$tmp/report"
