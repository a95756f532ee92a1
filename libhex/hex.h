/*
 * hex.h - the one public header of libhex, the all-hexahedral mesh library of hexkit.
 *
 * Conventions
 *  - In memory every id is a 0-based int32_t index; in files and on command lines ids are
 *    1-based (formats convert on the way in and out).
 *  - Hex corners follow Exodus/VTK order: 0-3 the bottom quad counter-clockwise seen from +z,
 *    corner i+4 above corner i.  A right-handed hex has a positive Jacobian.
 *  - The library never prints and never exits: a function returns a status and, on failure,
 *    writes one located message ("where: what") into a struct hex_err.
 *  - Valence means the number of quad faces around an edge (the thesis convention); hex
 *    counts are stored beside it where both matter.
 *
 * Who owns and frees what
 *  - A struct hex_mesh * returned by the library (hex_mesh_new, hex_mesh_clone, hex_read,
 *    hex_read_buffer, hex_import, the hex_gen_* generators) belongs to the caller, who frees
 *    it with hex_mesh_free (NULL is fine).  The mesh owns everything it points to: xyz, hex,
 *    its sections and their keyword, name and records (hex_mesh_add_section copies keyword
 *    and name); never free those separately, and do not keep pointers into them across a call
 *    that may add, remove or resize sections or nodes (the arrays may move).  The arrays
 *    (xyz, hex, the records of a section) come from libhex's large-array allocator (big
 *    pages where the system has them), not malloc: grow them with hex_mesh_reserve and
 *    hex_section_resize, never with realloc, free or an assignment of your own array.
 *  - Structs the caller provides and the library fills (hex_adj, hex_topo, hex_sheet,
 *    hex_column, hex_layout, hex_prediction) own their arrays: release them with the matching
 *    *_free (hex_adj_free, ...), which frees the contents, not the struct, and leaves it
 *    empty.  A failed call frees what it built, so *_free is needed only after success (and
 *    harmless after a failure).
 *  - Plain arrays the library allocates and returns (hex_mesh_set_mask) are freed with free().
 *  - Pointers passed in (option strings, masks, meshes marked const, FILE *) are borrowed for
 *    the duration of the call and never freed or kept; the caller opens and closes files.
 *  - struct hex_err holds its message inline: nothing to free.  Its hint (enum hex_hint) says
 *    what a caller may suggest; library messages name no command-line option.
 *
 * The API is what this header declares: every hex_ symbol libhex.a exports is declared here
 * (tests/api.bats checks it with nm).  The internals, in the libhex/..._impl.h headers (the
 * thread pool, the random generator, hash maps, the virtual overlay, the formats' helpers),
 * carry the prefixes hexi_, hexfmt_ and hexz_, are not installed and may change at any time.
 */
#ifndef HEX_H
#define HEX_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define HEX_VERSION "0.1.0"
const char *hex_version(void);

/* ------------------------------------------------------------------ status and errors */

enum hex_status {
	HEX_OK = 0,
	HEX_EDATA = 1,    /* malformed or invalid input data */
	HEX_EREFUSED = 2, /* a topology operation refused: it would make an invalid mesh */
	HEX_ENOMEM = 3,
	HEX_EIO = 4,
	HEX_EARG = 5      /* bad argument from the caller */
};

struct hex_err {
	int status;
	char msg[1024]; /* "where: what", no program name, no newline */
	int hint;       /* enum hex_hint: what the caller may suggest (hex_err_set clears it) */
};

/* Library messages name no command-line option: a refusal that a tool's option can overcome
 * carries a hint, and each tool phrases it with its own options. */
enum hex_hint {
	HEX_HINT_NONE = 0,
	HEX_HINT_FILL,           /* the set's interface is not a manifold surface or folds: fill the set */
	HEX_HINT_ALONG_BOUNDARY, /* the set is the whole mesh: pillow along the boundary */
	HEX_HINT_DROP_NONHEX,    /* a mixed mesh: drop the non-hex cells */
	HEX_HINT_PILLOW_FIRST    /* no pillowed region (coarsening section, pillow set): pillow it */
};
/* hex_err_set, then the hint; returns status. */
int hex_err_hint(struct hex_err *err, int status, int hint, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 4, 5)))
#endif
	;

/* Records a message (printf format) and returns status; a later call overwrites. */
int hex_err_set(struct hex_err *err, int status, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 3, 4)))
#endif
	;

/* ------------------------------------------------------------------ the mesh */

/* Local structure of a hex in Exodus order. */
extern const int hex_edge_nodes[12][2];   /* corner pairs of the 12 edges */
extern const int hex_face_nodes[6][4];    /* corners of the 6 faces, outward normal by RH rule */
extern const int hex_edge_class[12];      /* 0,1,2: which of the 3 parallel edge classes */
extern const int hex_face_opposite[6];    /* face opposite to each face */

/* What a section's records attach to; this is what lets any tool remap a section it does
 * not understand when it renumbers nodes or hexes. */
enum hex_attach {
	HEX_ATTACH_GLOBAL = 0, /* carried unchanged */
	HEX_ATTACH_NODE = 1,   /* one record per node, in node order */
	HEX_ATTACH_HEX = 2,    /* one record per hex, in hex order */
	HEX_ATTACH_NODEID = 3, /* every value is a node id (i32) */
	HEX_ATTACH_HEXID = 4,  /* every value is a hex id (i32) */
	HEX_ATTACH_EDGE = 5    /* i32xK, K >= 2: values 0 and 1 are node ids naming an edge, the
	                          rest plain values; a record whose edge collapses is dropped */
};

enum hex_type { HEX_F64 = 0, HEX_I32 = 1, HEX_TEXT = 2 };

/* A section other than nodes and hexes: sets, fields, geometry, history, layouts and any
 * section a tool does not know.  Records are ncomp values of one type; text records are
 * one string each. */
struct hex_section {
	char *keyword;   /* e.g. "set", "field", "geometry", "history", or unknown */
	char *name;      /* "-" when unnamed */
	int attach;      /* enum hex_attach */
	int type;        /* enum hex_type */
	int ncomp;       /* values per record (1 for text) */
	size_t count;    /* number of records */
	double *f64;     /* count*ncomp values when type == HEX_F64 */
	int32_t *i32;    /* count*ncomp values when type == HEX_I32; ids are 0-based */
	char **text;     /* count strings when type == HEX_TEXT */
};

struct hex_mesh {
	size_t nnodes;
	size_t nhexes;
	double *xyz;     /* 3*nnodes */
	int32_t *hex;    /* 8*nhexes, 0-based node ids */
	size_t nsections;
	size_t capsections;
	struct hex_section *sections; /* in stream order; the writer keeps that order */
	size_t capnodes, caphexes;    /* allocated capacities of xyz and hex */
	int variant;                  /* enum hex_variant the stream was read in (text when built) */
};

/* Well-known section keywords. */
#define HEX_SEC_GEOMETRY "geometry" /* node, i32x2: dimension 0..3, entity id (1-based) */
#define HEX_SEC_SET "set"           /* hexid or nodeid, i32x1: a named set */
#define HEX_SEC_FIELD "field"       /* node or hex, f64xK: a named field */
#define HEX_SEC_HISTORY "history"   /* global text: "tool version arguments" */

struct hex_mesh *hex_mesh_new(void);
void hex_mesh_free(struct hex_mesh *m);
/* Reserve room; new storage is uninitialised. */
int hex_mesh_reserve(struct hex_mesh *m, size_t nnodes, size_t nhexes);
/* Append a node or a hex; return the new 0-based id or -1 when out of memory. */
int32_t hex_mesh_add_node(struct hex_mesh *m, double x, double y, double z);
int32_t hex_mesh_add_hex(struct hex_mesh *m, const int32_t nodes[8]);
/* Deep copy. */
struct hex_mesh *hex_mesh_clone(const struct hex_mesh *m);

/* Sections.  find returns the first match (name NULL matches any) or NULL. */
struct hex_section *hex_mesh_find(const struct hex_mesh *m, const char *keyword, const char *name);
/* Append an empty section with storage for count records (zeroed); NULL when out of memory. */
struct hex_section *hex_mesh_add_section(struct hex_mesh *m, const char *keyword, const char *name,
                                         int attach, int type, int ncomp, size_t count);
