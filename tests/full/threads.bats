#!/usr/bin/env bats
# make check-full: tests/unit/test_threads.c (the library from 4 threads at once, each getting
# the single thread's digests) under ThreadSanitizer, so that CI runs it (make check
# SANITIZE=thread does the same in the tree).  Built in a scratch copy of the sources, so the
# tree's own build keeps its flags.
bats_require_minimum_version 1.5.0
load ../test_helper

@test "4 threads calling the library at once: no data race under ThreadSanitizer" {
	cc="${HEXKIT_CC:-cc}"
	echo 'int main(void) { return 0; }' > "$BATS_TEST_TMPDIR/t.c"
	$cc -fsanitize=thread "$BATS_TEST_TMPDIR/t.c" -o "$BATS_TEST_TMPDIR/t" 2> /dev/null && "$BATS_TEST_TMPDIR/t" ||
		skip "$cc cannot build and run a ThreadSanitizer program here"
	W="$BATS_TEST_TMPDIR/src"
	mkdir -p "$W/tests"
	cd "$HEXKIT_ROOT"
	cp -R Makefile libhex formats cmd "$W/"
	cp -R tests/unit "$W/tests/"
	run make -C "$W" -s -j"$(nproc)" CC="$cc" SANITIZE=thread build/tests/test_threads
	[ "$status" -eq 0 ] || { echo "$output" | tail -n 5; return 1; }
	run --separate-stderr "$W/build/tests/test_threads"
	[ "$status" -eq 0 ] || { printf '%s\n%s\n' "$output" "$stderr" | head -n 40; return 1; }
	[[ "$output" == *"ok 1 "* ]] && [[ "$output" == *"1..1"* ]] || { echo "$output"; return 1; }
	# a race report ends the run non-zero; the report itself on stderr
	[[ "$stderr" != *"ThreadSanitizer"* ]] || { echo "$stderr" | head -n 40; return 1; }
}
