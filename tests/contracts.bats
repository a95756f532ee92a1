#!/usr/bin/env bats
# Cross-tool contracts, checked generically for every tool in bin/: --help equals the man page
# SYNOPSIS, --version, unknown options, the man page EXAMPLES run, the bad-input corpus, byte-
# identical output on a rerun, and unknown sections and history surviving every mesh writer.
bats_require_minimum_version 1.5.0
load test_helper

setup() { T="$BATS_TEST_TMPDIR"; S="$BATS_FILE_TMPDIR"; cd "$HEXKIT_ROOT"; }

# Every tool the build installs.
tools() { ls "$HEXKIT_ROOT/bin"; }
# Every tool that reads a mesh (all but the generator).
readers() { tools | grep -vx hexgen; }
# Arguments a tool needs to get past option checks on a plain box.
needs() { case "$1" in hexpillow | hexcoarsen) echo "--box 0,0,0,1,1,1" ;; esac; }
# except LIST: the tools on stdin not named in the space-separated LIST.
except() { grep -vxF -f <(printf '%s\n' $1) || true; }

# The man page SYNOPSIS as text (groff without overstrike, so no col(1); wide lines;
# whitespace folded) and the --help text.
synopsis() {
	groff -mandoc -Tascii -P-cbu -rLL=300n "$HEXKIT_ROOT/man/$1.1" 2>/dev/null |
		sed -n '/^SYNOPSIS/,/^DESCRIPTION/p' | sed '1d;$d' | tr -s ' \n' ' ' | sed 's/^ //; s/ $//'
}
helptext() { "$1" --help | sed 's/^usage: //' | tr -s ' \n' ' ' | sed 's/^ //; s/ $//'; }

check_help() {
	local t="$1" s h
	"$t" --help > /dev/null || { echo "$t --help: exit $?"; return 1; }
	s=$(synopsis "$t") h=$(helptext "$t")
	[ -n "$s" ] || { echo "$t: no SYNOPSIS in man/$t.1"; return 1; }
	[ "$s" = "$h" ] || { printf '%s --help differs from its SYNOPSIS\n man:  %s\n help: %s\n' "$t" "$s" "$h"; return 1; }
}

# TOOL ARGS...: exit 2, empty stdout, one stderr line "TOOL: ...".
check_usage_error() {
	local t="$1"
	run --separate-stderr "$@"
	[ "$status" -eq 2 ] || { echo "$*: exit $status, want 2"; return 1; }
	[ -z "$output" ] || { echo "$*: stdout not empty"; return 1; }
	[ "${#stderr_lines[@]}" -eq 1 ] || { printf '%s: want one stderr line, got:\n%s\n' "$*" "$stderr"; return 1; }
	case "$stderr" in "$t: "*) ;; *) echo "$*: stderr does not start with '$t: ': $stderr"; return 1 ;; esac
}