void hex_mesh_remove_section(struct hex_mesh *m, struct hex_section *s);
void hex_section_clear(struct hex_section *s);
/* Resize the record storage of a section (new records zeroed / NULL strings). */
int hex_section_resize(struct hex_section *s, size_t count);

/* Convenience: a hex set (HEX_SEC_SET, attach hexid) as a membership mask of nhexes bytes;
 * returns NULL (and sets err) when the set is missing. Caller frees. */
uint8_t *hex_mesh_set_mask(const struct hex_mesh *m, const char *name, struct hex_err *err);
/* Replace or create hex set NAME from a membership mask. */
int hex_mesh_set_from_mask(struct hex_mesh *m, const char *name, const uint8_t *mask);
/* Geometry classification of node n: dimension (0..3; 3 when unclassified) and entity id. */
int hex_mesh_node_dim(const struct hex_mesh *m, int32_t n, int32_t *entity);
/* Append a history record "tool version args..." built from argv. */
int hex_mesh_add_history(struct hex_mesh *m, const char *tool, int argc, char **argv);

/* Renumbering.  node_map[i] = new id of old node i, or -1 to delete it (its records in
 * node-attached sections are dropped; merged nodes share a new id: node records take the
 * value of the lowest old id unless the caller has combined them first).  hex_map likewise.
 * new counts are given.  Id-valued sections are remapped; ids mapped to -1 are dropped from
 * them; duplicates created by merging are removed from sets. */
int hex_mesh_renumber(struct hex_mesh *m, const int32_t *node_map, size_t new_nnodes,
                      const int32_t *hex_map, size_t new_nhexes, struct hex_err *err);

/* ------------------------------------------------------------------ the native format */

enum hex_variant { HEX_TEXT_VARIANT = 0, HEX_BINARY_VARIANT = 1 };

/* Read one hexmesh stream (either variant, detected from the magic line).  name is used in
 * messages ("name:line: what").  Returns NULL and fills err on failure. */
struct hex_mesh *hex_read(FILE *f, const char *name, struct hex_err *err);
/* Read from a memory buffer (used by tests and the fuzz target). */
struct hex_mesh *hex_read_buffer(const char *buf, size_t len, const char *name, struct hex_err *err);
int hex_write(FILE *f, const struct hex_mesh *m, int variant, struct hex_err *err);

/* ------------------------------------------------------------------ validation */

struct hex_validity {
	size_t bad_ids;        /* hexes with a node id out of range */
	size_t repeated_nodes; /* hexes with fewer than 8 distinct nodes */
	size_t nonfinite;      /* nodes with a NaN or infinite coordinate */
	size_t left_handed;    /* hexes whose 8 corner Jacobians are all negative */
	size_t inverted;       /* hexes with some corner Jacobian <= 0 (includes left-handed) */
	size_t duplicates;     /* hexes with the node set of an earlier hex */
	size_t nonmanifold_faces, nonmanifold_edges;
	size_t face_doublets, edge_doublets;
	int32_t first_bad;     /* first offending hex (or node for nonfinite), -1 if none */
};

/* Structural checks needed before topology can be built: ids in range, 8 distinct nodes,
 * finite coordinates.  Returns HEX_EDATA with a message naming the first offender. */
int hex_mesh_check_basic(const struct hex_mesh *m, const char *name, struct hex_err *err);
/* Sign of a hex: +1 all corner Jacobians > 0, -1 all < 0 (left-handed), 0 mixed/degenerate. */
int hex_orientation(const struct hex_mesh *m, int32_t h);
/* The same from the 8 corner coordinates (flat, p[3*k + c]). */
int hex_corner_orientation(const double p[24]);
/* Reorder left-handed hexes (swap top and bottom quads); returns how many were fixed. */
size_t hex_mesh_fix_orientation(struct hex_mesh *m);

/* ------------------------------------------------------------------ topology */

/* Node-to-hex adjacency in CSR form: the one whole-mesh structure every local query uses.
 * Built by counting sort in O(nodes + hexes); hexes of a node are in increasing order. */
struct hex_adj {
	size_t nnodes, nhexes;
	const int32_t *hex; /* the mesh's connectivity (not owned) */
	int32_t *off;       /* nnodes+1 offsets */
	int32_t *list;      /* 8*nhexes hex ids */
};

int hex_adj_build(struct hex_adj *a, const struct hex_mesh *m, struct hex_err *err);
void hex_adj_free(struct hex_adj *a);
/* The adjacency near the given nodes only (ids must be in range, repeats allowed): the lists
 * of the nodes within `rings` (0..254) rings of hexes of them complete and ascending as
 * hex_adj_build's, every other list empty, so a query whose nodes are all covered answers as on
 * the whole adjacency (hex_edge_valence of an edge of given nodes needs rings 1: it looks at its
 * faces' diagonal corners).  A pass over the connectivity per ring, for a report that queries
 * a few edges of a large mesh.  hex_adj_free frees it. */
int hex_adj_build_at(struct hex_adj *a, const struct hex_mesh *m, const int32_t *nodes, size_t n, int rings,
                     struct hex_err *err);
/* Hexes containing both nodes a and b (an edge), ascending; returns the count (<= max are
 * stored). */
int hex_adj_edge_hexes(const struct hex_adj *a, int32_t n0, int32_t n1, int32_t *out, int max);
/* Hexes containing the 4 nodes of a quad; returns the count. */
int hex_adj_face_hexes(const struct hex_adj *a, const int32_t q[4], int32_t *out, int max);
/* Hex across local face f of hex h, -1 on the boundary, -2 when the face is non-manifold. */
int32_t hex_adj_neighbor(const struct hex_adj *a, int32_t h, int f);
/* Local index (0..7) of node n in hex h, -1 if absent. */
int hex_local_node(const int32_t *hexnodes, int32_t n);
/* Local edge (0..11) of hex h joining nodes a and b, -1 if not an edge of h. */
int hex_local_edge(const int32_t *hexnodes, int32_t a, int32_t b);
/* Local face (0..5) of hex h with the 4 given nodes (any order), -1 if not a face of h. */
int hex_local_face(const int32_t *hexnodes, const int32_t q[4]);
/* The quad opposite quad q in a hex, label for label: out[j] is the neighbour of q[j] in the
 * hex off q.  Returns -1 when q is not a face of the hex. */
int hex_opposite_quad(const int32_t *hexnodes, const int32_t q[4], int32_t out[4]);
/* 1 when two quads have the same 4 nodes (in any order). */
int hex_same_quad(const int32_t *p, const int32_t *q);

/* Whole-mesh derived topology: unique edges and faces with their incidences, flat arrays. */
struct hex_topo {
	size_t nedges, nfaces;
	int32_t *edge;       /* 2*nedges, node ids, edge[2i] < edge[2i+1] */
	int32_t *edge_nhex;  /* hexes around each edge */
	int32_t *edge_nface; /* quad faces around each edge: the valence */
	uint8_t *edge_flag;  /* HEX_BOUNDARY | HEX_NONMANIFOLD */
	int32_t *hex_edge;   /* 12*nhexes: unique edge of each local edge */
	int32_t *face;       /* 4*nfaces, nodes as in the first hex that has the face */
	int32_t *face_hex;   /* 2*nfaces: the hexes on the face (-1 when boundary) */
	int32_t *face_nhex;  /* hexes on each face (1 boundary, 2 interior, >2 non-manifold) */
	int32_t *hex_face;   /* 6*nhexes: unique face of each local face */
	uint8_t *node_flag;  /* HEX_BOUNDARY for nodes on a boundary face */
};
#define HEX_BOUNDARY 1u
#define HEX_NONMANIFOLD 2u

int hex_topo_build(struct hex_topo *t, const struct hex_mesh *m, const struct hex_adj *a,
                   struct hex_err *err);
void hex_topo_free(struct hex_topo *t);
/* Fill v (struct hex_validity) with the topological checks (non-manifold, doublets,
 * duplicates) plus the geometric ones. */
int hex_mesh_validate(const struct hex_mesh *m, struct hex_validity *v, struct hex_err *err);
/* The same on a node-to-hex adjacency the caller has already built for m (NULL: build one),
 * so a tool that needs the adjacency anyway does not hold two (35 MiB at 1M hexes). */
int hex_mesh_validate_adj(const struct hex_mesh *m, const struct hex_adj *a, struct hex_validity *v,
                          struct hex_err *err);

