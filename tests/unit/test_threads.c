/* libhex from several threads at once: 4 threads run the whole coarsening pipeline (generate,
 * pillow, layout search with prediction and look-ahead, collapse and extraction, smoothing,
 * quality, validation, every writer and reader) on their own meshes, started together, and
 * each gets the digest a single thread gets alone.  Under ThreadSanitizer (make check
 * SANITIZE=thread) this is the test that the library's lookup tables and other shared state
 * are safe; without it, it still checks that concurrent runs do not disturb each other. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "unit.h"

#define NTHREADS 4

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
	const unsigned char *c = p;
	for (size_t i = 0; i < n; i++)
		h = (h ^ c[i]) * 1099511628211ull;
	return h;
}

/* FNV-1a of everything a writer puts out for m in format fmt. */
static uint64_t export_digest(uint64_t h, const struct hex_mesh *m, int fmt, struct hex_err *err, int *bad)
{
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	struct hex_io_opts io;
	hex_io_defaults(&io);
	int rc = f ? fmt == HEX_FORMAT_NATIVE ? hex_write(f, m, HEX_TEXT_VARIANT, err) : hex_export(f, m, fmt, &io, err) : -1;
	if (f)
		fclose(f);
	if (rc) {
		*bad = 1;
		free(buf);
		return h;
	}
	h = fnv(h, buf, len);
	/* read it back: the node and hex counts survive */
	FILE *in = fmemopen(buf, len, "rb");
	struct hex_mesh *back = in ? hex_import(in, "memory", fmt, &io, err) : NULL;
	if (in)
		fclose(in);
	if (!back || back->nnodes != m->nnodes || back->nhexes != m->nhexes)
		*bad = 1;
	hex_mesh_free(back);
	free(buf);
	return h;
}

struct run {
	uint64_t digest;
	int bad; /* some step failed */
	char msg[256];
};

