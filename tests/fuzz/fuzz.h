/* fuzz.h: the entry points every harness in tests/fuzz/ defines (libFuzzer's interface), so
 * that one harness builds two ways: with clang -fsanitize=fuzzer, whose main() mutates inputs
 * (make fuzz), and with the project's compiler and fuzz_replay.c's main(), which replays the
 * seeds and the regression inputs of tests/fuzz/regressions/ in make test. docs/development.md
 * describes both. */
#ifndef SPH_FUZZ_H
#define SPH_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

/* Once, before the first input: set up what every input shares. Returns 0. */
int LLVMFuzzerInitialize(int *argc, char ***argv);

/* One input. Returns 0; a bug found is an abort() (or a sanitizer's report), never a return
 * value. Must leave nothing allocated or open behind (libFuzzer's -detect_leaks). */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A harness's own check failed: print `what` and abort, so that libFuzzer keeps the input. */
static inline _Noreturn void fuzz_fail(const char *what)
{
	fprintf(stderr, "fuzz: %s\n", what);
	fflush(stderr);
	abort();
}

#endif
