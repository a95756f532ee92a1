#!/usr/bin/env bats
# hexgen: counts from first principles for every family, classification, determinism,
# refusals, usage = man SYNOPSIS, man page examples.
bats_require_minimum_version 1.5.0
load test_helper
load gen_helper

setup() { TMP="$BATS_TEST_TMPDIR"; S="$BATS_FILE_TMPDIR"; }

# The unstructured families jittered (seed 11), made once for the two tests reading them
# (hexgen butterfly takes a CPU second).
setup_file() {
	local fam
	for fam in cubesphere butterfly ljunction pillowbox; do
		"$BATS_TEST_DIRNAME/../bin/hexgen" $fam --jitter 0.2 --seed 11 > "$BATS_FILE_TMPDIR/$fam.hm"
	done
}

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
		! cmp -s "$TMP/a.hm" "$TMP/c.hm" || false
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

@test "the output is checked whole and stamped last; --no-check leaves it unstamped; a stage writes the same either way" {
	for fam in "box 3 2 2" "cylinder --angular 4" "part --angular 4" "blocks --levels 2 --cells 2 --region-depth 2" "cubesphere --cells 2" \
		"butterfly --cells 2 --axial 2" "ljunction --cells 2" "pillowbox --cells 4"; do
		# shellcheck disable=SC2086 # the family and its options are words
		hexgen $fam > "$TMP/s.hm"
		# the stamp is the last section: one record, a 16-digit digest
		[ "$(tail -n 3 "$TMP/s.hm" | head -n 1)" = "@checked - global 1 text" ]
		tail -n 2 "$TMP/s.hm" | head -n 1 | grep -Eqx '1 [0-9a-f]{16}'
		# shellcheck disable=SC2086
		hexgen $fam --no-check > "$TMP/u.hm"
		[ "$(grep -c '^@checked' "$TMP/u.hm")" -eq 0 ]
		# hexconvert --check stamps the same mesh with the same record
		[ "$(hexconvert --check "$TMP/u.hm" | tail -n 2)" = "$(tail -n 2 "$TMP/s.hm")" ]
	done
	# hexpillow trusts the stamp: the same output as after its own whole check (but the history)
	hexgen box 6 6 6 | hexpillow --box 2,2,2,4,4,4 | grep -v '^hexgen ' > "$TMP/ps"
	hexgen box 6 6 6 --no-check | hexpillow --box 2,2,2,4,4,4 | grep -v '^hexgen ' > "$TMP/pu"
	cmp "$TMP/ps" "$TMP/pu"
	grep -qx '@checked - global 1 text' "$TMP/ps"
	# an edited coordinate makes the stamp stale: the next gate checks the whole mesh again
	hexgen box 6 5 4 | awk 'NR == 104 { $0 = "5.2 2.1 2.3" } 1' > "$TMP/inv.hm"
	run -0 --separate-stderr hexpillow --box 1,1,1,2,2,2 "$TMP/inv.hm"
	[ "$stderr" = "hexpillow: $TMP/inv.hm: left to the operation and the output gate (away from the region or of a kind it resolves): 4 hexes inverted: 40 46 70 76" ]
	run -1 --separate-stderr hexpillow --box 2,1,1,4,3,3 "$TMP/inv.hm"
	[ -z "$output" ]
	[[ "$stderr" == *"invalid input: 4 hexes inverted: 40 46 70 76"* ]]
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

# sing FILE KEY: a number from hexinfo --json --singularities
sing() { hexinfo --json --singularities "$1" | sed -n "s/.*\"$2\": \([0-9]*\).*/\1/p"; }
# kinds FILE: the per-kind curve lines of hexinfo --singularities
kinds() { hexinfo --singularities "$1" | sed -n 's/^  \(interior\|boundary\)/\1/p'; }

@test "cubesphere: counts from the 7 blocks; 20 valence-3 curves, 7 components" {
	for c in "3 2" "4 4" "5 3" "3 5"; do
		set -- $c
		hexgen cubesphere --cells $1 --radial $2 --radius 2 > "$TMP/s.hm"
		# the inner cube's lattice, then per radial layer a cube surface of 6 N^2 + 2 nodes
		[ "$(count nodes - "$TMP/s.hm")" -eq $(( ($1 + 1) ** 3 + $2 * (6 * $1 * $1 + 2) )) ]
		[ "$(count hexes - "$TMP/s.hm")" -eq $(( $1 ** 3 + 6 * $1 * $1 * $2 )) ]
		[ "$(entities "$TMP/s.hm" 0)" -eq 0 ]
		[ "$(entities "$TMP/s.hm" 1)" -eq 0 ]
		[ "$(entities "$TMP/s.hm" 2)" -eq 1 ]
		# the cube and the inner half of the radial layers
		[ "$(count set region "$TMP/s.hm")" -eq $(( $1 ** 3 + 6 * $1 * $1 * ($2 / 2) )) ]
		[ "$(sing "$TMP/s.hm" interior_singular_edges)" -eq $(( 12 * $1 + 8 * $2 )) ]
		[ "$(sing "$TMP/s.hm" boundary_singular_edges)" -eq 0 ]
		[ "$(sing "$TMP/s.hm" singular_nodes)" -eq 8 ]
		[ "$(sing "$TMP/s.hm" components)" -eq 7 ]
		[ "$(sing "$TMP/s.hm" sheets)" -eq 4 ]
		[ "$(sing "$TMP/s.hm" chords)" -eq 6 ]
		# lengths ascending: the 8 corner curves (NR) and the 12 cube edges (N)
		if [ "$2" -lt "$1" ]; then want="$2:8 $1:12"; elif [ "$2" -gt "$1" ]; then want="$1:12 $2:8"; else want="$1:20"; fi
		[ "$(kinds "$TMP/s.hm")" = "interior valence 3 (3 hexes): 20 curves, length $want" ]
	done
	hexgen cubesphere --cells 4 --radial 4 > "$TMP/s.hm"
	[ "$(kinds "$TMP/s.hm")" = "interior valence 3 (3 hexes): 20 curves, length 4:20" ]
}

@test "butterfly: the O-grid wraps the ends; the swept cylinder has 4 end-to-end curves" {
	hexgen butterfly --cells 3 --axial 5 --radial 2 > "$TMP/b.hm"
	[ "$(count nodes - "$TMP/b.hm")" -eq $(( 16 * 6 + 2 * (2 * 9 + 4 * 15 + 2) )) ]
	[ "$(count hexes - "$TMP/b.hm")" -eq $(( 45 + 2 * (18 + 60) )) ]
	[ "$(entities "$TMP/b.hm" 0)" -eq 0 ]
	[ "$(entities "$TMP/b.hm" 1)" -eq 2 ]
	[ "$(entities "$TMP/b.hm" 2)" -eq 3 ]
	# box edges: 8 across (3 edges) and 4 along z (5), corner curves 8 (2); rims: 2 x 4 curves of 3
	[ "$(kinds "$TMP/b.hm")" = "interior valence 3 (3 hexes): 20 curves, length 2:8 3:8 5:4
boundary valence 3 (2 hexes): 8 curves, length 3:8" ]
	[ "$(sing "$TMP/b.hm" singular_nodes)" -eq 16 ]
	[ "$(sing "$TMP/b.hm" components)" -eq 7 ]
	hexgen cylinder --angular 3 --radial 2 --axial 5 > "$TMP/c.hm"
	[ "$(kinds "$TMP/c.hm")" = "interior valence 3 (3 hexes): 4 curves, length 5:4" ]
	[ "$(sing "$TMP/c.hm" singular_nodes)" -eq 0 ]
	[ "$(sing "$TMP/c.hm" components)" -eq 5 ]
}

@test "ljunction: padded L, its feature curves inside with valence 3 and 5" {
	for n in 2 3 4; do
		hexgen ljunction --cells $n > "$TMP/l.hm"
		# the L prism's lattice, then one twin per boundary node
		all=$(( (3 * n * n + 4 * n + 1) * (n + 1) )) inner=$(( (3 * n * n - 4 * n + 1) * (n - 1) ))
		[ "$(count nodes - "$TMP/l.hm")" -eq $(( 2 * all - inner )) ]
		[ "$(count hexes - "$TMP/l.hm")" -eq $(( 3 * n ** 3 + 14 * n * n )) ]
		[ "$(entities "$TMP/l.hm" 0)" -eq 12 ]
		[ "$(entities "$TMP/l.hm" 1)" -eq 18 ]
		[ "$(entities "$TMP/l.hm" 2)" -eq 8 ]
		[ "$(kinds "$TMP/l.hm")" = "interior valence 3 (3 hexes): 27 curves, length 1:10 $n:13 $((2 * n)):4
interior valence 5 (5 hexes): 3 curves, length 1:2 $n:1
boundary valence 3 (2 hexes): 18 curves, length $n:14 $((2 * n)):4" ]
		[ "$(sing "$TMP/l.hm" singular_nodes)" -eq 24 ]
	done
}

@test "pillowbox: 12 + 8 valence-3 and 12 valence-5 curves, 33 components" {
	for c in "5 1" "6 2" "8 4"; do
		set -- $c
		hexgen pillowbox --cells $1 --inner $2 > "$TMP/p.hm"
		[ "$(count hexes - "$TMP/p.hm")" -eq $(( $1 ** 3 + 6 * $2 * $2 )) ]
		[ "$(count nodes - "$TMP/p.hm")" -eq $(( ($1 + 1) ** 3 + 6 * $2 * $2 + 2 )) ]
		[ "$(count set region "$TMP/p.hm")" -eq $(( $2 ** 3 + 6 * $2 * $2 )) ]
		[ -z "$(count set pillow "$TMP/p.hm")" ]
		[ "$(entities "$TMP/p.hm" 0)" -eq 8 ]
		if [ "$2" -eq 1 ]; then
			[ "$(kinds "$TMP/p.hm")" = "interior valence 3 (3 hexes): 20 curves, length 1:20
interior valence 5 (5 hexes): 12 curves, length 1:12" ]
		else
			[ "$(kinds "$TMP/p.hm")" = "interior valence 3 (3 hexes): 20 curves, length 1:8 $2:12
interior valence 5 (5 hexes): 12 curves, length $2:12" ]
		fi
		[ "$(sing "$TMP/p.hm" singular_nodes)" -eq 16 ]
		[ "$(sing "$TMP/p.hm" components)" -eq 33 ]
	done
}

@test "unstructured families: deterministic, valid, jitter keeps the structure, refusals" {
	for fam in cubesphere butterfly ljunction pillowbox; do
		cp "$S/$fam.hm" "$TMP/a.hm"
		HEXKIT_THREADS=1 hexgen $fam --jitter 0.2 --seed 11 > "$TMP/b.hm"
		cmp "$TMP/a.hm" "$TMP/b.hm"
		hexgen $fam --jitter 0.2 --seed 12 > "$TMP/c.hm"
		! cmp -s "$TMP/a.hm" "$TMP/c.hm" || false
		run -0 hexquality --check "$TMP/a.hm"
		cmp <(HEXKIT_THREADS=1 hexinfo --json --singularities "$TMP/a.hm") <(HEXKIT_THREADS=2 hexinfo --json --singularities "$TMP/a.hm")
		hexgen $fam > "$TMP/d.hm"
		[ "$(kinds "$TMP/a.hm")" = "$(kinds "$TMP/d.hm")" ]
		# the classification is the one the dihedral angles give (a threshold between the
		# right angles and the smooth surfaces' turn; hexclassify's default 30 is below the latter)
		hexclassify --force --angle 45 "$TMP/d.hm" > "$TMP/r.hm"
		cmp <(records geometry - "$TMP/d.hm" | cut -d' ' -f1) <(records geometry - "$TMP/r.hm" | cut -d' ' -f1)
	done
	for args in "cubesphere --cells 0" "cubesphere --angular 3" "butterfly --radius 0" "ljunction --radial 2" \
		"pillowbox --inner 5" "pillowbox --cells 6 --inner 3" "pillowbox --cells 2 --inner 1" "cubesphere --jitter 0.5"; do
		run --separate-stderr hexgen $args
		[ "$status" -eq 2 ] || { echo "hexgen $args: status $status"; return 1; }
		assert_clean_failure hexgen || { echo "hexgen $args"; return 1; }
	done
}

@test "unstructured families: VTK reads them and its Verdict scaled Jacobian agrees" {
	/usr/bin/python3 -c 'import vtkmodules.vtkFiltersVerdict' 2>/dev/null || skip "no python3 vtk"
	for fam in cubesphere butterfly ljunction pillowbox; do
		hexconvert -o "$TMP/$fam.vtk" "$S/$fam.hm"
	done
	run /usr/bin/python3 "$HEXKIT_ROOT/tests/vtk_crosscheck.py" "$TMP"/{cubesphere,butterfly,ljunction,pillowbox}.vtk
	[ "$status" -eq 0 ] || { echo "$output"; false; }
	[ "$(grep -c ' hexes, 0 differing values$' <<< "$output")" -eq 4 ]
}

@test "the man page examples run" {
	run_examples hexgen
	[ "$(count hexes - "$TMP/ex/box8.hexmesh")" -eq 512 ]
	[ -s "$TMP/ex/blocks.hexmesh" ]
}