# The examples of a man page: DIR/N.sh for each .Dl line and each .Bd -literal block of the
# EXAMPLES section, roff escapes undone and a leading "$ " prompt removed.
extract_examples() {
	awk -v d="$2" '
	function unesc(s) {
		gsub(/\\-/, "-", s); gsub(/\\\*\(Gt/, ">", s); gsub(/\\\*\(Lt/, "<", s)
		gsub(/\\\(ba/, "|", s); gsub(/\\&/, "", s); gsub(/\\e/, "\\", s)
		sub(/^\$ /, "", s); return s
	}
	/^\.Sh EXAMPLES/ { on = 1; next }
	/^\.Sh / { on = 0 }
	!on { next }
	/^\.Dl / { n++; sub(/^\.Dl /, ""); f = sprintf("%s/%02d.sh", d, n); print unesc($0) > f; close(f); next }
	/^\.Bd -literal/ { n++; f = sprintf("%s/%02d.sh", d, n); inb = 1; next }
	/^\.Ed/ { if (inb) close(f); inb = 0; next }
	inb { print unesc($0) > f }' "$HEXKIT_ROOT/man/$1.1"
}

# Runs a tool's examples in order (later ones may use earlier output) in a scratch directory
# that has samples/ and, when the test meshes exist, data/.  Without the test meshes (or with
# NODATA=1: the test meshes' examples are a test of their own) an example reading data/ is
# left out, and so is every later one reading a file it would have written (named after -o
# or >).
check_examples() {
	local t="$1" dir="$T/ex-$1" n=0 f
	mkdir -p "$dir/run"
	: > "$dir/unwritten"
	extract_examples "$t" "$dir"
	ln -s "$HEXKIT_ROOT/samples" "$dir/run/samples"
	if [ -d "$DATA" ]; then ln -s "$DATA" "$dir/run/data"; fi
	for f in "$dir"/*.sh; do
		[ -e "$f" ] || break
		if { grep -q 'data/' "$f" && { [ -n "${NODATA:-}" ] || [ ! -d "$DATA/real" ]; }; } ||
			{ [ -s "$dir/unwritten" ] && grep -qwF -f "$dir/unwritten" "$f"; }; then
			echo "# $t: example left out (data/): $(cat "$f")"
			grep -oE '(-o|>) *[^ |;&<>]+' "$f" | sed -E 's/^(-o|>) *//' >> "$dir/unwritten"
			continue
		fi
		(cd "$dir/run" && sh -e "$f" > "$dir/out" 2>&1) ||
			{ printf '%s example failed:\n%s\n%s\n' "$t" "$(cat "$f")" "$(tail -n 5 "$dir/out")"; return 1; }
		n=$((n + 1))
	done
	[ "$n" -ge 1 ] || { echo "$t: no runnable EXAMPLES in man/$t.1"; return 1; }
}

# Every file of the bad-input corpus: non-zero exit, empty stdout, one stderr line
# "TOOL: tests/fixtures/bad/FILE..." (located in the input), and with -o FILE no FILE.
# A structural error (checked after parsing) must be the one EXPECT names, not another.
# (Plain redirections, not bats' run: some 900 runs.)  STRIDE=K: every Kth file only.
check_bad_input() {
	local t="$1" file msg want o=0 rc err extra i=0
	local -a errl
	"$t" --help | grep -q -- '-o FILE' && o=1
	extra=$(needs "$t")
	while IFS='	' read -r file msg; do
		i=$((i + 1))
		[ $(((i - 1) % ${STRIDE:-1})) -eq 0 ] || continue
		rc=0
		"$t" $extra "tests/fixtures/bad/$file" > "$T/$t.out" 2> "$T/$t.err" || rc=$?
		mapfile -t errl < "$T/$t.err"
		err="${errl[0]-}"
		[ "$rc" -ne 0 ] || { echo "$t $file: exit 0"; return 1; }
		[ ! -s "$T/$t.out" ] || { echo "$t $file: stdout not empty"; return 1; }
		[ "${#errl[@]}" -eq 1 ] || { printf '%s %s: want one stderr line, got:\n%s\n' "$t" "$file" "$(cat "$T/$t.err")"; return 1; }
		case "$err" in "$t: tests/fixtures/bad/$file"*) ;;
		*) echo "$t $file: stderr is not '$t: tests/fixtures/bad/$file...': $err"; return 1 ;; esac
		case "$msg" in ": node "* | ": hex "*)
			want="$t: tests/fixtures/bad/$file$msg"
			[ "$err" = "$want" ] || { echo "$t $file: got '$err', want '$want'"; return 1; } ;;
		esac
		[ "$o" -eq 1 ] || continue
		rm -f "$T/$t.hexmesh"
		rc=0
		"$t" $extra -o "$T/$t.hexmesh" "tests/fixtures/bad/$file" > "$T/$t.out" 2> "$T/$t.err" || rc=$?
		mapfile -t errl < "$T/$t.err"
		[ "$rc" -ne 0 ] || { echo "$t -o FILE $file: exit 0"; return 1; }
		[ ! -e "$T/$t.hexmesh" ] || { echo "$t -o FILE $file: FILE left behind"; return 1; }
		[ ! -s "$T/$t.out" ] && [ "${#errl[@]}" -eq 1 ] ||
			{ printf '%s -o FILE %s: want no stdout and one stderr line, got:\n%s\n' "$t" "$file" "$(cat "$T/$t.err")"; return 1; }
	done < tests/fixtures/bad/EXPECT
}

