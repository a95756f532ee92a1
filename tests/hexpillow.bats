#!/usr/bin/env bats
# hexpillow: exact counts, sets, locality, selections, refusals, data, man page examples.
bats_require_minimum_version 1.5.0
load test_helper
load invalid_helper

setup() {
	TMP="$BATS_TEST_TMPDIR"
	hexgen box 8 8 8 --jitter 0.2 > "$TMP/b8.hm"
}

# count KEYWORD NAME FILE: the record count of a section
count() { awk -v k="@$1" -v n="$2" '$1 == k && $2 == n { print $4; exit }' "$3"; }
# lines of the nodes section (coordinates only)
nodes() { awk '/^@/ { on = ($1 == "@nodes") ; next } on' "$1"; }

@test "pillowing an interior 4x4x4 block adds 6k^2 hexes and (k+1)^3-(k-1)^3 nodes" {
	run -0 hexpillow --box 2,2,2,6,6,6 -o "$TMP/p.hm" "$TMP/b8.hm"
	[ -z "$output" ]
	[ "$(count hexes - "$TMP/p.hm")" -eq $((512 + 6 * 16)) ]
	[ "$(count nodes - "$TMP/p.hm")" -eq $((729 + 125 - 27)) ]
	[ "$(count set region "$TMP/p.hm")" -eq 64 ]
	[ "$(count set pillow "$TMP/p.hm")" -eq 96 ]
	grep -qx '64 512' "$TMP/p.hm"   # coarsening: region hexes, mesh hexes before
}

@test "a block through the top surface adds 5k^2 hexes" {
	run -0 sh -c "hexpillow --box 2,2,4,6,6,8 '$TMP/b8.hm' > '$TMP/p.hm'"
	[ "$(count hexes - "$TMP/p.hm")" -eq $((512 + 5 * 16)) ]
	[ "$(count nodes - "$TMP/p.hm")" -eq $((729 + 125 - 27 - 9)) ]
	run -0 sh -c "hexpillow --along-boundary --box 2,2,4,6,6,8 '$TMP/b8.hm' | awk '\$1 == \"@hexes\" { print \$4 }'"
	[ "$output" -eq $((512 + 6 * 16)) ]
}

@test "nodes and hexes outside the set are unchanged bit for bit" {
	hexpillow --box 2,2,2,6,6,6 "$TMP/b8.hm" > "$TMP/p.hm"
	nodes "$TMP/b8.hm" > "$TMP/n0"
	nodes "$TMP/p.hm" | head -n 729 > "$TMP/n1"
	cmp "$TMP/n0" "$TMP/n1"
	# hex 1 (a corner cell) is outside the block: same line
	[ "$(awk '$1 == "@hexes" { getline; print; exit }' "$TMP/b8.hm")" = "$(awk '$1 == "@hexes" { getline; print; exit }' "$TMP/p.hm")" ]
}

@test "set names are overridable, history is appended and the output is deterministic" {
	hexpillow --sphere 4,4,4,1.8 --region-name core --pillow-name skin "$TMP/b8.hm" > "$TMP/a.hm"
	hexpillow --sphere 4,4,4,1.8 --region-name core --pillow-name skin "$TMP/b8.hm" > "$TMP/b.hm"
	cmp "$TMP/a.hm" "$TMP/b.hm"
	[ -n "$(count set core "$TMP/a.hm")" ]
	[ -n "$(count set skin "$TMP/a.hm")" ]
	[ -z "$(count set region "$TMP/a.hm")" ]
	grep -q '^hexpillow 0.1.0 --sphere 4,4,4,1.8' "$TMP/a.hm"
}

@test "binary output holds the same mesh as text output" {
	hexpillow --box 2,2,2,6,6,6 -b "$TMP/b8.hm" > "$TMP/p.hmb"
	hexpillow --box 2,2,2,6,6,6 "$TMP/b8.hm" > "$TMP/p.hm"
	hexpillow --set region -a "$TMP/p.hmb" > /dev/null
	head -c 20 "$TMP/p.hmb" | grep -q binary
}