/* Edge valence histogram without storing edges (lean: only the node-to-hex adjacency).
 * interior[k] / boundary[k] count edges with k quad faces, k < HEX_VALENCE_MAX (the last bin
 * holds k >= HEX_VALENCE_MAX-1).  mask, when not NULL, restricts to edges of hexes with
 * mask[h] != 0.  nonmanifold counts edges whose faces-hexes is not 0 or 1.  a may be NULL:
 * the count then lists each node's corners itself (the adjacency's memory, none kept, faster
 * than building a to count); ids must then be in range (HEX_EDATA otherwise). */
#define HEX_VALENCE_MAX 16
struct hex_valence {
	size_t interior[HEX_VALENCE_MAX];
	size_t boundary[HEX_VALENCE_MAX];
	size_t nonmanifold;
	size_t interior_edges, boundary_edges;
};
int hex_valence_count(const struct hex_mesh *m, const struct hex_adj *a, const uint8_t *mask,
                      struct hex_valence *v, struct hex_err *err);
/* Valence (quad faces) and hex count of one edge; boundary set to 1 when on the boundary. */
int hex_edge_valence(const struct hex_adj *a, int32_t n0, int32_t n1, int *nhex, int *boundary);

/* Boundary feature classification from dihedral angles when the stream has none: surface
 * nodes 2, curve nodes 1 (on a boundary edge whose dihedral angle differs from 180 degrees by
 * more than angle_deg, or on a boundary edge without exactly two boundary faces), vertices 0
 * (on 3 or more feature edges, a feature-curve end, or where a curve turns by more than
 * angle_deg), interior 3 (entity 1).  Entity ids number connected surface patches (split by
 * feature edges) and curves (split at vertices; a closed loop without one is one curve), in
 * order of first face / first edge; vertices in node order.  Linear.  Adds the geometry
 * section or replaces it in place.  angle_deg must be in (0, 180). */
#define HEX_FEATURE_ANGLE_DEFAULT 30.0
int hex_classify_features(struct hex_mesh *m, double angle_deg, struct hex_err *err);

/* ------------------------------------------------------------------ sheets and columns */

/* The sheet (dual surface) through an edge: every edge reached by stepping to topologically
 * parallel edges inside hexes.  Flags describe its shape. */
struct hex_sheet {
	size_t nhexes, nedges;
	int32_t *hexes;     /* ascending hex ids */
	int32_t *edges;     /* 2*nedges node pairs (a < b), in discovery order */
	int self_intersecting; /* some hex has two edge classes in the sheet */
	int self_touching;     /* some node lies on more than one sheet edge */
	int closed;            /* no sheet edge lies on the boundary */
};
int hex_sheet_find(const struct hex_mesh *m, const struct hex_adj *a, int32_t n0, int32_t n1,
                   struct hex_sheet *s, struct hex_err *err);
void hex_sheet_free(struct hex_sheet *s);

/* The column (dual chord) through a quad: ordered hexes and the cross-section quads between
 * them, with consistent node labels: section k is quad[4k..4k+3] and label j of section k+1
 * is the neighbour of label j of section k along the column.  nsections = nhexes + 1 for an
 * open column (first and last are boundary quads), nhexes for a ring. */
struct hex_column {
	size_t nhexes, nsections;
	int32_t *hexes;
	int32_t *quad;
	int ring;
	int self_intersecting; /* a hex visited twice */
	int self_touching;     /* a node in more than one section */
};
int hex_column_find(const struct hex_mesh *m, const struct hex_adj *a, const int32_t q[4],
                    struct hex_column *c, struct hex_err *err);
void hex_column_free(struct hex_column *c);

/* ------------------------------------------------------------------ quality */

/* Per-hex metrics.  Default ("honest") semantics equal Verdict on well-shaped hexes and give
 * 0 for degenerate ones; HEX_QUALITY_VERDICT reproduces VTK 9.1's Verdict numbers exactly,
 * 1e30 sentinels included. */
struct hex_metrics {
	double scaled_jacobian;
	double jacobian;
	double shape;
	double condition;
	double volume;
	double knupp_shape; /* Knupp f_shape, thesis eq. 2-2 */
};
#define HEX_QUALITY_VERDICT 1u
void hex_metrics_compute(const double p[24], unsigned flags, struct hex_metrics *out);
/* Corner coordinates are passed flat: p[3*k + c] is coordinate c of corner k.
 * Gather the 8 corner coordinates of hex h. */
void hex_corners(const struct hex_mesh *m, int32_t h, double p[24]);
/* A hex is degenerate when an edge or frame vector vanishes relative to its size. */
int hex_is_degenerate(const double p[24]);

/* Metrics of every hex, computed with all cores; out has nhexes entries. Deterministic. */
int hex_quality_all(const struct hex_mesh *m, unsigned flags, struct hex_metrics *out,
                    struct hex_err *err);

/* Metric indices (the order of struct hex_metrics, of --per-hex columns and JSON keys). */
enum hex_metric_id {
	HEX_M_SCALED_JACOBIAN, HEX_M_JACOBIAN, HEX_M_SHAPE, HEX_M_CONDITION, HEX_M_VOLUME,
	HEX_M_KNUPP_SHAPE, HEX_NMETRICS
};
extern const char *const hex_metric_names[HEX_NMETRICS]; /* "scaled_jacobian", ... */
double hex_metric_value(const struct hex_metrics *x, int metric);

/* hex_metrics_compute that also classifies the hex (the same in both modes): returns
 * HEX_DEGENERATE (an edge or principal axis shorter than 1e-8 of the longest edge), or
 * HEX_INVERTED (not degenerate, some corner or centre determinant <= 0), or 0.  Default mode:
 * a degenerate hex has scaled Jacobian, shape and f_shape 0 and condition +inf; an inverted
 * one shape and f_shape 0 and condition +inf. */
#define HEX_DEGENERATE 1u
#define HEX_INVERTED 2u
unsigned hex_metrics_eval(const double p[24], unsigned flags, struct hex_metrics *out);

/* Whole-mesh (or masked) summary, one pass, no per-hex storage; deterministic for any thread
 * count (per-chunk compensated sums reduced in chunk order). */
#define HEX_SJ_BINS 20 /* scaled-Jacobian histogram: bins of 0.1 over [-1, 1], 1 in the last */
struct hex_quality_stat {
	double min, mean, max; /* over the finite values; 0 when count is 0 */
	size_t count;          /* hexes with a finite value (condition: +inf left out) */
};
struct hex_quality_report {
	size_t hexes;      /* hexes summarised (those in the mask) */
	size_t inverted;   /* HEX_INVERTED hexes */
	size_t degenerate; /* HEX_DEGENERATE hexes */
	struct hex_quality_stat stat[HEX_NMETRICS];
	size_t sj_hist[HEX_SJ_BINS]; /* non-degenerate hexes by scaled Jacobian */
	size_t sj_outside;           /* non-degenerate hexes with a value outside [-1,1] (sentinels) */
};
int hex_quality_summary(const struct hex_mesh *m, unsigned flags, const uint8_t *mask,
                        struct hex_quality_report *r, struct hex_err *err);
/* hex_quality_summary and hex_valence_count of the same mesh and mask (a as for
 * hex_valence_count), run at once where there are two threads: the same results as the two
 * calls one after the other; on failure the first error of the two, in that order. */
int hex_quality_and_valences(const struct hex_mesh *m, unsigned flags, const uint8_t *mask, const struct hex_adj *a,
                             struct hex_quality_report *r, struct hex_valence *v, struct hex_err *err);

/* Topological offenders by hex, for naming them (hex_mesh_validate counts them): flags[h]
 * (nhexes bytes) gets the HEX_OFFENCE_* bits of hex h; both hexes of a bad pair are flagged. */
#define HEX_OFFENCE_DUPLICATE 1u
#define HEX_OFFENCE_FACE_DOUBLET 2u
#define HEX_OFFENCE_EDGE_DOUBLET 4u
#define HEX_OFFENCE_NONMANIFOLD 8u /* on a face with more than 2 hexes or a non-manifold edge */
int hex_mesh_offenders(const struct hex_mesh *m, const struct hex_adj *a, uint8_t *flags,
                       struct hex_err *err);

/* ------------------------------------------------------------------ generators */

/* NX x NY x NZ box of size sx x sy x sz at the origin, classified (8 vertices, 12 curves, 6
 * surfaces, volume 1).  jitter in [0, 0.5): random node displacement as a fraction of the cell
 * size, from a deterministic generator seeded by seed; boundary nodes stay on their faces,
 * curve nodes on their edges, corners fixed. */
