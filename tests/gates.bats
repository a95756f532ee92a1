#!/usr/bin/env bats
# The validity gates' policy (issue 8, hex_mesh_check_split): a topology tool refuses what makes
# its operation undefined or its output invalid, not a defect a user's mesh may have where the
# operation does not go.  Both directions on crafted meshes whose defects are known from their
# construction: a 6x6x3 block of unit cubes (hex ids 1 + x + 6y + 36z), and beside its corner
# hex 36 (x = y = 5, z = 0) a cube (109) touching it along the edge (6,6,0)-(6,6,1) only (two
# parts touching along an edge: that edge is non-manifold, its 2 hexes are named); the region
# is a sphere around hex (1,1,1), far from it.
bats_require_minimum_version 1.5.0
load test_helper

setup() { T="$BATS_TEST_TMPDIR"; }

# block KIND [N Z] > FILE: the block (N x N x Z, default 6 x 6 x 3), plus (touch) the touching cube, (edge) a hex on two
# edges of the corner hex (an edge doublet), (fold) an interior node pulled so one hex inverts, (dup) a duplicate of the
# block's last hex, (inv) its last hex inverted (its corner node (6,6,3), which no other hex has,
# pulled inside), (near) the touching cube moved to touch the region's corner column instead.
block() {
	python3 - "$1" "${2:-6}" "${3:-3}" <<'PY'
import sys
kind = sys.argv[1]
N, Z = int(sys.argv[2]), int(sys.argv[3])
nodes, hexes = [], []
def nid(x, y, z): return 1 + x + (N + 1) * (y + (N + 1) * z)
for z in range(Z + 1):
    for y in range(N + 1):
        for x in range(N + 1):
            nodes.append([x, y, z])
for z in range(Z):
    for y in range(N):
        for x in range(N):
            hexes.append([nid(x, y, z), nid(x + 1, y, z), nid(x + 1, y + 1, z), nid(x, y + 1, z),
                          nid(x, y, z + 1), nid(x + 1, y, z + 1), nid(x + 1, y + 1, z + 1), nid(x, y + 1, z + 1)])
if kind == "touch":  # nodes 197-199 at z = 0: (7,6), (7,7), (6,7); 200-202 above them
    k = len(nodes)
    for z in (0, 1):
        for (x, y) in ((N + 1, N), (N + 1, N + 1), (N, N + 1)):
            nodes.append([x, y, z])
    hexes.append([nid(N, N, 0), k + 1, k + 2, k + 3, nid(N, N, 1), k + 4, k + 5, k + 6])
if kind == "touch2":  # the touching cube, two high: the touching edge runs (6,6,0)-(6,6,1.4)-(6,6,2)
    k = len(nodes)
    for z in (0, 1, 2):
        for (x, y) in ((N + 1, N), (N + 1, N + 1), (N, N + 1)):
            nodes.append([x, y, z])
    for z in (0, 1):
        b = k + 3 * z
        hexes.append([nid(N, N, z), b + 1, b + 2, b + 3, nid(N, N, z + 1), b + 4, b + 5, b + 6])
    nodes[nid(N, N, 1) - 1][2] = 1.4  # off the middle: a smoothing along the edge would move it
if kind == "edge":  # a hex on the corner hex's edges (6,6,0)-(6,6,1) and (6,6,0)-(6,5,0), no face shared
    k = len(nodes)
    nodes += [[N + 0.3, N - 1, 1], [N + 1, N - 1, 0], [N + 1, N, 0], [N + 1, N - 1, 1], [N + 1, N, 1]]
    hexes.append([nid(N, N - 1, 0), k + 2, k + 3, nid(N, N, 0), k + 1, k + 4, k + 5, nid(N, N, 1)])
if kind == "dup":
    hexes.append(list(hexes[-1]))
if kind == "fold":  # an interior node, (4,4,1), pulled far across hex 65 ((4,4,1)-(5,5,2)): it is inverted
    nodes[nid(4, 4, 1) - 1] = [4.9, 4.9, 1.95]
if kind == "inv":
    nodes[nid(N, N, Z) - 1] = [N - 0.8, N - 0.8, Z - 0.9]
print("hexmesh 1 text")
print("@nodes - node %d f64x3" % len(nodes))
for p in nodes: print(*p)
print("@hexes - nodeid %d i32x8" % len(hexes))
for h in hexes: print(*h)
print("@end")
PY
}

