/*
 * The format registry: one row per format with everything the rest of the toolkit asks of
 * it (its names, the extensions that choose it as an output, the content detector, the
 * reader and the writer), in the manner of libMeshb's keyword table.  Adding a format is
 * adding a row and its reader and writer files; hex_format_name, hex_format_parse,
 * hex_format_from_path, hex_format_detect, hex_import and hex_export all read this table.
 */
#include <string.h>

#include "fmt_impl.h"

/* ---------------------------------------------------------------- detectors */

static int starts(const char *p, const char *e, const char *word)
{
	size_t n = strlen(word);
	return (size_t)(e - p) >= n && memcmp(p, word, n) == 0;
}

static int detect_native(const struct hexfmt_sniff *s) { return starts(s->raw, s->end, "hexmesh "); }

static int detect_vtk(const struct hexfmt_sniff *s)
{
	return starts(s->first, s->end, "# vtk DataFile") || starts(s->p, s->end, "# vtk DataFile");
}

static int detect_vtu(const struct hexfmt_sniff *s)
{
	if (!starts(s->p, s->end, "<?xml") && !starts(s->p, s->end, "<VTKFile"))
		return 0;
	size_t rest = (size_t)(s->end - s->p);
	for (size_t i = 0; i + 16 <= rest; i++)
		if (memcmp(s->p + i, "UnstructuredGrid", 16) == 0)
			return 1;
	return 0;
}

/* "$MeshFormat" then the version: 4.x is MSH 4.1, anything else 2.2. */
static int msh_version4(const struct hexfmt_sniff *s)
{
	const char *q = s->p + 11;
	while (q < s->end && (*q == ' ' || *q == '\r' || *q == '\n'))
		q++;
	return starts(q, s->end, "4");
}
static int detect_msh22(const struct hexfmt_sniff *s) { return starts(s->p, s->end, "$MeshFormat") && !msh_version4(s); }
static int detect_msh41(const struct hexfmt_sniff *s) { return starts(s->p, s->end, "$MeshFormat") && msh_version4(s); }

static int detect_medit(const struct hexfmt_sniff *s)
{
	return starts(s->p, s->end, "MeshVersionFormatted") || starts(s->p, s->end, "Dimension") ||
	       starts(s->p, s->end, "Vertices");
}

static int detect_mfem(const struct hexfmt_sniff *s) { return starts(s->p, s->end, "MFEM mesh"); }
static int detect_ovm(const struct hexfmt_sniff *s)
{
	return starts(s->p, s->end, "OVM ASCII") || starts(s->p, s->end, "OVM BIN");
}
static int detect_abaqus(const struct hexfmt_sniff *s) { return s->p < s->end && *s->p == '*'; }

/* AVS UCD: a first line of exactly five whole numbers. */
static int detect_ucd(const struct hexfmt_sniff *s)
{
	int words = 0;
	const char *q = s->p, *e = s->end;
	while (q < e && *q != '\n') {
		while (q < e && (*q == ' ' || *q == '\t' || *q == '\r'))
			q++;
		if (q >= e || *q == '\n')
			break;
		const char *w = q;
		while (q < e && *q >= '0' && *q <= '9')
			q++;
		if (q == w || (q < e && *q != ' ' && *q != '\t' && *q != '\r' && *q != '\n'))
			return 0;
		words++;
	}
	return words == 5;
}

/* ---------------------------------------------------------------- writers with a variant */

static int write_native(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err)
{
	return hex_write(f, m, o->binary ? HEX_BINARY_VARIANT : HEX_TEXT_VARIANT, err);
}
static int write_msh22(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err)
{
	return hexfmt_write_msh(f, m, 0, o, err);
}
static int write_msh41(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err)
{
	return hexfmt_write_msh(f, m, 1, o, err);
}

/* ---------------------------------------------------------------- the table */

/* In enum order (row i is format i).  The native row has no foreign reader: hex_import
 * streams it through the hexmesh reader. */
