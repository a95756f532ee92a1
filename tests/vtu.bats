#!/usr/bin/env bats
# Compressed VTU (hexconvert --compress, the VTU reader's zlib / LZ4 / appended paths): round
# trips through every writer variant, Python's zlib and python3-lz4 decompress what we write,
# hostile size claims fail as "truncated" in one line, LZMA is refused, the real UNISIM grid
# (zlib appended, as VTK writes it) reads.  Cross-checks against VTK itself are in
# tests/interop/run (make interop).
bats_require_minimum_version 1.5.0
load test_helper

PY=/usr/bin/python3

setup() {
	TMP="$BATS_TEST_TMPDIR" # (bats removes it: no mktemp and rm a test)
	cp "$HEXKIT_ROOT/samples/part.hexmesh" "$TMP/part.hexmesh"
}

# The mesh without its history (VTU cannot hold history).
# the mesh without its history and validity stamp (VTU carries neither)
body() { grep -v '^hexconvert ' "$1" | sed '/^@checked /,+1d' | sed '/^@history /,/^@/{/^@history /d;/^@end/!d}'; }

@test "every VTU variant reads back the same mesh (sets, geometry, several 32 KB blocks)" {
	hexgen box 30 30 30 --jitter 0.3 --seed 2 > "$TMP/big.hexmesh"
	for m in part big; do
		hexconvert -q -a "$TMP/$m.hexmesh" -o "$TMP/$m.ref.hexmesh"
		for v in "-a" "-b" "--compress zlib" "--compress lz4" "--compress none"; do
			# shellcheck disable=SC2086
			hexconvert -q $v "$TMP/$m.hexmesh" -o "$TMP/$m.vtu"
			hexconvert -q -a "$TMP/$m.vtu" -o "$TMP/$m.back.hexmesh"
			diff <(body "$TMP/$m.ref.hexmesh") <(body "$TMP/$m.back.hexmesh") || { echo "$m $v differs"; return 1; }
		done
	done
	# Compression is real: zlib well under the uncompressed base64 size.
	hexconvert -q -b "$TMP/big.hexmesh" -o "$TMP/plain.vtu"
	hexconvert -q --compress zlib "$TMP/big.hexmesh" -o "$TMP/z.vtu"
	hexconvert -q --compress lz4 "$TMP/big.hexmesh" -o "$TMP/l.vtu"
	plain=$(wc -c < "$TMP/plain.vtu") z=$(wc -c < "$TMP/z.vtu") l=$(wc -c < "$TMP/l.vtu")
	[ $((z * 2)) -lt "$plain" ] && [ "$l" -lt "$plain" ] || { echo "sizes: plain $plain zlib $z lz4 $l"; return 1; }
	grep -q 'compressor="vtkZLibDataCompressor"' "$TMP/z.vtu"
	grep -q 'compressor="vtkLZ4DataCompressor"' "$TMP/l.vtu"
}

@test "compressed output is deterministic, for any thread count" {
	hexgen box 30 30 30 --jitter 0.3 --seed 2 > "$TMP/big.hexmesh"
	for c in zlib lz4; do
		HEXKIT_THREADS=1 hexconvert -q --compress $c "$TMP/big.hexmesh" -o "$TMP/a.vtu"
		HEXKIT_THREADS=2 hexconvert -q --compress $c "$TMP/big.hexmesh" -o "$TMP/b.vtu"
		HEXKIT_THREADS=7 hexconvert -q --compress $c "$TMP/big.hexmesh" -o "$TMP/c.vtu"
		cmp "$TMP/a.vtu" "$TMP/b.vtu" && cmp "$TMP/a.vtu" "$TMP/c.vtu" || false
	done
}