SPHERE=1.5,1.5,1.5,1.2

@test "gates: a defect away from the region passes the input gate with one note, and stays in the output" {
	block touch > "$T/in.hexmesh"
	# the whole-mesh check still reports it, naming both hexes (the corner column's and the cube)
	run -1 hexquality --check "$T/in.hexmesh"
	[ "$output" = "hexquality: $T/in.hexmesh: invalid: 2 hexes non-manifold: 36 109" ]
	run --separate-stderr -0 hexpillow --sphere "$SPHERE" -o "$T/p.hexmesh" "$T/in.hexmesh"
	[ -z "$output" ]
	grep -q "^hexpillow: $T/in.hexmesh: left to the operation and the output gate (.*): 2 hexes non-manifold: 36 109$" <<< "$stderr"
	# pillowed (more hexes), the defect kept where it was: new since the input, nothing
	[ "$(hexinfo "$T/p.hexmesh" | sed -n 's/^hexes *//p')" -gt 109 ]
	run -1 hexquality --check "$T/p.hexmesh"
	[[ "$output" == *"2 hexes non-manifold"* ]]
	run -0 hexquality --check --since "$T/in.hexmesh" "$T/p.hexmesh"
	[ -z "$output" ]
	# the whole pipeline too, on a 9x9x9 block (the touching pair: hexes 81 and 730):
	# hexcoarsen's passes are judged against its input
	block touch 9 9 > "$T/big.hexmesh"
	run --separate-stderr -0 hexcoarsen --box 2,2,2,8,8,8 -o "$T/c.hexmesh" "$T/big.hexmesh"
	run -0 hexquality --check --since "$T/big.hexmesh" "$T/c.hexmesh"
	run -1 hexquality --check "$T/c.hexmesh"
	[[ "$output" == *": invalid: 2 hexes non-manifold: "* ]]
	[ "$(hexinfo "$T/c.hexmesh" | sed -n 's/^hexes *//p')" -lt 730 ]
}

@test "gates: what overlaps volume is refused anywhere; what the operation reaches and cannot resolve, in reach" {
	# a duplicate hex far from the region: no mesh of a solid has one
	block dup > "$T/dup.hexmesh"
	run --separate-stderr -1 hexpillow --sphere "$SPHERE" "$T/dup.hexmesh"
	[ -z "$output" ]
	# (the duplicate's faces are on 3 hexes: it, 108 and their face neighbours are non-manifold)
	[ "$stderr" = "hexpillow: $T/dup.hexmesh: invalid input: 2 hexes duplicate: 108 109; 5 hexes non-manifold: 72 102 107 108 109; --no-check to go on anyway" ]
	# an inverted hex: far away it passes, in reach (the sphere moved onto it) it is refused
	# with the repair
	block inv > "$T/inv.hexmesh"
	run --separate-stderr -0 hexpillow --sphere "$SPHERE" -o "$T/p.hexmesh" "$T/inv.hexmesh"
	[[ "$stderr" == *"left to the operation and the output gate"*": 1 hex inverted: 108"* ]]
	run --separate-stderr -1 hexpillow --sphere 4.5,4.5,1.5,1.2 "$T/inv.hexmesh"
	[ -z "$output" ]
	[ "$stderr" = "hexpillow: $T/inv.hexmesh: invalid input: 1 hex inverted: 108; untangle it first (hexsmooth --untangle); or --no-check to go on anyway" ]
	# a whole-mesh tool (no region) refuses every defect, as before
	block touch > "$T/touch.hexmesh"
	run --separate-stderr -1 hexclassify "$T/touch.hexmesh"
	[ "$stderr" = "hexclassify: $T/touch.hexmesh: invalid input: 2 hexes non-manifold: 36 109; --no-check to go on anyway" ]
}

