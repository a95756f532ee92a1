"""Checks of the library's public face, used by tests/api.bats.

  api_check.py symbols HEADER NMOUT  every hex_ symbol libhex.a defines (NMOUT: `nm -g
                                     --defined-only` output) is declared in HEADER and every
                                     function and object HEADER declares is defined; a global
                                     symbol outside hex_ carries an internal prefix.
  api_check.py options FILE...       no C string literal in FILE names a command-line option
                                     (libhex and formats return a hint; the tools phrase it).

Prints one line per problem and exits 1 when there is any."""
import re
import sys

# Internal prefixes: libhex/*_impl.h (hexi_), formats/ (hexfmt_), the block codecs (hexz_).
INTERNAL = ("hexi_", "hexfmt_", "hexz_")


def tokens(src):
    """(line, kind, text) of a C source with comments dropped: kind 's' for a string literal
    (text without quotes), 'c' for code between literals."""
    i, n, line, code = 0, len(src), 1, []
    while i < n:
        c = src[i]
        if src.startswith("/*", i) or src.startswith("//", i):
            j = src.find("*/", i + 2) + 2 if src[i + 1] == "*" else src.find("\n", i)
            j = n if j < 2 or j < i else j
            code.append(" " + "\n" * src.count("\n", i, j))
            line += src.count("\n", i, j)
            i = j
        elif c in "\"'":
            yield line, "c", "".join(code)
            code, j, buf = [], i + 1, []
            while j < n and src[j] != c and src[j] != "\n":
                buf.append(src[j:j + 2] if src[j] == "\\" else src[j])
                j += 2 if src[j] == "\\" else 1
            if c == '"':
                yield line, "s", "".join(buf)
            i = j + 1
        else:
            code.append(c)
            line += c == "\n"
            i += 1
    yield line, "c", "".join(code)


def declared(header):
    """Functions (name followed by '(', not a function-pointer type) and extern objects."""
    code = "".join(t for _, k, t in tokens(open(header).read()) if k == "c")
    code = re.sub(r"^\s*#.*$", "", code, flags=re.M)  # macros name no symbol
    names = set(re.findall(r"(?<![\w])(?<!\(\*)(hex_\w+)\s*\(", code))
    names |= set(re.findall(r"\bextern\b[^;]*?\b(hex_\w+)\s*[\[;]", code))
    return names


def symbols(header, nmout):
    have = {}
    for ln in open(nmout):
        f = ln.split()
        # compiler and sanitizer symbols (_..., .L...) are not the library's names
        if len(f) == 3 and f[1].isupper() and not f[2].startswith(("_", ".")):
            have[f[2]] = f[1]
    want = declared(header)
    bad = 0
    for s in sorted(have):
        if s.startswith("hex_") and s not in want:
            print("libhex.a exports %s, which %s does not declare (internal: give it a %s prefix)" % (s, header, "/".join(INTERNAL)))
            bad = 1
        elif not s.startswith("hex_") and not s.startswith(INTERNAL):
            print("libhex.a exports %s: neither hex_ (public) nor an internal prefix %s" % (s, "/".join(INTERNAL)))
            bad = 1
    for s in sorted(want - set(have)):
        print("%s declares %s, which libhex.a does not define" % (header, s))
        bad = 1
    if not want:
        print("%s: no declarations found" % header)
        bad = 1
    return bad


# --name or -x as a word of a message ("non-hex", "%-8s", "1-based" are not options).
OPTION = re.compile(r"(?<![\w%.-])--?[A-Za-z][A-Za-z0-9-]*")


def options(files):
    bad = 0
    for f in files:
        for line, kind, text in tokens(open(f, encoding="utf-8", errors="replace").read()):
            m = OPTION.search(text) if kind == "s" else None
            if m:
                print('%s:%d: "%s" names the option %s' % (f, line, text, m.group(0)))
                bad = 1
    return bad


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "symbols":
        sys.exit(symbols(sys.argv[2], sys.argv[3]))
    if len(sys.argv) >= 3 and sys.argv[1] == "options":
        sys.exit(options(sys.argv[2:]))
    sys.exit(__doc__)
