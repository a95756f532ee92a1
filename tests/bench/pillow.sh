#!/bin/bash
# Benchmark (not a test): pillow a 20x20x20 block in a 1,000,000-hex box and smooth it.
# Compares hexpillow with a plain read+write of the same stream (a tiny program linked
# against libhex) and, when it is built, with hexquality --json.  Best of 3 wall times.
# Run from anywhere after make: sh tests/bench/pillow.sh [N]   (N^3 hexes, default 100)
set -eu
cd "$(dirname "$0")/../.."
n=${1:-100}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
export PATH="$PWD/bin:$PATH"
cat > "$tmp/copy.c" <<'C'
#include <stdio.h>
#include "hex.h"
int main(int argc, char **argv)
{
	struct hex_err err;
	FILE *f = argc > 1 ? fopen(argv[1], "rb") : stdin;
	struct hex_mesh *m = f ? hex_read(f, "in", &err) : NULL;
	if (!f)
		return 1;
	if (!m || hex_write(stdout, m, m->variant, &err)) {
		fprintf(stderr, "copy: %s\n", err.msg);
		return 1;
	}
	hex_mesh_free(m);
	return 0;
}
C
${CC:-cc} -O2 -Ilibhex "$tmp/copy.c" build/libhex.a -lm -lpthread -o "$tmp/copy"
hexgen box "$n" "$n" "$n" -b > "$tmp/box.hm"
lo=$(awk -v n="$n" 'BEGIN { print n / 2 - 10 }')
hi=$(awk -v n="$n" 'BEGIN { print n / 2 + 10 }')
box="$lo,$lo,$lo,$hi,$hi,$hi"
hexpillow --box "$box" "$tmp/box.hm" > "$tmp/pillowed.hm"

best() { # label, command...: best of 3 wall-clock seconds
	local label=$1 b="" t s e
	shift
	for _ in 1 2 3; do
		s=$(date +%s.%N)
		"$@" > /dev/null
		e=$(date +%s.%N)
		t=$(awk -v s="$s" -v e="$e" 'BEGIN { printf "%.3f", e - s }')
		if [ -z "$b" ] || awk -v t="$t" -v b="$b" 'BEGIN { exit !(t < b) }'; then b=$t; fi
	done
	printf '%-44s %8s s\n' "$label" "$b"
	last=$b
}

echo "# $((n * n * n)) hexes, pillow block $box ($(( 6 * 20 * 20 )) new hexes)"
best "read + write (libhex copy)" "$tmp/copy" "$tmp/box.hm"; copy=$last
best "hexpillow --box (20^3 block)" hexpillow --box "$box" "$tmp/box.hm"; pil=$last
best "hexsmooth (region + pillow + 1 ring)" hexsmooth "$tmp/pillowed.hm"; smo=$last
awk -v p="$pil" -v c="$copy" 'BEGIN { printf "hexpillow / read+write = %.2f\n", p / c }'
if command -v hexquality > /dev/null 2>&1; then
	best "hexquality --json" hexquality --json "$tmp/box.hm"; q=$last
	awk -v p="$pil" -v q="$q" 'BEGIN { printf "hexpillow / hexquality --json = %.2f (target <= 1.5)\n", p / q }'
else
	echo "hexquality not built: no comparison with hexquality --json"
fi