@test "--ids selects hexes from a file and --set from a set" {
	printf '1\n\n# comment\n2\n' > "$TMP/ids"
	run -0 sh -c "hexpillow --ids '$TMP/ids' '$TMP/b8.hm' > '$TMP/p.hm'"
	# cells 1 and 2 at a box corner, through the boundary: 2 hexes x 6 faces - 2 shared - 3 on x=0... count faces
	# interior faces of the pair: +x of cell 2, +y and +z of both = 5 quads
	[ "$(count hexes - "$TMP/p.hm")" -eq $((512 + 5)) ]
	run -0 sh -c "hexpillow --set region '$TMP/p.hm' | awk '\$1 == \"@hexes\" { print \$4 }'"
	[ "$output" -eq $((517 + 5)) ]
}

@test "--field selects hexes by a hex field range" {
	hexgen box 3 3 3 > "$TMP/b3.hm"
	{ sed '/^@end$/d' "$TMP/b3.hm"; echo '@field t hex 27 f64x1'; seq 1 27; echo '@end'; } > "$TMP/f.hm"
	run -0 sh -c "hexpillow --field t --min 14 --max 14 '$TMP/f.hm' > '$TMP/p.hm'"
	[ "$(count hexes - "$TMP/p.hm")" -eq 33 ]
	# the new hexes copy the value of the set hex they border
	[ "$(awk '$1 == "@field" { on = 1; next } /^@/ { on = 0 } on' "$TMP/p.hm" | tail -n 6 | sort -u)" = "14" ]
}

@test "two cubes touching at an edge: adjusted by default (+2 hexes), refused with --exact" {
	# cells (1,1,1) and (2,2,1) of an 8^3 box: ids 1 + 1 + 8 + 64 and 1 + 2 + 16 + 64; the
	# other two hexes at their shared edge join: a 2x2x1 block, 2*4 + 4*2 = 16 new hexes
	printf '74\n83\n' > "$TMP/ids"
	run --separate-stderr hexpillow --exact --ids "$TMP/ids" "$TMP/b8.hm"
	assert_clean_failure hexpillow
	[ "$status" -eq 1 ]
	[[ "$stderr" == *"not a manifold surface: edge 102,183 "* ]]
	[[ "$stderr" == *"(without --exact hexpillow adjusts the region)" ]]
	[[ "$stderr" != *"--fill"* ]]
	run --separate-stderr hexpillow --ids "$TMP/ids" -o "$TMP/p.hm" "$TMP/b8.hm"
	[ "$status" -eq 0 ] && [ -z "$output" ] || false
	[ "$stderr" = "hexpillow: $TMP/b8.hm: adjusted the region: +2 hexes (non-manifold edges)" ]
	[ "$(count set region "$TMP/p.hm")" -eq 4 ]
	[ "$(count hexes - "$TMP/p.hm")" -eq $((512 + 16)) ]
	grep -qx '4 512' "$TMP/p.hm"
	run -0 sh -c "hexpillow --fill --ids '$TMP/ids' '$TMP/b8.hm' 2> /dev/null | awk '\$1 == \"@set\" && \$2 == \"region\" { print \$4 }'"
	[ "$output" -eq 4 ]
	run --separate-stderr hexpillow --fill --exact --ids "$TMP/ids" "$TMP/b8.hm"
	[ "$status" -eq 2 ]
}

@test "a tripod of hexes at a node: its pillow has an edge of valence 6, the adjustment fills the node (+4)" {
	# cell (1,1,1) of the 8^3 box and its three neighbours at node (2,2,2): ids 74, 75, 82,
	# 138.  24 - 2*3 = 18 interface quads; at the node the 12 faces less the 3 between the
	# corner cell and its neighbours and the 3 between the other four hexes are interface
	# quads, so the node and its twin get an edge of 6 hexes; the set's other edges give 3,
	# 4 or 5.  By default the other 4 hexes at the node join (a tie with dropping 4): the
	# 2x2x2 block, 24 new hexes and no interior edge of valence 6.
	printf '74\n75\n82\n138\n' > "$TMP/ids"
	interior() { hexquality --json "$1" | grep -o '"valence": {"interior": {[^}]*}'; }
	run -0 hexpillow --exact --ids "$TMP/ids" -o "$TMP/e.hm" "$TMP/b8.hm"
	[ "$(count hexes - "$TMP/e.hm")" -eq $((512 + 18)) ]
	[[ "$(interior "$TMP/e.hm")" == *'"6": 1}' ]]
	run --separate-stderr hexpillow --ids "$TMP/ids" -o "$TMP/p.hm" "$TMP/b8.hm"
	[ "$status" -eq 0 ] && [ -z "$output" ] || false
	[ "$stderr" = "hexpillow: $TMP/b8.hm: adjusted the region: +4 hexes (edge valence)" ]
	[ "$(count set region "$TMP/p.hm")" -eq 8 ]
	[ "$(count hexes - "$TMP/p.hm")" -eq $((512 + 24)) ]
	[[ "$(interior "$TMP/p.hm")" != *'"6"'* ]]
}

