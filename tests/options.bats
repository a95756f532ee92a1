#!/usr/bin/env bats
# Command lines (cmd/common.c opt_next): POSIX bundling of short options (-ao FILE, -oFILE),
# options after operands in every tool, "--" ending the options, and a missing argument
# that never takes an operand's place.
bats_require_minimum_version 1.5.0
load test_helper

setup() {
	T="$BATS_TEST_TMPDIR"
	hexgen box 3 3 3 -b > "$T/b.hexmesh"
}

nohist() { awk '/^@/ { h = ($1 == "@history") } !h' "$1"; }

# Mesh-reading tools with options that make them write a mesh from a plain box: OPTIONS|TOOL
options_of() {
	cat <<-EOF
	hexconvert|-a
	hexclassify|--force -a
	hexsmooth|--layers 2 -a
	hexpillow|--box 1,1,1,2,2,2 -a
	hexcollapse|--no-check --quad 1,2,6,5 -a
	hexextract|--edge 2,3 -a
	EOF
}

@test "bundled short options equal the separate ones: -ao FILE, -aoFILE" {
	hexconvert -a -o "$T/sep" "$T/b.hexmesh"
	hexconvert -ao "$T/bundled" "$T/b.hexmesh"
	hexconvert -ao"$T/glued" "$T/b.hexmesh"
	head -1 "$T/bundled" | grep -qx 'hexmesh 1 text'
	cmp <(nohist "$T/sep") <(nohist "$T/bundled")
	cmp <(nohist "$T/sep") <(nohist "$T/glued")
	hexgen box 2 2 2 -bo "$T/g.bin"
	head -c 16 "$T/g.bin" | grep -q binary
	# an unknown letter in a bundle names that letter
	run --separate-stderr hexconvert -aZ "$T/b.hexmesh"
	[ "$status" -eq 2 ]
	assert_clean_failure hexconvert
	[[ "$stderr" == *"unknown option '-Z'"* ]]
}

@test "options after operands, in every mesh-reading tool, give the same output" {
	while IFS='|' read -r t opts; do
		$t $opts -o "$T/before" "$T/b.hexmesh" || { echo "failed: $t $opts"; return 1; }
		$t "$T/b.hexmesh" $opts -o "$T/after" || { echo "failed: $t FILE $opts"; return 1; }
		cmp <(nohist "$T/before") <(nohist "$T/after") || { echo "$t: options after the operand differ"; return 1; }
	done < <(options_of)
	# reports too
	cmp <(hexinfo --json "$T/b.hexmesh") <(hexinfo "$T/b.hexmesh" --json)
	cmp <(hexquality --json "$T/b.hexmesh") <(hexquality "$T/b.hexmesh" --json)
}

@test "-- ends the options; a missing argument does not take an operand" {
	cp "$T/b.hexmesh" "$T/--json"
	run -0 hexinfo -- "$T/--json"
	[[ "$output" == *"nodes"* ]]
	run --separate-stderr hexinfo "$T/b.hexmesh" -- --json
	[ "$status" -eq 2 ]
	assert_clean_failure hexinfo
	run --separate-stderr hexconvert "$T/b.hexmesh" -o
	[ "$status" -eq 2 ]
	assert_clean_failure hexconvert
	[[ "$stderr" == *"'-o' needs an argument"* ]]
	[ ! -e "$T/b.hexmesh.tmp"* ]
	cmp "$T/b.hexmesh" <(hexgen box 3 3 3 -b)
	run --separate-stderr hexconvert -ao
	[ "$status" -eq 2 ]
	assert_clean_failure hexconvert
}
