# hexkit - all-hexahedral mesh adaptation tools over one format.
# Targets: all check bench install clean (plus interop, study, lint).
# Variables: CC, CFLAGS, PREFIX (/usr/local), DESTDIR, SANITIZE=1 (ASan + UBSan).

PREFIX  ?= /usr/local
DESTDIR ?=
CFLAGS  ?= -O2 -g
WARN     = -std=c11 -Wall -Wextra -Wpedantic -Werror
# No FMA contraction: quality metrics must match Verdict to the last bit.
FPFLAGS  = -ffp-contract=off
CPPFLAGS += -D_POSIX_C_SOURCE=200809L -Ilibhex
LDLIBS   = -lm -lpthread
ifeq ($(SANITIZE),1)
CFLAGS  += -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
LDFLAGS += -fsanitize=address,undefined
endif
ALLFLAGS = $(WARN) $(FPFLAGS) $(CPPFLAGS) $(CFLAGS)

# Objects are rebuilt whenever the compiler or flags change (gcc vs clang, sanitizers).
STAMP := build/.flags-$(shell printf '%s' '$(CC) $(ALLFLAGS) $(LDFLAGS)' | cksum | cut -d' ' -f1)

LIBSRC  = $(sort $(wildcard libhex/*.c formats/*.c))
LIBOBJ  = $(LIBSRC:%.c=build/%.o)
CMDSRC  = $(sort $(filter-out cmd/common.c,$(wildcard cmd/*.c)))
TOOLS   = $(CMDSRC:cmd/%.c=bin/%)
SCRIPTS = $(sort $(wildcard cmd/*.sh))
SCRIPTBIN = $(SCRIPTS:cmd/%.sh=bin/%)
UNITSRC = $(sort $(wildcard tests/unit/test_*.c))
UNITBIN = $(UNITSRC:tests/unit/%.c=build/tests/%)
MAN1    = $(sort $(wildcard man/*.1))
MAN5    = $(sort $(wildcard man/*.5))

# Keep objects (they are intermediate for the pattern rules); the flags stamp must stay an
# ordinary target so a change of compiler or flags rebuilds everything.
.PRECIOUS: build/%.o
.PHONY: demo all check check-full unit bats bench install clean interop study lint fuzz
all: $(TOOLS) $(SCRIPTBIN) build/libhex.a

$(STAMP):
	@mkdir -p build && rm -f build/.flags-* && touch $@

build/%.o: %.c libhex/hex.h $(wildcard libhex/*_impl.h) $(wildcard cmd/common.h) $(wildcard tests/unit/unit.h) $(STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(ALLFLAGS) -c $< -o $@

build/libhex.a: $(LIBOBJ)
	rm -f $@ && ar rcs $@ $^

bin/%: build/cmd/%.o build/cmd/common.o build/libhex.a
	@mkdir -p bin
	$(CC) $(CFLAGS) $(LDFLAGS) $< build/cmd/common.o build/libhex.a $(LDLIBS) -o $@

bin/%: cmd/%.sh
	@mkdir -p bin
	cp $< $@ && chmod +x $@

build/tests/%: build/tests/unit/%.o build/libhex.a
	@mkdir -p build/tests
	$(CC) $(CFLAGS) $(LDFLAGS) $< build/libhex.a $(LDLIBS) -o $@

# The pkg-config file names the install prefix, so it is written at install time.
PCFILE = printf 'prefix=%s\nlibdir=$${prefix}/lib\nincludedir=$${prefix}/include\n\nName: hexkit\nDescription: all-hexahedral mesh adaptation library\nVersion: %s\nLibs: -L$${libdir} -lhex -lm -lpthread\nCflags: -I$${includedir}\n' \
	'$(PREFIX)' "$$(sed -n 's/^\#define HEX_VERSION "\(.*\)"/\1/p' libhex/hex.h)"

# The main job on a bundled sample: coarsen half of the mechanical part's region, with
# edge-valence prediction, and print the quality report (predicted vs actual valences).
demo: all
	bin/hexpillow --set region samples/part.hexmesh | bin/hexlayout --ratio 0.5 | bin/hexpredict | \
		bin/hexcollapse | bin/hexextract | bin/hexsmooth | bin/hexquality

# The test command: unit tests and bats tests, one closing line "N passed, N failed".
check: all $(UNITBIN)
	@HEXKIT_CC='$(CC)' HEXKIT_CFLAGS='$(CFLAGS)' HEXKIT_LDFLAGS='$(LDFLAGS)' sh tests/run $(UNITBIN)

# The long runs: every tests/full/*.bats (real-mesh sweeps, the Gmsh-made coarsening cases).
check-full: all
	@bats tests/full

bench: all
	@sh tests/bench/run

# libFuzzer target for the hexmesh reader (needs clang with libclang_rt.fuzzer); runs FUZZ_TIME
# seconds from the fixture corpus, new inputs in bench-out/fuzz-corpus, crashes in bench-out/.
FUZZ_TIME ?= 60
build/fuzz_read: tests/fuzz/fuzz_read.c $(LIBSRC) libhex/hex.h
	@mkdir -p build
	clang $(WARN) $(FPFLAGS) $(CPPFLAGS) -g -O1 -fsanitize=fuzzer,address,undefined $(filter %.c,$^) $(LDLIBS) -o $@

fuzz: build/fuzz_read
	@mkdir -p bench-out/fuzz-corpus
	build/fuzz_read -max_total_time=$(FUZZ_TIME) -max_len=4096 -artifact_prefix=bench-out/ \
		bench-out/fuzz-corpus tests/fixtures/bad tests/fixtures/fuzz tests/fuzz/seeds

interop: all
	@sh tests/interop/run

study: all
	@sh study/run

lint:
	@for m in $(MAN1) $(MAN5); do groff -mandoc -ww -z $$m || exit 1; done; echo "man pages clean"

install: all
	mkdir -p $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/include \
		$(DESTDIR)$(PREFIX)/share/man/man1 $(DESTDIR)$(PREFIX)/share/man/man5
	for f in $(TOOLS) $(SCRIPTBIN); do cp $$f $(DESTDIR)$(PREFIX)/bin/ || exit 1; done
	cp build/libhex.a $(DESTDIR)$(PREFIX)/lib/
	cp libhex/hex.h $(DESTDIR)$(PREFIX)/include/
	$(PCFILE) > $(DESTDIR)$(PREFIX)/lib/pkgconfig/hexkit.pc
	for m in $(MAN1); do cp $$m $(DESTDIR)$(PREFIX)/share/man/man1/ || exit 1; done
	for m in $(MAN5); do cp $$m $(DESTDIR)$(PREFIX)/share/man/man5/ || exit 1; done

clean:
	rm -rf build bin
