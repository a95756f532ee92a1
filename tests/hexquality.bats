#!/usr/bin/env bats
# hexquality: valence closed forms, output contracts, --set, --check, predictions, coarsening,
# bad input, the man page's examples, and a bit-for-bit cross-check against VTK.
bats_require_minimum_version 1.5.0
load test_helper

setup() {
	T="$BATS_TEST_TMPDIR"
}

# One unit cube (nodes 1-8) and extra nodes 9 (0.3,0.3,0.3), 10 (0,0,1), 11 (0,1,1),
# 12 (0,1,1.5), 13 (1,1,1.5); HEXES is the hexes section body.
cube_mesh() {
	local n
	n=$(printf '%s\n' "$@" | wc -l)
	printf 'hexmesh 1 text\n@nodes - node 13 f64x3\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n'
	printf '0.3 0.3 0.3\n0 0 1\n0 1 1\n0 1 1.5\n1 1 1.5\n@hexes - nodeid %d i32x8\n' "$n"
	printf '%s\n' "$@"
	printf '@end\n'
}

json_get() { python3 -c "import json,sys; d=json.load(sys.stdin); v=($1); print(v)"; }

@test "valence of an NxNxN box has the closed-form counts" {
	for n in 1 2 3 5; do
		hexgen box $n $n $n --jitter 0.2 > "$T/b.hexmesh"
		run hexquality --json "$T/b.hexmesh"
		[ "$status" -eq 0 ]
		got=$(printf '%s' "$output" | json_get 'd["valence"]["interior"].get("4",0), d["valence"]["boundary"].get("2",0), d["valence"]["boundary"].get("3",0), sum(d["valence"]["interior"].values()), sum(d["valence"]["boundary"].values())')
		want="$((3 * n * (n - 1) * (n - 1))) $((12 * n)) $((12 * n * (n - 1))) $((3 * n * (n - 1) * (n - 1))) $((12 * n * n))"
		[ "$(echo $got | tr -d '(),')" = "$want" ] || { echo "n=$n got $got want $want"; false; }
	done
}

@test "the report shows counts, scaled Jacobian and both valence tables" {
	run sh -c 'hexgen box 4 4 4 | hexquality'
	[ "$status" -eq 0 ]
	[[ "$output" == *"hexes                            64"* ]]
	[[ "$output" == *"Min. scaled Jacobian             1.0000"* ]]
	printf '%s\n' "$output" | grep -Eq '^4 +- +108$'          # 3*4*9 interior edges of valence 4
	printf '%s\n' "$output" | grep -Eq '^2 +- +48$'           # 12*4 curve edges
	printf '%s\n' "$output" | grep -Eq '^3 +- +144$'          # 12*4*3 surface edges
	[[ "$output" == *"Surface/Curve edge valence"* ]]
}

@test "--json is one object with every key in a fixed order" {
	run sh -c 'hexgen box 3 2 2 --jitter 0.3 | hexquality --json'
	[ "$status" -eq 0 ]
	[ "${#lines[@]}" -eq 1 ]
	printf '%s' "$output" | python3 -m json.tool > /dev/null
	keys=$(printf '%s' "$output" | json_get '" ".join(d)')
	[ "$keys" = "nodes hexes scaled_jacobian jacobian shape condition volume knupp_shape valence inverted degenerate nonmanifold_edges" ]
	for k in scaled_jacobian jacobian shape condition volume knupp_shape; do
		[ "$(printf '%s' "$output" | json_get "' '.join(list(d['$k'])[:3])")" = "min mean max" ]
	done
	[ "$(printf '%s' "$output" | json_get 'd["hexes"], d["nodes"]')" = "(12, 36)" ]
}

