#!/usr/bin/env bats
# make check-full: hexlayout's man page examples from the repository root (the two-pass
# pipelines take a while; contracts.bats runs them from a scratch directory in make check).
bats_require_minimum_version 1.5.0
load ../test_helper
load ../layout_helper

@test "the man page EXAMPLES run" {
	run_example_blocks hexlayout 3
}
