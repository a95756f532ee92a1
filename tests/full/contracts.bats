#!/usr/bin/env bats
# make check-full: the cross-tool contracts that take long (hexcoarsen runs the whole pipeline).
bats_require_minimum_version 1.5.0
load ../test_helper

setup() { T="$BATS_TEST_TMPDIR"; }

@test "(f) determinism: hexcoarsen's text report" {
	hexgen box 12 12 12 > "$T/s0.hexmesh"
	hexcoarsen --box 2,2,2,10,10,10 --ratio 0.5 --report - "$T/s0.hexmesh" > "$T/one"
	hexcoarsen --box 2,2,2,10,10,10 --ratio 0.5 --report - "$T/s0.hexmesh" > "$T/two"
	cmp "$T/one" "$T/two"
}