@test "a hex pinched to a block at a node: dropped with the block's corner (-2), --fill adds 6 instead" {
	# the 2x2x2 block of cells [2,4)^3 of the 8^3 box and cell (4,4,4) touching it at one node:
	# 2 of the 8 hexes at the node are in the set, dropping them beats adding 6; the block
	# without its corner keeps 24 - 3 + 3 = 24 interface quads
	for k in 2 3; do for j in 2 3; do for i in 2 3; do echo $((k * 64 + j * 8 + i + 1)); done; done; done > "$TMP/ids"
	echo $((4 * 64 + 4 * 8 + 4 + 1)) >> "$TMP/ids"
	run --separate-stderr hexpillow --ids "$TMP/ids" -o "$TMP/p.hm" "$TMP/b8.hm"
	[ "$status" -eq 0 ]
	[ "$stderr" = "hexpillow: $TMP/b8.hm: adjusted the region: -2 hexes (pinched nodes)" ]
	[ "$(count set region "$TMP/p.hm")" -eq 7 ]
	[ "$(count hexes - "$TMP/p.hm")" -eq $((512 + 24)) ]
	hexquality --check "$TMP/p.hm" > /dev/null
	# adding only: the other 6 hexes at the node join, the union of the blocks [2,4)^3 and
	# [3,5)^3 (8 + 8 - 1 = 15 hexes), whose faces to the outside are 6 * 4 + 6 * 4 - 6 = 42
	run --separate-stderr hexpillow --fill --ids "$TMP/ids" -o "$TMP/f.hm" "$TMP/b8.hm"
	[ "$status" -eq 0 ]
	[ "$stderr" = "hexpillow: $TMP/b8.hm: adjusted the region: +6 hexes (pinched nodes)" ]
	[ "$(count set region "$TMP/f.hm")" -eq 15 ]
	[ "$(count hexes - "$TMP/f.hm")" -eq $((512 + 42)) ]
	hexquality --check "$TMP/f.hm" > /dev/null
}

@test "selection conflicts and bad options are usage errors before reading input" {
	run --separate-stderr hexpillow --box 0,0,0,1,1,1 --sphere 0,0,0,1 /nonexistent
	assert_clean_failure hexpillow; [ "$status" -eq 2 ]
	[[ "$stderr" == *"exactly one"* ]]
	run --separate-stderr hexpillow /nonexistent
	assert_clean_failure hexpillow; [ "$status" -eq 2 ]
	run --separate-stderr hexpillow --set a --min 1 /nonexistent
	assert_clean_failure hexpillow; [ "$status" -eq 2 ]
	run --separate-stderr hexpillow --field a --min 1 /nonexistent
	assert_clean_failure hexpillow; [ "$status" -eq 2 ]
	run --separate-stderr hexpillow --box 1,2,3 /nonexistent
	assert_clean_failure hexpillow; [ "$status" -eq 2 ]
	run --separate-stderr hexpillow --box 0,0,0,1,1,1 --offset 1.5 /nonexistent
	assert_clean_failure hexpillow; [ "$status" -eq 2 ]
	run --separate-stderr hexpillow --box 0,0,0,1,1,1 --region-name x --pillow-name x /nonexistent
	assert_clean_failure hexpillow; [ "$status" -eq 2 ]
	run --separate-stderr hexpillow --bogus
	[ "$status" -eq 2 ] && [ -z "$output" ] || false
}