@test "--per-hex has the header and one row per hex in stream order" {
	run sh -c 'hexgen box 4 3 2 --jitter 0.3 | hexquality --per-hex'
	[ "$status" -eq 0 ]
	[ "${lines[0]}" = "$(printf 'id\tscaled_jacobian\tjacobian\tshape\tcondition\tvolume\tknupp_shape')" ]
	[ "${#lines[@]}" -eq 25 ]
	[ "$(printf '%s\n' "$output" | sed 1d | cut -f1 | tr '\n' ' ')" = "$(seq 1 24 | tr '\n' ' ')" ]
	# the JSON minimum is the minimum of the rows
	jmin=$(hexgen box 4 3 2 --jitter 0.3 | hexquality --json | json_get 'repr(d["scaled_jacobian"]["min"])')
	rmin=$(printf '%s\n' "$output" | sed 1d | cut -f2 | python3 -c 'import sys; print(repr(min(float(x) for x in sys.stdin)))')
	[ "$jmin" = "$rmin" ]
}

@test "--histogram bins every hex" {
	run sh -c 'hexgen box 6 6 6 --jitter 0.4 | hexquality --histogram'
	[ "$status" -eq 0 ]
	[ "${#lines[@]}" -eq 22 ]
	total=$(printf '%s\n' "$output" | sed -n '2,21p' | awk -F'[])]' '{split($2, a, " "); s += a[1]} END {print s}')
	[ "$total" -eq 216 ]
}

@test "--set restricts metrics and valence to the set" {
	hexgen box 2 1 1 > "$T/two.hexmesh"
	sed '/^@end/i @set left hexid 1 i32x1\n1' "$T/two.hexmesh" > "$T/set.hexmesh"
	run hexquality --json --set left "$T/set.hexmesh"
	[ "$status" -eq 0 ]
	[ "$(printf '%s' "$output" | json_get 'd["hexes"], d["nodes"], d["set"], d["valence"]["boundary"]')" = "(1, 8, 'left', {'2': 8, '3': 4})" ]
	run --separate-stderr hexquality --set nosuch "$T/set.hexmesh"
	assert_clean_failure hexquality
}

@test "--check passes a valid mesh silently" {
	run --separate-stderr sh -c 'hexgen box 3 3 3 --jitter 0.3 | hexquality --check'
	[ "$status" -eq 0 ]
	[ -z "$output" ] && [ -z "$stderr" ] || false
}

@test "--check fails an inverted hex and names it" {
	cube_mesh "1 2 3 4 5 6 9 8" > "$T/inv.hexmesh"
	run --separate-stderr hexquality --check "$T/inv.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexquality
	[ "$stderr" = "hexquality: $T/inv.hexmesh: invalid: 1 hex inverted: 1" ]
}

@test "--check fails a degenerate hex, a duplicate hex and a face doublet" {
	cube_mesh "1 2 3 4 5 10 11 8" > "$T/deg.hexmesh"
	run --separate-stderr hexquality --check "$T/deg.hexmesh"
	assert_clean_failure hexquality
	[ "$status" -eq 1 ] && [[ "$stderr" == *"invalid: 1 hex degenerate: 1" ]] || false
	cube_mesh "1 2 3 4 5 6 7 8" "1 2 3 4 5 6 7 8" > "$T/dup.hexmesh"
	run --separate-stderr hexquality --check "$T/dup.hexmesh"
	assert_clean_failure hexquality
	[ "$status" -eq 1 ] && [[ "$stderr" == *"invalid: 2 hexes duplicate: 1 2" ]] || false
	# the second hex shares the bottom and front faces of the first
	cube_mesh "1 2 3 4 5 6 7 8" "1 2 3 4 5 6 13 12" > "$T/doublet.hexmesh"
	run --separate-stderr hexquality --check "$T/doublet.hexmesh"
	assert_clean_failure hexquality
	[ "$status" -eq 1 ] && [[ "$stderr" == *"invalid: 2 hexes in a face doublet: 1 2" ]] || false
}

@test "--check exits 2 on unreadable input" {
	run --separate-stderr sh -c 'echo garbage | hexquality --check'
	[ "$status" -eq 2 ]
	assert_clean_failure hexquality
}

