#!/usr/bin/env bats
# make check-full: the saved fuzz corpora (tests/fuzz/corpus/NAME) replayed through their
# libFuzzer harnesses under ASan and UBSan: every reader, the layout and prediction streams,
# with the round-trip oracles of tests/fuzz/*.c.  make fuzz grows the corpora.
bats_require_minimum_version 1.5.0
load ../test_helper

@test "the saved fuzz corpora replay cleanly under ASan and UBSan, with the round-trip oracles" {
	command -v clang > /dev/null || skip "clang is not installed"
	cd "$HEXKIT_ROOT"
	run make -s fuzz-build
	[ "$status" -eq 0 ] || { echo "$output" | tail -n 5; return 1; }
	n=0
	for d in tests/fuzz/corpus/*/; do
		name=$(basename "$d")
		[ -x "build/fuzz/$name" ] || { echo "no harness build/fuzz/$name"; return 1; }
		run "build/fuzz/$name" "$d"*
		[ "$status" -eq 0 ] || { echo "$name:"; echo "$output" | tail -n 20; return 1; }
		n=$((n + 1))
	done
	[ "$n" -eq 11 ]
}
