#!/usr/bin/env bats
# hexcoarsen as a pipeline stage: the mesh on stdout (or -o, atomic), reports with -v,
# --report FILE and --json FILE, its validity gates and pass roll-back, a robust script.
bats_require_minimum_version 1.5.0
load test_helper
load layout_helper
load invalid_helper

setup() {
	T="$BATS_TEST_TMPDIR"
	# a 10^3 box, its interior 6^3 the region: coarsened by half in 0.6 CPU s (a 12^3 box,
	# 2..10, takes 0.9 s, and the plumbing tests here run it ten times)
	hexgen box 10 10 10 > "$T/b.hexmesh"
}

@test "the coarsened mesh goes to stdout, into the next stage" {
	# a stage: read from stdin, piped on (two runs in all; --woodbury, the greedy layout, takes
	# a third of the default's time, and the plumbing is the same)
	hexcoarsen --woodbury --box 2,2,2,8,8,8 < "$T/b.hexmesh" | tee "$T/c.hexmesh" | hexconvert -o "$T/c.vtu"
	head -c 200 "$T/c.vtu" | grep -q VTKFile
	run -0 hexquality --check "$T/c.hexmesh"
	[ "$(hexquality --json "$T/c.hexmesh" | jget '["region_coarsening"]')" = 0.5 ]
	# -o FILE, the input named: the same mesh, and nothing on stdout
	run -0 --separate-stderr hexcoarsen --woodbury --box 2,2,2,8,8,8 -o "$T/o.hexmesh" "$T/b.hexmesh"
	[ -z "$output" ] && [ -z "$stderr" ] || false
	cmp "$T/o.hexmesh" "$T/c.hexmesh"
}

@test "reports: -v on stderr, --report FILE (text), --json FILE, '-' for stdout" {
	hexcoarsen --woodbury -v --box 2,2,2,8,8,8 --report "$T/r.txt" --json "$T/r.json" "$T/b.hexmesh" > "$T/c.hexmesh" 2> "$T/err"
	head -n 1 "$T/c.hexmesh" | grep -q '^hexmesh 1 text'
	grep -q "hexcoarsen: pass 1: region coarsening 50.0%" "$T/err"
	grep -q "Min. scaled Jacobian" "$T/err"
	cmp "$T/r.txt" <(hexquality < "$T/c.hexmesh")
	cmp "$T/r.json" <(hexquality --json < "$T/c.hexmesh")
	# --report - puts the report on stdout (the mesh only with -o)
	run -0 --separate-stderr hexcoarsen --woodbury --box 2,2,2,8,8,8 --report - "$T/b.hexmesh"
	[ "$output" = "$(cat "$T/r.txt")" ]
	hexcoarsen --woodbury --box 2,2,2,8,8,8 --json - -o "$T/m.hexmesh" "$T/b.hexmesh" > "$T/j"
	cmp "$T/j" "$T/r.json"
	cmp "$T/m.hexmesh" "$T/c.hexmesh"
}

@test "-o is atomic: a failing run leaves no file and no temporary beside it" {
	run --separate-stderr hexcoarsen --box 2,2,2,6,6,6 -o "$T/out.hexmesh" "$HEXKIT_ROOT/samples/box8.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexcoarsen
	[ ! -e "$T/out.hexmesh" ]
	! ls "$T" | grep -q '^out' || false
	run -0 sh -c "ls '$T' | grep -c '^out' || true"
	[ "$output" = 0 ]
	# an unwritable destination: exit 1, one line, the old file kept
	echo keep > "$T/ro.hexmesh"
	mkdir "$T/dir"
	# (the greedy layout, one pass: the destination is what is tested, and it is written last)
	run --separate-stderr hexcoarsen --woodbury --passes 1 --box 2,2,2,8,8,8 -o "$T/dir" "$T/b.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexcoarsen
	[ -d "$T/dir" ] && [ -z "$(ls -A "$T/dir")" ] || false
}

@test "signals: the temporary directory goes on TERM and INT" {
	# The run reads its input from a fifo held open here, so it is signalled mid-run (in its
	# copy of the input, after the traps are set: the copy's file exists) and cannot finish
	# first; closing the fifo then lets the shell act on the signal.  The exit status says the
	# signal ended the run (128 + signal), not a normal exit.  env --default-signal: an
	# asynchronous command of a non-interactive shell starts with INT ignored, and a shell
	# cannot trap a signal ignored on entry (so an INT sent to `hexcoarsen &` from a script does
	# nothing).
	mkdir "$T/tmp"
	mkfifo "$T/fifo"
	for sig in TERM INT; do
		TMPDIR="$T/tmp" env --default-signal=INT,TERM hexcoarsen --box 2,2,2,10,10,10 < "$T/fifo" > /dev/null 2>&1 &
		pid=$!
		exec 8> "$T/fifo"
		for i in $(seq 200); do ls "$T"/tmp/*/mesh > /dev/null 2>&1 && break; sleep 0.05; done
		ls "$T"/tmp/*/mesh > /dev/null
		kill -s "$sig" "$pid"
		exec 8>&-
		rc=0
		wait "$pid" || rc=$?
		want=$((128 + $(kill -l "$sig")))
		[ "$rc" -eq "$want" ] || { echo "$sig: exit $rc, want $want"; return 1; }
		[ -z "$(ls -A "$T/tmp")" ] || { echo "$sig left $(ls "$T/tmp")"; return 1; }
	done
}

