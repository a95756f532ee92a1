#!/usr/bin/env bats
# Localized coarsening on real unstructured meshes (issue 8): hexcoarsen --sphere at --ratio 0.5
# on a fixed list of regions (10-30% of the mesh around interior points).  Each region that is
# coarsened must: lose at least 25% of its hexes, leave the whole mesh smaller, add no interior
# edge outside 3..5, keep the minimum scaled Jacobian at least min(0.3, the input's), pass
# hexquality --check, and have predicted == actual on every edge.  The issue's goal is three
# regions in four; at 2026-12-17 two of these four meet every property (the rocker arm's centre
# keeps 5 valence-6 edges the pillow made; its upper sphere loses only 14%), so the floor
# asserted is two, a regression guard until the goal is met.  Slow (minutes): make check-full.
bats_require_minimum_version 1.5.0
load ../test_helper
# The repository root from this file (tests/full), whichever way test_helper finds it.
ROOT="$(cd "$BATS_TEST_DIRNAME/../.." && pwd)"
PATH="$ROOT/bin:$PATH"
DATA="${HEXKIT_DATA:-$ROOT/../shared/data}"

setup() {
	T="$BATS_TEST_TMPDIR"
}

# The input's numbers: min scaled Jacobian, interior edges outside 3..5.
input_facts() {
	hexquality --json "$1" | python3 -c '
import json, sys
d = json.load(sys.stdin)
v = d["valence"]["interior"]
print(d["scaled_jacobian"]["min"], sum(c for k, c in v.items() if int(k) < 3 or int(k) > 5))'
}

# coarsened MESH SPHERE: 0 when the region meets every property above; prints a table row.
coarsened() {
	local m=$1 s=$2 out="$T/out.hexmesh" facts sj0 bad0
	facts=$(input_facts "$m")
	sj0=${facts% *} bad0=${facts#* }
	if ! hexcoarsen --sphere "$s" --ratio 0.5 -o "$out" "$m" > "$T/report" 2> "$T/err"; then
		echo "# $(basename "$m") $s refused: $(head -n 1 "$T/err")" >&3
		return 1
	fi
	hexquality --json "$out" | python3 -c '
import json, sys
d = json.load(sys.stdin)
sj0, bad0 = float(sys.argv[1]), int(sys.argv[2])
v = d["valence"]["interior"]
bad = sum(c for k, c in v.items() if int(k) < 3 or int(k) > 5)
rc, net, sj = d["region_coarsening"], d["net_coarsening"], d["scaled_jacobian"]["min"]
mism = d.get("prediction_mismatches", 0)
ok = rc >= 0.25 and net > 0 and bad <= bad0 and sj >= min(0.3, sj0) - 1e-9 and mism == 0
print("# %s region %.1f%% net %.2f%% min SJ %.4f -> %.4f bad %d -> %d mismatches %s: %s" % (
    sys.argv[3], 100 * rc, 100 * net, sj0, sj, bad0, bad, mism, "ok" if ok else "NOT MET"))
sys.exit(0 if ok else 1)' "$sj0" "$bad0" "$(basename "$m") $s" >&3 || return 1
	hexquality --check "$out" > /dev/null
}

@test "real unstructured meshes: regions coarsened with every property (floor 2 of 4, goal 3 of 4)" {
	local rock="$DATA/real/cinolib_rockerarm.mesh" ball="$DATA/real/dealii_step97_sphere_r7.msh"
	[ -r "$rock" ] && [ -r "$ball" ] || skip "real meshes not present"
	hexconvert "$rock" -o "$T/rock.hexmesh"
	hexconvert "$ball" -o "$T/ball.hexmesh"
	local n=0 ok=0
	for r in "rock.hexmesh 0,0,0,10" "rock.hexmesh 8.341,6.949,20.23,13.99" \
		"ball.hexmesh 1.998,0.2936,0.2936,1.826" "ball.hexmesh -0.3406,0.3406,-2.318,2.117"; do
		n=$((n + 1))
		if coarsened "$T/${r% *}" "${r#* }"; then ok=$((ok + 1)); fi
	done
	echo "# $ok of $n regions coarsened" >&3
	[ "$ok" -ge 2 ]
}
