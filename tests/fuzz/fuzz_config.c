/* fuzz_config.c: the YAML config loader with --set overrides, as main.c calls it.
 *
 * Input: YAML text. Its leading lines of the form `#set KEY=VALUE` (YAML comments, so that
 * every config file is a seed as it is) are also passed as --set overrides, in order. The
 * text goes to config_load_string (config_load on a file's content: the same parser,
 * override and validation stages). On top of "no crash, no sanitizer report, no leak", a
 * config that loads must survive the round trip sph-run relies on for restarts: its resolved
 * YAML (config.resolved.yaml, /Config of every file) loads again to the same values of every
 * key (config_diff), and resolves to the same text. */
#include <string.h>

#include "config.h"
#include "fuzz.h"
#include "log.h"

/* At most this many overrides (main.c has no limit; more add no new code paths). */
#define FUZZ_MAX_SETS 16

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc;
	(void)argv;
	log_quiet = 1;
	return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	/* NUL-terminated copies: the text, and one of it cut into override lines */
	char *text = malloc(size + 1), *lines = malloc(size + 1);
	struct config *cfg = malloc(sizeof *cfg), *again = malloc(sizeof *again);
	if (!text || !lines || !cfg || !again)
		fuzz_fail("out of memory");
	memcpy(text, data, size);
	text[size] = '\0';
	memcpy(lines, text, size + 1);
	struct config_override over[FUZZ_MAX_SETS];
	int n_over = 0;
	for (char *line = lines; n_over < FUZZ_MAX_SETS && strncmp(line, "#set ", 5) == 0;) {
		char *end = strchr(line, '\n');
		over[n_over++].text = line + 5;
		if (!end)
			break;
		*end = '\0';
		line = end + 1;
	}
	if (config_load_string(cfg, "fuzz.yaml", text, over, n_over) == 0) {
		char *yaml = config_resolved_yaml(cfg);
		if (config_load_string(again, "fuzz.yaml:resolved", yaml, NULL, 0) != 0)
			fuzz_fail("the resolved YAML of a valid config does not load");
		char keys[4][128];
		if (config_diff(cfg, again, 0, keys, 4) != 0) {
			fprintf(stderr, "fuzz: key %s differs after the round trip\n", keys[0]);
			fuzz_fail("the resolved YAML loads to another config");
		}
		char *yaml2 = config_resolved_yaml(again);
		if (strcmp(yaml, yaml2) != 0)
			fuzz_fail("the resolved YAML of the resolved YAML differs");
		free(yaml2);
		free(yaml);
	}
	free(again);
	free(cfg);
	free(lines);
	free(text);
	return 0;
}
