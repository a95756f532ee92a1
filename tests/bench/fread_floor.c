/* The floor for reading a stream into memory: one fread of the whole file into freshly
 * allocated memory, touching every page; what the hexmesh binary reader is compared with. */
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
	FILE *f = argc == 2 ? fopen(argv[1], "rb") : NULL;
	if (!f || fseek(f, 0, SEEK_END) != 0)
		return 1;
	long n = ftell(f);
	rewind(f);
	char *b = malloc(n > 0 ? (size_t)n : 1);
	if (!b || fread(b, 1, (size_t)n, f) != (size_t)n)
		return 1;
	long s = 0;
	for (long i = 0; i < n; i += 4096)
		s += b[i];
	printf("%ld %ld\n", n, s);
	free(b);
	fclose(f);
	return 0;
}