struct hex_mesh *hex_gen_box(int nx, int ny, int nz, const double size[3], double jitter,
                             uint64_t seed, struct hex_err *err);

/* Swept families like the thesis's examples (section 4), built as a 2D quad section of
 * structured patches swept along +z, every section quad with its own number of layers.  All
 * are deterministic, conformal, right-handed, classified (vertices, curves, surfaces: the
 * construction's right-angle edges are features, its circles are smooth), carry a hex set
 * "region" for coarsening studies, and accept the jitter of hex_gen_box (nodes move only
 * along their geometric entity; a jitter that would invert a hex is refused with HEX_EARG).
 *
 * Cylinder of radius and height: O-grid cross-section, a core square of half-size 0.45 R
 * with na x na cells and 4 blocks of na (angular) x nr (radial) cells mapped to the circle,
 * nz layers.  3 surfaces, 2 curves, no vertices.  "region": the middle half of the layers. */
struct hex_mesh *hex_gen_cylinder(double radius, double height, int na, int nr, int nz, double jitter,
                                  uint64_t seed, struct hex_err *err);
/* Mechanical part: a plate of 7 x 3 square cells of width `width`, thickness 0.25 width,
 * nz layers; cells (1,1), (3,1), (5,1) have a hole of radius 0.2 width meshed by an O-grid
 * (na cells per side, nr radial cells: nr/2 up to radius 0.35 width, the rest to the cell
 * border), the other cells are solid na x na grids; around the middle hole a round boss of
 * radius 0.35 width rises 0.2 width in nb more layers.  11 surfaces, 20 curves, 8 vertices.
 * "region": the left 3 columns of cells (x < 3 width), full thickness. */
struct hex_mesh *hex_gen_part(double width, int na, int nr, int nz, int nb, double jitter, uint64_t seed,
                              struct hex_err *err);
/* Stacked blocks: `levels` blocks, block b (from 0 at the bottom) (levels-b) x (levels-b) x 1
 * units of length `unit`, each sitting on the one below, inset by half a unit on every side
 * (rounded to whole cells), `cells` cells per unit.  Merged volumes: hex sets "block1".. and
 * volume entity ids per block (a node on a merged surface belongs to the lower block).
 * 1+5*levels surfaces, 12*levels curves, 8*levels vertices.  "region": the top `depth`
 * layers of the stack. */
struct hex_mesh *hex_gen_blocks(int levels, int cells, double unit, int depth, double jitter, uint64_t seed,
                                struct hex_err *err);

/* ------------------------------------------------------------------ pillowing (hexpillow) */

struct hex_pillow_opts {
	int along_boundary;      /* 0 (default): the pillow passes through the mesh boundary */
	double offset;           /* how far twins move into the set, as a fraction of the way
	                            to the centre of their shrink-side hexes (see
	                            HEX_PILLOW_OFFSET_DEFAULT) */
	const char *region_name; /* hex set naming the shrink set afterwards, default "region" */
	const char *pillow_name; /* hex set naming the new layer, default "pillow" */
};
void hex_pillow_defaults(struct hex_pillow_opts *o);
/* Pillow the shrink set (mask of nhexes bytes).  Adds one hex per interface quad, names the
 * sets, records the pre-pillow counts in the "coarsening" section (global i32x2: region hexes,
 * mesh hexes) unless it is already there.  Refuses (HEX_EREFUSED, message naming the faces)
 * an interface that is not a manifold surface. */
int hex_pillow(struct hex_mesh *m, const uint8_t *shrink, const struct hex_pillow_opts *o,
               struct hex_err *err);
#define HEX_SEC_COARSENING "coarsening"
/* Default offset: twins move 30% of the way toward the centre of their shrink-side hexes
 * (boundary twins: of their shrink-side boundary faces, or half a curve edge). */
#define HEX_PILLOW_OFFSET_DEFAULT 0.3
/* Repair a shrink set whose interface is not a manifold surface by filling: every hex around
 * an interface edge in more than two interface quads (or one, along the boundary), every hex
 * at a node where the interface is pinched, and, once it is manifold, every hex at a node
 * where it folds (no direction enters the set on the positive side of all the interface
 * quads at the node) joins the set; repeated until none is left or max_rounds rounds have
 * run (then HEX_EREFUSED).  *added = hexes added. */
int hex_pillow_repair(const struct hex_mesh *m, uint8_t *shrink, int along_boundary, int max_rounds,
                      size_t *added, struct hex_err *err);

/* Adjusting a shrink set until it pillows (hexpillow's default).  Each round plans the pillow;
 * when it is refused for something a change of the set can remove (a non-manifold interface
 * edge, a pinched node, a boundary node whose twin has no single curve or surface to move
 * along, a node where no placement keeps the hexes valid, and, before the placement, an
 * interface edge or node where the pillow would make an interior edge of valence outside
 * 3..5), every such element is taken off the interface: the hexes around it outside the set
 * join it, or the hexes of the set around it leave it, whichever changes fewer hexes (ties:
 * join; fill_only: always join).  Within one ring: a hex may join only if it shares a node
 * with the given set, leave only if it shares a node with a hex outside it, and a hex changes
 * at most twice.  At most 64 rounds.  Refuses (HEX_EREFUSED) naming the element when no
 * change is allowed; valences no change removes are left and reported (valence_left).  A
 * node in more than five interface quads whose hexes all going to one side would change more
 * than four loses one ear a round instead (hexpillow(1)).  When the set cannot be adjusted,
 * again from the given set without ears, then without the valence rule; the first refusal
 * is returned and the set is left as given. */
enum hex_pillow_reason {
	HEX_PILLOW_NONMANIFOLD, HEX_PILLOW_PINCHED, HEX_PILLOW_BOUNDARY, HEX_PILLOW_FOLD, HEX_PILLOW_VALENCE,
	HEX_PILLOW_NREASONS
};
extern const char *const hex_pillow_reason_names[HEX_PILLOW_NREASONS]; /* "non-manifold edges", ... */
struct hex_pillow_adjustment {
	size_t added[HEX_PILLOW_NREASONS], dropped[HEX_PILLOW_NREASONS]; /* hexes, by reason */
	int rounds;
	/* Places where the pillow of the adjusted set still makes an interior edge of valence
	 * outside 3..5 (no change within one ring removes them), and which, 1-based: "edge a,b
	 * (6)" for an interface edge, "node n (6)" for the edge from a node to its twin. */
	size_t valence_left;
	char valence_msg[256];
	long valence_net; /* the pillow's change in the number of interior edges outside 3..5 */
};
int hex_pillow_adjust(const struct hex_mesh *m, uint8_t *shrink, const struct hex_pillow_opts *o, int fill_only,
                      struct hex_pillow_adjustment *adj, struct hex_err *err);

/* Shaping a geometric selection along the mesh's layers (libhex/shape.c).  The selection is
 * the hexes with key[h] <= 1 (a ball: centroid distance / radius).  A concave edge is an
 * interior edge more than half of whose hexes are in the set; a set without one is bounded
 * by pieces of the mesh's layers, which leaves the pillow's columns free to collapse either
 * way.  mask becomes the closure (outside hexes of concave edges added until none is left)
 * of the k hexes of least key, k chosen so that its size is nearest size (0 < size <= 1)
 * times the selection's; with grow_only, the closure of the whole selection.  A selection
 * without a concave edge, or whose closure runs past twice its size (four times with
 * grow_only), is kept as given. */
struct hex_region_shaping {
	size_t given, shaped;   /* hexes selected, hexes in the shaped set */
	size_t added, dropped;  /* hexes of the shaped set not selected, selected ones left out */
	size_t seeds;           /* k: the nearest hexes whose closure it is (0: kept as given) */
};
int hex_region_shape(const struct hex_mesh *m, const double *key, uint8_t *mask, int grow_only, double size,
                     struct hex_region_shaping *res, struct hex_err *err);
/* The same with a, the node-to-hex adjacency of m (hex_adj_build), when the caller has it or
 * needs it afterwards (NULL: built and freed inside). */
int hex_region_shape_adj(const struct hex_mesh *m, const struct hex_adj *a, const double *key, uint8_t *mask,
                         int grow_only, double size, struct hex_region_shaping *res, struct hex_err *err);

