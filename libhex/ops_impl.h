/* ops_impl.h - internal to libhex: the virtual mesh shared by column collapse, sheet
 * extraction (ops.c) and edge-valence prediction (predict.c).
 *
 * A topology step is a node merge map plus a set of removed hexes.  Steps are applied to an
 * overlay of the unchanged mesh: a union-find over the touched nodes only and a hash set of
 * removed hexes.  The image mesh (every node replaced by its class representative, removed
 * hexes skipped) is queried locally through the node-to-hex adjacency of the original mesh,
 * so a whole layout can be found, checked and predicted step by step at a cost proportional
 * to the touched region (two calloc'ed lookup arrays aside), and carried out with one renumbering at the end. */
#ifndef HEX_OPS_IMPL_H
#define HEX_OPS_IMPL_H

#include "hex.h"
#include "kmap_impl.h"


/* Growable int32 vector. */
struct hexi_vec {
	int32_t *v;
	size_t n, cap;
};
int hexi_vec_push(struct hexi_vec *v, int32_t x);
void hexi_vec_free(struct hexi_vec *v);

/* One step: merged node pairs (image ids at the time of the step) and removed hexes. */
struct hexi_step {
	struct hexi_vec pair;   /* 2 per merged pair */
	struct hexi_vec remove; /* removed hex ids */
	int kind;              /* 'c' column collapse, 'e' sheet extraction */
};
void hexi_step_free(struct hexi_step *s);

/* What the local checks found (counts) and the first problem as a message. */
struct hexi_check {
	size_t degenerate, duplicates, nonmanifold_faces, face_doublets, edge_doublets;
	size_t nonmanifold_edges, pinches, groups, geometry, self;
	int problem;   /* any of the above */
	char msg[512]; /* first problem, 1-based ids of the input stream */
};

struct hexi_vslot {
	int32_t key;
	uint32_t stamp;
	int32_t slot, link;
};
struct hexi_ctab {
	struct hexi_vslot *e;
	size_t cap, n; /* n: entries of the current call */
	int shift;     /* 32 - log2(cap) */
	int own;       /* e is its own block (else in the overlay's cblock) */
};

struct hexi_vmesh {
	const struct hex_mesh *m;
	const struct hex_adj *a;
	int32_t *recof;      /* per node: its record + 1, 0 when untouched (hexi_sparse_calloc) */
	size_t n, cap;
	int32_t *id, *parent, *next; /* per record: original id, parent record, circular members */
	double *pos;                 /* per record, valid at roots: class position */
	int32_t *dim, *ent;          /* per record, valid at roots: classification */
	int32_t *size;               /* per record, valid at roots: members */
	uint8_t *rmask;              /* per hex: removed */
	struct hexi_vec removed;      /* removed hex ids, in order */
	struct hexi_vec touched;      /* records touched, in order (for commit) */
	struct hexi_vec tmp;          /* scratch */
	/* Region mode (hex_layout_apply_touched): a is hexi_adj_build_local's, complete for the
	 * nodes with level[n] <= rings only.  A query outside sets miss, and the caller runs the
	 * steps again on a wider region; NULL level: a is the whole mesh's. */
	const uint8_t *level;
	int rings, miss;
	/* hexi_vm_apply's hash maps, kept from step to step (cleared, not freed: fresh tables
	 * of a few hundred KB were new mappings, and their first-touch faults, at every step) */
	struct hexi_kmap apply_maps[3]; /* cnt, tedge, dup */
	struct hexi_vec apply_vecs[7];  /* hl, xs, grp, roots, edges, the face index's deg, edge links */
	/* One call's caches (ops.c, "caches"): a step's finding and its checks ask for the same
	 * hexes' images and the same nodes' hex lists many times; within one call (the overlay
	 * unchanged) each is computed once.  Per hex and per node met in the call, in a hash
	 * table of the region's size: a stamp (gen << 4 | flags: an entry of an older call is an
	 * empty slot, so nothing is cleared) and a slot in the pools.  (Mesh-sized arrays on
	 * huge pages cost about 16 MB of peak memory: the region's ids span a quarter of the
	 * mesh's.) */
	int huge;                     /* recof and rmask on huge pages, the caches in cblock (vm_init) */
	uint32_t gen;
	struct hexi_ctab hc, nc;      /* per hex: image; per node: hex list, and a link */
	int coom;                     /* a table could not grow: the call fails (out of memory) */
	struct hexi_vslot cnone;      /* the slot given meanwhile */
	struct hexi_vec img;          /* per imaged hex: distinct count, then its 8 image nodes */
	struct hexi_vec lists;        /* per listed node: count, then its hexes ascending */
	void *ftab;                   /* the face index (ops.c, struct fent): open addressing */
	size_t fcap, fn;
	int fown;                     /* ftab is its own block (else in cblock) */
	void *cblock;                 /* a layout's overlay: the first tables and face index in one
	                               * 2 MB block (one huge page) */
};

