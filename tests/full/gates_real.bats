#!/usr/bin/env bats
# The validity gates' policy on the real meshes whose own defects made hexcoarsen refuse
# (issue 8, the sweep's rows in /work/brief/sweep-main.tsv): each mechanism on the region that
# showed it, with the defaults a user types.
#  - HexDom fertility has boundary edge doublets (hexes 503 512 531 540); centre30's pillow
#    puts new nodes on two of those hexes' inner faces and keeps the doublets where they are:
#    the output gate lets them through (the doublet is keyed by the nodes its hexes share).
#  - HexDom mountwithhole has 12 inverted hexes in reach of every interior ball: hexcoarsen
#    untangles them first, says so, and goes on (its refusal, if any, is a later stage's).
#  - HexDom bunny has boundary edges where two parts touch; low20's smoothing used to slide
#    them along their feature curve (called new: "8 hexes non-manifold"): their nodes are now
#    vertices and stay.
#  - HexDom bunny centre20 (shaped at 1x): the fast pass 2 falls below min(0.3, the input's)
#    minimum scaled Jacobian; it runs again with the look-ahead, is still below and is rolled
#    back, and the result (pass 1) keeps the floor.  (hepta centre30 showed this until the
#    other shaped sizes: its 1x set is now refused by the smoothing and 1.25x meets it.)
bats_require_minimum_version 1.5.0

ROOT="$(cd "$BATS_TEST_DIRNAME/../.." && pwd)"
PATH="$ROOT/bin:$PATH"
DATA="${HEXKIT_DATA:-$ROOT/../shared/data}/unstructured"

setup() { T="$BATS_TEST_TMPDIR"; }

mesh() {
	[ -r "$DATA/$1.vtk" ] || skip "real meshes not present"
	hexconvert -q -a -o "$T/$1.hexmesh" "$DATA/$1.vtk" < /dev/null
}

@test "fertility centre30: the input's boundary edge doublets on pillowed hexes are not called new" {
	mesh hexdom_fertility_hex_improve
	in="$T/hexdom_fertility_hex_improve.hexmesh"
	run -1 hexquality --check "$in"
	[[ "$output" == *"4 hexes in an edge doublet: 503 512 531 540"* ]]
	run --separate-stderr -0 hexpillow --sphere 0.381152,0.291043,0.161948,0.220921 -o "$T/p.hexmesh" "$in"
	run -0 hexquality --check --since "$in" "$T/p.hexmesh"
	# the doublets are still there (kept, not repaired, not added)
	run -1 hexquality --check "$T/p.hexmesh"
	[[ "$output" == *"4 hexes in an edge doublet: 503 512 531 540"* ]]
}

@test "mountwithhole: the inverted hexes in reach are untangled first, named, and the run goes on" {
	mesh hexdom_mountwithhole_hex
	in="$T/hexdom_mountwithhole_hex.hexmesh"
	run --separate-stderr hexcoarsen --sphere 3.3107,-0.873894,10.8765,9.59668 --ratio 0.5 -o "$T/c.hexmesh" "$in"
	grep -q "^hexcoarsen: $in: untangled 12 inverted or degenerate hexes in reach of the region first (as hexsmooth --untangle does, [0-9] rings*): 3141 3205 3206 3213 3214 3278 3333 3397 ...; minimum scaled Jacobian there now 0\.[0-9]*$" <<< "$stderr"
	[[ "$stderr" != *"invalid input"* ]]
	if [ "$status" -eq 0 ]; then
		run -0 hexquality --check "$T/c.hexmesh"
		run -0 hexquality --check --since "$in" "$T/c.hexmesh"
	fi
}

@test "bunny low20: the touching edges stay where they are; no pass is rolled back for a defect of the input" {
	mesh hexdom_bunny_hex_improve
	in="$T/hexdom_bunny_hex_improve.hexmesh"
	run --separate-stderr hexcoarsen --sphere 9765.64,47722.6,23703.3,9366.89 --ratio 0.5 -o "$T/c.hexmesh" "$in"
	[[ "$stderr" != *"non-manifold: 2316"* ]]
	[[ "$stderr" != *"new since the input"* ]]
}

