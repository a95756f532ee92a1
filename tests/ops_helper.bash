# Shared by hexcollapse.bats, hexextract.bats and hexpredict.bats.

# Record count of a section in a text stream on stdin: count KEYWORD
count() { awk -v k="@$1" '$1 == k { print $4; exit }'; }

# A stream with layout sections appended: with_layout FILE "collapse 4" "a b c d" ... ; each
# section header is "KEYWORD NCOMP" followed by its records (1-based ids).
with_layout() {
	local f="$1"
	shift
	sed '$d' "$f"
	while [ $# -gt 0 ]; do
		set -- "$@"
		local kw="${1% *}" nc="${1#* }"
		shift
		local recs=()
		while [ $# -gt 0 ] && [ "${1#* }" != "$1" ] && ! printf '%s' "$1" | grep -q '^[a-z]'; do
			recs+=("$1")
			shift
		done
		printf '@%s - nodeid %d i32x%d\n' "$kw" "${#recs[@]}" "$nc"
		printf '%s\n' "${recs[@]}"
	done
	printf '@end\n'
}

# --help equals the man page's SYNOPSIS as groff renders it.
synopsis_of() {
	groff -mandoc -Tascii -rLL=300n "$HEXKIT_ROOT/man/$1.1" 2>/dev/null | col -b |
		sed -n '/^SYNOPSIS/,/^DESCRIPTION/p' | sed '1d;$d' | tr -s ' \n' ' ' | sed 's/^ //; s/ $//'
}

# Runs every .Dl line of a man page's EXAMPLES in the test's scratch directory (with samples/),
# so the files an example writes neither land in the repository nor meet another test's.
run_examples() {
	mkdir -p "$BATS_TEST_TMPDIR/ex" && ln -sfn "$HEXKIT_ROOT/samples" "$BATS_TEST_TMPDIR/ex/samples"
	cd "$BATS_TEST_TMPDIR/ex"
	local n=0 cmd
	while IFS= read -r cmd; do
		run sh -c "$cmd"
		[ "$status" -eq 0 ] || { echo "failed: $cmd: $output"; return 1; }
		n=$((n + 1))
	done < <(sed -n '/^\.Sh EXAMPLES/,/^\.Sh /p' "$HEXKIT_ROOT/man/$1.1" | sed -n 's/^\.Dl //p' | sed 's/\\e/\\/g')
	[ "$n" -ge 3 ]
}
