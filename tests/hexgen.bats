#!/usr/bin/env bats
# hexgen: counts from first principles for every family, classification, determinism,
# refusals, usage = man SYNOPSIS, man page examples.
bats_require_minimum_version 1.5.0
load test_helper
load gen_helper

setup() { TMP="$BATS_TEST_TMPDIR"; }

@test "--help prints the man page SYNOPSIS" {
	run -0 hexgen --help
	[ "$(usage_words hexgen)" = "$(synopsis_words hexgen)" ]
	run -0 hexgen --version
	[ "$output" = "hexgen 0.1.0" ]
}

@test "box: (N+1)^3 nodes, N^3 hexes, 8 vertices, 12 curves, 6 surfaces" {
	hexgen box 3 4 5 > "$TMP/b.hm"
	[ "$(count nodes - "$TMP/b.hm")" -eq $((4 * 5 * 6)) ]
	[ "$(count hexes - "$TMP/b.hm")" -eq 60 ]
	[ "$(entities "$TMP/b.hm" 0)" -eq 8 ]
	[ "$(entities "$TMP/b.hm" 1)" -eq 12 ]
	[ "$(entities "$TMP/b.hm" 2)" -eq 6 ]
	# interior nodes: (NX-1)(NY-1)(NZ-1) of dimension 3
	[ "$(records geometry - "$TMP/b.hm" | awk '$1 == 3' | wc -l)" -eq $((2 * 3 * 4)) ]
}

@test "cylinder: counts from the O-grid for several resolutions" {
	for c in "2 1 2" "4 2 3" "8 4 16" "6 3 5"; do
		set -- $c
		hexgen cylinder --angular $1 --radial $2 --axial $3 --radius 2 --height 5 > "$TMP/c.hm"
		v=$(( ($1 + 1) * ($1 + 1) + 4 * $1 * $2 )) f=$(( $1 * $1 + 4 * $1 * $2 ))
		[ "$(count nodes - "$TMP/c.hm")" -eq $(( v * ($3 + 1) )) ]
		[ "$(count hexes - "$TMP/c.hm")" -eq $(( f * $3 )) ]
		[ "$(entities "$TMP/c.hm" 0)" -eq 0 ]
		[ "$(entities "$TMP/c.hm" 1)" -eq 2 ]
		[ "$(entities "$TMP/c.hm" 2)" -eq 3 ]
		# boundary nodes: 2 caps of V nodes, plus the side wall's 4 NA (NZ - 1)
		[ "$(records geometry - "$TMP/c.hm" | awk '$1 < 3' | wc -l)" -eq $(( 2 * v + 4 * $1 * ($3 - 1) )) ]
		[ "$(count set region "$TMP/c.hm")" -eq $(( f * ($3 - 2 * ($3 / 4)) )) ]
	done
}

@test "part: counts from the cell layout, 8 vertices, 20 curves, 11 surfaces" {
	for c in "8 4 4 3" "4 4 2 2" "6 5 3 2"; do
		set -- $c
		hexgen part --angular $1 --radial $2 --layers $3 --boss-layers $4 > "$TMP/p.hm"
		f=$(( 12 * $1 * $2 + 18 * $1 * $1 )) b=$(( 32 * $1 ))
		e=$(( (4 * f + b) / 2 ))
		v=$(( e - f - 2 )) fb=$(( 4 * $1 * ($2 / 2) )) vb=$(( 4 * $1 * ($2 / 2 + 1) ))
		[ "$(count hexes - "$TMP/p.hm")" -eq $(( f * $3 + fb * $4 )) ]
		[ "$(count nodes - "$TMP/p.hm")" -eq $(( v * ($3 + 1) + vb * $4 )) ]
		[ "$(entities "$TMP/p.hm" 0)" -eq 8 ]
		[ "$(entities "$TMP/p.hm" 1)" -eq 20 ]
		[ "$(entities "$TMP/p.hm" 2)" -eq 11 ]
	done
}