/* ------------------------------------------------------------------ collapse and extraction */

/* A coarsening layout as it travels in the stream: column collapses ("collapse", nodeid
 * i32x4: a quad a,b,c,d of the column, merging a with c), then sheet extractions ("extract",
 * nodeid i32x2: a seed edge).  Node ids are remapped by every tool that renumbers, so the
 * steps stay valid as earlier steps merge nodes. */
#define HEX_SEC_COLLAPSE "collapse"
#define HEX_SEC_EXTRACT "extract"
struct hex_layout {
	size_t ncollapse, nextract;
	int32_t *collapse; /* 4 per step */
	int32_t *extract;  /* 2 per step */
};
int hex_layout_from_mesh(const struct hex_mesh *m, struct hex_layout *l, struct hex_err *err);
/* Replace the layout sections of m with l (an empty part removes its section). */
int hex_layout_to_mesh(struct hex_mesh *m, const struct hex_layout *l, struct hex_err *err);
void hex_layout_free(struct hex_layout *l);

/* Collapse the column through quad q merging q[0] with q[2]; extract the sheet through edge
 * (n0, n1).  Both check the result before changing m and refuse (HEX_EREFUSED, naming the
 * elements) an operation that would make an invalid mesh; m is then unchanged. */
int hex_collapse_column(struct hex_mesh *m, const int32_t q[4], struct hex_err *err);
int hex_extract_sheet(struct hex_mesh *m, int32_t n0, int32_t n1, struct hex_err *err);
/* Carry out the layout's column collapses (HEX_LAYOUT_COLLAPSE) and/or sheet extractions
 * (HEX_LAYOUT_EXTRACT) in order: each step is found on the mesh as the earlier steps leave
 * it, checked, and the whole result is written into m with one renumbering.  Merged node:
 * position and classification by geometric ownership (lower dimension wins; same entity:
 * midpoint), f64 node sections averaged over the merged nodes, other node sections take the
 * lowest old id's record; removed hexes leave every hex-attached section and set.  Refuses
 * (HEX_EREFUSED, "collapse record K: ...") at the first invalid step; m is then unchanged. */
#define HEX_LAYOUT_COLLAPSE 1u
#define HEX_LAYOUT_EXTRACT 2u
int hex_layout_apply(struct hex_mesh *m, const struct hex_layout *l, unsigned which,
                     struct hex_err *err);

/* ------------------------------------------------------------------ prediction and layout */

/* Edge-valence prediction of a layout without changing the mesh (hexpredict).  Every step is
 * found on the image mesh of the earlier ones (a virtual node union-find plus removed hexes),
 * so the cost is proportional to the touched edges plus one adjacency build. */
#define HEX_SEC_PREDICTION "prediction"               /* edge i32x5: a, b, faces, hexes, boundary */
#define HEX_SEC_PREDICTED_VALENCE "predicted_valence" /* global i32x3: class, valence, count */
#define HEX_BAND_LO_DEFAULT 72.0   /* boundary edges: material angle per hex, degrees */
#define HEX_BAND_HI_DEFAULT 120.0
struct hex_predict_opts {
	int interior_lo, interior_hi; /* accepted interior valence, default 3..5 */
	double band_lo, band_hi;      /* accepted boundary angle per hex (dihedral / hexes) */
	int lenient_boundary;         /* 1 (default): a changed boundary edge outside the band also
	                                 passes when it was further outside before */
};
void hex_predict_defaults(struct hex_predict_opts *o);

/* One edge the layout touches, named by the pre-layout ids of its merged end nodes (the
 * lowest id of each merged group, which the renumbering tools map onto the surviving node). */
struct hex_pred_edge {
	int32_t a, b;
	int faces, hexes, boundary; /* exact prediction (merge map, ALGORITHMS 3.5) */
	int before_faces, before_hexes; /* of the one edge it comes from, -1 when merged */
	int thesis_faces;           /* equations 3-1..3-3 in sequence, -1 where undefined */
	int merged;                 /* results from merging two or more edges */
	double angle;               /* boundary: material dihedral angle (degrees), else 0 */
	int bad;                    /* fails the acceptance test */
};
struct hex_prediction {
	size_t nedges;
	struct hex_pred_edge *edges; /* ascending (a, b) */
	struct hex_valence before, after; /* whole-mesh histograms, hex_valence_count binning */
	size_t rejected;      /* edges failing the acceptance test */
	size_t disagreements; /* thesis formula != exact, where the formula is defined */
	size_t thesis_undefined;
	size_t doublets, pinches, groups, invalid; /* predicted problems (invalid: everything else) */
	int accepted;
	char msg[512];        /* first problem or rejected edge, 1-based ids */
};
int hex_predict(const struct hex_mesh *m, const struct hex_layout *l, const struct hex_predict_opts *o,
                struct hex_prediction *p, struct hex_err *err);
void hex_prediction_free(struct hex_prediction *p);
/* Replace the prediction sections: every edge whose valence changes or that results from a
 * merge or whose end nodes were renamed by a merge, and the predicted whole-mesh histogram. */
int hex_prediction_to_mesh(struct hex_mesh *m, const struct hex_prediction *p, struct hex_err *err);

/* Coarsening layout search (hexlayout): Woodbury's localized coarsening for a pillowed region.
 * One pass uses one family of mutually non-intersecting internal sheets (one "direction");
 * several directions are several passes, each with its own pillow. */

/* What the valence prediction (hex_predict) says about a candidate layout. */
struct hex_layout_prediction {
	int accepted;              /* every touched interior edge 3..5, boundary edges in band, valid */
	size_t rejected_edges;     /* touched edges failing the acceptance test */
	size_t problems;           /* predicted doublets, pinches, merge groups and invalid hexes */
	size_t irregular_interior; /* touched interior edges with a valence other than 4 */
};

enum hex_layout_mode {
	HEX_LAYOUT_WOODBURY = 0, /* greedy: argmax of the bordering-sheet minimum f_shape */
	HEX_LAYOUT_ALL = 1       /* enumerate candidates, score by prediction, keep the best */
};

struct hex_layout_opts {
	const char *region_name;     /* hex set of the region, default "region" */
	const char *pillow_name;     /* hex set of the pillow layer, default "pillow" */
	double ratio;                /* target region coarsening, 0 < ratio < 1, default 0.5 */
	int mode;                    /* enum hex_layout_mode, default HEX_LAYOUT_ALL */
	int family;                  /* -1 (default): any family, else only family k (0-based) */
	int predict;                 /* 1 (default): score --all candidates by hex_predict on the
	                                region, the pillow and two rings of hexes around them */
	const struct hex_predict_opts *popts; /* acceptance bands, NULL: hex_predict_defaults */
	int lookahead;               /* accepted candidates carried out and smoothed (hex_smooth,
	                                smooth_layers rings) on the local copy to rank them by the minimum
	                                scaled Jacobian reached; default 2, 0: off */
	double min_quality;          /* > 0: a look-ahead candidate reaching this minimum scaled
	                                Jacobian ranks before any that does not, whatever its
	                                distance to the target; default 0 (off) */
	int smooth_layers;           /* rings of hexes the look-ahead smooths with the region and
	                                pillow (hex_smooth_opts.layers): match the hexsmooth run
	                                that follows; default 1 (hexsmooth's default) */
	int chords_only;             /* 1: only the chord search (no family candidates); default 0 */
};
void hex_layout_defaults(struct hex_layout_opts *o);

