/* A fixed-chunk parallel loop on pthreads.  Chunks do not depend on the thread count, so
 * per-chunk partial results reduced in chunk order are deterministic. */
#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

#include "hex.h"
#include "core_impl.h"

int hexi_threads(void)
{
	const char *e = getenv("HEXKIT_THREADS");
	if (e && *e) {
		int n = atoi(e);
		if (n >= 1)
			return n > 64 ? 64 : n;
	}
	long n = sysconf(_SC_NPROCESSORS_ONLN);
	return n < 1 ? 1 : n > 64 ? 64 : (int)n;
}

size_t hexi_nchunks(size_t n) { return (n + HEXI_CHUNK - 1) / HEXI_CHUNK; }

struct job {
	size_t n, nchunks, step;
	size_t next; /* guarded by lock */
	pthread_mutex_t lock;
	hexi_range_fn fn;
	void *ctx;
};

static void *worker(void *arg)
{
	struct job *j = arg;
	for (;;) {
		pthread_mutex_lock(&j->lock);
		size_t c = j->next++;
		pthread_mutex_unlock(&j->lock);
		if (c >= j->nchunks)
			return NULL;
		size_t b = c * j->step, e = b + j->step < j->n ? b + j->step : j->n;
		j->fn(j->ctx, b, e, c);
	}
}

static int run_job(struct job *j, int nt)
{
	if (nt < 1)
		nt = hexi_threads();
	if ((size_t)nt > j->nchunks)
		nt = (int)j->nchunks;
	if (nt <= 1) {
		worker(j);
		return HEX_OK;
	}
	pthread_t tid[64];
	int started = 0;
	for (int i = 1; i < nt; i++)
		if (pthread_create(&tid[started], NULL, worker, j) == 0)
			started++;
	worker(j);
	for (int i = 0; i < started; i++)
		pthread_join(tid[i], NULL);
	pthread_mutex_destroy(&j->lock);
	return HEX_OK;
}

int hexi_parallel_for_at(size_t n, hexi_range_fn fn, void *ctx, int nt)
{
	struct job j = {n, hexi_nchunks(n), HEXI_CHUNK, 0, PTHREAD_MUTEX_INITIALIZER, fn, ctx};
	return run_job(&j, nt);
}

int hexi_parallel_for(size_t n, hexi_range_fn fn, void *ctx) { return hexi_parallel_for_at(n, fn, ctx, 0); }

int hexi_parallel_tasks_at(size_t ntasks, hexi_range_fn fn, void *ctx, int nt)
{
	struct job j = {ntasks, ntasks, 1, 0, PTHREAD_MUTEX_INITIALIZER, fn, ctx};
	return run_job(&j, nt);
}

int hexi_parallel_tasks(size_t ntasks, hexi_range_fn fn, void *ctx) { return hexi_parallel_tasks_at(ntasks, fn, ctx, 0); }