# check_bad_input, hexcoarsen on every fourth file only.
bad_input_short() { if [ "$1" = hexcoarsen ]; then STRIDE=4 check_bad_input "$1"; else check_bad_input "$1"; fi; }

# in_parallel FUNCTION TOOL...: FUNCTION TOOL for every tool, two at a time; the messages of
# the failures, and a failure if any failed.
in_parallel() {
	local fn="$1" t bad=0
	shift
	for t in "$@"; do
		( trap - DEBUG; "$fn" "$t" > "$T/$t.log" 2>&1 && rm "$T/$t.log" ) &
		[ "$(jobs -rp | wc -l)" -lt 2 ] || wait -n || true
	done
	wait
	for t in "$@"; do [ ! -e "$T/$t.log" ] || { cat "$T/$t.log"; bad=1; }; done
	return "$bad"
}

@test "every tool has a man page, every man page a tool" {
	for t in $(tools); do [ -f "man/$t.1" ] || { echo "no man/$t.1"; return 1; }; done
	for m in man/*.1; do [ -x "bin/$(basename "$m" .1)" ] || { echo "$m: no such tool"; return 1; }; done
	[ "$(tools | wc -l)" -ge 12 ]
}

@test "man pages: groff -ww and mandoc -Tlint (warnings and above) are clean" {
	for m in man/*.1 man/*.5; do
		run groff -mandoc -ww -z "$m"
		[ "$status" -eq 0 ] && [ -z "$output" ] || { echo "groff: $m: $output"; return 1; }
	done
	command -v mandoc > /dev/null || skip "mandoc not installed (apt-get install -y mandoc)"
	run mandoc -Tlint -W warning man/*.1 man/*.5
	[ "$status" -eq 0 ] && [ -z "$output" ] || { echo "$output"; return 1; }
}

@test "(a) --help exits 0 and equals the man page SYNOPSIS, for every tool" {
	for t in $(tools); do check_help "$t"; done
}

@test "(b) --version prints 'TOOL VERSION' (the library's version), for every tool" {
	v=$(sed -n 's/^#define HEX_VERSION "\(.*\)"/\1/p' libhex/hex.h)
	[ -n "$v" ]
	for t in $(tools); do
		run --separate-stderr "$t" --version
		[ "$status" -eq 0 ] && [ "$output" = "$t $v" ] && [ -z "$stderr" ] ||
			{ echo "$t --version: exit $status, '$output' '$stderr'"; return 1; }
	done
}

@test "(c) an unknown option exits 2 with one stderr line and empty stdout" {
	for t in $(tools); do
		check_usage_error "$t" --no-such-option
		check_usage_error "$t" -Z
	done
	check_usage_error hexgen box 2 2 2 --no-such-option
}

# hexcoarsen's and hexlayout's examples run whole coarsening pipelines on 16^3 boxes and the
# sample part (about a minute of CPU): a test of their own, skipped in make check (counted as
# a skip) and run in make check-full.  The examples that read the test meshes (data/) have a
# test of their own too, skipped when ../shared/data is absent; the others run always.
long_examples="hexcoarsen hexlayout"

@test "(d) every man page's EXAMPLES run, from a scratch directory with samples/ (but data/)" {
	NODATA=1 in_parallel check_examples $(tools | except "$long_examples")
}

@test "(d) the EXAMPLES that read the test meshes (data/) run" {
	[ -d "$DATA/real" ] || skip "no test meshes in $DATA"
	local t n=0
	for t in $(tools | except "$long_examples"); do
		grep -q 'data/' "man/$t.1" || continue
		check_examples "$t"
		n=$((n + 1))
	done
	[ "$n" -ge 1 ] || { echo "no man page has an example reading data/"; return 1; }
}

@test "(d) hexcoarsen's and hexlayout's EXAMPLES run (long: whole pipelines)" {
	long_test
	in_parallel check_examples $long_examples
}

# hexcoarsen is a shell pipeline (a temporary directory, hexpillow, the message rewritten:
# 0.1 CPU s a run, as much as all the other readers together): every fourth file here, every
# file in a test of its own in make check-full.
@test "(e) every file of the bad-input corpus fails cleanly in every mesh reader (hexcoarsen: every 4th)" {
	n=$(wc -l < tests/fixtures/bad/EXPECT)
	[ "$n" -eq "$(ls tests/fixtures/bad/*.hexmesh | wc -l)" ]
	in_parallel bad_input_short $(readers)
}

@test "(e) every file of the bad-input corpus fails cleanly in hexcoarsen (long: a pipeline a file)" {
	long_test
	in_parallel check_bad_input hexcoarsen
}

# The shared sample of (f) and (g), made once: a 12^3 box with a global unknown section, an unknown
# node-attached section holding each node's coordinates, and an unknown nodeid section naming
# the two opposite corners.
setup_file() {
	cd "$BATS_TEST_DIRNAME/.." && PATH="$PWD/bin:$PATH"
	local T="$BATS_FILE_TMPDIR"
	hexgen box 12 12 12 > "$T/base.hexmesh"
	local n
	n=$(awk '$1 == "@nodes" { print $4 }' "$T/base.hexmesh")
	{
		sed '$d' "$T/base.hexmesh"
		printf '@mydata - global 2 i32x3\n1 2 3\n4 5 6\n'
		echo "@mycoord - node $n f64x3"
		awk '/^@/ { on = ($1 == "@nodes"); next } on' "$T/base.hexmesh"
		printf '@mycorner - nodeid 1 i32x2\n1 %s\n@end\n' "$n"
	} > "$T/s0.hexmesh"
	hexpillow --box 2,2,2,10,10,10 "$T/s0.hexmesh" > "$T/pillowed.hexmesh"
	hexlayout --ratio 0.5 "$T/pillowed.hexmesh" > "$T/layout.hexmesh"
	hexpredict "$T/layout.hexmesh" > "$T/predicted.hexmesh"
	hexcollapse "$T/predicted.hexmesh" > "$T/collapsed.hexmesh"
}

# One command per tool (several for some), each reading the sample; stdout is compared.  The
# hexcoarsen lines and hexlayout --all (whole pipelines, a look-ahead over every candidate)
# run twice only in make check-full; the others, hexlayout's default search among them, always.
long_command() { case "$1" in "hexcoarsen "* | "hexlayout --all "*) return 0 ;; esac; return 1; }
commands() {
	cat <<-EOF
	hexgen box 5 4 3 --jitter 0.3 --seed 2
	hexgen cylinder --angular 6 --radial 2 --axial 3
	hexgen part --jitter 0.2 --seed 3
	hexgen blocks -b
	hexinfo --json --topology $T/s0.hexmesh
	hexconvert -b $T/s0.hexmesh
	hexconvert -q -t vtu $T/pillowed.hexmesh
	hexconvert -q -t msh $T/pillowed.hexmesh
	hexclassify --force $T/s0.hexmesh
	hexquality --json $T/collapsed.hexmesh
	hexquality --per-hex $T/pillowed.hexmesh
	hexpillow --box 2,2,2,10,10,10 $T/s0.hexmesh
	hexsmooth $T/pillowed.hexmesh
	hexlayout --ratio 0.5 $T/pillowed.hexmesh
	hexlayout --all --json $T/pillowed.hexmesh
	hexpredict $T/layout.hexmesh
	hexpredict --json $T/layout.hexmesh
	hexcollapse $T/predicted.hexmesh
	hexcollapse --quad 15,16,29,28 $T/s0.hexmesh
	hexextract $T/collapsed.hexmesh
	hexextract --edge 2,3 -b $T/s0.hexmesh
	hexcoarsen --box 2,2,2,10,10,10 --ratio 0.5 $T/s0.hexmesh
	hexcoarsen --box 2,2,2,10,10,10 --ratio 0.5 --json - $T/s0.hexmesh
	EOF
}

# twice CMD...: each command run twice gives the same, non-empty output.
twice() {
	local cmd
	for cmd in "$@"; do
		sh -c "$cmd" > "$T/one" 2> /dev/null || { echo "failed: $cmd"; return 1; }
		sh -c "$cmd" > "$T/two" 2> /dev/null
		[ -s "$T/one" ] || { echo "no output: $cmd"; return 1; }
		cmp -s "$T/one" "$T/two" || { echo "output differs between runs: $cmd"; return 1; }
	done
}

@test "(f) determinism: the same command twice gives byte-identical output, for every tool" {
	cp "$S"/*.hexmesh "$T"/
	for t in $(tools); do commands | grep -q "^$t " || { echo "no determinism command for $t"; return 1; }; done
	local -a short=()
	while IFS= read -r cmd; do long_command "$cmd" || short+=("$cmd"); done < <(commands)
	twice "${short[@]}"
}

@test "(f) determinism of the long commands (hexcoarsen, hexlayout --all): the same output twice" {
	long_test
	cp "$S"/*.hexmesh "$T"/
	local -a long=()
	while IFS= read -r cmd; do ! long_command "$cmd" || long+=("$cmd"); done < <(commands)
	[ "${#long[@]}" -ge 3 ]
	twice "${long[@]}"
}

@test "(f) determinism: 1 thread and 4 threads give byte-identical output (past one chunk)" {
	# 42^3 hexes: more than HEXI_CHUNK (65536) hexes and nodes, so the parallel loops split.
	hexgen box 42 42 42 --jitter 0.3 --seed 4 -b > "$T/big.hexmesh"
	[ "$(hexinfo --json "$T/big.hexmesh" | sed 's/.*"hexes": *\([0-9]*\).*/\1/')" -gt 65536 ]
	for cmd in "hexquality --json" "hexquality --per-hex" "hexinfo --json --topology" \
		"hexclassify --force" "hexconvert -t vtk" "hexpillow --box 10,10,10,30,30,30"; do
		HEXKIT_THREADS=1 $cmd "$T/big.hexmesh" > "$T/one" 2> /dev/null || { echo "failed: $cmd"; return 1; }
		HEXKIT_THREADS=4 $cmd "$T/big.hexmesh" > "$T/four" 2> /dev/null
		cmp -s "$T/one" "$T/four" || { echo "1 and 4 threads differ: $cmd"; return 1; }
	done
}

