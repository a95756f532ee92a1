#!/usr/bin/env bats
# make install honours PREFIX and DESTDIR and installs a usable library.

load test_helper

setup() {
	DEST="$BATS_TEST_TMPDIR/dest"
}

# Install with the flags of the build under test, so nothing is rebuilt differently.
install_to() { # DESTDIR PREFIX
	make -s -C "$HEXKIT_ROOT" install DESTDIR="$1" PREFIX="$2" \
		${HEXKIT_CC:+CC="$HEXKIT_CC"} ${HEXKIT_CFLAGS:+CFLAGS="$HEXKIT_CFLAGS"} ${HEXKIT_LDFLAGS:+LDFLAGS="$HEXKIT_LDFLAGS"}
}

@test "install puts tools, library, header, pkg-config file and man pages under DESTDIR/PREFIX" {
	run install_to "$DEST" /opt/hexkit
	[ "$status" -eq 0 ]
	[ -x "$DEST/opt/hexkit/bin/hexgen" ]
	[ -f "$DEST/opt/hexkit/lib/libhex.a" ]
	[ -f "$DEST/opt/hexkit/include/hex.h" ]
	grep -q '^prefix=/opt/hexkit$' "$DEST/opt/hexkit/lib/pkgconfig/hexkit.pc"
	for m in "$HEXKIT_ROOT"/man/*.1; do
		[ -e "$m" ] || continue
		[ -f "$DEST/opt/hexkit/share/man/man1/$(basename "$m")" ]
	done
}

@test "a program compiles and links against the installed library alone" {
	install_to "$DEST" /usr
	cat > "$BATS_TEST_TMPDIR/p.c" <<'C'
#include <hex.h>
#include <stdio.h>
int main(void)
{
	double size[3] = {2, 2, 2};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(2, 2, 2, size, 0, 1, &err);
	printf("%s %zu %zu\n", hex_version(), m->nnodes, m->nhexes);
	hex_mesh_free(m);
	return 0;
}
C
	# The library may have been built with sanitizers: link with the same flags.
	${HEXKIT_CC:-cc} -std=c11 -I"$DEST/usr/include" "$BATS_TEST_TMPDIR/p.c" -L"$DEST/usr/lib" -lhex -lm -lpthread ${HEXKIT_LDFLAGS:-} -o "$BATS_TEST_TMPDIR/p"
	run "$BATS_TEST_TMPDIR/p"
	[ "$status" -eq 0 ]
	[ "$output" = "$(sed -n 's/^#define HEX_VERSION "\(.*\)"/\1/p' "$HEXKIT_ROOT/libhex/hex.h") 27 8" ]
}
