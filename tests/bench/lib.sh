# Shared by the tests/bench/*.sh scripts (sourced after cd to the repo root): bin/ first on
# PATH, a scratch directory $tmp removed at exit, the copy floor tool, BENCH_N, and timers.
PATH=$PWD/bin:$PATH
copy=${BENCH_COPY:-bench-out/copy}
n=${BENCH_N:-100}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# best CMD...: best wall seconds of 3 runs (stdout discarded).
best() {
	for i in 1 2 3; do
		/usr/bin/time -f %e -a -o "$tmp/t" "$@" > /dev/null
	done
	sort -g "$tmp/t" | head -n 1
	rm -f "$tmp/t"
}
# rss_mib CMD...: peak resident memory of one run, MiB.
rss_mib() { /usr/bin/time -f %M -o "$tmp/m" "$@" > /dev/null; awk '{ printf "%.1f\n", $1 / 1024 }' "$tmp/m"; }
# ratio A B: A / B to 3 decimals.
ratio() { echo "$1 $2" | awk '{ printf "%.3f\n", $1 / $2 }'; }
