/* log.c: messages and fatal errors. */
#include "log.h"

#include <stdarg.h>
#include <string.h>

int log_quiet = 0;

static void log_v(FILE *f, const char *prefix, const char *fmt, va_list ap)
{
	fputs(prefix, f);
	vfprintf(f, fmt, ap);
	fputc('\n', f);
	fflush(f);
}

void log_info(const char *fmt, ...)
{
	if (log_quiet)
		return;
	va_list ap;
	va_start(ap, fmt);
	log_v(stdout, "", fmt, ap);
	va_end(ap);
}

void log_warn(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	log_v(stderr, "sph-run: warning: ", fmt, ap);
	va_end(ap);
}

void log_error(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	log_v(stderr, "sph-run: error: ", fmt, ap);
	va_end(ap);
}

int log_fail(char *err, size_t size, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err, size, fmt, ap);
	va_end(ap);
	return -1;
}

_Noreturn void log_fatal(int code, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	log_v(stderr, "sph-run: error: ", fmt, ap);
	va_end(ap);
	exit(code);
}

void *sph_malloc(size_t n, const char *what)
{
	void *p = malloc(n ? n : 1);
	if (!p)
		log_fatal(SPH_EXIT_IO, "out of memory allocating %zu bytes for %s", n, what);
	return p;
}

void *sph_calloc(size_t n, size_t size, const char *what)
{
	void *p = calloc(n ? n : 1, size ? size : 1);
	if (!p)
		log_fatal(SPH_EXIT_IO, "out of memory allocating %zu x %zu bytes for %s", n, size,
			  what);
	return p;
}

void *sph_realloc(void *p, size_t n, const char *what)
{
	void *q = realloc(p, n ? n : 1);
	if (!q)
		log_fatal(SPH_EXIT_IO, "out of memory allocating %zu bytes for %s", n, what);
	return q;
}

char *sph_strdup(const char *s)
{
	size_t n = strlen(s) + 1;
	char *d = sph_malloc(n, "string");
	memcpy(d, s, n);
	return d;
}