@test "degenerate and inverted hexes are counted; --verdict keeps VTK's sentinels" {
	cube_mesh "1 2 3 4 5 6 7 8" "1 2 3 4 5 6 9 8" "1 2 3 4 5 10 11 8" > "$T/mix.hexmesh"
	run hexquality --json "$T/mix.hexmesh"
	[ "$(printf '%s' "$output" | json_get 'd["inverted"], d["degenerate"], d["condition"]["infinite"], d["scaled_jacobian"]["max"]')" = "(1, 1, 2, 1)" ]
	run hexquality --json --verdict "$T/mix.hexmesh"
	[ "$(printf '%s' "$output" | json_get 'd["scaled_jacobian"]["max"], d["condition"]["max"]')" = "(1e+30, 3.333333333333333e+29)" ]
	run hexquality --per-hex "$T/mix.hexmesh"
	[ "$(printf '%s\n' "$output" | sed -n 4p | cut -f2,5)" = "$(printf '0\tinf')" ]
}

@test "predictions are compared edge by edge with the actual valence" {
	hexgen box 2 2 2 > "$T/b.hexmesh"
	# node 14 is the centre of the 2x2x2 box: its 6 edges are interior, valence 4
	pred='@prediction - edge 3 i32x5\n14 5 4 4 0\n14 11 4 4 0\n1 2 2 1 1\n@predicted_valence - global 3 i32x3\n0 4 6\n1 2 24\n1 3 24'
	sed "/^@end/i $pred" "$T/b.hexmesh" > "$T/p.hexmesh"
	run hexquality --json "$T/p.hexmesh"
	[ "$status" -eq 0 ]
	[ "$(printf '%s' "$output" | json_get 'd["prediction_mismatches"], d["predicted"] == d["valence"]')" = "(0, True)" ]
	run hexquality "$T/p.hexmesh"
	printf '%s\n' "$output" | grep -Eq '^4 +6 +6$'
	run hexquality --check "$T/p.hexmesh"
	[ "$status" -eq 0 ]
	# a wrong prediction is a mismatch and fails --check
	sed "/^@end/i @prediction - edge 1 i32x5\n14 5 5 5 0" "$T/b.hexmesh" > "$T/bad.hexmesh"
	run hexquality --json "$T/bad.hexmesh"
	[ "$(printf '%s' "$output" | json_get 'd["prediction_mismatches"]')" = "1" ]
	run --separate-stderr hexquality --check "$T/bad.hexmesh"
	assert_clean_failure hexquality
	[[ "$stderr" == *"invalid: 1 prediction mismatches at edges: 14-5" ]]
}

@test "coarsening figures come from the coarsening section and the region set" {
	hexgen box 4 2 2 > "$T/b.hexmesh"    # 16 hexes now
	# before pillowing: the region had 10 hexes and the mesh 20; now the region has 4
	sed '/^@end/i @coarsening - global 1 i32x2\n10 20\n@set region hexid 4 i32x1\n1\n2\n3\n4' "$T/b.hexmesh" > "$T/c.hexmesh"
	run hexquality --json "$T/c.hexmesh"
	[ "$status" -eq 0 ]
	[ "$(printf '%s' "$output" | json_get 'd["region_coarsening"], d["net_coarsening"], d["region_mean_scaled_jacobian"]')" = "(0.6, 0.4, 1)" ]
	run hexquality "$T/c.hexmesh"
	[[ "$output" == *"Actual coarsening (region)       60.00%"* ]]
	[[ "$output" == *"Net coarsening                   40.00%"* ]]
}

@test "results do not depend on the thread count" {
	hexgen box 50 50 30 --jitter 0.4 -b > "$T/big.hexb"
	a=$(HEXKIT_THREADS=1 hexquality --json "$T/big.hexb")
	b=$(HEXKIT_THREADS=2 hexquality --json "$T/big.hexb")
	[ "$a" = "$b" ]
}

@test "bad input: one stderr line, exit 1, empty stdout" {
	for input in 'garbage' 'hexmesh 1 text' "$(printf 'hexmesh 1 text\n@nodes - node 1 f64x3\nnan 0 0\n@hexes - nodeid 0 i32x8\n@end')"; do
		printf '%s\n' "$input" > "$T/bad.hexmesh"
		run --separate-stderr hexquality "$T/bad.hexmesh"
		[ "$status" -eq 1 ]
		assert_clean_failure hexquality
	done
	run --separate-stderr hexquality "$T/missing.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexquality
	cube_mesh "1 2 3 4 5 6 7 77" > "$T/range.hexmesh"
	run --separate-stderr hexquality --json "$T/range.hexmesh"
	assert_clean_failure hexquality
}

