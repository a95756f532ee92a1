#!/bin/sh
# Compressed VTU on a jittered box (default 100^3 = 1,000,000 hexes): the codecs' throughput on
# the mesh's own array bytes (points, connectivity, offsets, types as the VTU writer lays them
# out) against Python's zlib (the C zlib, level 6) and python3-lz4; hexconvert writing and
# reading zlib / LZ4 / uncompressed VTU against VTK 9 reading our file and writing and reading
# its own (zlib appended, its default).  Best of RUNS (default 3), CPU seconds and MB per CPU
# second (the machine is shared).  "key value" lines.
# Usage: sh tests/bench/vtu.sh [N [RUNS]]
cd "$(dirname "$0")/../.." || exit 2
n=${1:-100} runs=${2:-3}
PATH="$(pwd)/bin:$PATH"
PY=/usr/bin/python3
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT
${CC:-cc} -O2 -Ilibhex -o "$tmp/zcodec" tests/bench/zcodec.c build/libhex.a -lm -lpthread || exit 1
hexgen box "$n" "$n" "$n" --jitter 0.3 -b -o "$tmp/box.hexmesh" || exit 1
echo "hexes $((n * n * n))"
# The arrays' raw bytes, as the writer compresses them: decode our uncompressed binary VTU.
hexconvert -q -b "$tmp/box.hexmesh" -o "$tmp/plain.vtu" || exit 1
"$PY" - "$tmp/plain.vtu" "$tmp/raw.bin" <<'PYEOF'
import sys, re, base64, struct
t = open(sys.argv[1]).read()
out = open(sys.argv[2], "wb")
for s in re.findall(r'format="binary">\s*([A-Za-z0-9+/=]+)', t):
    b = base64.b64decode(s); out.write(b[8:8 + struct.unpack("<Q", b[:8])[0]])
PYEOF
echo "raw_MB $(($(wc -c < "$tmp/raw.bin") / 1000000))"
"$tmp/zcodec" "$tmp/raw.bin" "$runs" | sed 's/^/hexz_/'
"$PY" - "$tmp/raw.bin" "$runs" <<'PYEOF'
import sys, time, zlib
d = open(sys.argv[1], "rb").read(); runs = int(sys.argv[2]); B = 32768
blocks = [d[i:i + B] for i in range(0, len(d), B)]
def best(f):
    t = 1e30
    for _ in range(runs):
        t0 = time.process_time(); r = f(); t = min(t, time.process_time() - t0)
    return t, r
tc, z = best(lambda: [zlib.compress(b, 6) for b in blocks])
td, _ = best(lambda: [zlib.decompress(c) for c in z])
print("pyzlib_ratio %.3f" % (sum(map(len, z)) / len(d)))
print("pyzlib_compress_MBps %.1f\npyzlib_decompress_MBps %.1f" % (len(d) / tc / 1e6, len(d) / td / 1e6))
try:
    import lz4.block
    tc, z = best(lambda: [lz4.block.compress(b, store_size=False) for b in blocks])
    td, _ = best(lambda: [lz4.block.decompress(c, uncompressed_size=B) for c in z])
    print("pylz4_ratio %.3f" % (sum(map(len, z)) / len(d)))
    print("pylz4_compress_MBps %.1f\npylz4_decompress_MBps %.1f" % (len(d) / tc / 1e6, len(d) / td / 1e6))
except ImportError:
    pass
PYEOF
# best CPU seconds (user + system) of a command: the machine is shared, wall time would
# measure the other jobs.
best() {
	b=
	i=0
	while [ $i -lt "$runs" ]; do
		/usr/bin/time -f "%U %S" -o "$tmp/t" "$@" > /dev/null 2>&1 || { echo failed; return; }
		t=$(awk '{ print $1 + $2 }' "$tmp/t")
		if [ -z "$b" ] || [ "$(echo "$t < $b" | bc)" = 1 ]; then b=$t; fi
		i=$((i + 1))
	done
	printf '%.2f\n' "$b"
}
for c in zlib lz4 none; do
	echo "hexconvert_write_${c}_s $(best hexconvert -q --compress $c "$tmp/box.hexmesh" -o "$tmp/$c.vtu")"
	echo "vtu_${c}_MB $(($(wc -c < "$tmp/$c.vtu") / 1000000))"
	echo "hexconvert_read_${c}_s $(best hexconvert -q -b "$tmp/$c.vtu" -o "$tmp/out.hexmesh")"
done
if "$PY" -c 'import vtk' 2>/dev/null; then
	cat > "$tmp/vtkrw.py" <<'PYEOF'
import sys, vtk
r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(sys.argv[1]); r.Update()
if len(sys.argv) > 2:
    w = vtk.vtkXMLUnstructuredGridWriter(); w.SetFileName(sys.argv[2]); w.SetInputData(r.GetOutput()); w.Write()
PYEOF
	echo "vtk_read_ours_zlib_s $(best "$PY" "$tmp/vtkrw.py" "$tmp/zlib.vtu")"
	echo "vtk_read_ours_lz4_s $(best "$PY" "$tmp/vtkrw.py" "$tmp/lz4.vtu")"
	echo "vtk_read_and_write_zlib_appended_s $(best "$PY" "$tmp/vtkrw.py" "$tmp/zlib.vtu" "$tmp/vtkz.vtu")"
	echo "vtk_own_zlib_appended_MB $(($(wc -c < "$tmp/vtkz.vtu") / 1000000))"
	echo "vtk_read_own_zlib_appended_s $(best "$PY" "$tmp/vtkrw.py" "$tmp/vtkz.vtu")"
	echo "hexconvert_read_vtk_zlib_appended_s $(best hexconvert -q -b "$tmp/vtkz.vtu" -o "$tmp/out.hexmesh")"
fi
