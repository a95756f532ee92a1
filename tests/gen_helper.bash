# Helpers shared by the hexgen and hexclassify tests (TMP is the test's scratch directory).
# count KEYWORD NAME FILE: the record count of a section of a text stream
count() { awk -v k="@$1" -v n="$2" '$1 == k && $2 == n { print $4; exit }' "$3"; }
# the records of one section (text variant)
records() { awk -v k="@$1" -v n="$2" '/^@/ { on = ($1 == k && $2 == n); next } on' "$3"; }
# entities FILE DIM: distinct entity ids of that dimension in the geometry section
entities() { records geometry - "$1" | awk -v d="$2" '$1 == d { s[$2] = 1 } END { print length(s) }'; }
# the usage, and the man page SYNOPSIS, as one line of words
usage_words() { "$1" --help | sed 's/^usage: //' | tr -s ' \n' '  ' | sed 's/ $//'; }
synopsis_words() {
	groff -mandoc -Tascii -P-c -P-b -P-u "$HEXKIT_ROOT/man/$1.1" 2>/dev/null |
		sed -n '/^SYNOPSIS/,/^DESCRIPTION/p' | sed '1d;$d' | tr -s ' \n' '  ' | sed 's/^ //;s/ $//'
}
# run every .Dl line of the EXAMPLES section in a scratch directory that has samples/
run_examples() {
	mkdir -p "$TMP/ex" && ln -sf "$HEXKIT_ROOT/samples" "$TMP/ex/samples"
	sed -n '/^\.Sh EXAMPLES/,/^\.Sh /p' "$HEXKIT_ROOT/man/$1.1" | sed -n 's/^\.Dl //p' |
		sed 's/\\-/-/g; s/\\\*(Gt/>/g; s/\\(ba/|/g' > "$TMP/examples"
	[ -s "$TMP/examples" ]
	while IFS= read -r cmd; do
		(cd "$TMP/ex" && sh -ec "$cmd") || { echo "example failed: $cmd"; return 1; }
	done < "$TMP/examples"
}
# a text stream without its geometry section
strip_geometry() { awk '/^@/ { skip = ($1 == "@geometry") } !skip' "$1"; }
