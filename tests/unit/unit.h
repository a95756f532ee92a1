/* A minimal TAP-producing unit test framework: CHECK records a failure and continues. */
#ifndef UNIT_H
#define UNIT_H
#include <math.h>
#include <stdio.h>
#include <string.h>

static int unit_failed, unit_count, unit_case_failed;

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

#define TEST(name) static void name(void)
#define RUN(name)                                                                             \
	do {                                                                                      \
		unit_case_failed = 0;                                                                 \
		name();                                                                               \
		unit_count++;                                                                         \
		if (unit_case_failed)                                                                 \
			unit_failed++;                                                                    \
		printf("%s %d %s\n", unit_case_failed ? "not ok" : "ok", unit_count, #name);          \
		fflush(stdout);                                                                       \
	} while (0)
#define DONE() (printf("1..%d\n", unit_count), unit_failed ? 1 : 0)

#endif