/* The pipeline on a jittered 10^3 box with an 8^3 region; the digest covers every output. */
static void pipeline(struct run *out)
{
	struct hex_err err = {0};
	uint64_t h = 1469598103934665603ull;
	out->bad = 0;
	double size[3] = {10, 10, 10};
	struct hex_mesh *m = hex_gen_box(10, 10, 10, size, 0.2, 7, &err);
	if (!m)
		goto fail;
	uint8_t *mask = calloc(m->nhexes, 1);
	if (!mask)
		goto fail;
	for (int z = 1; z < 9; z++)
		for (int y = 1; y < 9; y++)
			for (int x = 1; x < 9; x++)
				mask[(size_t)z * 100 + (size_t)y * 10 + x] = 1;
	struct hex_pillow_opts po;
	hex_pillow_defaults(&po);
	int rc = hex_pillow(m, mask, &po, &err);
	free(mask);
	if (rc)
		goto fail;
	struct hex_layout_opts lo;
	hex_layout_defaults(&lo);
	lo.lookahead = 0; /* the look-ahead smooths; hex_smooth runs below */
	struct hex_layout l;
	struct hex_layout_report lr;
	if (hex_layout_find(m, &lo, &l, &lr, &err))
		goto fail;
	h = fnv(h, &lr.mesh_removed, sizeof lr.mesh_removed);
	h = fnv(h, &lr.simulated_min_sj, sizeof lr.simulated_min_sj);
	struct hex_predict_opts pro;
	hex_predict_defaults(&pro);
	struct hex_prediction p;
	if (hex_predict(m, &l, &pro, &p, &err)) {
		hex_layout_free(&l);
		goto fail;
	}
	h = fnv(h, &p.nedges, sizeof p.nedges);
	for (size_t i = 0; i < p.nedges; i++)
		h = fnv(h, &p.edges[i].hexes, sizeof p.edges[i].hexes);
	int accepted = p.accepted;
	hex_prediction_free(&p);
	rc = hex_layout_apply(m, &l, HEX_LAYOUT_COLLAPSE | HEX_LAYOUT_EXTRACT, &err);
	hex_layout_free(&l);
	if (rc || !accepted)
		goto fail;
	struct hex_smooth_opts so;
	hex_smooth_defaults(&so);
	so.iterations = 2;
	struct hex_smooth_stats ss;
	if (hex_smooth(m, NULL, &so, &ss, &err))
		goto fail;
	struct hex_quality_report q;
	if (hex_quality_summary(m, 0, NULL, &q, &err))
		goto fail;
	h = fnv(h, &q.stat[HEX_M_SCALED_JACOBIAN].min, sizeof(double));
	struct hex_quality_report q2;
	struct hex_valence val;
	if (hex_quality_and_valences(m, 0, NULL, NULL, &q2, &val, &err)) /* a thread of its own inside */
		goto fail;
	h = fnv(h, &q2.stat[HEX_M_SCALED_JACOBIAN].min, sizeof(double));
	h = fnv(h, &val, sizeof val);
	struct hex_validity v;
	if (hex_mesh_validate(m, &v, &err))
		goto fail;
	h = fnv(h, &v, sizeof v);
	if (hex_classify_features(m, 30, &err))
		goto fail;
	for (int fmt = HEX_FORMAT_NATIVE; fmt < HEX_FORMAT_COUNT; fmt++)
		h = export_digest(h, m, fmt, &err, &out->bad);
	hex_mesh_free(m);
	/* A box large enough for the node lists on threads (hex_adj_build, the valence count's
	 * own corner lists) beside the summary. */
	double bsize[3] = {48, 40, 36};
	m = hex_gen_box(48, 40, 36, bsize, 0.2, 3, &err); /* 69,120 hexes, 2 node chunks */
	if (!m)
		goto fail;
	struct hex_adj a;
	if (hex_adj_build(&a, m, &err))
		goto fail;
	h = fnv(h, a.off, (m->nnodes + 1) * sizeof *a.off);
	h = fnv(h, a.list, 8 * m->nhexes * sizeof *a.list);
	rc = hex_valence_count(m, &a, NULL, &val, &err);
	hex_adj_free(&a);
	if (rc)
		goto fail;
	h = fnv(h, &val, sizeof val);
	if (hex_quality_and_valences(m, 0, NULL, NULL, &q2, &val, &err))
		goto fail;
	h = fnv(h, &q2.stat[HEX_M_SCALED_JACOBIAN].min, sizeof(double));
	h = fnv(h, &val, sizeof val);
	hex_mesh_free(m);
	out->digest = h;
	return;
fail:
	hex_mesh_free(m);
	out->bad = 1;
	snprintf(out->msg, sizeof out->msg, "%.200s", err.msg);
}

static pthread_barrier_t start;

static void *thread_main(void *arg)
{
	pthread_barrier_wait(&start);
	pipeline(arg);
	return NULL;
}

/* NTHREADS pipelines started together. */
static void run_together(struct run *r)
{
	pthread_t t[NTHREADS];
	memset(r, 0, NTHREADS * sizeof *r);
	pthread_barrier_init(&start, NULL, NTHREADS);
	int started = 0;
	for (int i = 0; i < NTHREADS; i++)
		started += pthread_create(&t[i], NULL, thread_main, &r[i]) == 0;
	CHECK_EQ(started, NTHREADS);
	for (int i = 0; i < started; i++)
		pthread_join(t[i], NULL);
	pthread_barrier_destroy(&start);
	for (int i = started; i < NTHREADS; i++)
		r[i].bad = 1;
}

TEST(four_threads_get_the_single_thread_result)
{
	/* The threads go first, so any table still built at first use is built concurrently. */
	struct run r[NTHREADS], alone = {0};
	run_together(r);
	pipeline(&alone);
	if (alone.bad)
		printf("#   alone: %s\n", alone.msg);
	CHECK(!alone.bad);
	for (int i = 0; i < NTHREADS; i++) {
		if (r[i].bad)
			printf("#   thread %d: %s\n", i, r[i].msg);
		CHECK(!r[i].bad);
		CHECK(r[i].digest == alone.digest);
	}
}

int main(void)
{
	setenv("HEXKIT_THREADS", "3", 1); /* the library's own threads too, whatever the machine */
	RUN(four_threads_get_the_single_thread_result);
	return DONE();
}