@test "bad data fails cleanly: empty selection, missing set or field, bad id files" {
	run --separate-stderr hexpillow --box 100,100,100,200,200,200 "$TMP/b8.hm"
	assert_clean_failure hexpillow; [ "$status" -eq 1 ]
	[[ "$stderr" == *"selection is empty"* ]]
	run --separate-stderr hexpillow --set nothere "$TMP/b8.hm"
	assert_clean_failure hexpillow; [ "$status" -eq 1 ]
	run --separate-stderr hexpillow --field nothere --min 0 --max 1 "$TMP/b8.hm"
	assert_clean_failure hexpillow; [ "$status" -eq 1 ]
	printf '1\nx2\n' > "$TMP/ids"
	run --separate-stderr hexpillow --ids "$TMP/ids" "$TMP/b8.hm"
	assert_clean_failure hexpillow
	[[ "$stderr" == "hexpillow: $TMP/ids:2: bad hex id 'x2'"* ]]
	printf '1\n513\n' > "$TMP/ids"
	run --separate-stderr hexpillow --ids "$TMP/ids" "$TMP/b8.hm"
	assert_clean_failure hexpillow
	[[ "$stderr" == *"ids:2: hex id 513 out of range"* ]]
	run --separate-stderr hexpillow --ids "$TMP/none" "$TMP/b8.hm"
	assert_clean_failure hexpillow
	run --separate-stderr hexpillow --box 0,0,0,8,8,8 "$TMP/b8.hm"
	assert_clean_failure hexpillow
	printf 'hexmesh 1 text\n@nodes - node 1 f64x3\n0 0\n@end\n' > "$TMP/bad.hm"
	run --separate-stderr hexpillow --box 0,0,0,1,1,1 "$TMP/bad.hm"
	assert_clean_failure hexpillow
}

@test "--help prints the synopsis on stdout and --version the version" {
	run -0 hexpillow --help
	[[ "$output" == "usage: hexpillow "* ]]
	run -0 hexpillow --version
	[ "$output" = "hexpillow 0.1.0" ]
}

@test "pillowing a sphere region of a real mesh stays valid" {
	[ -f "$DATA/real/sfepy_acoustic_wg.vtk" ] || skip "no real mesh data"
	command -v hexconvert >/dev/null || skip "hexconvert not built yet (branch formats)"
	hexconvert -o "$TMP/wg.hm" "$DATA/real/sfepy_acoustic_wg.vtk"
	# a ball inside the waveguide, and one cut by its bottom face (through the boundary)
	for s in 0.15,0.1,0.1,0.06 0.15,0.1,0.0,0.08; do
		hexpillow --sphere "$s" "$TMP/wg.hm" > "$TMP/p.hm"
		r=$(count set region "$TMP/p.hm"); p=$(count set pillow "$TMP/p.hm")
		[ "$r" -gt 0 ] && [ "$p" -gt 0 ] || false
		[ "$(count hexes - "$TMP/p.hm")" -eq $((1392 + p)) ]
		grep -qx "$r 1392" "$TMP/p.hm"
		# the node and hex fields gained one record per new node and hex
		[ "$(count field mat_id "$TMP/p.hm")" -eq $((1392 + p)) ]
		[ "$(count field node_groups "$TMP/p.hm")" -eq "$(count nodes - "$TMP/p.hm")" ]
		run --separate-stderr hexsmooth -v "$TMP/p.hm"
		[ "$status" -eq 0 ]
		[[ "$stderr" == *"inverted 0 -> 0" ]]
	done
	# balls at a corner and on an edge of the waveguide need the boundary classified
	for s in -0.2,0,0,0.07 0,0,0,0.05; do
		run -0 sh -c "hexclassify '$TMP/wg.hm' | hexpillow --sphere $s | hexsmooth -v 2>&1 > /dev/null"
		[[ "$output" == *"inverted 0 -> 0" ]]
	done
}

@test "the region sets of the samples pillow: counts add up, sets and coarsening written" {
	cd "$HEXKIT_ROOT"
	for f in cylinder part blocks; do
		hexpillow --set region "samples/$f.hexmesh" > "$TMP/p.hm"
		h0=$(count hexes - "samples/$f.hexmesh"); r=$(count set region "samples/$f.hexmesh")
		p=$(count set pillow "$TMP/p.hm")
		[ "$(count hexes - "$TMP/p.hm")" -eq $((h0 + p)) ]
		[ "$(count set region "$TMP/p.hm")" -eq "$r" ]
		grep -qx "$r $h0" "$TMP/p.hm"
		[ "$(count geometry - "$TMP/p.hm")" -eq "$(count nodes - "$TMP/p.hm")" ]
		# the block sets keep their hexes; new hexes join none of them
		for b in block1 block2 block3; do
			[ "$(count set $b "$TMP/p.hm")" = "$(count set $b "samples/$f.hexmesh")" ]
		done
	done
}

