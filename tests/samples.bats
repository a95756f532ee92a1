#!/usr/bin/env bats
# The committed samples equal a fresh regeneration byte for byte, and match their README.
load test_helper

@test "samples/ equals a fresh regeneration byte for byte" {
	out="$BATS_TEST_TMPDIR/s"
	mkdir -p "$out"
	HEXGEN="$HEXKIT_ROOT/bin/hexgen" sh "$HEXKIT_ROOT/samples/regenerate.sh" "$out"
	n=0
	for f in "$out"/*.hexmesh; do
		cmp "$f" "$HEXKIT_ROOT/samples/$(basename "$f")"
		n=$((n + 1))
	done
	[ "$n" -eq 4 ]
	[ "$(ls "$HEXKIT_ROOT"/samples/*.hexmesh | wc -l)" -eq 4 ]
}

@test "the README's commands, node and hex counts are the samples'" {
	n=0
	while IFS='|' read -r _ file cmd nodes hexes _; do
		file=$(echo "$file" | tr -d ' `') cmd=$(echo "$cmd" | sed 's/^ *`//; s/` *$//')
		case "$file" in *.hexmesh) ;; *) continue ;; esac
		f="$HEXKIT_ROOT/samples/$file"
		grep -qx "${cmd/hexgen/hexgen 0.1.0}" "$f"
		[ "$(awk '$1 == "@nodes" { print $4 }' "$f")" -eq "$nodes" ]
		[ "$(awk '$1 == "@hexes" { print $4 }' "$f")" -eq "$hexes" ]
		n=$((n + 1))
	done < "$HEXKIT_ROOT/samples/README.md"
	[ "$n" -eq 4 ]
}
