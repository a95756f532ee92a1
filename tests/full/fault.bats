#!/usr/bin/env bats
# make check-full: allocation failures, SQLite style.  Every tool (and every reader, through
# hexconvert) is relinked with tests/fault/fail_alloc.c (-Wl,--wrap=malloc,...) and run with
# HEX_FAIL_ALLOC=N for N = 1, 2, ... until it completes; each failing run must end in one
# line on stderr naming the tool, exit 1 (2 where 1 is a verdict) and an empty stdout (under SANITIZE=1: no leak
# report, which would be more lines).
bats_require_minimum_version 1.5.0
load ../test_helper

setup_file() {
	local T="$BATS_FILE_TMPDIR" cc="${HEXKIT_CC:-cc}" t
	mkdir -p "$T/bin"
	cd "$HEXKIT_ROOT"
	# shellcheck disable=SC2086 # flag lists
	$cc ${HEXKIT_CFLAGS:--O2 -g} -std=c11 -D_POSIX_C_SOURCE=200809L -c tests/fault/fail_alloc.c -o "$T/fail_alloc.o"
	for t in bin/*; do
		[ -f "build/cmd/${t#bin/}.o" ] || continue
		# shellcheck disable=SC2086
		$cc ${HEXKIT_CFLAGS:--O2 -g} $HEXKIT_LDFLAGS "build/cmd/${t#bin/}.o" build/cmd/common.o "$T/fail_alloc.o" \
			build/libhex.a -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=strdup,--wrap=mmap,--wrap=mremap -lm -lpthread -o "$T/$t"
	done
	hexgen box 4 4 4 > "$T/b4.hexmesh"
	hexgen box 3 3 3 -b > "$T/b3.bin"
	# 64,000 hexes: its arrays pass 1 MB, so they are mappings (libhex/alloc.c), grown by
	# mremap when piped
	hexgen box 40 40 40 -b > "$T/b40.bin"
	hexgen box 10 10 10 | hexpillow --box 1,1,1,9,9,9 > "$T/p10.hexmesh"
	hexlayout --woodbury "$T/p10.hexmesh" > "$T/l10.hexmesh"
	hexpredict "$T/l10.hexmesh" > "$T/q10.hexmesh"
	for f in vtk vtu medit msh22 msh41 abaqus mfem ovm ucd; do hexconvert -q -t $f "$T/b4.hexmesh" > "$T/b4.$f"; done
}

setup() { T="$BATS_FILE_TMPDIR"; W="$BATS_TEST_TMPDIR"; export HEXKIT_THREADS=1; }

# sweep [-2] TOOL ARGS...: the fault build of TOOL with N = 1, 2, ... until a run succeeds;
# -2 for the tools whose exit 1 means a verdict (hexquality --check: invalid, hexpredict:
# rejected), so errors exit 2.
sweep() {
	local code=1 t n=0 rc lines
	[ "$1" != -2 ] || { code=2; shift; }
	t="$1"
	shift
	while :; do
		n=$((n + 1))
		[ "$n" -le 20000 ] || { echo "$t $*: still failing at N = $n"; return 1; }
		rc=0
		HEX_FAIL_ALLOC=$n "$T/bin/$t" "$@" > "$W/out" 2> "$W/err" || rc=$?
		[ "$rc" -ne 0 ] || break
		lines=$(wc -l < "$W/err")
		[ "$rc" -eq "$code" ] && [ ! -s "$W/out" ] && [ "$lines" -eq 1 ] && grep -q "^$t: " "$W/err" || {
			echo "$t $* with allocation $n failing: exit $rc, $(wc -c < "$W/out") bytes on stdout, stderr:"
			head -n 20 "$W/err"
			return 1
		}
	done
	[ "$n" -gt 1 ] || { echo "$t $*: no allocation failed (fault build not wrapped?)"; return 1; }
}

# sweepin FILE TOOL ARGS...: sweep with FILE piped into the tool's stdin.
sweepin() {
	local in="$1" t="$2" n=0 rc
	shift 2
	while :; do
		n=$((n + 1))
		[ "$n" -le 20000 ] || { echo "$t $* < $in: still failing at N = $n"; return 1; }
		rc=0
		cat "$in" | HEX_FAIL_ALLOC=$n "$T/bin/$t" "$@" > "$W/out" 2> "$W/err" || rc=$?
		[ "$rc" -ne 0 ] || break
		[ "$rc" -eq 1 ] && [ ! -s "$W/out" ] && [ "$(wc -l < "$W/err")" -eq 1 ] && grep -q "^$t: " "$W/err" || {
			echo "$t $* < $in with allocation $n failing: exit $rc, $(wc -c < "$W/out") bytes on stdout, stderr:"
			head -n 20 "$W/err"
			return 1
		}
	done
	[ "$n" -gt 1 ] || { echo "$t $*: no allocation failed (fault build not wrapped?)"; return 1; }
}

@test "hexgen, hexinfo, hexquality, hexclassify, hexsmooth survive every allocation failure" {
	sweep hexgen box 3 3 3
	sweep hexgen cylinder --angular 4 --radial 1 --axial 2
	sweep hexinfo --json --topology "$T/b4.hexmesh"
	sweep hexinfo "$T/b3.bin"
	sweep hexquality --json "$T/b4.hexmesh"
	sweep -2 hexquality --check "$T/b4.hexmesh"
	sweep hexclassify --force "$T/b4.hexmesh"
	sweep hexsmooth "$T/b4.hexmesh"
}

@test "every reader and writer (hexconvert) survives every allocation failure" {
	for f in vtk vtu medit msh22 msh41 abaqus mfem ovm ucd; do
		sweep hexconvert "$T/b4.$f"
		sweep hexconvert -q -t "$f" "$T/b4.hexmesh"
	done
	# the large-array allocator: mappings sized from a file, and grown from a pipe
	sweep hexconvert -b "$T/b40.bin"
	sweepin "$T/b40.bin" hexconvert -b
	# with -o FILE: no temporary left beside FILE by any failing run
	sweep hexconvert -o "$W/o.hexmesh" "$T/b3.bin"
	[ -s "$W/o.hexmesh" ]
	[ -z "$(find "$W" -name '*.tmp*')" ]
}

@test "hexpillow, hexlayout, hexpredict, hexcollapse, hexextract survive every allocation failure" {
	sweep hexpillow --box 1,1,1,3,3,3 "$T/b4.hexmesh"
	sweep hexlayout --woodbury "$T/p10.hexmesh"
	sweep -2 hexpredict "$T/l10.hexmesh"
	sweep hexcollapse "$T/q10.hexmesh"
	sweep hexextract "$T/q10.hexmesh"
	# one column of a box alone folds hexes: the output gate would refuse every run
	sweep hexcollapse --no-check --quad 1,2,7,6 "$T/b4.hexmesh"
	sweep hexextract --edge 2,3 "$T/b4.hexmesh"
}