/* What the search found; counts are hexes. */
struct hex_layout_report {
	size_t region_before, mesh_before; /* from the coarsening section */
	size_t region_now, pillow_now, mesh_now;
	size_t nsheets, nusable, nfamilies, ncandidates, npredicted, nsimulated;
	int mode;                 /* the mode actually used (ALL falls back to WOODBURY) */
	int fallback;             /* 1: initial region valences outside 3..5, Woodbury used */
	size_t initial_bad;       /* interior region edges outside 3..5 before the layout */
	int family;               /* family of the chosen layout, -1 when empty */
	size_t family_size;       /* sheets in that family */
	size_t npairs, ncaps;     /* groups in the chosen layout */
	size_t region_removed;    /* region hexes the layout removes */
	size_t mesh_removed;      /* all hexes it removes (columns and extraction sheets) */
	double target;            /* ratio */
	double region_coarsening; /* predicted: 1 - region after / region before */
	double net_coarsening;    /* predicted: (mesh before - mesh after) / region before */
	double woodbury_q;        /* min bordering-sheet f_shape over the chosen sheets */
	int predicted;            /* 1 when the chosen layout was checked by the predictor */
	struct hex_layout_prediction prediction;
	double simulated_min_sj;  /* look-ahead min scaled Jacobian of the choice, -2 when none */
	char groups[256];         /* the chosen groups, e.g. "1-3 5-7 +9" (1-based positions) */
	char families[256];       /* per family: sheets/usable sheets ("~" marks a chain cut out of
	                             a family that is not a path of adjacent sheets), e.g. "8/8 8/6" */
	/* The chord search (pillow chords and the sheet pieces they bound, any region): */
	size_t nchords, nchords_ok; /* chords of the pillow surface; simple ones inside the pillow */
	size_t nrings, chord_hexes; /* closed chords; hexes over all chords (2 per pillow hex) */
	size_t npieces, npieces_ok; /* sheet pieces inside the region; extractable ones */
	int chord_layout;           /* 1: the choice is a chord layout (groups "p3+p7/a": pieces, colouring) */
	size_t npieces_chosen;      /* pieces in it */
	/* Base-complex components of the region (hex_singularity) the layout leaves whole: one
	 * line naming the largest (its hexes, the singular curve along it) and why, "" when none. */
	size_t ncomponents, ncomponents_left; /* components holding region hexes; left whole */
	char note[400];
};

/* Find a coarsening layout for the pillowed region of m.  Refuses (HEX_EREFUSED) when no
 * layout has a positive net coarsening or, with a predictor, none is accepted. */
int hex_layout_find(const struct hex_mesh *m, const struct hex_layout_opts *o, struct hex_layout *l,
                    struct hex_layout_report *r, struct hex_err *err);

/* ------------------------------------------------------------------ foreign formats */

/* Foreign mesh formats (formats/vtk.c, medit.c, gmsh.c, abaqus.c, mfem.c, ovm.c, ucd.c).  Import
 * maps file order to stream order: the i-th node (point, vertex) becomes node i+1 and the j-th
 * hex cell becomes hex j+1.  What maps to what, and what each format loses, is documented in
 * hexconvert(1). */
enum hex_format {
	HEX_FORMAT_AUTO = 0,  /* import: detect by content */
	HEX_FORMAT_NATIVE,    /* hexmesh text or binary */
	HEX_FORMAT_VTK,       /* VTK legacy UNSTRUCTURED_GRID, ASCII or binary */
	HEX_FORMAT_VTU,       /* VTK XML UnstructuredGrid, ascii or inline base64 binary */
	HEX_FORMAT_MEDIT,     /* MEDIT / libMeshb ASCII .mesh */
	HEX_FORMAT_MSH22,     /* Gmsh MSH 2.2 ASCII */
	HEX_FORMAT_MSH41,     /* Gmsh MSH 4.1 ASCII */
	HEX_FORMAT_ABAQUS,    /* Abaqus .inp (C3D8 family) */
	HEX_FORMAT_MFEM,      /* MFEM mesh v1.0 */
	HEX_FORMAT_OVM,       /* OpenVolumeMesh ASCII .ovm */
	HEX_FORMAT_UCD,       /* AVS UCD ASCII (the other kind of .inp) */
	HEX_FORMAT_COUNT
};

struct hex_io_opts {
	int binary;           /* export: binary payload where the format has one (native, VTK) */
	int keep_orientation; /* import: leave left-handed hexes as they are (default: reorder) */
	int drop_nonhex;      /* import: drop non-hex cells (default: refuse, HEX_EREFUSED) */
	int strict;           /* export: refuse (HEX_EREFUSED) data the target cannot hold
	                         (default: drop it with a warning naming it) */
	double merge_tol;     /* import: merge nodes closer than this (max-norm); < 0 = off */
	/* Warnings and reports (one line each, "where: what"); NULL ignores them. */
	void (*warn)(void *ctx, const char *msg);
	void *warn_ctx;
	int drop_degenerate;  /* import: drop hexes with a repeated node, listed by id (default: refuse) */
	/* export: VTU binary data compressed in VTK's 32 KB blocks (HEX_COMPRESS_*); implies binary */
	int compress;
};
enum { HEX_COMPRESS_NONE, HEX_COMPRESS_ZLIB, HEX_COMPRESS_LZ4 };
void hex_io_defaults(struct hex_io_opts *o);

/* Format by name ("vtk", "vtu", "medit", "msh", "msh22", "msh41", "abaqus", "mfem", "ovm",
 * "ucd", "native"); -1 when unknown. */
int hex_format_parse(const char *name);
/* Output format from a file name's extension (.vtk .vtu .mesh .msh .inp .ovm); native otherwise. */
int hex_format_from_path(const char *path);
const char *hex_format_name(int format);
/* Input format from the first bytes of a file; -1 when not recognised. */
int hex_format_detect(const char *buf, size_t len);

/* Read a mesh in the given format (HEX_FORMAT_AUTO: detect).  Then, unless opts say otherwise:
 * non-hex cells refuse the import, left-handed hexes are reordered, nodes are merged when
 * merge_tol >= 0; each is reported through opts->warn.  NULL and err on failure. */
struct hex_mesh *hex_import(FILE *f, const char *name, int format, const struct hex_io_opts *opts,
                            struct hex_err *err);
/* Write m in a format; data the format cannot hold is named through opts->warn, or refused
 * under opts->strict before anything is written. */
int hex_export(FILE *f, const struct hex_mesh *m, int format, const struct hex_io_opts *opts,
               struct hex_err *err);

/* ------------------------------------------------------------------ orientation by consistency */

/* Decides mis-numbering from the shared faces, propagated over each face-connected component
 * (libhex/orient.c): a component numbered left-handed throughout is mirrored, hexes whose
 * numbering disagrees with their neighbours are renumbered (top and bottom quads swapped), a
 * folded hex numbered like its neighbours stays and counts as inverted.  apply = 0 only
 * counts what would be done.  Nodes must not repeat within a hex. */
struct hex_orient_stats {
	size_t components;          /* face-connected components */
	size_t mirrored_components; /* components numbered left-handed throughout ... */
	size_t mirrored;            /* ... and their hexes */
	size_t renumbered;          /* hexes disagreeing with their neighbours */
	size_t inverted;            /* hexes whose 8 corner Jacobians are not all positive afterwards */
	size_t folded;              /* of which all 8 are negative (numbered like their neighbours) */
	size_t conflicts;           /* shared faces no numbering satisfies (non-orientable) */
};
int hex_mesh_orient(struct hex_mesh *m, int apply, struct hex_orient_stats *st, struct hex_err *err);

/* Merge nodes whose coordinates differ by at most tol in every axis (deterministic: the lowest
 * id survives, the others map to it, transitively), with a grid hash over sorted cells.
 * *merged gets the number of nodes removed.  Refuses (HEX_EREFUSED) a merge that would give a
 * hex two equal corners, naming it. */
int hex_mesh_merge_nodes(struct hex_mesh *m, double tol, size_t *merged, struct hex_err *err);


/* ------------------------------------------------------------------ smoothing */

/* Smooth node positions on the hexes of set (NULL = the whole mesh) plus `layers` rings of
 * hexes sharing a node with them: a smart Laplacian (a move is kept only when the minimum
 * scaled Jacobian of the node's hexes does not drop), a node-wise damped Newton pass on the
 * squared condition number of the corners (feasible: flat corners are a barrier), and a
 * pattern search raising each node's worst hex (negative values first, which untangles); the
 * minimum scaled Jacobian over the smoothed hexes never drops.  Only nodes whose hexes are
 * all smoothed move, so everything else stays bit for bit; vertices stay; surface and curve
 * nodes move on a smooth reconstruction of the input's boundary (curved patches from facet
 * normals, Hermite curve segments; a plane or straight curve exactly) taken from the
 * geometry section (without one, boundary nodes stay; nodes classified below dimension 3
 * inside the mesh stay).  Gauss-Seidel in ascending node order: deterministic.  hexsmooth(1)
 * gives the details. */