# Decode each DataArray of a VTU written by hexconvert with Python alone (base64, VTK's block
# header, zlib.decompress or lz4.block.decompress) and compare with the uncompressed file.
py_check() {
	"$PY" - "$1" "$2" <<'EOF'
import sys, base64, struct, re, zlib
comp, plain = open(sys.argv[1]).read(), open(sys.argv[2]).read()
def arrays(text):
    return re.findall(r'<DataArray[^>]*Name="([^"]*)"[^>]*format="binary">\s*([A-Za-z0-9+/=\s]*?)\s*</DataArray>', text)
def b64(s):  # VTK encodes the header and the blocks as separate padded streams
    s = re.sub(r'\s', '', s)
    out, i = b"", 0
    while i < len(s):
        j = s.find("=", i)
        j = len(s) if j < 0 else j
        while j < len(s) and s[j] == "=": j += 1
        out += base64.b64decode(s[i:j]); i = j
    return out
def plain_bytes(s):
    b = b64(s); n = struct.unpack("<Q", b[:8])[0]; return b[8:8 + n]
def comp_bytes(s, kind):
    b = b64(s); nb, bs, last = struct.unpack("<3Q", b[:24])
    sizes = struct.unpack("<%dQ" % nb, b[24:24 + 8 * nb]); at = 24 + 8 * nb; out = b""
    for k, c in enumerate(sizes):
        u = bs if k < nb - 1 or last == 0 else last
        blk = b[at:at + c]; at += c
        if kind == "zlib":
            d = zlib.decompress(blk)
        else:
            import lz4.block
            d = lz4.block.decompress(blk, uncompressed_size=u)
        assert len(d) == u, (len(d), u)
        out += d
    return out
kind = "zlib" if "vtkZLibDataCompressor" in comp else "lz4"
A, B = arrays(comp), arrays(plain)
assert len(A) == len(B) and len(A) >= 4, (len(A), len(B))
for (na, sa), (nb_, sb) in zip(A, B):
    assert na == nb_, (na, nb_)
    assert comp_bytes(sa, kind) == plain_bytes(sb), na
print("ok", len(A), "arrays")
EOF
}

@test "Python's zlib decompresses every block we deflate" {
	[ -x "$PY" ] || skip "no $PY"
	hexgen box 30 30 30 --jitter 0.3 --seed 2 > "$TMP/big.hexmesh"
	for m in part big; do
		hexconvert -q -b "$TMP/$m.hexmesh" -o "$TMP/plain.vtu"
		hexconvert -q --compress zlib "$TMP/$m.hexmesh" -o "$TMP/z.vtu"
		run -0 py_check "$TMP/z.vtu" "$TMP/plain.vtu"
	done
}

@test "python3-lz4 decompresses every block we compress" {
	[ -x "$PY" ] && "$PY" -c 'import lz4.block' 2>/dev/null || skip "no python3-lz4 (apt-get install -y python3-lz4)"
	hexgen box 30 30 30 --jitter 0.3 --seed 2 > "$TMP/big.hexmesh"
	hexconvert -q -b "$TMP/big.hexmesh" -o "$TMP/plain.vtu"
	hexconvert -q --compress lz4 "$TMP/big.hexmesh" -o "$TMP/l.vtu"
	run -0 py_check "$TMP/l.vtu" "$TMP/plain.vtu"
}

# A one-hex VTU whose Points array is the given base64 text, under the given VTKFile attributes.
tiny_vtu() {
	cat <<EOF
<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" $1>
  <UnstructuredGrid>
    <Piece NumberOfPoints="8" NumberOfCells="1">
      <Points>
        <DataArray type="Float64" Name="Points" NumberOfComponents="3" format="binary">
          $2
        </DataArray>
      </Points>
      <Cells>
        <DataArray type="Int64" Name="connectivity" format="ascii">0 1 2 3 4 5 6 7</DataArray>
        <DataArray type="Int64" Name="offsets" format="ascii">8</DataArray>
        <DataArray type="UInt8" Name="types" format="ascii">12</DataArray>
      </Cells>
    </Piece>
  </UnstructuredGrid>
</VTKFile>
EOF
}
le64() { printf "$(printf '%016x' "$1" | sed 's/\(..\)/\1 /g' | awk '{for(i=8;i>=1;i--) printf "\\x%s", $i}')"; }

@test "header sizes that the input cannot hold fail as truncated, in one line, before allocating" {
	z='header_type="UInt64" compressor="vtkZLibDataCompressor"'
	# 1 block of 16 TB from 16 compressed bytes; 2^40 blocks; a compressed size past the end.
	printf '%s\n' "$(tiny_vtu "$z" "$( { le64 1; le64 17592186044416; le64 0; le64 16; head -c 16 /dev/zero; } | base64 -w0)")" > "$TMP/16tb.vtu"
	printf '%s\n' "$(tiny_vtu "$z" "$( { le64 1099511627776; le64 32768; le64 0; } | base64 -w0)")" > "$TMP/blocks.vtu"
	printf '%s\n' "$(tiny_vtu "$z" "$( { le64 1; le64 192; le64 0; le64 4000; head -c 40 /dev/zero; } | base64 -w0)")" > "$TMP/csize.vtu"
	printf '%s\n' "$(tiny_vtu 'header_type="UInt64"' "$( { le64 17592186044416; head -c 192 /dev/zero; } | base64 -w0)")" > "$TMP/plain.vtu"
	for f in 16tb blocks csize plain; do
		[ "$(wc -c < "$TMP/$f.vtu")" -lt 2048 ]
		run --separate-stderr hexconvert "$TMP/$f.vtu" -o "$TMP/out.hexmesh"
		assert_clean_failure hexconvert
		[ "$status" -eq 1 ]
		[[ "$stderr" == *"$f.vtu:6: truncated: "* ]] || { echo "$f: $stderr"; return 1; }
		[ ! -e "$TMP/out.hexmesh" ]
	done
}

