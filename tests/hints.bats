#!/usr/bin/env bats
# Messages never suggest an option the tool does not have (issue 8).  Every option ("--word")
# in a message string of the sources is collected and checked against the --help of the tool
# that prints it: "hexNAME --opt" names hexNAME; a bare "--opt" is the printing tool's.  Who
# prints: a tool's own source (cmd/hexNAME.c, cmd/hexcoarsen.sh); for cmd/common.c, every tool
# calling the function the string is in (directly or through other functions of common.c;
# a branch "self ? A : B" with strcmp(progname, "hexX") prints A only in hexX); the library
# (libhex/, formats/) prints through every tool, so it must name no option at all.  And since
# hexcoarsen tells its first stage's refusals as its own and runs every stage, a bare option in
# a refusal (not a usage error) of a stage it runs must be one of hexcoarsen's too, unless
# hexcoarsen always passes that option to the stage (hexsmooth --untangle).
bats_require_minimum_version 1.5.0
load test_helper

setup() { cd "$HEXKIT_ROOT"; }

@test "hints: every option a message suggests is an option of the tool that prints it" {
	for t in bin/hex*; do "$t" --help > "$BATS_TEST_TMPDIR/$(basename "$t").help" 2>&1 || true; done
	run python3 - "$BATS_TEST_TMPDIR" <<'PY'
import glob, os, re, sys
helpdir = sys.argv[1]
OPT = re.compile(r'(?:\b(hex[a-z]+) )?(?<![\w-])(--[a-z][a-z-]*)')
LIT = re.compile(r'"((?:[^"\\]|\\.)*)"')
def options(tool):
    # --help and --version: every tool's (tests/contracts.bats), outside its SYNOPSIS
    try:
        return set(re.findall(r'--[a-z][a-z-]*', open(os.path.join(helpdir, tool + ".help")).read())) | {"--help", "--version"}
    except OSError:
        return None
tools = sorted(os.path.basename(p)[:-2] for p in glob.glob("cmd/hex*.c")) + ["hexcoarsen"]
bad, seen = [], 0
def check(where, printer, literal, refusal=False, stage=None, line=""):
    global seen
    for m in OPT.finditer(literal):
        named, opt = m.group(1), m.group(2)
        tool = named or printer
        have = options(tool)
        seen += 1
        if have is None or opt not in have:
            bad.append("%s: %s suggests %s, which %s does not have" % (where, printer, (named + " " if named else "") + opt, tool))
        # a stage's bare option in a refusal reaches hexcoarsen's user
        # (a hint guarded by its own option, "o.exact && ... --exact", needs the user to have
        # given it: hexcoarsen's user cannot)
        guarded = re.search(r'\bo\.%s\b' % opt[2:].replace("-", "_"), line)
        if stage and refusal and not named and opt not in options("hexcoarsen") and opt not in passed[printer] and not guarded:
            bad.append("%s: %s, run by hexcoarsen, suggests %s, which hexcoarsen does not have" % (where, printer, opt))
def literals(line):
    # string literals of a line, skipping one that is exactly an option (a table entry, a
    # comparison, an argument vector: not a message)
    return [s for s in LIT.findall(line) if not re.fullmatch(r'--[a-z][a-z-]*', s)]
# Stages hexcoarsen runs: the words of its pipeline lines.
co = open("cmd/hexcoarsen.sh").read()
stages = {t for t in tools if t != "hexcoarsen" and re.search(r'\b%s ["$-]' % t, co)}
# the options hexcoarsen passes to each stage: a suggestion of one of them cannot reach its user
passed = {t: set(re.findall(r'--[a-z][a-z-]*', " ".join(l for l in co.split("\n") if re.search(r'\b%s ["$-]' % t, l))))
          for t in stages}
# 1. a tool's own source: the message calls (not usage(), whose text is the SYNOPSIS)
for t in tools:
    if t == "hexcoarsen":
        continue
    src = open("cmd/%s.c" % t).read().split("\n")
    inusage, prev = False, True
    for i, line in enumerate(src, 1):
        if re.match(r'^static void usage\(', line):
            inusage = True
        if inusage:
            inusage = line != "}"
            continue
        if line.lstrip().startswith(('{"', '/*', '*')):
            continue
        if not re.search(r'\b(die|die_free|warn_msg|fprintf|snprintf|return)\b|\? "|: "', line) and not line.strip().startswith('"'):
            continue
        # a continuation line (a string, a ternary's branch) belongs to the call above it
        if line.strip().startswith(('"', ':', '?')):
            refusal = prev
        else:
            refusal = 'EXIT_USAGE' not in line
        prev = refusal
        for s in literals(line):
            check("cmd/%s.c:%d" % (t, i), t, s, refusal, t in stages, line)
# 2. hexcoarsen.sh: its die lines, the rolled-back reasons and what it writes on stderr
for i, line in enumerate(co.split("\n"), 1):
    if re.search(r'\bdie [0-9]|\bwhy=|>&2', line) and not line.lstrip().startswith('#'):
        for s in LIT.findall(line):
            check("cmd/hexcoarsen.sh:%d" % i, "hexcoarsen", s.replace("$prog", "hexcoarsen"))
# 3. common.c: functions, their callers (transitively), the tools that call them
common = open("cmd/common.c").read().split("\n")
func, body = None, {}
for i, line in enumerate(common, 1):
    m = re.match(r'^(?:static )?[a-z_]+[ *]+([a-z_]+)\(', line)
    if m and not line.rstrip().endswith(';'):
        func = m.group(1)
        body[func] = []
    if func:
        body[func].append((i, line))
callers = {f: {g for g, b in body.items() if g != f and any(re.search(r'\b%s\(' % f, l) for _, l in b)} for f in body}
def tools_calling(f, stack=()):
    out = {t for t in tools if t != "hexcoarsen" and re.search(r'\b%s\(' % f, open("cmd/%s.c" % t).read())}
    for g in callers[f]:
        if g not in stack:
            out |= tools_calling(g, stack + (f,))
    return out
for f, b in body.items():
    selfs = set(re.findall(r'strcmp\(progname, "(hex[a-z]+)"\)', "\n".join(l for _, l in b)))
    for i, line in b:
        lits = literals(line)
        if not lits or not re.search(r'\b(die|die_free|warn_msg|fprintf|snprintf)\b', line):
            continue
        own = re.findall(r'self \? "((?:[^"\\]|\\.)*)"', line)
        for s in lits:
            printers = tools_calling(f)
            if s in own:
                printers &= selfs
            for t in sorted(printers):
                check("cmd/common.c:%d (%s)" % (i, f), t, s.replace("%s --help", t + " --help"),
                      "EXIT_USAGE" not in line, t in stages)
# 4. the library names no option
for p in sorted(glob.glob("libhex/*.c") + glob.glob("formats/*.c")):
    for i, line in enumerate(open(p).read().split("\n"), 1):
        if line.lstrip().startswith(('/*', '*', '//')):
            continue
        for s in literals(line):
            if re.search(r'(?<![\w-])--[a-z]', s):
                bad.append("%s:%d: the library names an option in a message: %s" % (p, i, s))
print("%d suggested options checked in %d tools (stages of hexcoarsen: %s)" % (seen, len(tools), " ".join(sorted(stages))))
for b in bad:
    print(b)
sys.exit(1 if bad or seen < 20 else 0)
PY
	echo "$output"
	[ "$status" -eq 0 ]
	[[ "$output" == *"suggested options checked"* ]]
}
