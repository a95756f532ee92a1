#!/usr/bin/env bats
# hexconvert: every real mesh against its MANIFEST, orientation repair, round trips through
# every format, sets, mixed meshes, --strict, bad input, options, the man page examples.
bats_require_minimum_version 1.5.0
load test_helper

setup() {
	TMP="$BATS_TEST_TMPDIR" # (bats removes it: no mktemp and rm a test)
	hexgen box 3 2 2 --jitter 0.3 --seed 5 > "$TMP/box.hexmesh"
}

need_data() { [ -d "$DATA/real" ] || skip "no test meshes in $DATA"; }

# counts FILE: "nodes hexes" of a native text stream
counts() { awk '/^@nodes /{n=$4} /^@hexes /{h=$4} END{print n, h}' "$1"; }
# nodes FILE: the @nodes payload (coordinates, %.17g-exact text)
nodes() { sed -n '/^@nodes /,/^@hexes /p' "$1"; }
hexes() { sed -n '/^@hexes /,/^@/p' "$1" | sed '$d'; }

@test "every real mesh converts with the MANIFEST's node and hex counts" {
	need_data
	while IFS="$(printf '\t')" read -r file repo path commit lic fmt nn nh rest; do
		[ "$file" = file ] && continue
		run -0 hexconvert -q -a "$DATA/real/$file"
		printf '%s\n' "$output" > "$TMP/out.hexmesh"
		[ "$(counts "$TMP/out.hexmesh")" = "$nn $nh" ] || { echo "$file: $(counts "$TMP/out.hexmesh"), want $nn $nh"; return 1; }
	done < "$DATA/real/MANIFEST.tsv"
}