@test "corrupt compressed blocks fail cleanly, naming the array and block" {
	hexconvert -q --compress zlib "$TMP/part.hexmesh" -o "$TMP/z.vtu"
	hexconvert -q --compress lz4 "$TMP/part.hexmesh" -o "$TMP/l.vtu"
	# Replace characters in the middle of the Points block data (after its header).
	for f in z l; do
		awk '/Name="Points"/{p=1; print; next} p==1{ s=$0; n=length(s); print substr(s,1,n-200) "AAAAAAAA" substr(s,n-191); p=0; next} {print}' \
			"$TMP/$f.vtu" > "$TMP/bad$f.vtu"
		run --separate-stderr hexconvert "$TMP/bad$f.vtu" -o "$TMP/out.hexmesh"
		assert_clean_failure hexconvert
		[[ "$stderr" == *"DataArray Points block "* ]] || { echo "$stderr"; return 1; }
		[ ! -e "$TMP/out.hexmesh" ]
	done
}

@test "LZMA is refused in one line; an ascii VTU that names a compressor reads" {
	printf '%s\n' "$(tiny_vtu 'compressor="vtkLZMADataCompressor"' "AQAAAAAAAAA=")" > "$TMP/lzma.vtu"
	run --separate-stderr hexconvert "$TMP/lzma.vtu"
	assert_clean_failure hexconvert
	[[ "$stderr" == *"LZMA-compressed VTU (vtkLZMADataCompressor) is not supported"* ]]
	hexconvert -q -a "$TMP/part.hexmesh" -o "$TMP/part.vtu"
	sed 's/header_type="UInt64"/header_type="UInt32" compressor="vtkZLibDataCompressor"/' "$TMP/part.vtu" > "$TMP/ascii.vtu"
	grep -q 'compressor=' "$TMP/ascii.vtu"
	hexconvert -q "$TMP/ascii.vtu" -o "$TMP/back.hexmesh"
	hexconvert -q -a "$TMP/part.hexmesh" -o "$TMP/ref.hexmesh"
	diff <(body "$TMP/ref.hexmesh") <(body "$TMP/back.hexmesh")
}

@test "--compress usage: only VTU, known methods, not with -a" {
	run --separate-stderr hexconvert --compress gzip "$TMP/part.hexmesh" -o "$TMP/x.vtu"
	[ "$status" -eq 2 ]
	run --separate-stderr hexconvert --compress zlib "$TMP/part.hexmesh" -o "$TMP/x.vtk"
	[ "$status" -eq 2 ]
	run --separate-stderr hexconvert -a --compress lz4 "$TMP/part.hexmesh" -o "$TMP/x.vtu"
	[ "$status" -eq 2 ]
	run --separate-stderr hexconvert -a --compress none "$TMP/part.hexmesh" -o "$TMP/x.vtu"
	[ "$status" -eq 2 ]
	# none is binary without compression, like -b.
	hexconvert -q --compress none "$TMP/part.hexmesh" -o "$TMP/n.vtu"
	hexconvert -q -b "$TMP/part.hexmesh" -o "$TMP/b.vtu"
	cmp "$TMP/n.vtu" "$TMP/b.vtu"
	rm "$TMP/n.vtu" "$TMP/b.vtu"
	[ ! -e "$TMP/x.vtu" ] && [ ! -e "$TMP/x.vtk" ] || false
}

@test "the UNISIM reservoir grid (zlib appended, String arrays) reads as VTK reads it" {
	f="$DATA/vtk-written/pyvista_UNISIM-II-D.vtu"
	[ -f "$f" ] || skip "no $f"
	# Without --drop-degenerate the only complaint is the first repeated node (warnings are
	# held until an import succeeds, so a refusal is one line).
	run --separate-stderr hexconvert -a "$f" -o "$TMP/u.hexmesh"
	[[ "$stderr" != *compress* && "$stderr" != *truncated* ]] || false
	if hexconvert --help | grep -q -- --drop-degenerate; then
		# The compressed data decode; the String arrays are skipped, named in one warning.
		run --separate-stderr hexconvert -a --drop-degenerate "$f" -o "$TMP/u.hexmesh"
		[[ "$stderr" == *"'filename' (field data), 'name' (field data)"* ]] || { echo "$stderr"; return 1; }
		# 985 of its 47610 cells repeat a node (MANIFEST); the rest are the hexes.
		run -0 hexconvert -q -a --drop-degenerate "$f" -o "$TMP/u.hexmesh"
		[ "$(awk '/^@nodes /{n=$4} /^@hexes /{h=$4} END{print n, h}' "$TMP/u.hexmesh")" = "58433 46625" ]
	else
		# Without --drop-degenerate the only complaint is the first repeated node.
		[ "$status" -eq 1 ]
		[[ "$stderr" == *"hex 25393: node 17883 appears twice"* ]] || { echo "$stderr"; return 1; }
	fi
}

