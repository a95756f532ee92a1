#!/usr/bin/env bats
# The issue-9 cases with the settings a user types (the region and the ratio): Gmsh-made
# meshes (block, thick-walled pipe, cube-sphere shell; .geo scripts here) and the bundled
# mechanical part, coarsened by hexcoarsen with its defaults, must reach min scaled Jacobian
# >= 0.45, pass hexquality --check, and land within 10 points of the target.  Then a real
# unstructured mesh: smoothing after a pillow pass keeps min SJ >= min(0.3, the input's).
# Slow (tens of seconds a case): run by make check-full.
bats_require_minimum_version 1.5.0
HEXKIT_ROOT="$(cd "$BATS_TEST_DIRNAME/../.." && pwd)"
PATH="$HEXKIT_ROOT/bin:$PATH"
DATA="${HEXKIT_DATA:-$HEXKIT_ROOT/../shared/data}"

json_min_sj() { sed -n 's/.*"scaled_jacobian": {"min": \([0-9.eE+-]*\).*/\1/p'; }
json_coarsening() { sed -n 's/.*"region_coarsening": \([0-9.eE+-]*\).*/\1/p'; }

# mesh NAME: the Gmsh case NAME.geo as a classified hexmesh in $BATS_TEST_TMPDIR/NAME.hm
mesh() {
	command -v gmsh > /dev/null || skip "gmsh is not installed"
	local t="$BATS_TEST_TMPDIR"
	gmsh -3 -format msh22 -o "$t/$1.msh" "$BATS_TEST_DIRNAME/$1.geo" > "$t/gmsh.log" 2>&1
	hexconvert "$t/$1.msh" -o "$t/$1.raw.hm"
	hexclassify "$t/$1.raw.hm" > "$t/$1.hm"
}

# coarsen FILE REGION...: hexcoarsen with only the region and --ratio 0.5; checks the result
coarsen() {
	local f="$1" t="$BATS_TEST_TMPDIR"
	shift
	run -0 hexcoarsen "$@" --ratio 0.5 -o "$t/out.hm" "$f"
	run -0 hexquality --check "$t/out.hm"
	run -0 hexquality --json "$t/out.hm"
	local q c
	q=$(printf '%s\n' "$output" | json_min_sj)
	c=$(printf '%s\n' "$output" | json_coarsening)
	echo "# $* : min SJ $q, region coarsening $c" >&3
	awk -v q="$q" 'BEGIN { exit !(q + 0 >= 0.45) }'
	awk -v c="$c" 'BEGIN { exit !(c + 0 >= 0.40) }'
}

@test "block 12x12x6, region on the bottom face" {
	mesh block
	[ "$(hexinfo "$BATS_TEST_TMPDIR/block.hm" | awk '$1 == "hexes" { print $2 }')" -eq 864 ]
	coarsen "$BATS_TEST_TMPDIR/block.hm" --box 3,3,0,9,9,3
}

@test "block 12x12x6, region inside" {
	mesh block
	coarsen "$BATS_TEST_TMPDIR/block.hm" --box 3,3,2,9,9,4
}

@test "thick-walled pipe, region through both curved walls and an end face" {
	mesh pipe
	[ "$(hexinfo "$BATS_TEST_TMPDIR/pipe.hm" | awk '$1 == "hexes" { print $2 }')" -eq 1024 ]
	coarsen "$BATS_TEST_TMPDIR/pipe.hm" --box 0,-1.3,0,2.5,1.3,2
}

@test "thick-walled pipe, a quarter through both curved walls" {
	mesh pipe
	coarsen "$BATS_TEST_TMPDIR/pipe.hm" --box -0.5,0.5,1,2.5,2.5,3.5
}

@test "thick-walled pipe, a slab through both walls on both sides" {
	mesh pipe
	coarsen "$BATS_TEST_TMPDIR/pipe.hm" --box 1,-2.5,0,2.5,2.5,4
}

@test "cube-sphere shell, half of it" {
	mesh shell
	[ "$(hexinfo "$BATS_TEST_TMPDIR/shell.hm" | awk '$1 == "hexes" { print $2 }')" -eq 1536 ]
	coarsen "$BATS_TEST_TMPDIR/shell.hm" --box 0,-2.5,-2.5,2.5,2.5,2.5
}

@test "mechanical part sample, its region" {
	coarsen "$HEXKIT_ROOT/samples/part.hexmesh" --set region
}

@test "real unstructured mesh (rocker arm): smoothing after a pillow pass keeps min SJ >= min(0.3, input)" {
	local f="$DATA/real/cinolib_rockerarm.mesh" t="$BATS_TEST_TMPDIR"
	[ -r "$f" ] || skip "no $f"
	hexconvert "$f" -o "$t/r.hm"
	q0=$(hexquality --json "$t/r.hm" | json_min_sj)
	for s in 0,0,0,14 0,0,-30,16; do
		hexpillow --sphere "$s" "$t/r.hm" > "$t/p.hm"
		run -0 --separate-stderr hexsmooth -v -o "$t/s.hm" "$t/p.hm"
		echo "# sphere $s: $stderr" >&3
		run -0 hexquality --check "$t/s.hm"
		q=$(hexquality --json "$t/s.hm" | json_min_sj)
		awk -v q="$q" -v q0="$q0" 'BEGIN { f = q0 < 0.3 ? q0 : 0.3; exit !(q + 0 >= f) }'
	done
}
