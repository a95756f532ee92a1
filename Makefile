# hexkit - all-hexahedral mesh adaptation tools over one format.
# Targets: all check check-full bench install clean (plus interop, study, sweep, lint, fuzz).
# Variables: CC, CFLAGS, PREFIX (/usr/local), DESTDIR, SANITIZE=1 (ASan + UBSan), SANITIZE=thread.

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
# ThreadSanitizer: tests/unit/test_threads.c runs the library from 4 threads at once.
ifeq ($(SANITIZE),thread)
CFLAGS  += -fsanitize=thread -fno-omit-frame-pointer
LDFLAGS += -fsanitize=thread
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
.PRECIOUS: build/%.o build/fuzz/obj/%.o
.PHONY: demo all check check-build check-full fuzz-build unit bats bench install clean interop study sweep lint fuzz fuzz-vtu
all: $(TOOLS) $(SCRIPTBIN) build/libhex.a

$(STAMP):
	@mkdir -p build && rm -f build/.flags-* && touch $@

# The metrics' and the smoother's square roots vectorise only without errno (neither reads
# errno: the same values).
build/libhex/metrics.o build/libhex/smooth.o: FPFLAGS += -fno-math-errno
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

# The test command: unit tests and bats tests, one closing line "N passed, N failed, N skipped".
# check-full adds tests/full/*.bats: the long real-mesh sweeps, corpus and study runs, and the
# allocation-failure sweep (tests/full/fault.bats relinks the tools with tests/fault/fail_alloc.c),
# and the long parts of tests/*.bats (long_test, full_run: HEXKIT_FULL=1).  HEXKIT_JOBS=N: tests
# at once (default: the CPUs); HEXKIT_BATS='FILE...': only those bats files.
TESTENV = HEXKIT_CC='$(CC)' HEXKIT_CFLAGS='$(CFLAGS)' HEXKIT_LDFLAGS='$(LDFLAGS)'
# The build before the tests runs one job per CPU unless make was given -j itself (a plain
# `make check` in a fresh clone would otherwise compile on one core).
CHECKJOBS = $(if $(filter -j%,$(MAKEFLAGS)),,-j$(shell nproc 2>/dev/null || echo 1))
check-build: all $(UNITBIN)
	@:
check:
	@$(MAKE) --no-print-directory $(CHECKJOBS) check-build
	@$(TESTENV) sh tests/run $(UNITBIN)

check-full:
	@$(MAKE) --no-print-directory $(CHECKJOBS) check-build
	@$(TESTENV) sh tests/run --full $(UNITBIN)

bench: all
	@sh tests/bench/run

# libFuzzer targets (clang with libclang_rt.fuzzer): fuzz_read (the hexmesh reader and its
# round trips), fuzz_layout (the layout and prediction streams) and fuzz_<format> (each foreign
# reader, with an export/import round-trip oracle).  make fuzz builds them all and runs each
# FUZZ_TIME seconds from its saved corpus tests/fuzz/corpus/NAME (new inputs go to
# bench-out/fuzz/NAME, crashes to bench-out/); make check-full replays the saved corpora.
FUZZ_TIME ?= 60
FUZZ_FORMATS = vtk vtu medit msh22 msh41 abaqus mfem ovm ucd
FUZZERS = build/fuzz/fuzz_read build/fuzz/fuzz_layout $(FUZZ_FORMATS:%=build/fuzz/fuzz_%)
FUZZCC = clang $(WARN) $(FPFLAGS) $(CPPFLAGS) -g -O1
FUZZOBJ = $(LIBSRC:%.c=build/fuzz/obj/%.o)
build/fuzz/obj/%.o: %.c libhex/hex.h $(wildcard libhex/*_impl.h)
	@mkdir -p $(dir $@)
	$(FUZZCC) -fsanitize=fuzzer-no-link,address,undefined -c $< -o $@
build/fuzz/libhex.a: $(FUZZOBJ)
	rm -f $@ && ar rcs $@ $^
build/fuzz/fuzz_read build/fuzz/fuzz_layout: build/fuzz/%: tests/fuzz/%.c build/fuzz/libhex.a
	$(FUZZCC) -fsanitize=fuzzer,address,undefined $^ $(LDLIBS) -o $@
build/fuzz/fuzz_%: tests/fuzz/fuzz_import.c build/fuzz/libhex.a
	$(FUZZCC) -fsanitize=fuzzer,address,undefined -DFUZZ_FORMAT=HEX_FORMAT_$$(echo $* | tr a-z A-Z) $^ $(LDLIBS) -o $@

fuzz-build: $(FUZZERS)

fuzz: $(FUZZERS)
	@for f in $(FUZZERS); do n=$${f#build/fuzz/}; mkdir -p bench-out/fuzz/$$n tests/fuzz/corpus/$$n; \
		echo "# $$n: $(FUZZ_TIME) s"; \
		$$f -max_total_time=$(FUZZ_TIME) -max_len=8192 -artifact_prefix=bench-out/ \
			bench-out/fuzz/$$n tests/fuzz/corpus/$$n || exit 1; done

# The same for the block codecs and the VTU reader (tests/fuzz/fuzz_vtu.c).
build/fuzz_vtu: tests/fuzz/fuzz_vtu.c $(LIBSRC) libhex/hex.h libhex/zcodec_impl.h
	@mkdir -p build
	clang $(WARN) $(FPFLAGS) $(CPPFLAGS) -g -O1 -fsanitize=fuzzer,address,undefined $(filter %.c,$^) $(LDLIBS) -o $@

fuzz-vtu: build/fuzz_vtu
	@mkdir -p bench-out/fuzz-vtu-corpus
	build/fuzz_vtu -max_total_time=$(FUZZ_TIME) -max_len=4096 -artifact_prefix=bench-out/ \
		bench-out/fuzz-vtu-corpus tests/fuzz/vtu-seeds

interop: all
	@sh tests/interop/run

study: all
	@sh study/run

# Issue 8's done-when over every unstructured mesh and interior ball (tests/full/sweep.sh, an
# hour or more on 2 cores): not part of check-full, which CI runs; tests/full/unstructured.bats
# guards a fixed subset.  SWEEP_JOBS (default 2) regions at once.
sweep: all
	@nice -n 10 sh tests/full/sweep.sh -j $${SWEEP_JOBS:-2}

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