# A one-hex VTU whose Points are appended (raw) with the given bytes, offset and attributes.
appended_vtu() {
	printf '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" %s>\n' "$1"
	printf '<UnstructuredGrid><Piece NumberOfPoints="8" NumberOfCells="1">\n<Points>\n'
	printf '<DataArray type="Float64" Name="Points" NumberOfComponents="3" format="appended" offset="%s"/>\n' "$2"
	printf '</Points><Cells>\n<DataArray type="Int64" Name="connectivity" format="ascii">0 1 2 3 4 5 6 7</DataArray>\n'
	printf '<DataArray type="Int64" Name="offsets" format="ascii">8</DataArray>\n'
	printf '<DataArray type="UInt8" Name="types" format="ascii">12</DataArray>\n</Cells></Piece></UnstructuredGrid>\n'
	if [ "$3" = none ]; then printf '</VTKFile>\n'; return; fi
	printf '<AppendedData encoding="raw">\n   _'
	cat
	printf '\n</AppendedData>\n</VTKFile>\n'
}

@test "appended data: a valid raw block reads; lying sizes and offsets fail as truncated in one line" {
	z='header_type="UInt64" compressor="vtkZLibDataCompressor"'
	# A good uncompressed block: the unit cube's corners in VTK order.
	{ le64 192; for p in "0 0 0" "1 0 0" "1 1 0" "0 1 0" "0 0 1" "1 0 1" "1 1 1" "0 1 1"; do
		for c in $p; do [ "$c" = 1 ] && printf '\0\0\0\0\0\0\360\077' || printf '\0\0\0\0\0\0\0\0'; done
	done; } > "$TMP/cube.bin"
	appended_vtu 'header_type="UInt64"' 0 < "$TMP/cube.bin" > "$TMP/good.vtu"
	run -0 hexconvert -q -a "$TMP/good.vtu"
	[[ "$output" == *"@hexes - nodeid 1 i32x8"* && "$output" == *$'\n1 1 1\n'* ]] || { echo "$output"; return 1; }
	appended_vtu 'header_type="UInt64"' 5000 < "$TMP/cube.bin" > "$TMP/offset.vtu"
	{ le64 17592186044416; head -c 100 /dev/zero; } | appended_vtu 'header_type="UInt64"' 0 > "$TMP/plain16tb.vtu"
	{ le64 1; le64 17592186044416; le64 0; le64 16; head -c 16 /dev/zero; } | appended_vtu "$z" 0 > "$TMP/z16tb.vtu"
	{ le64 4294967296; le64 32768; le64 0; } | appended_vtu "$z" 0 > "$TMP/zblocks.vtu"
	for f in offset plain16tb z16tb zblocks; do
		run --separate-stderr hexconvert "$TMP/$f.vtu" -o "$TMP/out.hexmesh"
		assert_clean_failure hexconvert
		[[ "$stderr" == *"$f.vtu:5: truncated: "* ]] || { echo "$f: $stderr"; return 1; }
		[ ! -e "$TMP/out.hexmesh" ]
	done
	# Appended arrays with no AppendedData section, and a section without its '_' marker.
	appended_vtu 'header_type="UInt64"' 0 none > "$TMP/nosection.vtu"
	run --separate-stderr hexconvert "$TMP/nosection.vtu"
	assert_clean_failure hexconvert
	[[ "$stderr" == *"no AppendedData section"* ]]
	sed 's/   _/   X/' "$TMP/good.vtu" > "$TMP/nomarker.vtu"
	run --separate-stderr hexconvert "$TMP/nomarker.vtu"
	assert_clean_failure hexconvert
	[[ "$stderr" == *"'_' marker"* ]]
}

@test "an attribute value spanning lines still gives a one-line message (fuzz regression)" {
	hexconvert -q -a "$TMP/part.hexmesh" -o "$TMP/part.vtu"
	awk '!d && /format="ascii"/ { sub(/format="ascii"/, "format=\"asc\nii\""); d = 1 } { print }' "$TMP/part.vtu" > "$TMP/split.vtu"
	run --separate-stderr hexconvert "$TMP/split.vtu"
	assert_clean_failure hexconvert
	[[ "$stderr" == *"format 'asc\nii' is not supported"* ]]
}
