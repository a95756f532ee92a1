#!/usr/bin/env bats
# make check-full: the whole study (make study, into a scratch directory) as a reader sees it
# in a real browser (headless Chromium): every SVG and HTML page parses, renders non-blank,
# and logs no console error.  The checker itself is checked on pages that must fail.
bats_require_minimum_version 1.5.0
load ../test_helper

setup() {
	T="$BATS_TEST_TMPDIR"
	cd "$HEXKIT_ROOT"
	command -v chromium > /dev/null || skip "chromium is not installed (apt-get install -y chromium)"
	/usr/bin/python3 -c 'import vtk' 2> /dev/null || skip "python3-vtk9 is not installed"
}

@test "the browser check fails a malformed, a blank and a script-error page" {
	printf '<svg xmlns="http://www.w3.org/2000/svg"><text>&lt;0 <0</text></svg>' > "$T/bad.svg"
	printf '<svg xmlns="http://www.w3.org/2000/svg" width="9" height="9"><rect width="9" height="9" fill="white"/></svg>' > "$T/blank.svg"
	printf '<!DOCTYPE html><html><body><p>text</p><script>nosuch()</script></body></html>' > "$T/js.html"
	run /usr/bin/python3 tests/render_check.py "$T/bad.svg" "$T/blank.svg" "$T/js.html"
	[ "$status" -eq 1 ]
	[[ "$output" == *"bad.svg: the browser could not parse it"* ]]
	[[ "$output" == *"blank.svg: the page renders blank"* ]]
	[[ "$output" == *"js.html: console: "*"nosuch"* ]]
}

@test "make study: every page parses, renders and logs no error in Chromium" {
	STUDY_OUT="$T/out" run sh study/run
	[ "$status" -eq 0 ] || { echo "$output"; return 1; }
	python3 -c 'import sys, xml.etree.ElementTree as E
for f in sys.argv[1:]: E.parse(f)' "$T/out"/*.svg "$T/out/index.html"
	run /usr/bin/python3 tests/render_check.py "$T/out/index.html" "$T/out"/*.svg
	[ "$status" -eq 0 ] || { echo "$output"; return 1; }
}
