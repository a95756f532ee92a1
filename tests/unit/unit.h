/* A minimal TAP-producing unit test framework: CHECK records a failure and continues. */
#ifndef UNIT_H
#define UNIT_H
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static int unit_failed, unit_count, unit_case_failed;
static char unit_skip_reason[1024]; /* set by SKIP: the case is reported "ok N name # skip why" */

#define CHECK(cond)                                                                           \
	do {                                                                                      \
		if (!(cond)) {                                                                        \
			printf("#   %s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, #cond);               \
			unit_case_failed = 1;                                                             \
		}                                                                                     \
	} while (0)

#define CHECK_EQ(a, b)                                                                        \
	do {                                                                                      \
		long long _a = (long long)(a), _b = (long long)(b);                                   \
		if (_a != _b) {                                                                       \
			printf("#   %s:%d: %s = %lld, expected %lld\n", __FILE__, __LINE__, #a, _a, _b);   \
			unit_case_failed = 1;                                                             \
		}                                                                                     \
	} while (0)

/* Relative closeness, for reference values. */
#define CHECK_NEAR(a, b, rel)                                                                 \
	do {                                                                                      \
		double _a = (a), _b = (b);                                                            \
		if (!(fabs(_a - _b) <= (rel) * fmax(1.0, fabs(_b)))) {                                \
			printf("#   %s:%d: %s = %.17g, expected %.17g\n", __FILE__, __LINE__, #a, _a, _b); \
			unit_case_failed = 1;                                                             \
		}                                                                                     \
	} while (0)

/* SKIP("why %s", ...): the case cannot run here (missing test data); follow it with return. */
#define SKIP(...) snprintf(unit_skip_reason, sizeof unit_skip_reason, __VA_ARGS__)

/* Wall-clock seconds, for UNIT_TIMING=1: each case then prints "# NAME: N ms" after it. */
static inline double unit_now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#define TEST(name) static void name(void)
#define RUN(name)                                                                             \
	do {                                                                                      \
		double _t0 = unit_now();                                                              \
		unit_case_failed = 0;                                                                 \
		unit_skip_reason[0] = 0;                                                              \
		name();                                                                               \
		if (getenv("UNIT_TIMING"))                                                            \
			printf("# %s: %.0f ms\n", #name, 1e3 * (unit_now() - _t0));                       \
		unit_count++;                                                                         \
		if (unit_case_failed)                                                                 \
			unit_failed++;                                                                    \
		printf("%s %d %s%s%s\n", unit_case_failed ? "not ok" : "ok", unit_count, #name,       \
		       unit_skip_reason[0] && !unit_case_failed ? " # skip " : "",                    \
		       unit_case_failed ? "" : unit_skip_reason);                                     \
		fflush(stdout);                                                                       \
	} while (0)
#define DONE() (printf("1..%d\n", unit_count), unit_failed ? 1 : 0)

#endif
