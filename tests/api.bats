#!/usr/bin/env bats
# The library's public face: libhex/hex.h is the API (what libhex.a exports under hex_ is
# exactly what it declares), and library messages name no command-line option (libhex and
# formats return a hint code; each tool phrases it with its own options).
bats_require_minimum_version 1.5.0
load test_helper

setup() { cd "$HEXKIT_ROOT"; }

@test "no message of libhex/ or formats/ names a command-line option" {
	command -v python3 > /dev/null || skip "python3 not installed"
	run python3 tests/api_check.py options libhex/*.c libhex/*.h formats/*.c
	[ "$status" -eq 0 ] || { echo "$output"; return 1; }
	# the check finds one: the message formats/foreign.c had before its hint
	printf 'int f(void) { return g("mixed mesh; use --drop-nonhex to drop them"); }\n' > "$BATS_TEST_TMPDIR/x.c"
	run python3 tests/api_check.py options "$BATS_TEST_TMPDIR/x.c"
	[ "$status" -eq 1 ] && [[ "$output" == *"x.c:1: "*"names the option --drop-nonhex" ]]
	# and leaves words with dashes alone, and comments
	printf '/* see --help */ const char *s = "non-hex %%-8s 1-based -";\n' > "$BATS_TEST_TMPDIR/y.c"
	run -0 python3 tests/api_check.py options "$BATS_TEST_TMPDIR/y.c"
}
