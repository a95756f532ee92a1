# Shared by hexlayout.bats, hexcoarsen.bats and pipeline.bats.

# A value of a flat JSON object on stdin: jget KEY
jget() { python3 -c "import json,sys; d=json.load(sys.stdin); v=d$1; print(v if not isinstance(v, bool) else str(v).lower())"; }

# Runs every .Bd -literal block of a man page's EXAMPLES (continued lines joined), each with
# sh -e, in a scratch directory with samples/ (what an example writes stays out of the
# repository); at least $2 blocks.
run_example_blocks() {
	local dir="$BATS_TEST_TMPDIR/ex" n=0
	mkdir -p "$dir/run"
	ln -sfn "$HEXKIT_ROOT/samples" "$dir/run/samples"
	cd "$HEXKIT_ROOT"
	awk -v d="$dir" '/^\.Sh EXAMPLES/ { on = 1; next } /^\.Sh / { on = 0 }
		on && /^\.Bd/ { n++; f = d "/" n ".sh"; inb = 1; next }
		on && /^\.Ed/ { inb = 0; next }
		on && inb { gsub(/\\e/, "\\"); gsub(/\\-/, "-"); print > f }' "man/$1.1"
	cd "$dir/run"
	for f in "$dir"/*.sh; do
		run sh -e "$f"
		[ "$status" -eq 0 ] || { echo "example failed: $(cat "$f"): $output"; return 1; }
		n=$((n + 1))
	done
	[ "$n" -ge "$2" ]
}

# --help equals the man page's SYNOPSIS as groff renders it (whitespace folded).
same_synopsis() {
	local s h
	s=$(groff -mandoc -Tascii -rLL=300n "$HEXKIT_ROOT/man/$1.1" 2>/dev/null | col -b |
		sed -n '/^SYNOPSIS/,/^DESCRIPTION/p' | sed '1d;$d' | tr -s ' \n' ' ' | sed 's/^ //; s/ $//')
	h=$("$1" --help | sed 's/^usage: //' | tr -s ' \n' ' ' | sed 's/^ //; s/ $//')
	[ "$s" = "$h" ] || { echo "man: $s"; echo "help: $h"; return 1; }
}

# The hexes of the text hexmesh FILE holding edge A-B (1-based node ids, the hex edge table),
# and how many of them are in set region: "hexes in_region"
edge_hexes() {
	python3 - "$1" "$2" "$3" <<'PY'
import sys
f, a, b = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
E = [(0,1),(1,2),(2,3),(3,0),(4,5),(5,6),(6,7),(7,4),(0,4),(1,5),(2,6),(3,7)]
hexes, region, sec, k = [], set(), None, 0
for line in open(f):
    w = line.split()
    if w and w[0].startswith('@'):
        sec = 'h' if w[0] == '@hexes' else 'r' if w[:2] == ['@set', 'region'] else None
        continue
    if sec == 'h':
        k += 1
        v = [int(x) for x in w[:8]]
        if any({v[i], v[j]} == {a, b} for i, j in E):
            hexes.append(k)
    elif sec == 'r':
        region.update(int(x) for x in w)
print(len(hexes), sum(h in region for h in hexes))
PY
}

# smooth_layers_reach N...: for each N, the look-ahead's simulated minimum scaled Jacobian
# (hexlayout --smooth-layers N) is what hexsmooth --layers N reaches on the layout's result.
# (tests/hexlayout.bats runs N = 2, tests/full/hexlayout.bats N = 1 and 3.)
smooth_layers_reach() {
	cd "$HEXKIT_ROOT"
	hexpillow --set region --offset 0.9 samples/part.hexmesh > "$T/p.hm"
	for n in "$@"; do
		sim=$(hexlayout --smooth-layers $n --min-quality 0.45 --json "$T/p.hm" | sed -n 's/.*"simulated_min_sj":\([0-9.]*\).*/\1/p')
		[ -n "$sim" ]
		hexlayout --smooth-layers $n --min-quality 0.45 "$T/p.hm" | hexpredict | hexcollapse | hexextract > "$T/e.hm"
		run --separate-stderr hexsmooth -v --layers $n "$T/e.hm"
		[ "$status" -eq 0 ]
		[[ "$stderr" == *" -> $sim, inverted"* ]] || { echo "--smooth-layers $n: simulated $sim, hexsmooth: $stderr"; return 1; }
	done
}

# 1-based ids of the hexes of a text hexmesh whose centroid lies in a ball: ball_ids FILE CX CY CZ R
ball_ids() {
	awk -v cx="$2" -v cy="$3" -v cz="$4" -v r="$5" '$1 == "@nodes" { s = "n"; next } $1 == "@hexes" { s = "h"; next }
		/^@/ { s = ""; next } s == "n" { n++; X[n] = $1; Y[n] = $2; Z[n] = $3 }
		s == "h" { h++; x = y = z = 0; for (i = 1; i <= 8; i++) { x += X[$i]; y += Y[$i]; z += Z[$i] }
			x = x / 8 - cx; y = y / 8 - cy; z = z / 8 - cz; if (x * x + y * y + z * z <= r * r) print h }' "$1"
}