@test "blocks: counts level by level, 8K vertices, 12K curves, 1+5K surfaces, merged volumes" {
	hexgen blocks --levels 3 --cells 4 --region-depth 5 > "$TMP/k.hm"
	[ "$(count hexes - "$TMP/k.hm")" -eq $(( (144 + 64 + 16) * 4 )) ]
	# levels 0-4: 13x13 nodes, 5-8: 9x9, 9-12: 5x5
	[ "$(count nodes - "$TMP/k.hm")" -eq $(( 5 * 169 + 4 * 81 + 4 * 25 )) ]
	[ "$(entities "$TMP/k.hm" 0)" -eq 24 ]
	[ "$(entities "$TMP/k.hm" 1)" -eq 36 ]
	[ "$(entities "$TMP/k.hm" 2)" -eq 16 ]
	[ "$(entities "$TMP/k.hm" 3)" -eq 3 ]
	[ "$(count set block1 "$TMP/k.hm")" -eq 576 ]
	[ "$(count set block3 "$TMP/k.hm")" -eq 64 ]
	# the top 5 layers: 4 of the top block (16 hexes each), 1 of the middle one (64)
	[ "$(count set region "$TMP/k.hm")" -eq $(( 4 * 16 + 64 )) ]
	hexgen blocks --levels 2 --cells 3 --size 0.5 > "$TMP/k2.hm"
	[ "$(count hexes - "$TMP/k2.hm")" -eq $(( (36 + 9) * 3 )) ]
	[ "$(entities "$TMP/k2.hm" 0)" -eq 16 ]
}

@test "the same arguments give the same bytes; another seed another mesh" {
	for fam in "box 4 4 4" cylinder part blocks; do
		hexgen $fam --jitter 0.2 --seed 11 > "$TMP/a.hm"
		hexgen $fam --jitter 0.2 --seed 11 > "$TMP/b.hm"
		cmp "$TMP/a.hm" "$TMP/b.hm"
		hexgen $fam --jitter 0.2 --seed 12 > "$TMP/c.hm"
		! cmp -s "$TMP/a.hm" "$TMP/c.hm"
	done
}

@test "jitter keeps boundary nodes on the geometry: the angles give the same classification" {
	for fam in "box 5 5 5" cylinder part blocks; do
		hexgen $fam --jitter 0.3 --seed 4 > "$TMP/j.hm"
		hexclassify --force "$TMP/j.hm" > "$TMP/r.hm"
		records geometry - "$TMP/j.hm" | cut -d' ' -f1 > "$TMP/d0"
		records geometry - "$TMP/r.hm" | cut -d' ' -f1 > "$TMP/d1"
		cmp "$TMP/d0" "$TMP/d1"
	done
	# cylinder wall nodes stay on the circle of radius 1
	hexgen cylinder --jitter 0.3 > "$TMP/j.hm"
	paste -d' ' <(records nodes - "$TMP/j.hm") <(records geometry - "$TMP/j.hm") |
		awk '$4 == 2 && $3 > 0 && $3 < 4 { r = sqrt($1 * $1 + $2 * $2); if (r < 1 - 1e-12 || r > 1 + 1e-12) bad++ }
		     END { exit bad > 0 }'
}

@test "the generated classification is the one hexclassify derives" {
	hexgen cylinder > "$TMP/c.hm"
	hexclassify --force "$TMP/c.hm" > "$TMP/r.hm"
	cmp <(records geometry - "$TMP/c.hm") <(records geometry - "$TMP/r.hm")
	hexgen part > "$TMP/p.hm"
	hexclassify --force "$TMP/p.hm" > "$TMP/r.hm"
	cmp <(records geometry - "$TMP/p.hm") <(records geometry - "$TMP/r.hm")
}

@test "-b writes the binary variant, -o a file, history records the command" {
	hexgen cylinder --angular 4 -b > "$TMP/c.hmb"
	head -n 1 "$TMP/c.hmb" | grep -q binary
	run -0 hexgen part --angular 4 -o "$TMP/p.hm"
	[ -z "$output" ]
	grep -qx 'hexgen 0.1.0 part --angular 4 -o '"$TMP/p.hm" "$TMP/p.hm"
}

@test "bad arguments: one stderr line, exit 2, empty stdout" {
	for args in "" "cone" "box" "box 2 2" "box 0 2 2" "box 2 2 2 --jitter 0.5" "box 2 2 2 --size 1,1" \
		"box 2 2 2 --size 1,0,1" "box 2 2 2 --radius 1" "box 2 2 2 extra" "cylinder --angular 1" \
		"cylinder --radial 0" "cylinder --radius -1" "cylinder --height 0" "cylinder --layers 2" \
		"cylinder --bogus" "cylinder --axial" "part --radial 1" "part --boss-layers 0" "part --size x" \
		"part --jitter 0.49 --seed 2" "blocks --levels 0" "blocks --region-depth 13" "blocks --cells 4x" \
		"blocks --seed -1" "blocks --angular 4"; do
		run --separate-stderr hexgen $args
		[ "$status" -eq 2 ] || { echo "hexgen $args: status $status"; return 1; }
		assert_clean_failure hexgen || { echo "hexgen $args"; return 1; }
	done
}

@test "the man page examples run" {
	run_examples hexgen
	[ "$(count hexes - "$TMP/ex/box8.hexmesh")" -eq 512 ]
	[ -s "$TMP/ex/blocks.hexmesh" ]
}
