#!/usr/bin/env bats
# Messages (issue 9): every hint a tool prints names an option that tool has (or names the
# tool it belongs to: "hexsmooth --untangle"); library messages name no option at all.
bats_require_minimum_version 1.5.0
load test_helper

setup() { T="$BATS_TEST_TMPDIR"; cd "$HEXKIT_ROOT"; }

@test "every option a tool's messages name is in that tool's --help (static scan of cmd/)" {
	for t in $(ls bin); do "$t" --help > "$T/$t.help"; done
	run python3 - "$T" <<'PY'
import os, re, sys
T = sys.argv[1]
tools = sorted(os.listdir("bin"))
helps = {t: open(os.path.join(T, t + ".help")).read() for t in tools}
def has(tool, opt):
    return re.search(r"(?<![\w-])" + re.escape(opt) + r"(?![\w-])", helps[tool]) is not None
def strings(path):
    src = open(path).read()
    if path.endswith(".c"):
        src = re.sub(r"/\*.*?\*/", "", src, flags=re.S)
        # the usage text is the --help itself
        src = re.sub(r"static void usage\(FILE \*f\)\n\{.*?\n\}\n", "", src, flags=re.S)
        return re.findall(r'"((?:[^"\\\n]|\\.)*)"', src)
    src = re.sub(r"usage\(\) \{.*?\n\}\n", "", src, flags=re.S)
    # the messages: what die prints and the reasons (why=) it gives
    return [m for l in src.split("\n") if re.search(r"\bdie [0-9]|\bwhy=", l)
            for m in re.findall(r'"((?:[^"\\]|\\.)*)"', l)]
OPT = re.compile(r"(?:\b(hex[a-z]+) )?(--[a-z][a-z-]*)")
bad = []
def check(where, text, tool, allowed=None):
    for m in OPT.finditer(text):
        owner, opt = m.group(1) or tool, m.group(2)
        if owner not in helps or opt in ("--help", "--version"):
            continue
        if allowed is not None and opt not in allowed and m.group(1) is None:
            bad.append("%s: '%s' names %s, not allowed in shared messages" % (where, text, opt))
        elif allowed is None and not has(owner, opt):
            bad.append("%s: '%s' names %s, which %s --help does not have" % (where, text, opt, owner))
for t in tools:
    for ext in (".c", ".sh"):
        p = "cmd/" + t + ext
        if os.path.exists(p):
            for s in strings(p):
                check(p, s, t)
# hexcoarsen tells hexpillow's hints (its first stage's refusals) as its own
src = open("cmd/hexpillow.c").read()
body = re.search(r"static const char \*hint\(.*?\n\}\n", src, flags=re.S).group(0)
for s in re.findall(r'"((?:[^"\\\n]|\\.)*)"', body):
    check("cmd/hexpillow.c hint() (relayed by hexcoarsen)", s, "hexcoarsen")
# cmd/common.c is every tool's: its options are --help (all have it), --no-check (every tool
# that runs a gate), --untangle (printed by hexsmooth only), or another tool's.
users = [t for t in tools if os.path.exists("cmd/%s.c" % t) and "gate_input" in open("cmd/%s.c" % t).read()]
for s in strings("cmd/common.c"):
    check("cmd/common.c", s, "hexkit", {"--help", "--no-check", "--untangle"})
for t in users:
    if not has(t, "--no-check"): bad.append("%s runs a gate but has no --no-check" % t)
if not has("hexsmooth", "--untangle"): bad.append("hexsmooth has no --untangle")
if not has("hexcoarsen", "--no-check"): bad.append("hexcoarsen has no --no-check")
# the library (libhex/, formats/) names no option
for d in ("libhex", "formats"):
    for f in sorted(os.listdir(d)):
        if f.endswith(".c"):
            for s in strings(os.path.join(d, f)):
                if re.search(r"(^|[\s(])--[a-z]", s):
                    bad.append("%s/%s: library message names an option: '%s'" % (d, f, s))
print("\n".join(bad))
sys.exit(1 if bad else 0)
PY
	[ "$status" -eq 0 ] || { echo "$output"; return 1; }
	# the scan sees what it should: a made-up option in a message would fail it
	grep -q 'use --along-boundary' cmd/hexpillow.c
}

@test "hints for an option already given are not repeated; hexcoarsen's hints are its own options" {
	hexgen box 4 4 4 > "$T/b.hexmesh"
	printf '22\n27\n' > "$T/ids" # two hexes sharing one edge: the interface is not manifold
	# by default the region is adjusted (and said so); --exact refuses and names no option
	run -0 --separate-stderr hexpillow --ids "$T/ids" "$T/b.hexmesh"
	[[ "$stderr" == "hexpillow: $T/b.hexmesh: adjusted the region: "* ]]
	run -1 --separate-stderr hexpillow --exact --ids "$T/ids" "$T/b.hexmesh"
	[[ "$stderr" == *"(without --exact hexpillow adjusts the region)" ]]
	[[ "$stderr" != *"--fill"* ]]
	# the whole mesh: --along-boundary, unless given
	run -1 --separate-stderr hexpillow --box -1,-1,-1,9,9,9 "$T/b.hexmesh"
	[[ "$stderr" == *"(it is the whole mesh); use --along-boundary" ]]
	run -1 --separate-stderr hexcoarsen --box -1,-1,-1,9,9,9 "$T/b.hexmesh"
	[[ "$stderr" == "hexcoarsen: $T/b.hexmesh: "*"; use --along-boundary" ]]
	hexcoarsen --help | grep -q -- --along-boundary
	hexcoarsen --help | grep -q -- --fill
}