# section KEYWORD FILE: the records of a section (text variant); count KEYWORD FILE: its count.
section() { awk -v k="@$1" '/^@/ { on = ($1 == k); next } on' "$2"; }
count() { awk -v k="@$1" '$1 == k { print $4; exit }' "$2"; }

# kept IN OUT: the unknown sections and the history of IN survive in OUT: @mydata unchanged,
# @mycoord one record per node with every node on the x = 0 face (untouched by every tool
# here, whatever the renumbering) still carrying its own coordinates, @mycorner naming the
# nodes at the two corners; IN's history a prefix of OUT's, with at least one new record.
kept() {
	local in="$1" out="$2" a b
	[ "$(section mydata "$out")" = "$(printf '1 2 3\n4 5 6')" ] || { echo "$out: @mydata lost or changed"; return 1; }
	[ "$(count mycoord "$out")" = "$(count nodes "$out")" ] || { echo "$out: @mycoord not one record per node"; return 1; }
	section nodes "$out" > "$T/xyz"
	section mycoord "$out" > "$T/val"
	[ "$(paste -d '|' "$T/xyz" "$T/val" | awk -F'|' '{ split($1, p, " ") } p[1] == 0 && $1 != $2' | wc -l)" -eq 0 ] ||
		{ echo "$out: @mycoord not remapped with the nodes"; return 1; }
	[ "$(awk '{ split($0, p, " ") } p[1] == 0' "$T/xyz" | wc -l)" -eq 169 ] || { echo "$out: x = 0 face changed"; return 1; }
	read -r a b < <(section mycorner "$out")
	[ "$(sed -n "${a}p" "$T/xyz")" = "0 0 0" ] && [ "$(sed -n "${b}p" "$T/xyz")" = "12 12 12" ] ||
		{ echo "$out: @mycorner ($a $b) not remapped"; return 1; }
	section history "$in" > "$T/h.in"
	section history "$out" > "$T/h.out"
	[ "$(wc -l < "$T/h.out")" -gt "$(wc -l < "$T/h.in")" ] || { echo "$out: no history record added"; return 1; }
	[ "$(head -n "$(wc -l < "$T/h.in")" "$T/h.out")" = "$(cat "$T/h.in")" ] || { echo "$out: earlier history changed"; return 1; }
}