@test "gates: the output gate names only what is new since the input" {
	block touch > "$T/in.hexmesh"
	# the touching cube's far corner shifted (node 202): the touching edge is where it was, so
	# nothing is new; an end of that edge (node 98, (6,6,1)) shifted: the offence is elsewhere,
	# new on both its hexes
	awk '/^@nodes/ { on = 1; print; next } /^@/ { on = 0 } on && ++n == 202 { $1 += 0.25 } { print }' \
		"$T/in.hexmesh" > "$T/moved.hexmesh"
	run -0 hexquality --check --since "$T/in.hexmesh" "$T/moved.hexmesh"
	awk '/^@nodes/ { on = 1; print; next } /^@/ { on = 0 } on && ++n == 98 { $3 += 0.125 } { print }' \
		"$T/in.hexmesh" > "$T/moved.hexmesh"
	run -1 hexquality --check --since "$T/in.hexmesh" "$T/moved.hexmesh"
	[ "$output" = "hexquality: $T/moved.hexmesh: invalid: new since the input: 2 hexes non-manifold: 36 109" ]
	# a clean input: every defect of the result is new
	block plain > "$T/plain.hexmesh"
	run -1 hexquality --check --since "$T/plain.hexmesh" "$T/in.hexmesh"
	[ "$output" = "hexquality: $T/in.hexmesh: invalid: new since the input: 2 hexes non-manifold: 36 109" ]
	run -2 hexquality --json --since "$T/plain.hexmesh" "$T/in.hexmesh"
	[[ "$output" == *"--since goes with --check"* ]]
}

@test "gates: a doublet the input had is known by the nodes its hexes share, not by where the hexes are" {
	# (edge) hex 109 shares the corner hex 36's edges (6,6,0)-(6,6,1) and (6,6,0)-(6,5,0) and no
	# face: an edge doublet (and, along those edges, non-manifold)
	block edge > "$T/in.hexmesh"
	run -1 hexquality --check "$T/in.hexmesh"
	[ "$output" = "hexquality: $T/in.hexmesh: invalid: 2 hexes in an edge doublet: 36 109; 2 hexes non-manifold: 36 109" ]
	# hex 109's own corner (node 199, (7,6,0)) moved: the hexes' centroids move, the doublet
	# (the shared nodes) stays: nothing new; a shared node (node 49, (6,6,0)) moved: the doublet is elsewhere, new
	awk '/^@nodes/ { on = 1; print; next } /^@/ { on = 0 } on && ++n == 199 { $1 += 0.25 } { print }' \
		"$T/in.hexmesh" > "$T/moved.hexmesh"
	run -0 hexquality --check --since "$T/in.hexmesh" "$T/moved.hexmesh"
	awk '/^@nodes/ { on = 1; print; next } /^@/ { on = 0 } on && ++n == 49 { $1 += 0.125 } { print }' \
		"$T/in.hexmesh" > "$T/moved.hexmesh"
	run -1 hexquality --check --since "$T/in.hexmesh" "$T/moved.hexmesh"
	[ "$output" = "hexquality: $T/moved.hexmesh: invalid: new since the input: 2 hexes in an edge doublet: 36 109; 2 hexes non-manifold: 36 109" ]
	# a clean input: the doublet is new
	block plain > "$T/plain.hexmesh"
	run -1 hexquality --check --since "$T/plain.hexmesh" "$T/in.hexmesh"
	[[ "$output" == *": invalid: new since the input: 2 hexes in an edge doublet: 36 109; "* ]]
	# a region holding both hexes: the pillow puts new nodes on hex 36's inner faces and keeps the
	# doublet where it was; its output gate lets it through, and so does --since
	run --separate-stderr -0 hexpillow --box 4,4,0,8,8,1 -o "$T/p.hexmesh" "$T/in.hexmesh"
	[ "$(hexinfo "$T/p.hexmesh" | sed -n 's/^hexes *//p')" -gt 109 ]
	run -0 hexquality --check --since "$T/in.hexmesh" "$T/p.hexmesh"
	run -1 hexquality --check "$T/p.hexmesh"
	[[ "$output" == *"2 hexes in an edge doublet"* ]]
	# the whole pipeline on a 9x9x9 block (the pair: hexes 81 and 730), a box on the corner
	block edge 9 9 > "$T/big.hexmesh"
	run --separate-stderr -0 hexcoarsen --box 3,3,0,11,11,6 -o "$T/c.hexmesh" "$T/big.hexmesh"
	run -0 hexquality --check --since "$T/big.hexmesh" "$T/c.hexmesh"
	run -1 hexquality --check "$T/c.hexmesh"
	[[ "$output" == *"2 hexes in an edge doublet"* ]]
	[ "$(hexinfo "$T/c.hexmesh" | sed -n 's/^hexes *//p')" -lt 730 ]
}

