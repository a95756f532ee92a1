# iface.awk REGION_IDS MESH.hexmesh: the number of interface quads of a hex set, counted from
# first principles: faces (as sorted node quadruples) that two hexes of the mesh share and
# exactly one hex of the set holds.  Faces on the mesh boundary are not counted (the pillow
# passes through the boundary).  REGION_IDS: one 1-based hex id a line.
function key(a, b, c, d,   t) {
	if (a > b) { t = a; a = b; b = t }
	if (c > d) { t = c; c = d; d = t }
	if (a > c) { t = a; a = c; c = t }
	if (b > d) { t = b; b = d; d = t }
	if (b > c) { t = b; b = c; c = t }
	return a " " b " " c " " d
}
FNR == NR { inset[$1] = 1; next }
$1 == "@hexes" { on = 1; next }
/^@/ { on = 0; next }
on {
	h++
	k[1] = key($1, $2, $6, $5); k[2] = key($2, $3, $7, $6); k[3] = key($3, $4, $8, $7)
	k[4] = key($4, $1, $5, $8); k[5] = key($1, $4, $3, $2); k[6] = key($5, $6, $7, $8)
	for (i = 1; i <= 6; i++) { all[k[i]]++; if (h in inset) ins[k[i]]++ }
}
END { n = 0; for (f in ins) if (all[f] == 2 && ins[f] == 1) n++; print n }