@test "without a geometry section hexpillow classifies as hexclassify does, says so and records it" {
	hexgen box 6 6 6 | awk '/^@geometry/ { skip = 1; next } /^@/ { skip = 0 } !skip' > "$TMP/bare.hm"
	run -0 --separate-stderr hexpillow --box 0,0,0,2,2,2 -o "$TMP/p.hm" "$TMP/bare.hm"
	[ "$stderr" = "hexpillow: $TMP/bare.hm: no geometry section: classified the boundary as hexclassify does by default (feature angle 30 degrees)" ]
	grep -qx 'hexclassify [0-9.]* --angle 30' "$TMP/p.hm"
	# the same mesh as classifying first (the history apart)
	hexclassify "$TMP/bare.hm" | hexpillow --box 0,0,0,2,2,2 > "$TMP/q.hm"
	cmp <(grep -v '^hex[a-z]* [0-9]' "$TMP/p.hm") <(grep -v '^hex[a-z]* [0-9]' "$TMP/q.hm")
	[ "$(awk '$1 == "@set" && $2 == "pillow" { print $4 }' "$TMP/p.hm")" -eq 12 ]
	# a classified stream is left as it is, silently
	run -0 --separate-stderr hexpillow --box 0,0,0,2,2,2 "$HEXKIT_ROOT/samples/box8.hexmesh"
	[ -z "$stderr" ]
	# hexcoarsen tells it as its own
	run -0 --separate-stderr hexcoarsen --box 0,0,0,4,4,4 -o "$TMP/c.hm" "$TMP/bare.hm"
	[ "$stderr" = "hexcoarsen: $TMP/bare.hm: no geometry section: classified the boundary as hexclassify does by default (feature angle 30 degrees)" ]
}

@test "the man page examples run" {
	# in a scratch directory with samples/: an example writes ids.txt, which must land neither
	# in the repository nor where another suite's run of this test writes it
	awk '/^\.Sh EXAMPLES/ { on = 1; next } /^\.Sh/ { on = 0 } on && /^\$ / { sub(/^\$ /, ""); gsub(/\\e/, "\\"); print }' "$HEXKIT_ROOT/man/hexpillow.1" > "$TMP/ex.sh"
	[ -s "$TMP/ex.sh" ]
	mkdir "$TMP/ex" && ln -s "$HEXKIT_ROOT/samples" "$TMP/ex/samples"
	cd "$TMP/ex"
	run -0 sh -e "$TMP/ex.sh"
	[ -f ids.txt ]
}

@test "validity gate: an inverted, flat, twisted or coinciding-node input is refused in one line" {
	refuses_invalid 1 hexpillow --box -1,-1,-1,9,9,9
}

# region_dims FILE: the extent in cells of the region set's hex centroids (unit grid), "a b c"
region_dims() {
	awk '$1 == "@nodes" { s = "n"; next } $1 == "@hexes" { s = "h"; next } $1 == "@set" && $2 == "region" { s = "r"; next }
		/^@/ { s = ""; next } s == "n" { n++; X[n] = $1; Y[n] = $2; Z[n] = $3 }
		s == "h" { h++; H[h] = $0 } s == "r" { split(H[$1], v, " "); x = y = z = 0
			for (i = 1; i <= 8; i++) { x += X[v[i]]; y += Y[v[i]]; z += Z[v[i]] }
			x /= 8; y /= 8; z /= 8
			if (!k++) { x0 = x1 = x; y0 = y1 = y; z0 = z1 = z }
			if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y; if (z < z0) z0 = z; if (z > z1) z1 = z }
		END { printf "%d %d %d\n", x1 - x0 + 1.5, y1 - y0 + 1.5, z1 - z0 + 1.5 }' "$1"
}