@test "the gmsh meshes convert from MSH 2.2, MSH 4.1, MEDIT and VTK with 6272, 3860 and 1519 hexes" {
	need_data
	for pair in swept_cylinder:6272 plate_with_holes:3860 stacked_blocks:1519; do
		base=${pair%%:*} want=${pair##*:}
		first=
		for ext in _v22.msh _v41.msh .mesh .vtk; do
			hexconvert -q "$DATA/gmsh/$base$ext" > "$TMP/g.hexmesh"
			set -- $(counts "$TMP/g.hexmesh")
			[ "$2" = "$want" ] || { echo "$base$ext: $2 hexes, want $want"; return 1; }
			[ -z "$first" ] || [ "$first" = "$1" ] || { echo "$base$ext: $1 nodes, other files $first"; return 1; }
			first=$1
		done
	done
}

@test "left-handed hexes are reordered and reported with the MANIFEST's counts" {
	need_data
	run --separate-stderr -0 hexconvert "$DATA/real/dealii_grid_in_msh_01.3da.v41.msh" -o "$TMP/d.hexmesh"
	[ "$stderr" = "hexconvert: $DATA/real/dealii_grid_in_msh_01.3da.v41.msh: 200 left-handed hexes reordered to positive orientation (200 in 1 component numbered left-handed throughout, mirrored; 0 disagreeing with their neighbours)" ]
	run --separate-stderr -0 hexconvert "$DATA/real/gmds_hexa.vtk" -o "$TMP/g.hexmesh"
	[[ "$stderr" == *": 3003 left-handed hexes reordered to positive orientation ("* ]]
	# Afterwards no hex is inverted: re-importing reports nothing.
	for f in d g; do
		run --separate-stderr -0 sh -c "hexconvert -q -t vtk '$TMP/$f.hexmesh' | hexconvert -f vtk -o '$TMP/$f.again.hexmesh'"
		[ -z "$stderr" ] || { echo "$f: $stderr"; return 1; }
	done
}

@test "hexquality finds no inverted hex after conversion, and the MANIFEST's count with --keep-orientation" {
	need_data
	command -v hexquality > /dev/null || skip "hexquality is not built"
	while IFS="$(printf '\t')" read -r file repo path commit lic fmt nn nh notes; do
		[ "$file" = file ] && continue
		left=$(printf '%s\n' "$notes" | sed -n 's/.*hex_inverted_all8=\([0-9]*\).*/\1/p')
		[ -n "$left" ] || continue
		run -0 sh -c "hexconvert -q '$DATA/real/$file' | hexquality --json"
		[[ "$output" == *'"inverted": 0,'* ]] || { echo "$file: $output"; return 1; }
		run -0 sh -c "hexconvert -q --keep-orientation '$DATA/real/$file' | hexquality --json"
		[[ "$output" == *"\"inverted\": $left,"* ]] || { echo "$file kept: want $left inverted"; return 1; }
	done < "$DATA/real/MANIFEST.tsv"
}

@test "--keep-orientation leaves left-handed hexes and says so" {
	need_data
	run --separate-stderr -0 hexconvert --keep-orientation "$DATA/real/dealii_grid_in_msh_01.3da.v41.msh" -o "$TMP/k.hexmesh"
	[[ "$stderr" == *"200 left-handed hexes kept as they are ("* ]]
	run --separate-stderr -0 hexconvert "$DATA/real/dealii_grid_in_msh_01.3da.v41.msh" -o "$TMP/f.hexmesh"
	# Same corners, top and bottom swapped.
	a=$(hexes "$TMP/k.hexmesh" | sed -n 2p) b=$(hexes "$TMP/f.hexmesh" | sed -n 2p)
	set -- $a
	[ "$b" = "$5 $6 $7 $8 $1 $2 $3 $4" ]
}

@test "round trips through every format keep counts, coordinates bit for bit and hexes" {
	for t in vtk vtk:-b vtu vtu:-b medit msh22 msh22:-b msh41 msh41:-b abaqus mfem ovm ucd; do
		fmt=${t%%:*} flag=${t#*:}
		if [ "$flag" = "$t" ]; then flag=; fi
		hexconvert -q $flag -t "$fmt" "$TMP/box.hexmesh" > "$TMP/x.$fmt"
		hexconvert -q -a "$TMP/x.$fmt" > "$TMP/back.hexmesh"
		[ "$(nodes "$TMP/back.hexmesh")" = "$(nodes "$TMP/box.hexmesh")" ] || { echo "$t: coordinates differ"; return 1; }
		[ "$(hexes "$TMP/back.hexmesh")" = "$(hexes "$TMP/box.hexmesh")" ] || { echo "$t: hexes differ"; return 1; }
	done
}

@test "real meshes round-trip through VTK, MSH and MEDIT with the same coordinates" {
	need_data
	for f in cinolib_rockerarm.mesh dealii_step97_sphere_r7.msh mfem_beam-sphere.mesh ovm_Cylinder.ovm dealii_3d_test_abaqus.inp; do
		hexconvert -q -a "$DATA/real/$f" > "$TMP/a.hexmesh"
		for fmt in vtk msh41 medit; do
			hexconvert -q -t $fmt "$TMP/a.hexmesh" | hexconvert -q -a > "$TMP/b.hexmesh"
			[ "$(nodes "$TMP/b.hexmesh")" = "$(nodes "$TMP/a.hexmesh")" ] || { echo "$f via $fmt: coordinates differ"; return 1; }
			[ "$(hexes "$TMP/b.hexmesh")" = "$(hexes "$TMP/a.hexmesh")" ] || { echo "$f via $fmt: hexes differ"; return 1; }
		done
	done
}

@test "physical groups become sets and survive VTK, VTU, MSH, MEDIT and Abaqus" {
	need_data
	hexconvert -q "$DATA/gmsh/stacked_blocks_v41.msh" > "$TMP/s.hexmesh"
	grep '^@set ' "$TMP/s.hexmesh" > "$TMP/sets"
	[ "$(cut -d' ' -f2,4 "$TMP/sets" | tr '\n' ' ')" = "base 588 tower 490 cap 294 right 147 " ]
	for fmt in vtk vtu msh22 msh41 medit abaqus; do
		hexconvert -q -t $fmt "$TMP/s.hexmesh" | hexconvert -q > "$TMP/r.hexmesh"
		for name in base tower cap right; do
			[ "$(sed -n "/^@set $name hexid/,/^@/p" "$TMP/r.hexmesh")" = "$(sed -n "/^@set $name hexid/,/^@/p" "$TMP/s.hexmesh")" ] ||
				{ echo "$fmt: set $name differs"; return 1; }
		done
	done
}

@test "boundary quads with references become surface classification" {
	need_data
	hexconvert -q "$DATA/real/cinolib_rockerarm.mesh" > "$TMP/r.hexmesh"
	# 4076 boundary quads: their nodes are dimension 2, all others 3.
	run -0 sh -c "sed -n '/^@geometry/,/^@/p' '$TMP/r.hexmesh' | awk '\$1==2' | wc -l"
	[ "$output" -gt 3000 ]
	hexconvert -q "$DATA/real/mfem_fichera.mesh" > "$TMP/f.hexmesh"
	grep -q '^@geometry - node 26 i32x2' "$TMP/f.hexmesh"
	# Written back as MEDIT, the boundary is the 24 quads of the Fichera corner.
	hexconvert -q -t medit "$TMP/f.hexmesh" > "$TMP/f.mesh"
	[ "$(sed -n '/^Quadrilaterals/{n;p}' "$TMP/f.mesh")" = 24 ]
}

@test "Abaqus sets with GENERATE inside an instance become node and hex sets" {
	need_data
	hexconvert -q "$DATA/real/dealii_3d_test_abaqus.inp" > "$TMP/a.hexmesh"
	grep -q '^@set _PickedSet3-2 hexid 125 i32x1' "$TMP/a.hexmesh"
	grep -q '^@set _PickedSet4-2 hexid 250 i32x1' "$TMP/a.hexmesh"
	grep -q '^@set _PickedSet3 nodeid 216 i32x1' "$TMP/a.hexmesh"
	run --separate-stderr -0 hexconvert "$DATA/real/dealii_3d_test_abaqus.inp" -o "$TMP/b.hexmesh"
	[[ "$stderr" == *"skipped keywords without mesh data: *Solid Section, *Surface, *Material" ]]
}

@test "--merge-nodes merges the 666 coincident nodes of the gmds mesh" {
	need_data
	run --separate-stderr -0 hexconvert -q --merge-nodes 1e-9 "$DATA/real/gmds_hexa.vtk" -o "$TMP/m.hexmesh"
	[ "$(counts "$TMP/m.hexmesh")" = "4641 4004" ]
	run --separate-stderr -0 hexconvert --merge-nodes 1e-9 "$DATA/real/gmds_hexa.vtk" -o "$TMP/m2.hexmesh"
	[[ "$stderr" == *"merged 666 coincident nodes (tolerance 1e-09)"* ]]
	cmp "$TMP/m.hexmesh" "$TMP/m.hexmesh"
	run --separate-stderr hexconvert --merge-nodes 10 "$TMP/box.hexmesh"
	assert_clean_failure hexconvert
	[[ "$stderr" == *"would collapse hex"* ]]
}

mixed_vtk() {
	printf '# vtk DataFile Version 2.0\nmixed\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 9 double\n'
	printf '0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1 2 0 0\n'
	printf 'CELLS 4 24\n8 0 1 2 3 4 5 6 7\n4 1 8 2 5\n4 1 8 2 6\n4 0 1 5 4\nCELL_TYPES 4\n12\n10\n10\n9\n'
}

@test "mixed meshes are refused with counts by type, --drop-nonhex drops them" {
	mixed_vtk > "$TMP/mixed.vtk"
	run --separate-stderr hexconvert "$TMP/mixed.vtk"
	assert_clean_failure hexconvert
	[ "$stderr" = "hexconvert: $TMP/mixed.vtk: mixed mesh: 2 non-hex cells (2 tetra); use --drop-nonhex to drop them" ]
	run --separate-stderr -0 hexconvert --drop-nonhex "$TMP/mixed.vtk" -o "$TMP/d.hexmesh"
	[ "$stderr" = "hexconvert: $TMP/mixed.vtk: dropped 2 non-hex cells (2 tetra)" ]
	[ "$(counts "$TMP/d.hexmesh")" = "9 1" ]
}

@test "what a format cannot hold is named in a warning, or refused under --strict" {
	printf 'hexmesh 1 text\n@nodes - node 8 f64x3\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n@hexes - nodeid 1 i32x8\n1 2 3 4 5 6 7 8\n@field t node 8 f64x1\n1\n2\n3\n4\n5\n6\n7\n8\n@end\n' > "$TMP/f.hexmesh"
	run --separate-stderr -0 hexconvert -t medit "$TMP/f.hexmesh"
	[ "$stderr" = "hexconvert: warning: MEDIT cannot hold node field t; not written" ]
	run --separate-stderr hexconvert --strict -t medit "$TMP/f.hexmesh"
	assert_clean_failure hexconvert
	run --separate-stderr hexconvert --strict "$TMP/f.hexmesh" -o "$TMP/out.mesh"
	assert_clean_failure hexconvert
	[ ! -e "$TMP/out.mesh" ]
	# VTK keeps the field: nothing to warn about.
	run --separate-stderr -0 hexconvert --strict -t vtk "$TMP/f.hexmesh"
	[ -z "$stderr" ]
}

@test "input from stdin, output format from -o's extension" {
	run -0 sh -c "hexconvert -q -o '$TMP/o.vtu' < '$TMP/box.hexmesh'"
	head -1 "$TMP/o.vtu" | grep -q '^<?xml'
	hexconvert -q "$TMP/box.hexmesh" -o "$TMP/o.msh"
	[ "$(sed -n 2p "$TMP/o.msh")" = "4.1 0 8" ]
	hexconvert -q "$TMP/box.hexmesh" -o "$TMP/o.inp"
	head -1 "$TMP/o.inp" | grep -q '^\*Heading'
	hexconvert -q "$TMP/o.inp" -b -o "$TMP/o.out"
	[ "$(head -1 "$TMP/o.out")" = "hexmesh 1 binary" ]
}

@test "an AVS UCD .inp is detected by content, not by its extension" {
	hexconvert -q -t ucd "$TMP/box.hexmesh" > "$TMP/ucd.inp"
	run -0 hexconvert -q -a "$TMP/ucd.inp"
	printf '%s\n' "$output" > "$TMP/u.hexmesh"
	[ "$(nodes "$TMP/u.hexmesh")" = "$(nodes "$TMP/box.hexmesh")" ]
}

# bad_case NAME CONTENT: must fail with one located line and print nothing.
bad_case() {
	printf '%b' "$2" > "$TMP/$1"
	run --separate-stderr hexconvert "$TMP/$1"
	assert_clean_failure hexconvert || { echo "case $1"; return 1; }
	[[ "$stderr" == "hexconvert: $TMP/$1:"* ]] || { echo "case $1: $stderr"; return 1; }
	run --separate-stderr hexconvert "$TMP/$1" -o "$TMP/$1.out"
	[ ! -e "$TMP/$1.out" ] || { echo "case $1 left an output file"; return 1; }
}

VTKH='# vtk DataFile Version 2.0\\nbad\\nASCII\\nDATASET UNSTRUCTURED_GRID\\n'
P8='POINTS 8 float\\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\\n'

@test "bad VTK input: truncated, wrong counts, ids out of range, NaN, non-hex, garbage" {
	bad_case trunc.vtk "${VTKH}POINTS 8 float\n0 0 0\n1 0"
	bad_case counts.vtk "${VTKH}${P8}CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 2\n12 12\n"
	bad_case range.vtk "${VTKH}${P8}CELLS 1 9\n8 0 1 2 3 4 5 6 8\nCELL_TYPES 1\n12\n"
	bad_case nan.vtk "${VTKH}POINTS 1 float\n0 nan 0\n"
	bad_case nonhex.vtk "${VTKH}${P8}CELLS 1 5\n4 0 1 2 4\nCELL_TYPES 1\n10\n"
	bad_case garbage.vtk "${VTKH}${P8}CELLS 1 9\n8 0 1 x 3 4 5 6 7\n"
	bad_case dataset.vtk "# vtk DataFile Version 2.0\nbad\nASCII\nDATASET POLYDATA\n"
	bad_case data.vtk "${VTKH}${P8}CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\nPOINT_DATA 7\n"
	bad_case bin.vtk "# vtk DataFile Version 2.0\nbad\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n\001\002"
	bad_case vtu.vtu '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid"><UnstructuredGrid><Piece NumberOfPoints="2" NumberOfCells="0"><Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1</DataArray></Points></Piece></UnstructuredGrid></VTKFile>\n'
}

@test "bad MEDIT input" {
	bad_case trunc.mesh 'MeshVersionFormatted 2\nDimension 3\nVertices\n3\n0 0 0 0\n'
	bad_case range.mesh 'MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 0 0 0\nHexahedra\n1\n1 2 3 4 5 6 7 8 0\n'
	bad_case nan.mesh 'MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 NaN 0 0\n'
	bad_case keyword.mesh 'MeshVersionFormatted 2\nDimension 3\nFoo\n'
	bad_case dim.mesh 'MeshVersionFormatted 2\nDimension 2\n'
	bad_case tets.mesh 'MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\nTetrahedra\n1\n1 2 3 4 0\nEnd\n'
}

@test "bad Gmsh input" {
	bad_case trunc.msh '$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 8 1 8\n3 1 0 8\n1\n2\n'
	bad_case range.msh '$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n$EndNodes\n$Elements\n1\n1 5 2 0 1 1 2 3 4 5 6 7 8\n$EndElements\n'
	bad_case counts.msh '$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2\n1 0 0 0\n$EndNodes\n'
	bad_case nan.msh '$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 nan 0\n$EndNodes\n'
	bad_case binary.msh '$MeshFormat\n4.1 1 8\n\001\0\0\0\n$EndMeshFormat\n$Nodes\n\001\0\0'
	bad_case type.msh '$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n$EndNodes\n$Elements\n1\n1 99 2 0 1 1\n$EndElements\n'
	bad_case version.msh '$MeshFormat\n3.0 0 8\n$EndMeshFormat\n'
}

@test "bad Abaqus, MFEM, OVM and UCD input" {
	bad_case undef.inp '*Node\n1, 0, 0, 0\n*Element, type=C3D8\n1, 1, 2, 3, 4, 5, 6, 7, 8\n'
	bad_case coord.inp '*Node\n1, 0, zero, 0\n'
	bad_case short.inp '*Node\n1, 0, 0, 0\n*Element, type=C3D8\n1, 1, 1, 1\n*End Part\n'
	bad_case tets.inp '*Node\n1,0,0,0\n2,1,0,0\n3,0,1,0\n4,0,0,1\n*Element, type=C3D4\n1, 1, 2, 3, 4\n'
	bad_case range.mfem 'MFEM mesh v1.0\ndimension\n3\nelements\n1\n1 5 0 1 2 3 4 5 6 7\nboundary\n0\nvertices\n1\n3\n0 0 0\n'
	bad_case curved.mfem 'MFEM mesh v1.0\ndimension\n3\nelements\n0\nboundary\n0\nvertices\n8\n\nnodes\nFiniteElementSpace\n'
	bad_case trunc.ovm 'OVM ASCII\nVertices\n3\n0 0 0\n'
	bad_case range.ovm 'OVM ASCII\nVertices\n1\n0 0 0\nEdges\n1\n0 1\n'
	bad_case range.ucd '1 1 0 0 0\n1 0 0 0\n1 1 hex 1 2 3 4 5 6 7 8\n'
	bad_case garbage.txt 'this is not a mesh\n'
	bad_case empty.vtk ''
}

@test "usage errors exit 2 with one line" {
	run --separate-stderr hexconvert -t nosuch "$TMP/box.hexmesh"
	[ "$status" -eq 2 ] && [ -z "$output" ] || false
	run --separate-stderr hexconvert --merge-nodes -1 "$TMP/box.hexmesh"
	[ "$status" -eq 2 ]
	run --separate-stderr hexconvert "$TMP/box.hexmesh" "$TMP/box.hexmesh"
	[ "$status" -eq 2 ]
	run --separate-stderr hexconvert /nonexistent/file.vtk
	assert_clean_failure hexconvert
}

@test "--help equals the man page SYNOPSIS, --version prints the version" {
	run -0 hexconvert --help
	[[ "$output" == "usage: hexconvert "* ]]
	syn=$(sed -n '/^\.Sh SYNOPSIS/,/^\.Sh DESCRIPTION/p' "$HEXKIT_ROOT/man/hexconvert.1" | grep -o '^\.Fl [a-z-]*' | sed 's/^\.Fl /-/' | sort -u | tr '\n' ' ')
	for f in $syn; do [[ "$output" == *"$f"* ]] || { echo "usage lacks $f"; return 1; }; done
	run -0 hexconvert --version
	[[ "$output" == "hexconvert "* ]]
}

@test "the man page EXAMPLES run" {
	need_data
	cd "$TMP"
	ln -s "$DATA" data
	sed -n '/^\.Sh EXAMPLES/,/^\.Sh /p' "$HEXKIT_ROOT/man/hexconvert.1" | sed -n '/^\.Dl /s/^\.Dl //p' | sed 's/\\-/-/g; s/\\(ba/|/g; s/\\e/\\/g' > examples.sh
	[ -s examples.sh ]
	while IFS= read -r cmd; do
		run sh -c "$cmd"
		[ "$status" -eq 0 ] || { echo "example failed: $cmd"; echo "$output"; return 1; }
	done < examples.sh
}

# ---------------------------------------------------------------- formats: VTK as VTK reads it (issue 10/11)

@test "VTK legacy 4.2 and 5.1, ASCII and binary, as VTK writes them: string, COLOR_SCALARS, METADATA skipped in one warning" {
	for f in vtk42_extras vtk42_extras_bin vtk51_extras vtk51_extras_bin; do
		run --separate-stderr -0 hexconvert -a "$FIXTURES/vtk/$f.vtk"
		[ "$stderr" = "hexconvert: $FIXTURES/vtk/$f.vtk: warning: skipped what the native format cannot hold: string array 'label', COLOR_SCALARS 'rgb', METADATA" ] || { echo "$f: $stderr"; return 1; }
		printf '%s\n' "$output" | grep -v '^hexconvert ' > "$TMP/$f.hexmesh"
		[ "$(counts "$TMP/$f.hexmesh")" = "8 1" ]
		grep -q '^@field temp node 8 f64x1$' "$TMP/$f.hexmesh"
	done
	# All four carry the same mesh and field.
	for f in vtk42_extras_bin vtk51_extras vtk51_extras_bin; do cmp "$TMP/vtk42_extras.hexmesh" "$TMP/$f.hexmesh"; done
}

@test "VTK legacy: upper-case type names and keywords, LOOKUP_TABLE, TEXTURE_COORDINATES and GLOBAL_IDS read" {
	printf '# vtk DataFile Version 3.1\nupper\nascii\ndataset unstructured_grid\nPOINTS 8 DOUBLE\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\ncells 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\nPOINT_DATA 8\nSCALARS s FLOAT 1\nLOOKUP_TABLE tab\n0 1 2 3 4 5 6 7\nLOOKUP_TABLE tab 2\n0 0 0 1 1 1 1 1\nTEXTURE_COORDINATES uv 2 float\n0 0 1 0 1 1 0 1 0 0 1 0 1 1 0 1\nCELL_DATA 1\nGLOBAL_IDS gid vtkIdType\n7\n' > "$TMP/u.vtk"
	run --separate-stderr -0 hexconvert -a "$TMP/u.vtk"
	[ "$stderr" = "hexconvert: $TMP/u.vtk: warning: skipped what the native format cannot hold: LOOKUP_TABLE 'tab'" ]
	[[ "$output" == *"@field s node 8 f64x1"* ]]
	[[ "$output" == *"@field uv node 8 f64x2"* ]]
	[[ "$output" == *"@field gid hex 1 f64x1"$'\n'"7"$'\n'* ]]
}

@test "VTK float points keep their float32 values (what VTK computes on)" {
	printf '# vtk DataFile Version 3.0\nf\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 FLOAT\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1.1\nCELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 1\n12\n' > "$TMP/f.vtk"
	run -0 hexconvert -a "$TMP/f.vtk"
	# 1.1 as float32 is 1.10000002384185791015625
	[[ "$output" == *$'\n'"0 1 1.100000023841858"$'\n'* ]]
	printf '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid"><UnstructuredGrid><Piece NumberOfPoints="8" NumberOfCells="1"><Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1.1</DataArray></Points><Cells><DataArray type="Int64" Name="connectivity" format="ascii">0 1 2 3 4 5 6 7</DataArray><DataArray type="Int64" Name="offsets" format="ascii">8</DataArray><DataArray type="UInt8" Name="types" format="ascii">12</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>\n' > "$TMP/f.vtu"
	run -0 hexconvert -a "$TMP/f.vtu"
	[[ "$output" == *$'\n'"0 1 1.100000023841858"$'\n'* ]]
	sed 's/FLOAT/double/' "$TMP/f.vtk" > "$TMP/d.vtk"
	run -0 hexconvert -a "$TMP/d.vtk"
	[[ "$output" == *$'\n'"0 1 1.1"$'\n'* ]]
}

@test "reader messages are one printable line: raw bytes and newlines escaped and cut" {
	long=$(head -c 300 /dev/zero | tr '\0' 'w')
	printf '# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 \377\001%s\n' "$long" > "$TMP/w.vtk"
	run --separate-stderr hexconvert "$TMP/w.vtk"
	assert_clean_failure hexconvert
	[[ "$stderr" == *'\xff\x01www'* ]] || { echo "$stderr"; return 1; }
	[ "${#stderr}" -lt 300 ]
	printf '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid"><UnstructuredGrid><Piece NumberOfPoints="8" NumberOfCells="1"><Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1</DataArray></Points><Cells><DataArray type="Int64" Name="conn\nectivity" format="ascii">0 1 2 3 4 5 6 7</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>\n' > "$TMP/n.vtu"
	run --separate-stderr hexconvert "$TMP/n.vtu"
	assert_clean_failure hexconvert
	[[ "$stderr" == *'conn\nectivity'* ]] || { echo "$stderr"; return 1; }
}

@test "VTK header counts are checked against the input before anything is reserved" {
	printf '# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1000000000 float\n0 0 0\n' > "$TMP/p.vtk"
	run --separate-stderr hexconvert "$TMP/p.vtk"
	assert_clean_failure hexconvert
	[ "$stderr" = "hexconvert: $TMP/p.vtk:6: truncated: header claims 1000000000 points, the input holds at most 1" ]
	printf '# vtk DataFile Version 3.0\nx\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 double\n\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\nCELLS 1 1999999999\n' > "$TMP/c.vtk"
	run --separate-stderr hexconvert "$TMP/c.vtk"
	assert_clean_failure hexconvert
	[[ "$stderr" == *": truncated: header claims 1999999999 cell list integers, the input holds at most 0" ]] || { echo "$stderr"; return 1; }
}

# stack Z3: a column of 3 unit hexes, levels z = 0 1 2 Z3, hex k on levels k and k+1; SWAP
# (a hex index) gets its top and bottom quads swapped.
stack() {
	printf '# vtk DataFile Version 3.0\nstack\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 16 double\n'
	for z in 0 1 2 "$1"; do printf '0 0 %s\n1 0 %s\n1 1 %s\n0 1 %s\n' $z $z $z $z; done
	printf 'CELLS 3 27\n'
	for k in 0 1 2; do
		b=$((4 * k)) t=$((4 * k + 4))
		if [ "$k" = "${2:--1}" ]; then b=$t t=$((4 * k)); fi
		printf '8 %d %d %d %d %d %d %d %d\n' $b $((b + 1)) $((b + 2)) $((b + 3)) $t $((t + 1)) $((t + 2)) $((t + 3))
	done
	printf 'CELL_TYPES 3\n12\n12\n12\n'
}

@test "orientation by consistency: a folded hex numbered like its neighbours stays inverted" {
	# The top hex folds back into the middle one (its top quad below its bottom): all 8 corner
	# Jacobians negative, but it runs the shared quad opposite to its neighbour.
	stack 1.5 > "$TMP/fold.vtk"
	run --separate-stderr -0 hexconvert "$TMP/fold.vtk" -o "$TMP/fold.hexmesh"
	[ "$stderr" = "hexconvert: $TMP/fold.vtk: warning: 1 hexes are inverted (1 folded: all corner Jacobians negative, numbered like their neighbours; 0 of mixed sign)" ]
	[ "$(hexes "$TMP/fold.hexmesh" | sed -n 4p)" = "9 10 11 12 13 14 15 16" ]
	command -v hexquality > /dev/null || skip "hexquality is not built"
	run -0 hexquality --json "$TMP/fold.hexmesh"
	[[ "$output" == *'"inverted": 1,'* ]]
}

@test "orientation by consistency: a hex disagreeing with its neighbours is renumbered, a left-handed column mirrored" {
	stack 3 1 > "$TMP/one.vtk"
	run --separate-stderr -0 hexconvert "$TMP/one.vtk" -o "$TMP/one.hexmesh"
	[ "$stderr" = "hexconvert: $TMP/one.vtk: 1 left-handed hexes reordered to positive orientation (0 in 0 components numbered left-handed throughout, mirrored; 1 disagreeing with their neighbours)" ]
	[ "$(hexes "$TMP/one.hexmesh" | sed -n 3p)" = "5 6 7 8 9 10 11 12" ]
	# The whole column numbered upside down, and folded at the top: 2 left-handed, 1 folded
	# right-handed; consistency mirrors all three, the folded one then counts as inverted.
	printf '# vtk DataFile Version 3.0\nm\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 16 double\n' > "$TMP/m.vtk"
	for z in 0 1 2 1.5; do printf '0 0 %s\n1 0 %s\n1 1 %s\n0 1 %s\n' $z $z $z $z >> "$TMP/m.vtk"; done
	printf 'CELLS 3 27\n8 4 5 6 7 0 1 2 3\n8 8 9 10 11 4 5 6 7\n8 12 13 14 15 8 9 10 11\nCELL_TYPES 3\n12\n12\n12\n' >> "$TMP/m.vtk"
	run --separate-stderr -0 hexconvert "$TMP/m.vtk" -o "$TMP/m.hexmesh"
	[ "$(printf '%s\n' "$stderr" | sed -n 1p)" = "hexconvert: $TMP/m.vtk: 3 left-handed hexes reordered to positive orientation (3 in 1 component numbered left-handed throughout, mirrored; 0 disagreeing with their neighbours)" ]
	[ "$(printf '%s\n' "$stderr" | sed -n 2p)" = "hexconvert: $TMP/m.vtk: warning: 1 hexes are inverted (1 folded: all corner Jacobians negative, numbered like their neighbours; 0 of mixed sign)" ]
	run --separate-stderr -0 hexconvert --keep-orientation "$TMP/m.vtk" -o "$TMP/k.hexmesh"
	[[ "$stderr" == *": 3 left-handed hexes kept as they are ("* ]]
}

@test "--drop-degenerate drops hexes with a repeated node, counted and listed on one line; sections follow" {
	printf '# vtk DataFile Version 3.0\ns\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 16 double\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1 0 0 2 1 0 2 1 1 2 0 1 2 0 0 3 1 0 3 1 1 3 0 1 3\nCELLS 4 36\n8 0 1 2 3 4 5 6 7\n8 4 5 6 7 8 9 10 10\n8 8 9 10 11 12 13 14 15\n8 8 8 10 11 12 13 14 15\nCELL_TYPES 4\n12 12 12 12\nCELL_DATA 4\nSCALARS id int 1\nLOOKUP_TABLE default\n10 20 30 40\n' > "$TMP/deg.vtk"
	run --separate-stderr hexconvert "$TMP/deg.vtk"
	assert_clean_failure hexconvert
	[ "$stderr" = "hexconvert: $TMP/deg.vtk: hex 2: node 11 appears twice" ]
	run --separate-stderr -0 hexconvert --drop-degenerate "$TMP/deg.vtk" -o "$TMP/d.hexmesh"
	[ "$stderr" = "hexconvert: $TMP/deg.vtk: dropped 2 degenerate hexes (a repeated node): 2 4" ]
	[ "$(counts "$TMP/d.hexmesh")" = "16 2" ]
	[ "$(sed -n '/^@field id hex 2 f64x1$/,/^@/p' "$TMP/d.hexmesh" | sed -n '2,3p' | tr '\n' ' ')" = "10 30 " ]
	# A native stream too (its sets follow).
	printf 'hexmesh 1 text\n@nodes - node 9 f64x3\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n5 5 5\n@hexes - nodeid 2 i32x8\n1 1 3 4 5 6 7 9\n1 2 3 4 5 6 7 8\n@set s hexid 1 i32x1\n2\n@end\n' > "$TMP/n.hexmesh"
	run --separate-stderr -0 hexconvert --drop-degenerate "$TMP/n.hexmesh"
	[ "$stderr" = "hexconvert: $TMP/n.hexmesh: dropped 1 degenerate hexes (a repeated node): 1" ]
	[[ "$output" == *$'@hexes - nodeid 1 i32x8\n1 2 3 4 5 6 7 8\n@set s hexid 1 i32x1\n1\n'* ]]
}

@test "MEDIT, Gmsh, MFEM, OVM, UCD and VTU header counts are checked against the input" {
	claim() { # FILE TEXT WANT: the one line names the claim and what the input can hold
		printf '%b' "$2" > "$TMP/$1"
		run --separate-stderr hexconvert "$TMP/$1"
		assert_clean_failure hexconvert || { echo "case $1"; return 1; }
		[[ "$stderr" == *": truncated: header claims "$3 ]] || { echo "case $1: $stderr"; return 1; }
	}
	claim a.mesh 'MeshVersionFormatted 2\nDimension 3\nVertices\n2000000000\n0 0 0 0\n' "2000000000 nodes, the input holds at most 1"
	claim b.mesh 'MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 0 0 0\nHexahedra\n1999999999\n1 1 1 1 1 1 1 1 0\n' "1999999999 elements, the input holds at most 5"
	claim a.msh '$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2000000000\n1 0 0 0\n' "2000000000 nodes, the input holds at most 1"
	claim b.msh '$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2000000000 1 2000000000\n3 1 0 1\n1\n0 0 0\n' "2000000000 nodes, the input holds at most 2"
	claim a.mfem 'MFEM mesh v1.0\ndimension\n3\nelements\n2000000000\n1 5 0 1 2 3 4 5 6 7\n' "2000000000 elements, the input holds at most 3"
	claim a.ovm 'OVM ASCII\nVertices\n2000000000\n0 0 0\n' "2000000000 nodes, the input holds at most 1"
	claim b.ovm 'OVM ASCII\nVertices\n1\n0 0 0\nEdges\n2000000000\n0 0\n' "2000000000 edges, the input holds at most 1"
	claim a.ucd '2000000000 1 0 0 0\n1 0 0 0\n' "2000000000 nodes, the input holds at most 1"
	claim a.vtu '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid"><UnstructuredGrid><Piece NumberOfPoints="2000000000" NumberOfCells="0"><Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0</DataArray></Points></Piece></UnstructuredGrid></VTKFile>\n' "2000000000 points, the input holds at most 10"
	# A 16 TB binary block claimed in a few bytes (the connectivity length comes from its header).
	claim b.vtu '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" header_type="UInt64"><UnstructuredGrid><Piece NumberOfPoints="0" NumberOfCells="1"><Cells><DataArray type="Int64" Name="connectivity" format="binary">AAAAAAAQAAA=</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>\n' "2199023255552 values, the input holds at most "*
}

@test "VTU: a repeated Points or Cells DataArray is refused (it leaked before)" {
	P='<DataArray type="Float64" NumberOfComponents="3" format="ascii">0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1</DataArray>'
	printf '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid"><UnstructuredGrid><Piece NumberOfPoints="8" NumberOfCells="1"><Points>%s%s</Points></Piece></UnstructuredGrid></VTKFile>\n' "$P" "$P" > "$TMP/r.vtu"
	run --separate-stderr hexconvert "$TMP/r.vtu"
	assert_clean_failure hexconvert
	[[ "$stderr" == *": DataArray Points appears twice" ]]
	O='<DataArray type="Int64" Name="offsets" format="ascii">8</DataArray>'
	printf '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid"><UnstructuredGrid><Piece NumberOfPoints="8" NumberOfCells="1"><Points>%s</Points><Cells>%s%s</Cells></Piece></UnstructuredGrid></VTKFile>\n' "$P" "$O" "$O" > "$TMP/o.vtu"
	run --separate-stderr hexconvert "$TMP/o.vtu"
	assert_clean_failure hexconvert
	[[ "$stderr" == *": DataArray offsets appears twice" ]]
}

@test "the Gmsh writer keeps tags sparse: physical id 2e9 on 4 hexes is instant, entity id 2^31-1 round-trips" {
	hexgen box 4 1 1 | awk '/^@end/{print "@set physical2000000000 hexid 4 i32x1\n1\n2\n3\n4"} {print}' > "$TMP/p.hexmesh"
	for t in msh22 msh41; do
		run -0 timeout 5 hexconvert -q -t "$t" "$TMP/p.hexmesh" -o "$TMP/p.$t.msh"
		run -0 hexconvert -q -a "$TMP/p.$t.msh"
		[[ "$output" == *$'\n'"@set physical2000000000 hexid 4 i32x1"$'\n'* ]] || { echo "$t: $output"; return 1; }
	done
	hexgen box 2 2 2 | awk '/^@geometry/{g=1;print;next} /^@/{g=0} g&&$1==2{print "2 2147483647";next} {print}' > "$TMP/e.hexmesh"
	for t in msh22 msh41; do
		run -0 timeout 5 hexconvert -q -t "$t" "$TMP/e.hexmesh" -o "$TMP/e.$t.msh"
		run -0 hexconvert -q -a "$TMP/e.$t.msh"
		[[ "$output" == *$'\n'"2 2147483647"$'\n'* ]] || { echo "$t: entity lost"; return 1; }
	done
}

@test "Abaqus/CalculiX decks as written: trailing commas, continuation lines, C3D8R and C3D20R corners, mixed types per count" {
	f="$FIXTURES/abaqus/calculix_mixed.inp"
	run --separate-stderr hexconvert "$f"
	assert_clean_failure hexconvert
	[ "$stderr" = "hexconvert: $f: mixed mesh: 2 non-hex cells (2 C3D6); use --drop-nonhex to drop them" ]
	run --separate-stderr -0 hexconvert --drop-nonhex -a "$f"
	[ "$(printf '%s\n' "$stderr" | wc -l)" -eq 3 ]
	[[ "$stderr" == *"1 quadratic bricks (C3D20, C3D27) read as the hexes of their 8 corners"* ]]
	[[ "$stderr" == *"skipped keywords without mesh data: *MATERIAL, *ELASTIC"* ]]
	[[ "$stderr" == *"dropped 2 non-hex cells (2 C3D6)"* ]]
	printf '%s\n' "$output" > "$TMP/c.hexmesh"
	[ "$(counts "$TMP/c.hexmesh")" = "28 2" ]
	[ "$(hexes "$TMP/c.hexmesh" | sed -n 3p)" = "5 6 7 8 13 14 15 16" ]
	# Sets: the bricks, the wedges (now empty), the quadratic brick, ALL (GENERATE over every
	# element type: the 2 hexes remain), TOP (GENERATE on nodes).
	for s in "BRICKS hexid 1" "WEDGES hexid 0" "QUAD hexid 1" "ALL hexid 2" "TOP nodeid 4"; do
		grep -q "^@set $s i32x1\$" "$TMP/c.hexmesh" || { echo "no @set $s"; return 1; }
	done
}

@test "Abaqus *Include is refused with one clear line" {
	printf '*Heading\n*Include, input=mesh.inp\n*Node\n1, 0, 0, 0\n' > "$TMP/i.inp"
	run --separate-stderr hexconvert "$TMP/i.inp"
	assert_clean_failure hexconvert
	[ "$stderr" = "hexconvert: $TMP/i.inp:2: *Include, input=mesh.inp is not supported: merge the included file into the deck" ]
}

@test "Gmsh binary MSH 2.2 and 4.1 as gmsh writes them, big-endian and 4-byte size_t too, read like the ASCII" {
	for f in cube_bin22 cube_bin41; do
		run --separate-stderr -0 hexconvert -a "$FIXTURES/gmsh/$f.msh"
		[ -z "$stderr" ]
		printf '%s\n' "$output" > "$TMP/$f.hexmesh"
		[ "$(counts "$TMP/$f.hexmesh")" = "27 8" ]
		grep -q '^@set block hexid 8 i32x1$' "$TMP/$f.hexmesh"
		grep -q '^@set bottom nodeid 9 i32x1$' "$TMP/$f.hexmesh"
	done
	[ "$(sed '/^@history/,$d' "$TMP/cube_bin22.hexmesh")" = "$(sed '/^@history/,$d' "$TMP/cube_bin41.hexmesh")" ]
	# Written by a big-endian machine (tests/fixtures/gmsh/make_bigendian.py): the unit cube.
	for f in cube_be22 cube_be41_ds4; do
		run -0 hexconvert -q -a "$FIXTURES/gmsh/$f.msh"
		[[ "$output" == *$'@hexes - nodeid 1 i32x8\n1 2 3 4 5 6 7 8\n@set physical5 hexid 1 i32x1\n1\n'* ]] || { echo "$f: $output"; return 1; }
		[[ "$output" == *$'\n0 1 1\n@hexes'* ]]
	done
	# What we write with -b is binary and reads back as what we write in ASCII.
	for t in msh22 msh41; do
		hexconvert -q -b -t $t "$TMP/cube_bin41.hexmesh" -o "$TMP/wb.msh"
		hexconvert -q -t $t "$TMP/cube_bin41.hexmesh" -o "$TMP/wa.msh"
		sed -n 2p "$TMP/wb.msh" | grep -q '^[24]\.[12] 1 8$'
		[ "$(hexconvert -q -a "$TMP/wb.msh" | sed '/^@history/,$d')" = "$(hexconvert -q -a "$TMP/wa.msh" | sed '/^@history/,$d')" ]
	done
}

@test "a piped hexmesh stream is parsed as it arrives: a bad record fails before the writer closes the pipe" {
	# The writer keeps the fifo open after 2 MB more; a reader that slurped the stream first
	# would wait for its end (timeout: status 124) instead of failing on line 3 (the reader
	# takes the pipe in blocks of up to 1 MB, so the 2 MB are there to be taken).
	local fifo="$BATS_TEST_TMPDIR/in"
	mkfifo "$fifo"
	timeout 60 hexconvert < "$fifo" > "$BATS_TEST_TMPDIR/out" 2> "$BATS_TEST_TMPDIR/err" &
	local pid=$!
	exec 8> "$fifo"
	{ printf 'hexmesh 1 text\n@nodes - node 2 f64x3\n0 0 x\n'; head -c 2100000 /dev/zero | tr '\0' '#'; } >&8 || true # SIGPIPE once the reader is gone
	local rc=0
	wait "$pid" || rc=$?
	exec 8>&-
	[ "$rc" -eq 1 ] || { echo "status $rc"; return 1; }
	[ "$(cat "$BATS_TEST_TMPDIR/err")" = "hexconvert: <stdin>:3: expected 3 real values in record 1 of @nodes -" ]
	[ ! -s "$BATS_TEST_TMPDIR/out" ]
}

@test "a binary stream through seven piped stages comes out byte-identical, from a file and from a pipe" {
	local t="$BATS_TEST_TMPDIR"
	hexgen box 30 30 30 -b -o "$t/b.hexmesh"
	hexconvert -b < "$t/b.hexmesh" > "$t/one"
	hexconvert -b < "$t/b.hexmesh" | hexconvert -b | hexconvert -b | hexconvert -b | hexconvert -b | \
		hexconvert -b | hexconvert -b > "$t/seven"
	cat "$t/b.hexmesh" | hexconvert -b > "$t/piped"
	cmp "$t/one" "$t/piped"
	# each stage adds its history record and nothing else: the same bytes up to @history
	local h1 h7
	h1=$(LC_ALL=C grep -abo '@history - global 2 text' "$t/one" | cut -d: -f1)
	h7=$(LC_ALL=C grep -abo '@history - global 8 text' "$t/seven" | cut -d: -f1)
	[ -n "$h1" ] && [ "$h1" = "$h7" ] || false
	cmp -n "$h1" "$t/one" "$t/seven"
	[ "$(hexinfo --json "$t/seven" | grep -o '"hexes": [0-9]*')" = '"hexes": 27000' ]
}

@test "--check refuses an invalid mesh (nothing written), stamps a valid one last, checks only in other formats" {
	# node (3,2,2) pushed through its neighbours: 4 inverted hexes
	hexgen box 6 5 4 --no-check | awk 'NR == 104 { $0 = "5.2 2.1 2.3" } 1' > "$TMP/inv.hm"
	run -1 --separate-stderr hexconvert --check "$TMP/inv.hm"
	[ -z "$output" ]
	[ "$stderr" = "hexconvert: $TMP/inv.hm: invalid input: 4 hexes inverted: 40 46 70 76; untangle it first (hexsmooth --untangle); or leave out --check to convert it unchecked" ]
	run -1 hexconvert --check -q "$TMP/inv.hm" -o "$TMP/inv.vtu"
	[ ! -e "$TMP/inv.vtu" ]
	# without --check it converts as before
	run -0 hexconvert -q "$TMP/inv.hm" -o "$TMP/inv.vtu"
	# a valid mesh: stamped, the stamp last even when the input had one earlier in the stream
	hexgen box 3 2 2 | awk '/^@history/ { h = 1 } h && /^@checked/ { print "@note - global 1 text"; print "x" } 1' > "$TMP/early.hm"
	run -0 hexconvert --check "$TMP/early.hm"
	[ "$(printf '%s\n' "$output" | grep -c '^@checked')" -eq 1 ]
	[ "$(printf '%s\n' "$output" | tail -n 3 | head -n 1)" = "@checked - global 1 text" ]
	# foreign formats carry no stamp: the check alone
	run -0 hexconvert --check -q "$TMP/box.hexmesh" -o "$TMP/box.vtu"
	[ "$(grep -c checked "$TMP/box.vtu")" -eq 0 ]
}