/* Allocates two lazily zeroed per-node and per-hex arrays; everything else grows with the
 * touched region. */
int hexi_vm_init(struct hexi_vmesh *vm, const struct hex_mesh *m, const struct hex_adj *a,
                struct hex_err *err);
void hexi_vm_free(struct hexi_vmesh *vm);
int32_t hexi_vm_find(struct hexi_vmesh *vm, int32_t n);
int hexi_vm_is_removed(const struct hexi_vmesh *vm, int32_t h);
/* Image nodes of hex h; returns the number of distinct ones. */
int hexi_vm_hex(struct hexi_vmesh *vm, int32_t h, int32_t out[8]);
/* Surviving hexes around image node n / edge (x,y) / quad q, ascending, into out (reset). */
int hexi_vm_node_hexes(struct hexi_vmesh *vm, int32_t n, struct hexi_vec *out);
int hexi_vm_edge_hexes(struct hexi_vmesh *vm, int32_t x, int32_t y, struct hexi_vec *out);
int hexi_vm_face_hexes(struct hexi_vmesh *vm, const int32_t q[4], struct hexi_vec *out);
/* Valence of image edge (x,y): faces returned, *nhex hexes, *bnd boundary faces around it
 * (0 interior, 2 manifold boundary, anything else non-manifold). */
int hexi_vm_edge_valence(struct hexi_vmesh *vm, int32_t x, int32_t y, int *nhex, int *bnd);
int hexi_vm_dim(struct hexi_vmesh *vm, int32_t n, int32_t *ent);

/* Build the step of a column collapse through image quad q (merging q[0] with q[2]) or of a
 * sheet extraction through image edge (x,y).  Shape problems (self-intersecting,
 * self-touching, pinch) are recorded in c; argument errors return a status. */
int hexi_vm_column_step(struct hexi_vmesh *vm, const int32_t q[4], struct hexi_step *st,
                       struct hexi_check *c, struct hex_err *err);
int hexi_vm_sheet_step(struct hexi_vmesh *vm, int32_t x, int32_t y, struct hexi_step *st,
                      struct hexi_check *c, struct hex_err *err);
/* Apply the step to the overlay: geometric tests of every pair, merge groups of more than two
 * nodes, the unions with the ownership rule for position and classification, the removals,
 * then the local validity checks of the result.  Problems are counted in c. */
int hexi_vm_apply(struct hexi_vmesh *vm, const struct hexi_step *st, struct hexi_check *c,
                 struct hex_err *err);
/* Carry the overlay out on the mesh: merged positions and classification and node fields
 * averaged over the merged nodes are written into m; maps gets the renumbering (removed hexes
 * and orphan nodes -1) for hex_mesh_renumber, which the caller runs after freeing the overlay
 * and the adjacency (peak memory).  The caller frees maps->node and maps->hex.  spare (or
 * NULL): a hexi_big block of at least nnodes + 1 int32 the commit may take for maps->node
 * (then *spare becomes NULL). */
struct hexi_vm_maps {
	int32_t *node;
	size_t nnodes;
	int32_t *hex;
	size_t nhexes;
};
int hexi_vm_commit(struct hexi_vmesh *vm, struct hex_mesh *m, struct hexi_vm_maps *maps, int32_t **spare,
                   struct hex_err *err);
/* hexi_vm_commit's status when a region-mode overlay queried past its region (m unchanged). */
#define HEX_VM_MISS 100

/* The faces of hex hn holding both its local nodes lx and ly, each keyed by its other two
 * nodes (lower id in the high half), in face order: two for an edge of the hex, one for a
 * face diagonal.  Returns how many. */
static inline int hexi_edge_face_keys(const int32_t hn[8], int lx, int ly, uint64_t key[2])
{
	int n = 0;
	for (int f = 0; f < 6; f++) {
		int hit = 0, k = 0;
		int32_t o[4];
		for (int c = 0; c < 4; c++) {
			int l = hex_face_nodes[f][c];
			if (l == lx || l == ly)
				hit++;
			else
				o[k++] = hn[l];
		}
		if (hit == 2)
			key[n++] = o[0] < o[1] ? (uint64_t)(uint32_t)o[0] << 32 | (uint32_t)o[1]
			                       : (uint64_t)(uint32_t)o[1] << 32 | (uint32_t)o[0];
	}
	return n;
}

#endif
