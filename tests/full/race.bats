#!/usr/bin/env bats
# make check-full: two make check suites at once in the same tree (as two people, or CI and a
# person, run them), at full size: every unit and every tests/*.bats file, each suite with its
# default jobs (the CPUs: bats files at once where GNU parallel is installed, units likewise), as
# make check runs them once its build is done (the tree is built before check-full's tests, so
# make check's build step would do nothing).  Each must pass on its own terms, so no test may
# keep a file at a fixed path, and none may write into the tree (no file in it is newer than the
# start).  (tests/testrun.bats checks the same for tests/run's own files on a scratch tree.)
# RACE_UNITS and HEXKIT_BATS narrow the suites (to try this test itself).
bats_require_minimum_version 1.5.0
load ../test_helper

@test "two make check suites at once in the same tree, at full size, both pass" {
	T="$BATS_TEST_TMPDIR"
	cd "$HEXKIT_ROOT"
	units=${RACE_UNITS:-$(ls build/tests/test_* | tr '\n' ' ')}
	[ -n "$units" ]
	# every test of the bats files each suite runs
	# shellcheck disable=SC2086 # a list of paths without spaces
	want=$(bats --count ${HEXKIT_BATS:-tests/*.bats})
	[ "$want" -gt 0 ]
	# a clean environment (bats's own libexec directory off PATH, no HEXKIT_FULL, no
	# HEXKIT_JOBS: each suite takes the CPUs, as make check does)
	p=$(printf '%s' "$PATH" | tr ':' '\n' | grep -v bats-core | paste -sd:)
	touch "$T/start"
	sleep 1
	for i in 1 2; do
		# shellcheck disable=SC2086 # $units is a list of paths without spaces
		env -i PATH="$p" HOME="$HOME" ${HEXKIT_DATA:+HEXKIT_DATA="$HEXKIT_DATA"} ${HEXKIT_BATS:+HEXKIT_BATS="$HEXKIT_BATS"} \
			sh tests/run $units > "$T/run$i" 2>&1 &
	done
	wait
	for i in 1 2; do
		grep -E '^[0-9]+ passed, 0 failed, [0-9]+ skipped$' "$T/run$i" > /dev/null ||
			{ grep -E '^not ok|passed,' "$T/run$i"; return 1; }
		# full size: every bats test and every unit ran, in parallel where it can
		grep -qx "1\.\.$want" "$T/run$i" || { echo "run $i: not the $want bats tests"; grep '^1\.\.' "$T/run$i"; return 1; }
		[ "$(grep -c '^# unit: ' "$T/run$i")" -eq "$(echo $units | wc -w)" ]
		if [ "$(nproc)" -gt 1 ] && command -v parallel > /dev/null; then
			grep -q "^# bats --jobs $(nproc) --no-parallelize-within-files: " "$T/run$i" ||
				{ echo "run $i: bats files not in parallel"; return 1; }
		fi
	done
	# the same tests ran in both
	[ "$(tail -n 1 "$T/run1")" = "$(tail -n 1 "$T/run2")" ]
	# and wrote nothing into the tree (the build is done before make check's tests)
	new=$(find . -path ./.git -prune -o -path ./build -prune -o -path ./bench-out -prune -o -newer "$T/start" -print)
	[ -z "$new" ] || { printf 'written into the tree:\n%s\n' "$new"; return 1; }
}