struct hex_smooth_opts {
	int layers;     /* rings of neighbour hexes smoothed with the set, default 1 */
	int iterations; /* sweeps of each pass (at most; a pass stops when nothing moves), default 10 */
};
struct hex_smooth_stats {
	size_t hexes, free_nodes, moved;
	double min_before, min_after; /* minimum scaled Jacobian over the smoothed hexes */
	size_t inverted_before, inverted_after;
};
void hex_smooth_defaults(struct hex_smooth_opts *o);
int hex_smooth(struct hex_mesh *m, const uint8_t *set, const struct hex_smooth_opts *o,
               struct hex_smooth_stats *st, struct hex_err *err);

/* ------------------------------------------------------------------ singularity structure */

/* Singular edges, singular curves and nodes, and the base complex (Gao, Deng and Chen 2015;
 * Gao et al. 2017), built in linear time from the derived topology.
 *
 * An interior edge is singular when its valence (quad faces = hexes) is not 4.  A boundary
 * edge is singular when its hex count differs from the ideal for its material dihedral angle
 * theta (the sum over its hexes of each hex's angle at the edge): max(1, round(theta / 90
 * degrees)) (ALGORITHMS.md 3.2), so flat boundary edges want 2 hexes, convex features 1 and
 * reentrant ones 3; a padded (pillowed) feature, 2 hexes at 90 degrees, is singular.
 * Non-manifold edges are left out (counted).
 *
 * Singular edges of one kind (interior or boundary, valence) chain into curves through nodes
 * where exactly two of them meet; every other meeting point is a singular node: 3 or more
 * singular edges, or 2 of different kinds.  A curve ends at a singular node, on the boundary
 * (an interior curve ending at a boundary node, or a boundary curve at a dead end), or is a
 * closed loop.
 *
 * Separatrices: every interior face at a singular edge, or at a boundary edge with 3 or more
 * hexes (a reentrant feature), is traced through regular interior edges (4 hexes), crossing to
 * the face opposite it (the one sharing no hex), until it reaches a singular or boundary edge.
 * Components are the hex sets joined across the other interior faces.  Inside a component the
 * three edge directions of its hexes are matched across faces; base-complex sheets are the
 * classes of (component, direction) joined by mesh edges (a mesh sheet carries its direction
 * into every component it crosses), base-complex chords the classes joined by mesh faces
 * (a column runs through opposite faces).  A structured box: no singular edges, 1 component, 3
 * sheets, 3 chords. */
enum hex_sing_end {
	HEX_SING_END_NODE = 0,     /* at a singular node */
	HEX_SING_END_BOUNDARY = 1, /* on the boundary: an interior curve reaching a boundary node,
	                              or a boundary curve stopping there */
	HEX_SING_END_FREE = 2,     /* an interior curve stopping inside the mesh (invalid mesh) */
	HEX_SING_END_LOOP = 3      /* a closed curve has no ends */
};
struct hex_sing_curve {
	int32_t first, nedges; /* edges s->curve_edge[first .. first + nedges - 1], in order */
	int32_t faces, hexes;  /* valence (quad faces) and hexes of every edge of the curve */
	int boundary;          /* 1: a curve of boundary edges */
	int closed;            /* 1: a loop (node[0] == node[1], ends HEX_SING_END_LOOP) */
	int32_t node[2];       /* end nodes, along the curve's order */
	int end[2];            /* enum hex_sing_end of each end */
};
struct hex_singularity {
	size_t nedges;            /* singular edges, ascending node pairs */
	int32_t *edge;            /* 2*nedges: nodes a < b */
	int32_t *edge_faces, *edge_hexes;
	uint8_t *edge_boundary;   /* 1 for boundary edges */
	int32_t *edge_curve;      /* curve of each singular edge */
	size_t interior_edges, boundary_edges;
	size_t ncurves, interior_curves, boundary_curves, closed_curves;
	struct hex_sing_curve *curves; /* ordered by their first edge's position */
	int32_t *curve_edge;      /* nedges indices into edge[], curve by curve */
	size_t nnodes;            /* singular nodes, ascending */
	int32_t *node;
	size_t ncomponents, nsheets, nchords;
	int32_t *hex_component;   /* nhexes: component of every hex, 0-based, numbered in order of
	                             their lowest hex */
	size_t separatrix_faces;  /* interior faces on separatrices */
	size_t nonmanifold_edges; /* left out of the analysis */
	size_t twisted;           /* faces where a component's directions do not match (a
	                             component that is not a block, e.g. a twisted ring) */
};
/* Build the structure of m (a: its node-to-hex adjacency, NULL builds one). */
int hex_singularity_build(const struct hex_mesh *m, const struct hex_adj *a, struct hex_singularity *s,
                          struct hex_err *err);
/* The same on the derived topology of m the caller already has (hex_topo_build): most of the
 * cost of hex_singularity_build is building that topology. */
int hex_singularity_build_topo(const struct hex_mesh *m, const struct hex_topo *t, struct hex_singularity *s,
                               struct hex_err *err);
void hex_singularity_free(struct hex_singularity *s);
/* Index (into edge[]) of the singular edge joining nodes a and b, -1 when that edge is not
 * singular; binary search. */
int32_t hex_singularity_find_edge(const struct hex_singularity *s, int32_t a, int32_t b);
/* The curves of a region: counts[c] (ncurves entries) gets the number of edges of curve c
 * that have a hex in mask; returns how many curves have at least one. */
size_t hex_singularity_curves_in(const struct hex_singularity *s, const struct hex_adj *a, const uint8_t *mask,
                                 int32_t *counts);

/* Unstructured sample families with a singularity structure known from their construction
 * (libhex/gen_unstructured.c).  Deterministic, right-handed, classified by the dihedral
 * classifier (the construction's right angles are features, its smooth surfaces are not),
 * smoothed (hex_smooth defaults), with a hex set "region" for coarsening studies.  jitter in [0, 0.5) moves interior nodes
 * only, by that fraction of their shortest edge (a jitter that would invert a hex: HEX_EARG).
 *
 * Cube-sphere: an inner cube of half-size 0.4 radius (n^3 cells) and 6 blocks (n x n x nr)
 * from its faces to the sphere.  Its 12 edges and the 8 radial edges from its corners are
 * valence-3 curves (lengths n and nr) meeting at the 8 corners; 7 components, 4 base-complex
 * sheets, 6 chords.  1 surface.  (From n = 3 on: coarser spheres bend by more than 45 degrees
 * across the blocks' outer edges, whose 2 hexes the dihedral rule then calls singular.)  "region": the inner cube and the inner nr/2 radial layers. */
struct hex_mesh *hex_gen_cubesphere(double radius, int n, int nr, double jitter, uint64_t seed,
                                    struct hex_err *err);
/* Butterfly cylinder: the same 7 blocks fitted to a cylinder of radius and height standing on
 * z = 0: an inner box (n x n x nz cells) leaving a gap of 0.55 min(radius, height / 2) to the
 * wall and to the ends, 4 blocks to the wall and 2 to the ends, nr cells deep.  The O-grid wraps the ends too, unlike
 * hex_gen_cylinder's swept one: 12 valence-3 curves on the box edges (lengths n and nz), 8
 * valence-3 curves from its corners to the two rims, where the rim edges (2 hexes at 90
 * degrees) are boundary-singular.  3 surfaces, 2 curves.  "region" as the cube-sphere's. */
struct hex_mesh *hex_gen_butterfly(double radius, double height, int n, int nz, int nr, double jitter,
                                   uint64_t seed, struct hex_err *err);
/* Padded L junction (polycube-like): three unit cubes of n^3 cells, (0,0), (1,0) and (0,1) in
 * the xy plane, with one layer of hexes on the whole boundary.  The former feature curves are
 * inside: 17 convex ones of valence 3 and the reentrant one of valence 5, lengths n or 2n;
 * the 12 edges from the corners inward are valence 3 (10 convex corners) or 5 (2 reentrant
 * corners), length 1.  Every boundary feature edge has 2 hexes (boundary-singular).  8
 * surfaces, 18 curves, 12 vertices.  "region": hexes centred within 1.5 units of the corner
 * (x and y). */
struct hex_mesh *hex_gen_ljunction(int n, double unit, double jitter, uint64_t seed, struct hex_err *err);
/* Pillowed box: an n^3 box of unit cells whose centred k^3 region is pillowed (hex_pillow
 * defaults) and smoothed (hex_smooth defaults); n - k even, 1 <= k <= n - 2.  12 valence-3
 * curves on the shrunk region's edges (length k), 12 valence-5 curves on the old interface's
 * edges (length k), 8 valence-3 curves of length 1 joining their corners; 16 singular nodes;
 * 33 components.  jitter: hex_gen_box's, before pillowing.  "region": the pillowed region and
 * its pillow. */