@test "bunny centre20: a pass below the quality floor runs again with the look-ahead; still below, it is rolled back and the result keeps the floor" {
	mesh hexdom_bunny_hex_improve
	in="$T/hexdom_bunny_hex_improve.hexmesh"
	run --separate-stderr -0 hexcoarsen -v --sphere 17408.4,46147.8,22653.3,10263.4 --ratio 0.5 --json "$T/j" -o "$T/c.hexmesh" "$in"
	re='pass ([0-9]+): with a minimum scaled Jacobian of ([0-9.]+), below the floor ([0-9.]+) \(--min-quality\); again with the look-ahead'
	[[ "$stderr" =~ $re ]]
	n=${BASH_REMATCH[1]} floor=${BASH_REMATCH[3]}
	[[ "$stderr" == *"pass $n rolled back: with a minimum scaled Jacobian of "*", below the floor $floor (--min-quality)"* ]]
	python3 - "$T/j" "$floor" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["scaled_jacobian"]["min"] >= float(sys.argv[2]) - 1e-9, d["scaled_jacobian"]
assert d["region_coarsening"] >= 0.25 and d["net_coarsening"] > 0, d
PY
	run -0 hexquality --check --since "$in" "$T/c.hexmesh"
}

@test "fertility low20: an edge doublet at a touching edge is where that edge is; a smoothing that slides its hexes' third common node along a curve keeps it the input's" {
	mesh hexdom_fertility_hex_improve
	in="$T/hexdom_fertility_hex_improve.hexmesh"
	# from the hexes: each doublet pair (3+ common nodes, no common face, 2+ common edges;
	# topo.c's rule), its common edges with more than two boundary faces (touching), and one
	# common node on no touching edge; moved.hexmesh moves that node, moved2.hexmesh an end of
	# a touching edge, each by a tenth of the shortest edge at it
	python3 - "$in" "$T" <<'PY'
import sys
from collections import Counter, defaultdict
src, T = sys.argv[1], sys.argv[2]
L = open(src).read().split("\n")
sec, i = {}, 0
while i < len(L):
    w = L[i].split()
    if w and w[0].startswith("@") and w[0] != "@end":
        n = int(w[3]); sec[w[0]] = (i, n); i += n + 1
    else:
        i += 1
i0, nn = sec["@nodes"]
xyz = [list(map(float, l.split())) for l in L[i0 + 1:i0 + 1 + nn]]
i1, nh = sec["@hexes"]
hexes = [list(map(int, l.split())) for l in L[i1 + 1:i1 + 1 + nh]]
F = ((0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7))
E = ((0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7))
fc = Counter(frozenset(h[j] for j in f) for h in hexes for f in F)
ebf = Counter()
for h in hexes:
    for f in F:
        q = [h[j] for j in f]
        if fc[frozenset(q)] == 1:
            for k in range(4): ebf[frozenset((q[k], q[(k + 1) % 4]))] += 1
at = defaultdict(set)
for k, h in enumerate(hexes):
    for n in h: at[n].add(k)
free, touch = None, None
for x in range(len(hexes)):
    for y in sorted(set().union(*(at[n] for n in hexes[x]))):
        if y <= x: continue
        sh = set(hexes[x]) & set(hexes[y])
        if len(sh) < 3 or len(sh) == 8: continue
        if any(frozenset(hexes[x][j] for j in f) in {frozenset(hexes[y][j] for j in g) for g in F} for f in F): continue
        ey = {frozenset((hexes[y][a], hexes[y][b])) for a, b in E}
        common = [frozenset((hexes[x][a], hexes[x][b])) for a, b in E if frozenset((hexes[x][a], hexes[x][b])) in ey]
        if len(common) < 2: continue
        ends = set().union(*[e for e in common if ebf[e] > 2]) if any(ebf[e] > 2 for e in common) else set()
        if ends and sh - ends and free is None:
            free, touch = min(sh - ends), min(ends)
assert free is not None, "no doublet with a common node off its touching edges"
def move(n, out):
    p = xyz[n - 1]
    d = min(sum((xyz[m - 1][c] - p[c]) ** 2 for c in range(3)) ** 0.5
            for h in hexes if n in h for a, b in E for m in (h[a], h[b]) if n in (h[a], h[b]) and m != n)
    M = list(L)
    q = list(p); q[0] += d / 10
    M[i0 + n] = "%.17g %.17g %.17g" % tuple(q)
    open(out, "w").write("\n".join(M))
move(free, T + "/moved.hexmesh")
move(touch, T + "/moved2.hexmesh")
PY
	run -0 hexquality --check --since "$in" "$T/moved.hexmesh"
	run -1 hexquality --check --since "$in" "$T/moved2.hexmesh"
	[[ "$output" == *"new since the input: "*" in an edge doublet"* ]]
	# and the coarsening of low20 (the boundary classified at 45 degrees: its smoothing slides
	# such a node) is not rolled back for it
	run --separate-stderr hexcoarsen --sphere 0.221541,0.205854,0.16767,0.173775 --ratio 0.5 -o "$T/c.hexmesh" "$in"
	[[ "$stderr" != *"new since the input"* ]]
}