@test "conflicting options are usage errors" {
	run --separate-stderr hexquality --json --per-hex /dev/null
	[ "$status" -eq 2 ] && [ -z "$output" ] || false
	run --separate-stderr hexquality --check --set x /dev/null
	[ "$status" -eq 2 ] && [ -z "$output" ] || false
}

@test "--help equals the man page synopsis" {
	run hexquality --help
	[ "$status" -eq 0 ]
	syn=$(sed -n '/^\.Sh SYNOPSIS/,/^\.Sh DESCRIPTION/p' "$HEXKIT_ROOT/man/hexquality.1" | sed -n 's/^\.Nm$/hexquality/p; s/^\.Op \(.*\)$/[\1]/p' | sed 's/Fl -/--/g; s/Ar //g' | tr '\n' ' ' | sed 's/ $//')
	[ "$output" = "usage: $syn" ] || { echo "help: $output"; echo "man:  usage: $syn"; false; }
}

@test "the man page examples run" {
	cd "$HEXKIT_ROOT"
	n=0
	while IFS= read -r cmd; do
		run sh -c "$cmd"
		[ "$status" -eq 0 ] || { echo "failed: $cmd: $output"; false; }
		n=$((n + 1))
	done < <(sed -n '/^\.Sh EXAMPLES/,/^\.Sh /p' man/hexquality.1 | sed -n 's/^\.Dl //p' | sed 's/\\e/\\/g')
	[ "$n" -ge 4 ]
}

@test "--verdict equals VTK's vtkMeshQuality bit for bit" {
	/usr/bin/python3 -c 'import vtkmodules.vtkFiltersVerdict' 2>/dev/null || skip "python3-vtk9 is not installed"
	hexgen box 8 7 6 --jitter 0.45 --seed 5 > "$T/j.hexmesh"
	cube_mesh "1 2 3 4 5 6 7 8" "1 2 3 4 5 6 9 8" "1 2 3 4 5 10 11 8" "5 6 7 8 1 2 3 4" > "$T/odd.hexmesh"
	run /usr/bin/python3 "$HEXKIT_ROOT/tests/vtk_crosscheck.py" "$T/j.hexmesh" "$T/odd.hexmesh"
	[ "$status" -eq 0 ] || { echo "$output"; false; }
	[ "$(grep -c ' hexes, 0 differing values$' <<< "$output")" -eq 2 ]
}

@test "--verdict equals VTK's vtkMeshQuality bit for bit on a Gmsh-written mesh" {
	/usr/bin/python3 -c 'import vtkmodules.vtkFiltersVerdict' 2>/dev/null || skip "python3-vtk9 is not installed"
	[ -e "$DATA/gmsh/swept_cylinder.vtk" ] || skip "no shared data at $DATA"
	run /usr/bin/python3 "$HEXKIT_ROOT/tests/vtk_crosscheck.py" "$DATA/gmsh/swept_cylinder.vtk"
	[ "$status" -eq 0 ] || { echo "$output"; false; }
}

@test "the default equals --verdict on every hex that is not inverted or degenerate" {
	hexgen box 20 20 20 --jitter 0.45 > "$T/j.hexmesh"  # has some inverted hexes
	hexquality --per-hex "$T/j.hexmesh" > "$T/d.tsv"
	hexquality --per-hex --verdict "$T/j.hexmesh" > "$T/v.tsv"
	run python3 - "$T/d.tsv" "$T/v.tsv" <<'PY'
import sys
d = [l.split('\t') for l in open(sys.argv[1]).read().split('\n')[1:] if l]
v = [l.split('\t') for l in open(sys.argv[2]).read().split('\n')[1:] if l]
good = bad = inv = 0
for a, b in zip(d, v):
    if a[4] == 'inf':
        inv += 1
        continue
    good += 1
    # scaled Jacobian, Jacobian, condition, volume to the bit; shape to 1e-12
    if a[1:3] != b[1:3] or a[4:6] != b[4:6] or abs(float(a[3]) - float(b[3])) > 1e-12 * float(b[3]):
        bad += 1
print(good, inv, bad)
sys.exit(1 if bad or not good or not inv else 0)
PY
	[ "$status" -eq 0 ] || { echo "$output"; false; }
}