@test "a file name with sed's special characters is named as given" {
	d="$T/a|b&c"
	mkdir "$d"
	printf 'hexmesh 1 text\n@nodes - node 1 f64x3\n0 0\n@end\n' > "$d/bad.hexmesh"
	run --separate-stderr hexcoarsen --box 0,0,0,1,1,1 "$d/bad.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexcoarsen
	[[ "$stderr" == "hexcoarsen: $d/bad.hexmesh:"* ]]
}

@test "invalid input is refused with one line naming the offender and the repair" {
	# (a single hex, all its nodes vertices, cannot be untangled: refused as hexpillow does)
	INVALID_FILES="flat twisted coinciding" refuses_invalid 1 hexcoarsen --box -1,-1,-1,9,9,9
	# an inverted hex whose interior node can move is untangled first (the note comes with a
	# result, tests/gates.bats): here the run then stops at the pillow, in one line, since the
	# box is the whole mesh
	run --separate-stderr -1 hexcoarsen --box -1,-1,-1,9,9,9 "$BATS_TEST_TMPDIR/inverted.hexmesh"
	[ "$stderr" = "hexcoarsen: $BATS_TEST_TMPDIR/inverted.hexmesh: pillow: the set has no interface (it is the whole mesh); use --along-boundary" ]
}

@test "real meshes: an unmerged crack is refused naming the repair, and passes once merged" {
	[ -f "$DATA/real/gmds_hexa.vtk" ] || skip "no test meshes in $DATA"
	hexconvert -q -o "$T/g.hexmesh" "$DATA/real/gmds_hexa.vtk"
	# a box around node 16, which coincides with node 1339: the gate refuses the coinciding
	# nodes within the region's reach (11 of the mesh's 666), naming the repair
	run --separate-stderr hexcoarsen --box 200,240,240,225,265,260 "$T/g.hexmesh"
	[ "$status" -eq 1 ]
	assert_clean_failure hexcoarsen
	[[ "$stderr" == "hexcoarsen: $T/g.hexmesh: invalid input: 11 nodes coinciding: 1339 (at node 16) "*"(hexconvert --merge-nodes TOL); or --no-check to go on anyway" ]]
	hexconvert -q --merge-nodes 0 -o "$T/m.hexmesh" "$DATA/real/gmds_hexa.vtk"
	run -0 hexquality --check "$T/m.hexmesh"
	# bodies that touch at nodes (a contact problem) are valid
	[ -f "$DATA/real/mfem_beam-sphere.mesh" ] || skip "no mfem_beam-sphere.mesh"
	hexconvert -q "$DATA/real/mfem_beam-sphere.mesh" | hexquality --check
}

@test "-o writes through a symbolic link, keeps the file's mode and never replaces a device" {
	echo old > "$T/target" && chmod 640 "$T/target" && ln -s target "$T/link" || false
	run -0 hexcoarsen --woodbury --box 2,2,2,8,8,8 --passes 1 -o "$T/link" "$T/b.hexmesh"
	[ -L "$T/link" ] && [ "$(stat -c %a "$T/target")" = 640 ] || false
	head -n 1 "$T/target" | grep -q '^hexmesh 1 '
	run -0 hexcoarsen --woodbury --box 2,2,2,8,8,8 --passes 1 -o /dev/null "$T/b.hexmesh"
	[ -c /dev/null ]
	[ -z "$(ls "$T" | grep '\.tmp')" ]
}

@test "a coarsening that fails is tried at other sizes of the shaped region; the first refusal is reported" {
	hexgen box 6 6 6 > "$T/g.hm"
	# at the ball's own size the layout removes no more than the pillow adds: hexlayout's refusal
	hexpillow --sphere 3,3,3,1.8 "$T/g.hm" 2> /dev/null | hexlayout --ratio 0.5 --no-check > /dev/null 2> "$T/l.err" && false
	want=$(sed "s|^hexlayout: <stdin>: |hexcoarsen: $T/g.hm: pass 1, hexlayout: |" "$T/l.err")
	[[ "$want" == *"region too small"* ]]
	run --separate-stderr -1 hexcoarsen --sphere 3,3,3,1.8 "$T/g.hm"
	[ -z "$output" ]
	[ "$stderr" = "$want" ]
	# -v says what each size gave, in the order tried (a set an earlier size gave is skipped)
	run --separate-stderr -1 hexcoarsen -v --sphere 3,3,3,1.8 "$T/g.hm"
	[ "$(printf '%s\n' "${stderr_lines[@]}" | sed -n 's/^hexcoarsen: the region shaped at \([0-9.]*\)x .*/\1/p' | tr '\n' ' ')" = "1 0.8 1.25 0.7 1.5 " ]
	[ "${stderr_lines[${#stderr_lines[@]} - 1]}" = "$want" ]
	# with --fill: the set as given, no other size
	run --separate-stderr -1 hexcoarsen -v --fill --sphere 3,3,3,1.8 "$T/g.hm"
	[[ "$stderr" != *"shaped at"* ]] || false
}
