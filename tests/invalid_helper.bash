# Crafted invalid inputs for the validity gates (issue 9): every tool that changes topology or
# geometry refuses each with one stderr line naming the first offender and the repair, exit 1
# (hexpredict: 2, its exit 1 means a rejected layout), and nothing on stdout.

# make_invalid DIR: DIR/inverted.hexmesh (an interior node of a 4^3 box pushed through its
# hex's far corner: hex 43 inverted), DIR/flat.hexmesh (one hex whose top face is pressed
# into the plane of its bottom face: degenerate), DIR/twisted.hexmesh (one hex whose top face
# is turned by 150 degrees: inverted corners), DIR/coinciding.hexmesh (two hexes that do not
# share their common face: nodes 13..16 sit on nodes 2, 5, 8, 11).  (awk, not python3: eight
# suites make them, and a python3 start costs ten times an awk's.)
make_invalid() {
	local d="$1"
	hexgen box 4 4 4 | awk '/^@/ { sec = $1; k = 0; print; next }
		sec == "@nodes" && ++k == 63 { print "2.9 2.9 2.9"; next } { print }' > "$d/inverted.hexmesh"
	one_hex() {
		awk -v mode="$1" 'BEGIN {
			split("0 1 1 0", X); split("0 0 1 1", Y)
			print "hexmesh 1 text\n@nodes - node 8 f64x3"
			for (i = 1; i <= 4; i++) printf "%.17g %.17g %.17g\n", X[i], Y[i], 0
			if (mode == "flat") { for (i = 1; i <= 4; i++) printf "%.17g %.17g %.17g\n", X[i] + 0.3, Y[i] + 0.2, 0 }
			else print "0 0 1\n1 0 1\n0 1 1\n1 1 1"
			print "@hexes - nodeid 1 i32x8\n1 2 3 4 5 6 7 8\n@end" }'
	}
	one_hex flat > "$d/flat.hexmesh"
	one_hex twisted > "$d/twisted.hexmesh"
	{
		printf 'hexmesh 1 text\n@nodes - node 16 f64x3\n'
		hexgen box 2 1 1 | awk '/^@/ { on = ($1 == "@nodes"); next } on'
		printf '1 0 0\n1 1 0\n1 0 1\n1 1 1\n'
		printf '@hexes - nodeid 2 i32x8\n1 2 5 4 7 8 11 10\n13 3 6 14 15 9 12 16\n@end\n'
	} > "$d/coinciding.hexmesh"
}

# What the first stderr line must say for each file (after "TOOL: FILE: invalid input: ").
invalid_what() {
	case "$1" in
	inverted) echo "1 hex inverted: 43; untangle it" ;;
	flat) echo "1 hex inverted: 1; untangle it" ;;
	twisted) echo "1 hex inverted: 1; untangle it" ;;
	coinciding) echo "4 nodes coinciding: 13 (at node 2) ...; merge the coinciding nodes first (hexconvert --merge-nodes TOL)" ;;
	esac
}

# refuses_invalid CODE TOOL ARGS...: TOOL ARGS FILE refuses each crafted file cleanly, and
# with -o OUT leaves no OUT (INVALID_FILES: the files, default all four).
refuses_invalid() {
	local code="$1" t="$2" f want
	shift 2
	make_invalid "$BATS_TEST_TMPDIR"
	for f in ${INVALID_FILES:-inverted flat twisted coinciding}; do
		run --separate-stderr "$t" "$@" "$BATS_TEST_TMPDIR/$f.hexmesh"
		[ "$status" -eq "$code" ] || { echo "$t $f: exit $status, want $code: $stderr"; return 1; }
		assert_clean_failure "$t" || { echo "($t $f)"; return 1; }
		want="$t: $BATS_TEST_TMPDIR/$f.hexmesh: invalid input: $(invalid_what "$f")"
		[[ "$stderr" == "$want"* ]] || { printf '%s %s:\n got: %s\nwant: %s...\n' "$t" "$f" "$stderr" "$want"; return 1; }
		[[ "$stderr" == *"--no-check to go on anyway" ]] || { echo "$t $f: no --no-check: $stderr"; return 1; }
		rm -f "$BATS_TEST_TMPDIR/out"
		run --separate-stderr "$t" "$@" -o "$BATS_TEST_TMPDIR/out" "$BATS_TEST_TMPDIR/$f.hexmesh"
		[ "$status" -eq "$code" ] && [ ! -e "$BATS_TEST_TMPDIR/out" ] || { echo "$t -o $f: exit $status or OUT left"; return 1; }
	done
}