struct hex_mesh *hex_gen_pillowbox(int n, int k, double jitter, uint64_t seed, struct hex_err *err);

/* ------------------------------------------------------------------ validity gates */

/* What hexquality --check rejects, by kind, with the first offenders: the one check behind
 * every tool's input and output gate.  Inverted and degenerate hexes as hex_metrics_eval
 * classifies them; duplicate hexes, face and edge doublets and non-manifold hexes as
 * hex_mesh_validate_adj counts them (named by hex_mesh_offenders); coinciding nodes: nodes at
 * exactly the position of a lower-numbered node, on a boundary face that sits on another
 * boundary face (an unmerged crack; bodies touching at a node or an edge are valid).  Linear:
 * one metric pass, one hash of the node positions, the adjacency checks. */
enum hex_check_kind {
	HEX_CK_INVERTED, HEX_CK_DEGENERATE, HEX_CK_DUPLICATE, HEX_CK_FACE_DOUBLET, HEX_CK_EDGE_DOUBLET,
	HEX_CK_NONMANIFOLD, HEX_CK_COINCIDENT, HEX_CK_NKINDS
};
extern const char *const hex_check_names[HEX_CK_NKINDS]; /* "inverted", ..., "coinciding" */
#define HEX_CHECK_IDS 8
#define HEX_CHECK_GEOMETRY 1u /* inverted, degenerate */
#define HEX_CHECK_TOPOLOGY 2u /* duplicates, doublets, non-manifold */
#define HEX_CHECK_NODES 4u    /* coinciding nodes */
#define HEX_CHECK_ALL 7u
struct hex_gate_check {
	size_t count[HEX_CK_NKINDS];                 /* offending hexes (nodes for coinciding) */
	int32_t first[HEX_CK_NKINDS][HEX_CHECK_IDS]; /* the first ones in id order, -1 beyond count */
	int32_t pair[2];                             /* first coinciding pair: lower node, higher */
};
/* Fills c for the checks in what (HEX_CHECK_*); a is the node-to-hex adjacency of m or NULL
 * (built when the topology is checked).  Returns an error only for out of memory or ids out
 * of range (hex_mesh_check_basic): an invalid mesh is HEX_OK with counts. */
int hex_mesh_check(const struct hex_mesh *m, const struct hex_adj *a, unsigned what, struct hex_gate_check *c,
                   struct hex_err *err);
size_t hex_check_total(const struct hex_gate_check *c);
/* "2 hexes inverted: 5 9; 1 node coinciding: 7 (at node 3)" (1-based ids), at most cap bytes. */
void hex_check_describe(const struct hex_gate_check *c, char *buf, size_t cap);

/* ------------------------------------------------------------------ local stages (issue 12)
 * A stage that acts on a region checks only what it touched, given an input known valid.
 * hex_mesh_digest: 64-bit digest of the node positions and the connectivity (the validity
 * stamp a gate writes records it; a mesh changed since no longer matches).  Not a
 * cryptographic hash: the stamp guards against mistakes, not against forgery.
 * hex_mesh_check_local: the checks in what, for a mesh whose only changes since a valid state
 * are at the given nodes (moved, merged, or of a removed hex): every hex with such a node
 * (inverted, degenerate, duplicate, doublet, non-manifold, the last three seen with every
 * hex sharing a node) and every other node at exactly a touched node's position.  *clean is
 * 1 when nothing was found; 0 means "run hex_mesh_check" (it names the offenders, and
 * decides whether a coincidence is a crack). */
uint64_t hex_mesh_digest(const struct hex_mesh *m);
int hex_mesh_check_local(const struct hex_mesh *m, const int32_t *nodes, size_t n, unsigned what, int *clean,
                         struct hex_err *err);
/* hex_layout_apply (single: as hex_collapse_column / hex_extract_sheet, messages without the
 * record number) on a mesh that has passed hex_mesh_check_basic (not run again: a
 * pass over the connectivity) that also returns, malloc'ed in *touched (caller frees), the result's ids of
 * every node a step merged or that belonged to a removed hex: each hex whose shape or
 * neighbourhood changed has one.  The adjacency is built for the layout's region only
 * (widened, then whole, when a step reaches past it): the cost follows the region. */
int hex_layout_apply_touched(struct hex_mesh *m, const struct hex_layout *l, unsigned which, int single,
                             int32_t **touched, size_t *ntouched, struct hex_err *err);
/* hex_smooth, also returning (malloc'ed, caller frees) the ids of the nodes it moved. */
int hex_smooth_moved(struct hex_mesh *m, const uint8_t *set, const struct hex_smooth_opts *o,
                     struct hex_smooth_stats *st, int32_t **moved, size_t *nmoved, struct hex_err *err);
/* The gates' policy (issue 8): what a topology operation must refuse versus the defects a
 * user's mesh may legitimately have where the operation does not go.  Refused anywhere: what
 * the check itself cannot pass over (hex_mesh_check_basic) and hexes that overlap volume
 * (duplicates, a face of more than two hexes): no mesh of a solid has them.  Refused in reach
 * of the operation (the hexes it may change and rings rings around them): every other kind,
 * since there the operation is undefined (a pillow or a sheet through a non-manifold edge or
 * an edge doublet) or cannot keep its promise (a positive hex).  Elsewhere they are the
 * input's own (a boundary edge doublet, two parts touching along an edge, a crack of
 * coinciding nodes, a bad hex far away) and pass, tolerated.  base: the input's offences (kind
 * and position, hex_mesh_check_split's base_out), which a result may keep: its output gate
 * refuses only what is new.  handled: kinds the operation itself deals with in reach (the
 * pillow separates doublets and non-manifold edges: it is their usual repair); they pass and
 * the output gate refuses any that the result keeps or makes where it changed.  A NULL policy (or NULL reach and base) refuses everything, as
 * hex_mesh_check does. */
struct hex_check_base {
	size_t n;
	uint64_t *key; /* sorted: hash of the kind and where it is (check.c: the nodes a doublet's hexes share,
	                  a touching edge's ends, the hex centroid, the node position; exact bits) */
};
struct hex_check_policy {
	const uint8_t *reach;                /* nhexes bytes, the hexes the operation may change; NULL: all */
	/* (handled applies in reach, and with reach NULL everywhere) */
	int rings;                           /* rings of hexes (sharing a node) added to reach */
	const struct hex_check_base *base;   /* offences the input had (NULL: none) */
	unsigned handled;                    /* 1 << HEX_CK_* kinds the operation resolves itself in
	                                        reach (its output gate judges the result) */
};
/* Blocking offenders into c, tolerated ones into tolerated (may be NULL); base_out (may be
 * NULL) receives the keys of every offender, for a later output gate (hex_check_base_free). */
int hex_mesh_check_split(const struct hex_mesh *m, const struct hex_adj *a, unsigned what,
                         const struct hex_check_policy *policy, struct hex_gate_check *c,
                         struct hex_gate_check *tolerated, struct hex_check_base *base_out, struct hex_err *err);
void hex_check_base_free(struct hex_check_base *b);

/* Untangling where an operation goes (issue 8): the inverted and degenerate hexes of reach
 * (nhexes bytes; NULL: the whole mesh) and rings rings of hexes sharing a node around it (the
 * input gate's reach) are smoothed as hexsmooth --untangle does (hex_smooth of those hexes
 * and 1, 2, then 4 rings while any stays folded; boundary nodes move only with a geometry
 * section; apply 0: only counted, left = found).  A tool that would refuse such an input in
 * reach untangles it first and says so; what stays folded is left to its input gate, which
 * names it. */
struct hex_untangle_report {
	size_t found, left;                  /* folded hexes in reach before and after */
	int32_t first[HEX_CHECK_IDS];        /* the first found (ids), -1 beyond found */
	int32_t left_first[HEX_CHECK_IDS];   /* the first left */
	int layers;                          /* the rings of the last smoothing */
	size_t moved;                        /* node moves (summed over the smoothings) */
	double min_after;                    /* lowest scaled Jacobian of the found hexes after */
};
int hex_untangle_near(struct hex_mesh *m, const uint8_t *reach, int rings, int apply, struct hex_untangle_report *r,
                      struct hex_err *err);

#endif
