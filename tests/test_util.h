/* test_util.h: small helpers shared by the cmocka tests (header-only, static). */
#ifndef SPH_TEST_UTIL_H
#define SPH_TEST_UTIL_H

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

/* A fresh temporary directory under $TMPDIR (or /tmp); the caller owns the returned buffer. */
static inline char *test_tmpdir(const char *tag)
{
	const char *base = getenv("TMPDIR");
	char *buf = malloc(4096);
	snprintf(buf, 4096, "%s/sph-test-%s-XXXXXX", base ? base : "/tmp", tag);
	if (!mkdtemp(buf)) {
		perror("mkdtemp");
		abort();
	}
	return buf;
}

/* Write `text` to `path` (overwriting). */
static inline void test_write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	if (!f) {
		perror(path);
		abort();
	}
	fputs(text, f);
	fclose(f);
}

/* Remove a test's temporary directory and free its name. */
static inline void test_rm_rf(char *dir)
{
	char cmd[4300];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	if (system(cmd) != 0)
		fprintf(stderr, "test: could not remove %s\n", dir);
	free(dir);
}

#endif
