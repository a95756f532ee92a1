# Shared setup for the bats tests: the freshly built tools come first on PATH.  The root is
# found from this file (tests/), so tests/full/*.bats load it as ../test_helper.
HEXKIT_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PATH="$HEXKIT_ROOT/bin:$PATH"
DATA="${HEXKIT_DATA:-$HEXKIT_ROOT/../shared/data}"
FIXTURES="$HEXKIT_ROOT/tests/fixtures"
export PATH DATA FIXTURES HEXKIT_ROOT

# A failing command must leave stdout empty and print exactly one line on stderr that
# starts with the program name.  Use after: run --separate-stderr ...
assert_clean_failure() {
	local prog="$1"
	[ "$status" -ne 0 ] || { echo "expected failure, got status 0"; return 1; }
	[ -z "$output" ] || { echo "stdout not empty: $output"; return 1; }
	[ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || { echo "want one stderr line, got: $stderr"; return 1; }
	case "$stderr" in "$prog: "*) ;; *) echo "stderr does not start with '$prog: ': $stderr"; return 1 ;; esac
}

# The long parts of make check run only in make check-full (tests/run --full sets HEXKIT_FULL=1):
# `full_run` is true there, and `long_test` as a test's first line skips it in make check
# (counted as a skip; a slow test of its own belongs in tests/full/ instead).
full_run() { [ -n "${HEXKIT_FULL:-}" ]; }
long_test() { full_run || skip "long: runs in make check-full"; }

# python3 is the system's (/usr/bin/python3, where the Debian packages the tests use are) when
# there is one: a version manager's shim first on PATH (pyenv's is a bash script) costs five
# times the interpreter's own start, and the tests start python3 a few hundred times.
if [ -x /usr/bin/python3 ]; then
	python3() { /usr/bin/python3 "$@"; }
	export -f python3
fi
