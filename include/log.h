/* log.h: messages, fatal errors and the process exit codes of sph-run.
 *
 * Three kinds of error (see ../shared/STYLE.md): user input is collected and reported as
 * file:line:col by config.c; environment errors (I/O, memory, HDF5) name the object and the
 * cause; broken invariants trip SPH_ASSERT, which compiles away unless SPH_DEBUG is defined. */
#ifndef SPH_LOG_H
#define SPH_LOG_H

#include <stdio.h>
#include <stdlib.h>

/* Exit codes, documented in `sph-run --help` and docs/batch.md. */
enum sph_exit {
	SPH_EXIT_OK = 0,
	SPH_EXIT_INTERNAL = 1,     /* a bug: broken invariant */
	SPH_EXIT_USAGE = 2,        /* bad command line or config: nothing was run or written */
	SPH_EXIT_IO = 3,           /* file system or HDF5 failure */
	SPH_EXIT_NUMERICAL = 4,    /* NaN/Inf or state outside sane bounds */
	SPH_EXIT_CHECKPOINTED = 5, /* stopped early (signal, wall-time limit) with a checkpoint:
	                              resubmit with --restart latest */
};

/* Below this many items a loop runs on one thread: a parallel region costs more than it saves
 * there, and on a loaded machine its barrier can cost far more. Results do not depend on it. */
#define SPH_OMP_MIN_ITEMS 4096

#define SPH_PRINTF(fmt, args) __attribute__((format(printf, fmt, args)))

/* Global verbosity is the one piece of process state outside the run object: it belongs to
 * the terminal, not to the simulation. */
extern int log_quiet;

void log_info(const char *fmt, ...) SPH_PRINTF(1, 2);
void log_warn(const char *fmt, ...) SPH_PRINTF(1, 2);
void log_error(const char *fmt, ...) SPH_PRINTF(1, 2);
/* Print "sph-run: error: ..." and exit with `code`. */
_Noreturn void log_fatal(int code, const char *fmt, ...) SPH_PRINTF(2, 3);
/* Format a problem into err (size bytes) for the caller to report, and return -1: the
 * failure return of a reader that says what went wrong. */
int log_fail(char *err, size_t size, const char *fmt, ...) SPH_PRINTF(3, 4);

/* Allocation that never returns NULL: out of memory is an environment error. */
void *sph_malloc(size_t n, const char *what);
void *sph_calloc(size_t n, size_t size, const char *what);
void *sph_realloc(void *p, size_t n, const char *what);
char *sph_strdup(const char *s);

#ifdef SPH_DEBUG
#define SPH_ASSERT(c)                                                                              \
	do {                                                                                       \
		if (!(c))                                                                          \
			log_fatal(SPH_EXIT_INTERNAL, "%s:%d: assertion failed: %s", __FILE__,      \
				  __LINE__, #c);                                                   \
	} while (0)
#else
#define SPH_ASSERT(c) ((void)0)
#endif

#endif
