#!/bin/sh
# regions.sh MESH.hexmesh: balls for a pillow sweep, one "label cx,cy,cz,r" a line.
# Centres are hex centroids nearest to points of the bounding box (its centre and a quarter
# of the longest extent either side of it, so they lie in the mesh), radii chosen so that the
# ball holds a given fraction of the hexes; two more balls sit on the hexes of extreme x and
# z, so they are cut by the boundary.  Text hexmesh input only.
set -e
f="$1"
tmp="${TMPDIR:-/tmp}/regions.$$"
trap 'rm -f "$tmp".*' EXIT
# Hex centroids, one "x y z" a line.
awk '$1 == "@nodes" { sec = "n"; next } $1 == "@hexes" { sec = "h"; next } /^@/ { sec = ""; next }
	sec == "n" { n++; X[n] = $1; Y[n] = $2; Z[n] = $3 }
	sec == "h" { x = y = z = 0; for (i = 1; i <= 8; i++) { x += X[$i]; y += Y[$i]; z += Z[$i] }
	             printf "%.17g %.17g %.17g\n", x / 8, y / 8, z / 8 }' "$f" > "$tmp.c"
nh=$(wc -l < "$tmp.c")
# Targets: label fraction tx ty tz
awk 'NR == 1 { for (i = 1; i <= 3; i++) lo[i] = hi[i] = $i }
	{ for (i = 1; i <= 3; i++) { if ($i < lo[i]) lo[i] = $i; if ($i > hi[i]) hi[i] = $i } }
	$1 > mx || NR == 1 { mx = $1; bx = $0 } $3 < mz || NR == 1 { mz = $3; bz = $0 }
	END {
		a = 1; for (i = 2; i <= 3; i++) if (hi[i] - lo[i] > hi[a] - lo[a]) a = i
		for (i = 1; i <= 3; i++) c[i] = (lo[i] + hi[i]) / 2
		print "centre10", 0.10, c[1], c[2], c[3]
		print "centre20", 0.20, c[1], c[2], c[3]
		print "centre30", 0.30, c[1], c[2], c[3]
		for (s = -1; s <= 1; s += 2) {
			for (i = 1; i <= 3; i++) d[i] = c[i]
			d[a] += s * (hi[a] - lo[a]) / 4
			print (s < 0 ? "low20" : "high20"), 0.20, d[1], d[2], d[3]
		}
		print "xmax10", 0.10, bx; print "zmin10", 0.10, bz
	}' "$tmp.c" > "$tmp.t"
while read -r label frac tx ty tz; do
	# the centroid nearest to the target, then the radius holding frac of the hexes
	set -- $(awk -v x="$tx" -v y="$ty" -v z="$tz" '{ d = ($1-x)^2 + ($2-y)^2 + ($3-z)^2
		if (NR == 1 || d < b) { b = d; p = $0 } } END { print p }' "$tmp.c")
	cx=$1 cy=$2 cz=$3
	k=$(awk -v n="$nh" -v f="$frac" 'BEGIN { k = int(n * f); print k < 1 ? 1 : k }')
	r=$(awk -v x="$cx" -v y="$cy" -v z="$cz" '{ printf "%.17g\n", sqrt(($1-x)^2 + ($2-y)^2 + ($3-z)^2) }' "$tmp.c" |
		sort -g | awk -v k="$k" 'NR == k { a = $1 } NR == k + 1 { print (a + $1) / 2; exit }')
	printf '%s %.6g,%.6g,%.6g,%.6g\n' "$label" "$cx" "$cy" "$cz" "$r"
done < "$tmp.t"