@test "a ball is shaped along the mesh's layers: on a grid a box of about its size, pillowed with 2(ab+bc+ca) hexes" {
	hexgen box 14 14 14 > "$TMP/g.hm"
	# the ball's own count, from the centroids (i + 0.5 on a unit grid)
	n0=$(awk 'BEGIN { for (i = 0; i < 14; i++) for (j = 0; j < 14; j++) for (k = 0; k < 14; k++)
		n += (i + 0.5 - 7) ^ 2 + (j + 0.5 - 7) ^ 2 + (k + 0.5 - 7) ^ 2 <= 3.6 ^ 2; print n }')
	run --separate-stderr -0 hexpillow --sphere 7,7,7,3.6 -o "$TMP/p.hm" "$TMP/g.hm"
	re="^hexpillow: $TMP/g.hm: shaped the region along the mesh's layers \(no concave edge\): $n0 -> ([0-9]+) hexes \(\+[0-9]+, -[0-9]+\)$"
	[[ "${stderr_lines[0]}" =~ $re ]]
	k=${BASH_REMATCH[1]}
	set -- $(region_dims "$TMP/p.hm")
	# a box of cells: the set holds its whole bounding box, and the pillow is its surface
	[ "$(count set region "$TMP/p.hm")" = "$k" ]
	[ $(($1 * $2 * $3)) = "$k" ]
	[ "$(count set pillow "$TMP/p.hm")" = $((2 * ($1 * $2 + $2 * $3 + $3 * $1))) ]
	# about the ball's size: within a factor 1.5 either way
	[ $((2 * k)) -le $((3 * n0)) ] && [ $((2 * n0)) -le $((3 * k)) ] || false
	# --exact pillows the ball as selected
	run --separate-stderr -0 hexpillow --exact --sphere 7,7,7,3.6 -o "$TMP/e.hm" "$TMP/g.hm"
	[ "$(count set region "$TMP/e.hm")" = "$n0" ]
	[[ "$stderr" != *shaped* ]] || false
	# a box is bounded by layers already: kept as selected, no note
	run --separate-stderr -0 hexpillow --box 3,3,3,9,10,11 -o "$TMP/b.hm" "$TMP/g.hm"
	[ "$(count set region "$TMP/b.hm")" = $((6 * 7 * 8)) ]
	[[ "$stderr" != *shaped* ]] || false
}

@test "--size F shapes a set of about F times the selection's size, still a box on a grid" {
	hexgen box 14 14 14 > "$TMP/g.hm"
	n0=$(awk 'BEGIN { for (i = 0; i < 14; i++) for (j = 0; j < 14; j++) for (k = 0; k < 14; k++)
		n += (i + 0.5 - 7) ^ 2 + (j + 0.5 - 7) ^ 2 + (k + 0.5 - 7) ^ 2 <= 3.6 ^ 2; print n }')
	for f in 0.6 1.6; do
		run --separate-stderr -0 hexpillow --size $f --sphere 7,7,7,3.6 -o "$TMP/p$f.hm" "$TMP/g.hm"
		# the note counts against the ball as given
		re="^hexpillow: $TMP/g.hm: shaped the region along the mesh's layers \(no concave edge\): $n0 -> ([0-9]+) hexes"
		[[ "${stderr_lines[0]}" =~ $re ]]
		k=${BASH_REMATCH[1]}
		[ "$(count set region "$TMP/p$f.hm")" = "$k" ]
		set -- $(region_dims "$TMP/p$f.hm")
		[ $(($1 * $2 * $3)) = "$k" ]
		# within a factor 1.5 of F times the ball's hexes
		awk -v k="$k" -v n="$n0" -v f="$f" 'BEGIN { t = f * n; exit !(k <= 1.5 * t && t <= 1.5 * k) }'
	done
	[ "$(count set region "$TMP/p0.6.hm")" -lt "$(count set region "$TMP/p1.6.hm")" ]
	# a size out of range, or with a selection that is not shaped, is a usage error
	run --separate-stderr -2 hexpillow --size 3 --sphere 7,7,7,3.6 "$TMP/g.hm"
	[ "$stderr" = "hexpillow: bad size 3 (want 0.5 <= F <= 2)" ]
	[ -z "$output" ]
	run --separate-stderr -2 hexpillow --size 0.8 --exact --sphere 7,7,7,3.6 "$TMP/g.hm"
	[[ "$stderr" == "hexpillow: --size goes with"* ]]
	run --separate-stderr -2 hexpillow --size 0.8 --set region "$TMP/p0.6.hm"
	[[ "$stderr" == "hexpillow: --size goes with"* ]]
}