# The cube-sphere's region is its inner cube (N^3) and the inner NR/2 radial layers: all 12
# cube-edge curves (N edges each) and the 8 corner curves, whose edge from layer j to j+1
# has the hexes of layer j+1 only, so NR/2 of their edges are in the set.
@test "--set reports the set's singular curves (cube-sphere region, pillowed box)" {
	hexgen cubesphere --cells 4 --radial 4 > "$T/s.hexmesh"
	run -0 hexquality --set region "$T/s.hexmesh"
	[[ "$output" == *"
Singular curves in set           20 (interior 20, boundary 0)
  interior valence 3 (3 hexes): 20 curves, $((12 * 4 + 8 * 2)) edges in set, length 4:20
"* ]] || { echo "$output"; false; }
	run -0 hexquality --json --set region "$T/s.hexmesh"
	[ "$(printf '%s' "$output" | json_get 'd["singular_curves"]["count"], d["singular_curves"]["edges_in_set"], sorted(set((c["valence"], c["length"], c["in_set"]) for c in d["singular_curves"]["curves"]))')" = "(20, 64, [(3, 4, 2), (3, 4, 4)])" ]
	# the existing keys come first, unchanged; the curves are the last key
	[[ "$output" == '{"nodes": '*', "set": "region", "scaled_jacobian": {'*'"singular_curves": {'*'}]}}' ]]
	# without --set: no singular curves
	run -0 hexquality --json "$T/s.hexmesh"
	[[ "$output" != *singular_curves* ]]
	# a set of one hex inside the outer layer of the last block (cell 1,1 of 4x4) meets none
	sed '/^@end/i @set one hexid 1 i32x1\n438' "$T/s.hexmesh" > "$T/one.hexmesh"
	run -0 hexquality --json --set one "$T/one.hexmesh"
	[ "$(printf '%s' "$output" | json_get 'd["singular_curves"]')" = "{'count': 0, 'interior': 0, 'boundary': 0, 'edges_in_set': 0, 'curves': []}" ]
	# pillowed box: the region and its pillow hold all 32 curves, whole
	hexgen pillowbox --cells 7 --inner 3 > "$T/p.hexmesh"
	run -0 hexquality --set region "$T/p.hexmesh"
	[[ "$output" == *"
Singular curves in set           32 (interior 32, boundary 0)
  interior valence 3 (3 hexes): 20 curves, $((12 * 3 + 8)) edges in set, length 1:8 3:12
  interior valence 5 (5 hexes): 12 curves, $((12 * 3)) edges in set, length 3:12
"* ]] || { echo "$output"; false; }
}

@test "--check names unmerged coinciding nodes (a crack), not bodies that touch at a node" {
	load invalid_helper
	make_invalid "$T"
	run --separate-stderr hexquality --check "$T/coinciding.hexmesh"
	[ "$status" -eq 1 ] && [ "$stderr" = "hexquality: $T/coinciding.hexmesh: invalid: 4 nodes coinciding: 13 (at node 2) ..." ] || false
	# merged, the two hexes share their face and the mesh is valid
	hexconvert --merge-nodes 0 "$T/coinciding.hexmesh" -o "$T/merged.hexmesh" 2> /dev/null
	run -0 hexquality --check "$T/merged.hexmesh"
	# two cubes touching at one corner (node 9 on node 7): valid
	printf 'hexmesh 1 text\n@nodes - node 16 f64x3\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n' > "$T/touch.hexmesh"
	printf '1 1 1\n2 1 1\n2 2 1\n1 2 1\n1 1 2\n2 1 2\n2 2 2\n1 2 2\n@hexes - nodeid 2 i32x8\n1 2 3 4 5 6 7 8\n9 10 11 12 13 14 15 16\n@end\n' >> "$T/touch.hexmesh"
	run -0 hexquality --check "$T/touch.hexmesh"
}
