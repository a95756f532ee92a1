#!/bin/sh
# Issue 12 parts 2 and 4: the local stages against the copy stage, and hexquality --json
# against VTK.  On the 1M-hex box (hexgen box BENCH_N^3 -b, default 100) the README pipeline
# makes a 20^3 interior region (hexpillow --box, hexlayout --ratio 0.5, hexpredict, ... as
# in the README); then every stage is timed alone from its own input, best of BENCH_RUNS
# (default 3) runs, wall and CPU (user + system) seconds:
#   copy        hexconvert -b from stdin to stdout (read and write, nothing else)
#   hexpillow   the head stage on the box as hexgen writes it (checked and stamped: the stage
#               checks only where it acts)
#   hexpillow_unstamped   the same on the box without the stamp (hexgen --no-check, as a foreign
#               file arrives): the whole input check included
#   hexpredict, hexcollapse, hexextract, hexsmooth   the pipeline's stages on its streams
#   hexquality_json   hexquality --json of the box, against VTK 9.1 reading the same mesh
#                     as a default .vtu (zlib, base64) and computing the scaled Jacobian,
#                     in-process, best of the same number of runs
#   copy7, cat7  7 piped hexconvert -b stages against 7 piped cats on the box's stream
# Prints "key value" lines, then ratio_* lines (wall, and CPU in ratio_cpu_*).
set -e
cd "$(dirname "$0")/../.."
. tests/bench/lib.sh
runs=${BENCH_RUNS:-3}
lo=$((n / 2 - 10)) hi=$((n / 2 + 10))
hexgen box $n $n $n -b > "$tmp/in.hexb"
hexgen box $n $n $n -b --no-check > "$tmp/in_u.hexb"
echo "hexes $((n * n * n))"
hexpillow --box $lo,$lo,$lo,$hi,$hi,$hi < "$tmp/in.hexb" > "$tmp/p"
hexlayout --ratio 0.5 < "$tmp/p" > "$tmp/l"
hexpredict < "$tmp/l" > "$tmp/q"
hexcollapse < "$tmp/q" > "$tmp/c"
hexextract < "$tmp/c" > "$tmp/e"
# time NAME "COMMAND" IN: best wall and best CPU seconds of $runs runs.
time_stage() {
	: > "$tmp/ts"
	i=0
	while [ $i -lt "$runs" ]; do
		/usr/bin/time -f '%e %U %S' -a -o "$tmp/ts" sh -c "$2" < "$tmp/$3" > "$tmp/out"
		i=$((i + 1))
	done
	awk -v k="$1" 'NR == 1 || $1 < w { w = $1 } NR == 1 || $2 + $3 < c { c = $2 + $3 }
		END { printf "%s_s %.3f\n%s_cpu_s %.3f\n", k, w, k, c }' "$tmp/ts"
}
{
	time_stage copy "hexconvert -b" in.hexb
	# the head stage on the stamped box (hexgen's default), then on the unstamped one, which
	# includes the whole input check
	time_stage hexpillow "hexpillow --box $lo,$lo,$lo,$hi,$hi,$hi" in.hexb
	time_stage hexpillow_unstamped "hexpillow --box $lo,$lo,$lo,$hi,$hi,$hi" in_u.hexb
	time_stage hexpredict hexpredict l
	time_stage hexcollapse hexcollapse q
	time_stage hexextract hexextract c
	time_stage hexsmooth hexsmooth e
	time_stage hexquality_json "hexquality --json" in.hexb
	# 7 copy stages piped against 7 cats (issue 12: at most 4x); a stage writes nothing
	# before its input is read and checked, so the stages run one after another
	time_stage cat7 "cat | cat | cat | cat | cat | cat | cat" in.hexb
	time_stage copy7 "hexconvert -b | hexconvert -b | hexconvert -b | hexconvert -b | hexconvert -b | hexconvert -b | hexconvert -b" in.hexb
} | tee "$tmp/kv"
if /usr/bin/python3 -c 'import vtk, numpy' 2> /dev/null; then
	/usr/bin/python3 - "$tmp/in.hexb" "$tmp/in.vtu" "$runs" <<'PY' | tee -a "$tmp/kv"
import sys, time
sys.path.insert(0, 'tests/bench')
import quality_vtk as q
import vtk
mesh, vtu, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])
q.write_vtu(q.read_hexb(mesh), vtu, False)
best = bcpu = None
for _ in range(runs):
    t0, c0 = time.perf_counter(), time.process_time()
    r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(vtu); r.Update()
    f = vtk.vtkMeshQuality(); f.SetInputConnection(r.GetOutputPort())
    f.SetHexQualityMeasureToScaledJacobian(); f.Update()
    t, c = time.perf_counter() - t0, time.process_time() - c0
    best = t if best is None or t < best else best
    bcpu = c if bcpu is None or c < bcpu else bcpu
print('vtk_default_read_sj_s %.3f' % best)
print('vtk_default_read_sj_cpu_s %.3f' % bcpu)
PY
fi
awk '{ v[$1] = $2 } END {
	ns = split("hexpillow hexpillow_unstamped hexpredict hexcollapse hexextract hexsmooth", st, " ")
	for (i = 1; i <= ns; i++) {
		if (v["copy_s"] > 0) printf "ratio_%s_over_copy %.2f\n", st[i], v[st[i] "_s"] / v["copy_s"]
		if (v["copy_cpu_s"] > 0) printf "ratio_cpu_%s_over_copy %.2f\n", st[i], v[st[i] "_cpu_s"] / v["copy_cpu_s"]
	}
	if (v["cat7_s"] > 0) printf "ratio_copy7_over_cat7 %.2f\n", v["copy7_s"] / v["cat7_s"]
	if (v["cat7_cpu_s"] > 0) printf "ratio_cpu_copy7_over_cat7 %.2f\n", v["copy7_cpu_s"] / v["cat7_cpu_s"]
	if (v["vtk_default_read_sj_s"] > 0) printf "ratio_hexquality_json_over_vtk_default %.2f\n", v["hexquality_json_s"] / v["vtk_default_read_sj_s"]
	if (v["vtk_default_read_sj_cpu_s"] > 0) printf "ratio_cpu_hexquality_json_over_vtk_default %.2f\n", v["hexquality_json_cpu_s"] / v["vtk_default_read_sj_cpu_s"]
}' "$tmp/kv"