@test "gates: with --untangle a folded hex in reach is untangled first, named in one note; one that stays folded is refused" {
	block fold > "$T/in.hexmesh"
	run -1 hexquality --check "$T/in.hexmesh"
	[ "$output" = "hexquality: $T/in.hexmesh: invalid: 1 hex inverted: 65" ]
	# without --untangle: refused with the repair, as any folded hex in reach
	run --separate-stderr -1 hexpillow --sphere 4.5,4.5,1.5,1.2 "$T/in.hexmesh"
	[ "$stderr" = "hexpillow: $T/in.hexmesh: invalid input: 1 hex inverted: 65; untangle it first (hexsmooth --untangle); or --no-check to go on anyway" ]
	run --separate-stderr -0 hexpillow --untangle --sphere 4.5,4.5,1.5,1.2 -o "$T/p.hexmesh" "$T/in.hexmesh"
	[ -z "$output" ]
	grep -q "^hexpillow: $T/in.hexmesh: untangled 1 inverted or degenerate hex in reach of the region first (as hexsmooth --untangle does, 1 ring): 65; minimum scaled Jacobian there now [01]\.[0-9]*$" <<< "$stderr"
	# the result has no folded hex, and nothing new since the input
	run -0 hexquality --check "$T/p.hexmesh"
	run -0 hexquality --check --since "$T/in.hexmesh" "$T/p.hexmesh"
	run -2 hexpillow --untangle --no-check --sphere 4.5,4.5,1.5,1.2 "$T/in.hexmesh"
	# the corner hex 108 of block inv (its corner node, a vertex, pulled inside) cannot be
	# untangled: refused in one line, naming it
	block inv > "$T/inv.hexmesh"
	run --separate-stderr -1 hexpillow --untangle --sphere 4.5,4.5,1.5,1.2 "$T/inv.hexmesh"
	[ "$stderr" = "hexpillow: $T/inv.hexmesh: invalid input: 1 hex inverted: 108; untangle it first (hexsmooth --untangle); or --no-check to go on anyway" ]
	# hexcoarsen untangles with its defaults, says so as its own, and its result passes
	# (a 9^3 block: its search takes 1.7 CPU s, the 12^3 one 3.9 s)
	block fold 9 9 > "$T/big.hexmesh"
	run --separate-stderr -0 hexcoarsen --box 1,1,1,7,7,7 -o "$T/c.hexmesh" "$T/big.hexmesh"
	grep -q "^hexcoarsen: $T/big.hexmesh: untangled 1 inverted or degenerate hex in reach" <<< "$stderr"
	run -0 hexquality --check "$T/c.hexmesh"
	[ "$(hexinfo "$T/c.hexmesh" | sed -n 's/^hexes *//p')" -lt 729 ]
}

@test "gates: the nodes of an edge where two parts touch are vertices, so a smoothing leaves the defect where it is" {
	# the classification: node 98 ((6,6,1.4), inside the touching edge, straight through)
	# is a vertex (dimension 0); so is the end (6,6,2) (node 147)
	block touch2 > "$T/in.hexmesh"
	run -0 hexclassify -o "$T/k.hexmesh" "$T/in.hexmesh" --no-check
	[ "$(awk '$1 == "@geometry" { on = 1; next } /^@/ { on = 0 } on && ++n == 98 { print $1 }' "$T/k.hexmesh")" = 0 ]
	[ "$(awk '$1 == "@geometry" { on = 1; next } /^@/ { on = 0 } on && ++n == 147 { print $1 }' "$T/k.hexmesh")" = 0 ]
	# a smoothing of the whole mesh keeps the touching edge: nothing new since the input
	run -0 hexsmooth --all --no-check -o "$T/s.hexmesh" "$T/k.hexmesh"
	run -0 hexquality --check --since "$T/in.hexmesh" "$T/s.hexmesh"
}
