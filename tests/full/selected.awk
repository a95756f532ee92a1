# selected.awk -v s=CX,CY,CZ,R MESH.hexmesh: how many hexes hexpillow --sphere selects (centroid
# in the closed ball), with its arithmetic: corner coordinates over 8 summed in corner order.
BEGIN { split(s, b, ","); r2 = b[4] * b[4] }
$1 == "@nodes" { sec = "n"; next }
$1 == "@hexes" { sec = "h"; next }
/^@/ { sec = ""; next }
sec == "n" { n++; X[n] = $1; Y[n] = $2; Z[n] = $3 }
sec == "h" {
	x = y = z = 0
	for (i = 1; i <= 8; i++) { x += X[$i] / 8; y += Y[$i] / 8; z += Z[$i] / 8 }
	dx = x - b[1]; dy = y - b[2]; dz = z - b[3]
	if (dx * dx + dy * dy + dz * dz <= r2) c++
}
END { print c + 0 }