static const struct hexfmt_format formats[HEX_FORMAT_COUNT] = {
	{HEX_FORMAT_AUTO, "auto", NULL, {NULL}, {NULL}, NULL, NULL, NULL},
	{HEX_FORMAT_NATIVE, "native", "hexmesh", {"hexmesh"}, {NULL}, detect_native, NULL, write_native},
	{HEX_FORMAT_VTK, "vtk", "VTK", {NULL}, {".vtk"}, detect_vtk, hexfmt_read_vtk, hexfmt_write_vtk},
	{HEX_FORMAT_VTU, "vtu", "VTU", {NULL}, {".vtu"}, detect_vtu, hexfmt_read_vtu, hexfmt_write_vtu},
	{HEX_FORMAT_MEDIT, "medit", "MEDIT", {"mesh"}, {".mesh"}, detect_medit, hexfmt_read_medit, hexfmt_write_medit},
	{HEX_FORMAT_MSH22, "msh22", "Gmsh", {NULL}, {NULL}, detect_msh22, hexfmt_read_msh, write_msh22},
	{HEX_FORMAT_MSH41, "msh41", "Gmsh", {"msh", "gmsh"}, {".msh"}, detect_msh41, hexfmt_read_msh, write_msh41},
	{HEX_FORMAT_ABAQUS, "abaqus", "Abaqus", {"inp"}, {".inp"}, detect_abaqus, hexfmt_read_abaqus, hexfmt_write_abaqus},
	{HEX_FORMAT_MFEM, "mfem", "MFEM", {NULL}, {NULL}, detect_mfem, hexfmt_read_mfem, hexfmt_write_mfem},
	{HEX_FORMAT_OVM, "ovm", "OVM", {NULL}, {".ovm"}, detect_ovm, hexfmt_read_ovm, hexfmt_write_ovm},
	{HEX_FORMAT_UCD, "ucd", "UCD", {"avs"}, {".ucd"}, detect_ucd, hexfmt_read_ucd, hexfmt_write_ucd},
};

const struct hexfmt_format *hexfmt_format(int format)
{
	return format > HEX_FORMAT_AUTO && format < HEX_FORMAT_COUNT ? &formats[format] : NULL;
}

const char *hex_format_name(int format)
{
	return format >= 0 && format < HEX_FORMAT_COUNT ? formats[format].name : "unknown";
}

int hex_format_parse(const char *name)
{
	for (int i = 1; i < HEX_FORMAT_COUNT; i++)
		if (strcmp(name, formats[i].name) == 0)
			return i;
	for (int i = 1; i < HEX_FORMAT_COUNT; i++)
		for (int a = 0; a < HEXFMT_MAX_ALIASES && formats[i].aliases[a]; a++)
			if (strcmp(name, formats[i].aliases[a]) == 0)
				return i;
	return -1;
}

int hex_format_from_path(const char *path)
{
	const char *dot = path ? strrchr(path, '.') : NULL;
	if (!dot || strchr(dot, '/'))
		return HEX_FORMAT_NATIVE;
	for (int i = 1; i < HEX_FORMAT_COUNT; i++)
		for (int x = 0; x < HEXFMT_MAX_EXTS && formats[i].exts[x]; x++)
			if (strcmp(dot, formats[i].exts[x]) == 0)
				return i;
	return HEX_FORMAT_NATIVE;
}

int hex_format_detect(const char *buf, size_t len)
{
	struct hexfmt_sniff s = {buf, buf, buf, buf + len};
	const char *p = buf, *e = buf + len;
	if (starts(p, e, "\xef\xbb\xbf"))
		p += 3;
	/* Skip white space and '#' comment lines (MEDIT, UCD and MFEM allow them). */
	s.first = p;
	for (;;) {
		while (p < e && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n'))
			p++;
		if (p < e && *p == '#' && !starts(p, e, "# vtk DataFile")) {
			while (p < e && *p != '\n')
				p++;
			continue;
		}
		break;
	}
	s.p = p;
	/* The detectors are exclusive (each claims a different first word), so the order of the
	 * rows does not decide. */
	for (int i = 1; i < HEX_FORMAT_COUNT; i++)
		if (formats[i].detect(&s))
			return i;
	return -1;
}

/* "hexmesh, VTK, VTU, MEDIT, Gmsh, Abaqus, MFEM, OVM or UCD": every display name once. */
void hexfmt_known_formats(char *out, size_t cap)
{
	const char *seen[HEX_FORMAT_COUNT];
	int n = 0;
	for (int i = 1; i < HEX_FORMAT_COUNT; i++) {
		int dup = 0;
		for (int j = 0; j < n; j++)
			dup |= strcmp(seen[j], formats[i].display) == 0;
		if (!dup)
			seen[n++] = formats[i].display;
	}
	size_t len = 0;
	out[0] = 0;
	for (int j = 0; j < n && len < cap; j++) {
		const char *sep = j == 0 ? "" : j == n - 1 ? " or " : ", ";
		int w = snprintf(out + len, cap - len, "%s%s", sep, seen[j]);
		if (w < 0)
			break;
		len += (size_t)w;
	}
}
