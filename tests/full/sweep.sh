#!/bin/sh
# sweep.sh [-j N] [MESH...]: issue 8's done-when, measured.  For each unstructured mesh (by
# default the real ones under $HEXKIT_DATA and hexgen's unstructured families) and each
# interior ball of tests/full/regions.sh (centre10/20/30, low20, high20: 10-30% of the hexes
# around interior points), run `hexcoarsen --sphere BALL --ratio 0.5` and judge the result:
# the region loses >= 25% of its hexes, the mesh gets smaller, no new interior edge outside
# 3..5, min scaled Jacobian >= min(0.3, the input's), hexquality --check passes (--since the
# input: no defect the input did not have), predicted equals actual on every edge.  One TSV row per region on stdout, then "N of M regions met".
# Exit 0 always (it measures; tests/full/unstructured.bats asserts).  Needs python3.
cd "$(dirname "$0")/../.." || exit 1
ROOT=$PWD
PATH=${SWEEP_BIN:-$ROOT/bin}:$PATH
export PATH
DATA=${HEXKIT_DATA:-$ROOT/../shared/data}
# facts FILE: "min_sj interior_edges_outside_3_5"
facts() {
	hexquality --json "$1" | python3 -c '
import json, sys
d = json.load(sys.stdin); v = d["valence"]["interior"]
print(d["scaled_jacobian"]["min"], sum(c for k, c in v.items() if int(k) < 3 or int(k) > 5))'
}
# one MESH LABEL BALL: one TSV row
one() {
	m=$1 label=$2 ball=$3 b=$(basename "$m")
	o="$work/$b.$label"
	set -- $(facts "$m.in.hexmesh")
	sj0=$1 bad0=$2
	t0=$(date +%s.%N)
	if hexcoarsen --sphere "$ball" --ratio 0.5 -o "$o.out.hexmesh" "$m.in.hexmesh" > "$o.report" 2> "$o.err"; then
		t1=$(date +%s.%N)
		check=ok
		# valid: no defect the input did not have (a defect of the user's mesh away from the
		# region stays, and plain hexquality --check keeps reporting it)
		hexquality --check --since "$m.in.hexmesh" "$o.out.hexmesh" > /dev/null 2>&1 || check=FAILS
		hexquality --json "$o.out.hexmesh" | python3 -c '
import json, sys
d = json.load(sys.stdin)
b, label, ball, sj0, bad0, t, check = sys.argv[1:8]
sj0, bad0 = float(sj0), int(bad0)
v = d["valence"]["interior"]
bad = sum(c for k, c in v.items() if int(k) < 3 or int(k) > 5)
rc, net, sj = d.get("region_coarsening", 0), d.get("net_coarsening", 0), d["scaled_jacobian"]["min"]
mism = d.get("prediction_mismatches", 0)
why = []
if rc < 0.25: why.append("region %.1f%% < 25%%" % (100 * rc))
if net <= 0: why.append("mesh not smaller")
if bad > bad0: why.append("interior edges outside 3..5: %d -> %d" % (bad0, bad))
if sj < min(0.3, sj0) - 1e-9: why.append("min SJ %.3f < %.3f" % (sj, min(0.3, sj0)))
if mism: why.append("%d prediction mismatches" % mism)
if check != "ok": why.append("hexquality --check fails (a defect the input did not have)")
print("\t".join([b, label, ball, "met" if not why else "NOT MET", "%.1f%%" % (100 * rc),
    "%.2f%%" % (100 * net), "%.3f" % sj0, "%.3f" % sj, str(bad0), str(bad), t, "; ".join(why)]))
' "$b" "$label" "$ball" "$sj0" "$bad0" "$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')" "$check"
	else
		t1=$(date +%s.%N)
		printf '%s\t%s\t%s\trefused\t-\t-\t%.3f\t-\t%s\t-\t%s\t%s\n' "$b" "$label" "$ball" "$sj0" "$bad0" \
			"$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')" "$(grep -v '^hexcoarsen: pass' "$o.err" | tail -n 1 | cut -c1-300)"
	fi
}
if [ "$1" = --one ]; then
	shift
	one "$@"
	exit 0
fi
jobs=2
if [ "$1" = -j ]; then jobs=$2; shift 2; fi
work=${SWEEP_DIR:-$(mktemp -d "${TMPDIR:-/tmp}/sweep.XXXXXX")}
mkdir -p "$work"
# The tools as they are now: a rebuild during the sweep (an hour) must not change its rows.
rm -rf "$work/bin" && cp -R "$ROOT/bin" "$work/bin" || exit 1
SWEEP_BIN=$work/bin PATH=$work/bin:$PATH
export SWEEP_BIN
if [ $# -eq 0 ]; then
	for f in unstructured/hexdom_bunny_hex_improve.vtk unstructured/hexdom_fertility_hex_improve.vtk \
		unstructured/hexdom_mount_1_hex_improve.vtk unstructured/hexdom_hepta_hex.vtk \
		unstructured/hexdom_mountwithhole_hex.vtk real/cinolib_rockerarm.mesh \
		real/mfemdata_unstructured_hex.v22.msh real/dealii_step97_sphere_r7.msh; do
		[ -r "$DATA/$f" ] && set -- "$@" "$DATA/$f"
	done
	for g in "cubesphere --cells 6 --radial 6" "butterfly --cells 4 --axial 10" \
		"ljunction --cells 6" "pillowbox --cells 10 --inner 6"; do
		n=gen_$(echo "$g" | tr ' ' '_' | tr -d -)
		# shellcheck disable=SC2086 # $g is a family and its options
		hexgen $g -a -o "$work/$n.hexmesh" && set -- "$@" "$work/$n.hexmesh"
	done
fi
printf 'mesh\tregion\tball\tstatus\tregion_coarsening\tnet\tmin_sj_in\tmin_sj_out\tbad_in\tbad_out\tseconds\treason\n'
: > "$work/jobs"
for m in "$@"; do
	b=$(basename "$m")
	hexconvert -q -a -o "$work/$b.in.hexmesh" "$m" < /dev/null || { printf '%s\t-\t-\tunreadable\n' "$b"; continue; }
	sh tests/full/regions.sh "$work/$b.in.hexmesh" | while read -r label ball; do
		case $label in centre* | low* | high*) echo "$work/$b $label $ball" >> "$work/jobs" ;; esac
	done
done
export work HEXKIT_DATA="$DATA"
if command -v parallel > /dev/null 2>&1 && [ "$jobs" -gt 1 ]; then
	parallel -k -j "$jobs" --colsep ' ' sh "$0" --one {1} {2} {3} < "$work/jobs"
else
	while read -r m label ball; do one "$m" "$label" "$ball"; done < "$work/jobs"
fi > "$work/rows"
cat "$work/rows"
met=$(awk -F'\t' '$4 == "met"' "$work/rows" | wc -l)
all=$(wc -l < "$work/rows")
echo "$met of $all regions met"
