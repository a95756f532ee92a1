#!/usr/bin/env bats
# The hexmesh format through a tool that reads it (hexinfo): the bad-input corpus, hostile
# sizes, and text/binary agreement.
bats_require_minimum_version 1.5.0
load test_helper

setup() { cd "$HEXKIT_ROOT"; }

@test "every bad-input fixture fails with its one located line, exit 1, empty stdout" {
	local n=0
	while IFS="$(printf '\t')" read -r file msg; do
		run --separate-stderr hexinfo "tests/fixtures/bad/$file"
		assert_clean_failure hexinfo || { echo "fixture $file"; return 1; }
		[ "$status" -eq 1 ] || { echo "$file: status $status"; return 1; }
		[ "$stderr" = "hexinfo: tests/fixtures/bad/$file$msg" ] || { echo "$file: got '$stderr' want '$msg'"; return 1; }
		n=$((n + 1))
	done < tests/fixtures/bad/EXPECT
	# No fixture without an expectation.
	[ "$n" -eq "$(ls tests/fixtures/bad/*.hexmesh | wc -l)" ]
	[ "$n" -ge 40 ]
}

@test "bad input on stdin is named <stdin>" {
	run --separate-stderr sh -c 'hexinfo < tests/fixtures/bad/id-zero.hexmesh'
	assert_clean_failure hexinfo
	[ "$stderr" = "hexinfo: <stdin>:12: id 0 out of range 1..8 in record 1 of @hexes -" ]
}

# cut_clean FILE: FILE cut at 7 points (k/8 of its bytes, k = 1..7), each read by hexconvert
# (its format from the extension, as the name is kept): exit 0, or exit 1 with one stderr line
# "hexconvert: FILE..." and nothing on stdout; REFUSED counts the exits 1.  (Without bats's
# DEBUG trap, which would run on every command: 170 runs.)
cut_clean() {
	trap - DEBUG
	local f="$1" n k c rc lines
	n=$(wc -c < "$f")
	c="$BATS_TEST_TMPDIR/cut/$(basename "$f")"
	mkdir -p "$BATS_TEST_TMPDIR/cut"
	for k in $(seq 7); do
		head -c $((n * k / 8)) "$f" > "$c"
		rc=0
		hexconvert -q "$c" > "$BATS_TEST_TMPDIR/out" 2> "$BATS_TEST_TMPDIR/err" || rc=$?
		[ "$rc" -eq 0 ] && continue
		REFUSED=$((REFUSED + 1))
		lines=$(wc -l < "$BATS_TEST_TMPDIR/err")
		[ "$rc" -eq 1 ] && [ ! -s "$BATS_TEST_TMPDIR/out" ] && [ "$lines" -eq 1 ] && grep -q "^hexconvert: $c" "$BATS_TEST_TMPDIR/err" || {
			echo "$f cut at $((n * k / 8)) of $n bytes: exit $rc, $(wc -c < "$BATS_TEST_TMPDIR/out") bytes on stdout, stderr:"
			head -n 5 "$BATS_TEST_TMPDIR/err"
			return 1
		}
	done
}

# (This test read tests/fixtures/fuzz/, which never existed, so it checked nothing; the issue 11
# findings have their own regression tests, and the saved corpora are replayed under the
# sanitizers in make check-full: here every corpus file, every format, truncated.)
@test "the saved fuzz corpora cut short fail cleanly in every reader" {
	local f n=0
	REFUSED=0
	for f in tests/fuzz/corpus/*/*; do
		cut_clean "$f"
		n=$((n + 1))
	done
	[ "$n" -ge 20 ]
	# most cuts end mid-record: refused
	[ "$REFUSED" -gt $((n * 7 / 2)) ] || { echo "only $REFUSED of $((n * 7)) cuts refused"; return 1; }
}

@test "huge announced counts fail in little memory" {
	if grep -q __asan_init bin/hexinfo; then skip "address space limits do not apply under ASan"; fi
	for v in text binary; do
		run --separate-stderr sh -c "ulimit -v 200000; hexinfo tests/fixtures/bad/huge-count-$v.hexmesh"
		assert_clean_failure hexinfo
		case "$stderr" in *"truncated stream: section @nodes - ends after"*"of 2000000000 records") ;; *) echo "$stderr"; return 1 ;; esac
	done
}

@test "a line longer than 16 MiB is refused, not buffered without bound" {
	f="$BATS_TEST_TMPDIR/long.hexmesh"
	{ head -n 12 tests/fixtures/bad/id-high.hexmesh | sed 's/ 9$/ 8/'; echo '@notes - global 1 text'
	  head -c 17000000 /dev/zero | tr '\0' x; printf '\n@end\n'; } > "$f"
	run --separate-stderr hexinfo "$f"
	assert_clean_failure hexinfo
	[ "$stderr" = "hexinfo: $f:14: line longer than 16777216 bytes" ]
}

@test "text and binary streams of the same mesh read the same" {
	hexgen box 7 5 3 --jitter 0.25 --seed 4 -a -o "$BATS_TEST_TMPDIR/t.hexmesh"
	hexgen box 7 5 3 --jitter 0.25 --seed 4 -b -o "$BATS_TEST_TMPDIR/b.hexmesh"
	run hexinfo --json --topology "$BATS_TEST_TMPDIR/t.hexmesh"
	[ "$status" -eq 0 ]
	t=${output/\"text\"/X}
	run hexinfo --json --topology "$BATS_TEST_TMPDIR/b.hexmesh"
	[ "$status" -eq 0 ]
	b=${output/\"binary\"/X}
	[ "$t" = "$b" ]
}

@test "comments, blank lines and CRLF are accepted in the text variant" {
	f="$BATS_TEST_TMPDIR/crlf.hexmesh"
	hexgen box 2 2 2 | sed -e '2i # a comment' -e '4i\ ' -e 's/$/\r/' > "$f"
	run hexinfo "$f"
	[ "$status" -eq 0 ]
	[ "${lines[1]}" = "nodes    27" ]
	[ "${lines[2]}" = "hexes    8" ]
}

@test "hexmesh.5 examples run" {
	cd "$BATS_TEST_TMPDIR"
	awk '/^\.Sh/{ex=($2=="EXAMPLES")} ex && /^\.Bd -literal/{on=1;next} /^\.Ed/{on=0} ex && on' "$HEXKIT_ROOT/man/hexmesh.5" | sed 's/\\e/\\/g' > ex.sh
	run sh -e ex.sh
	[ "$status" -eq 0 ] || { cat ex.sh; echo "$output"; return 1; }
	[[ "$output" == *"@note - global 1 text"* ]]
	[ -s a ] && [ -s b ] || false
}

@test "out-of-spec geometry is refused by hexquality --check too (the bad fixtures cover hexinfo)" {
	for f in geometry-dimension geometry-entity geometry-dimension-binary; do
		run --separate-stderr hexquality --check "tests/fixtures/bad/$f.hexmesh"
		[ "$status" -ne 0 ] && [ -z "$output" ] || { echo "$f: status $status"; return 1; }
		[ "$stderr" = "hexquality: tests/fixtures/bad/$f.hexmesh$(sed -n "s/^$f.hexmesh\t//p" tests/fixtures/bad/EXPECT)" ] || { echo "$f: $stderr"; return 1; }
	done
}