@test "(g) unknown sections and history survive every mesh-writing tool, remapped" {
	cp "$S"/*.hexmesh "$T"/
	kept "$T/base.hexmesh" "$T/s0.hexmesh" > /dev/null && { echo "kept() accepts a stream without the sections"; return 1; }
	kept "$T/s0.hexmesh" "$T/pillowed.hexmesh"
	kept "$T/pillowed.hexmesh" "$T/layout.hexmesh"
	kept "$T/layout.hexmesh" "$T/predicted.hexmesh"
	kept "$T/predicted.hexmesh" "$T/collapsed.hexmesh"
	[ "$(count nodes "$T/collapsed.hexmesh")" -lt "$(count nodes "$T/predicted.hexmesh")" ]
	hexextract "$T/collapsed.hexmesh" > "$T/extracted.hexmesh"
	kept "$T/collapsed.hexmesh" "$T/extracted.hexmesh"
	[ "$(count nodes "$T/extracted.hexmesh")" -lt "$(count nodes "$T/collapsed.hexmesh")" ]
	hexsmooth "$T/pillowed.hexmesh" > "$T/smoothed.hexmesh"
	kept "$T/pillowed.hexmesh" "$T/smoothed.hexmesh"
	hexclassify --force "$T/s0.hexmesh" > "$T/classified.hexmesh"
	kept "$T/s0.hexmesh" "$T/classified.hexmesh"
	hexconvert -b "$T/s0.hexmesh" -o "$T/s0.bin.hexmesh"
	hexconvert -a "$T/s0.bin.hexmesh" > "$T/converted.hexmesh"
	kept "$T/s0.hexmesh" "$T/converted.hexmesh"
	hexcollapse --quad 15,16,29,28 "$T/s0.hexmesh" > "$T/column.hexmesh"
	kept "$T/s0.hexmesh" "$T/column.hexmesh"
	hexextract --edge 2,3 -b "$T/s0.hexmesh" | hexconvert -a > "$T/sheet.hexmesh"
	kept "$T/s0.hexmesh" "$T/sheet.hexmesh"
	# Two smoothing rings around a region starting 3 cells from x = 0 leave that face alone.
	hexcoarsen --box 3,2,2,11,10,10 --ratio 0.5 -o "$T/coarse.hexmesh" "$T/s0.hexmesh" > /dev/null
	kept "$T/s0.hexmesh" "$T/coarse.hexmesh"
	# every mesh writer was exercised (hexcoarsen's stages write the history)
	for t in $(readers | except "hexinfo hexquality hexcoarsen"); do
		grep -q "^$t " <(cat "$T"/*.hexmesh | awk '/^@history/ { on = 1; next } /^@/ { on = 0 } on') ||
			{ echo "$t wrote no history record here"; return 1; }
	done
}
