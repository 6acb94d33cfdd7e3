/* config.c: the YAML config loader, its validator, the resolved-config writer and the
 * reference generator.
 *
 * Three stages, kept apart:
 *  1. libyaml's event API builds a small node tree (scalar / sequence / mapping) in which every
 *     node remembers where it came from: a line and column of the file, or the --set override
 *     that made it.
 *  2. --set overrides are grafted onto that tree, so they meet exactly the same validator.
 *  3. The tree is checked against the schema tables (one per section, one for a block)
 *     and each value is stored through its entry's offset into struct config. Every problem is
 *     collected, sorted by position and printed at the end; nothing stops at the first one.
 * The resolved YAML, the Markdown reference and config_diff walk the same tables, so a key
 * added to a table is parsed, validated, defaulted, written back, documented and compared on
 * restart with no other change. config_load_string runs the same stages on text held in
 * memory (the resolved config stored in a checkpoint).
 *
 * The module is one file per part, sharing the declarations of config_internal.h:
 *  config.c         the loader's context and its diagnostics, config_load, config_diff;
 *  config_schema.c  the schema tables and the defaults computed from the rest of the config;
 *  config_yaml.c    the node tree, built with libyaml (stage 1), and the overrides (stage 2);
 *  config_check.c   the check of every key and value against the tables (stage 3);
 *  config_scene.c   the checks between keys that follow it;
 *  config_emit.c    the resolved YAML and the Markdown reference.
 */
#include "config_internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------- */
/* Diagnostics                                                                               */
/* ---------------------------------------------------------------------------------------- */

static void diag_add(struct ctx *c, int origin, int line, int col, bool warning, const char *fmt,
		     va_list ap) SPH_PRINTF(6, 0);

static void diag_add(struct ctx *c, int origin, int line, int col, bool warning, const char *fmt,
		     va_list ap)
{
	va_list ap2;
	va_copy(ap2, ap);
	int n = vsnprintf(NULL, 0, fmt, ap);
	SPH_ASSERT(n >= 0);
	char *msg = sph_malloc((size_t)n + 1, "config message");
	vsnprintf(msg, (size_t)n + 1, fmt, ap2);
	va_end(ap2);
	if (c->n_diags == c->cap_diags) {
		c->cap_diags = c->cap_diags ? 2 * c->cap_diags : 16;
		c->diags = sph_realloc(c->diags, (size_t)c->cap_diags * sizeof(*c->diags),
				       "config messages");
	}
	c->diags[c->n_diags] = (struct diag){ .origin = origin,
					      .line = line,
					      .col = col,
					      .seq = c->n_diags,
					      .warning = warning,
					      .msg = msg };
	c->n_diags++;
	if (!warning)
		c->n_errors++;
}

void config_error_origin(struct ctx *c, int origin, int line, int col, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	diag_add(c, origin, line, col, false, fmt, ap);
	va_end(ap);
}

void config_error_at(struct ctx *c, const struct cnode *at, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	diag_add(c, at->origin, at->line, at->col, false, fmt, ap);
	va_end(ap);
}

void config_warning_at(struct ctx *c, const struct cnode *at, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	diag_add(c, at->origin, at->line, at->col, true, fmt, ap);
	va_end(ap);
}

static int diag_cmp(const void *pa, const void *pb)
{
	const struct diag *a = pa, *b = pb;
	if (a->origin != b->origin)
		return a->origin < b->origin ? -1 : 1;
	if (a->line != b->line)
		return a->line < b->line ? -1 : 1;
	if (a->col != b->col)
		return a->col < b->col ? -1 : 1;
	return a->seq < b->seq ? -1 : a->seq > b->seq;
}

/* Prints the messages, file positions first in order, then the overrides in command-line
 * order. */
void config_diags_print(struct ctx *c)
{
	if (c->n_diags > 1)
		qsort(c->diags, (size_t)c->n_diags, sizeof(*c->diags), diag_cmp);
	for (int i = 0; i < c->n_diags; i++) {
		const struct diag *d = &c->diags[i];
		if (d->warning && c->errors_only)
			continue;
		const char *sev = d->warning ? "warning" : "error";
		if (d->origin > 0)
			fprintf(stderr, "--set %s: %s: %s\n", c->over[d->origin - 1].text, sev,
				d->msg);
		else if (d->line > 0)
			fprintf(stderr, "%s:%d:%d: %s: %s\n", c->path, d->line, d->col, sev,
				d->msg);
		else
			fprintf(stderr, "%s: %s: %s\n", c->path, sev, d->msg);
	}
	fflush(stderr);
}

void config_diags_free(struct ctx *c)
{
	for (int i = 0; i < c->n_diags; i++)
		free(c->diags[i].msg);
	free(c->diags);
}

void config_mark_ok(struct ctx *c, const void *field)
{
	size_t off = (size_t)((const char *)field - (const char *)c->cfg);
	SPH_ASSERT(off < sizeof(c->ok));
	c->ok[off] = 1;
}

bool config_field_ok(const struct ctx *c, const void *field)
{
	return c->ok[(size_t)((const char *)field - (const char *)c->cfg)];
}

/* ---------------------------------------------------------------------------------------- */
/* config_load                                                                               */
/* ---------------------------------------------------------------------------------------- */

/* config_load and config_load_string: `text` NULL reads the file `path`. */
static int load_config(struct config *cfg, const char *path, const char *text,
		       const struct config_override *over, int n_over, bool errors_only)
{
	struct ctx *c = sph_calloc(1, sizeof(*c), "config loader");
	c->errors_only = errors_only;
	c->path = path;
	c->text = text;
	c->over = over;
	c->cfg = cfg;
	memset(cfg, 0, sizeof(*cfg));

	if (strlen(path) >= sizeof(cfg->path)) {
		config_error_origin(c, 0, 0, 0, "the %s is too long (at most %zu characters)",
				    text ? "name" : "path", sizeof(cfg->path) - 1);
		goto out_print;
	}
	memcpy(cfg->path, path, strlen(path));

	bool failed;
	c->root = config_parse_file(c, &failed);
	if (failed)
		goto out_print;
	if (!c->root)
		c->root = config_node_new(CNODE_MAPPING, 0, 1, 1);
	if (c->root->type != CNODE_MAPPING) {
		char d[80];
		config_error_at(c, c->root, "expected a mapping of keys at the top level, got %s",
				config_node_describe(c->root, d, sizeof(d)));
		goto out_print;
	}
	for (int k = 0; k < n_over; k++)
		config_override_apply(c, k);
	config_validate(c);

out_print:
	config_diags_print(c);
	int n_errors = c->n_errors;
	config_node_free(c->root);
	config_diags_free(c);
	free(c);
	return n_errors;
}

int config_load(struct config *cfg, const char *path, const struct config_override *over,
		int n_over)
{
	return load_config(cfg, path, NULL, over, n_over, false);
}

int config_load_string(struct config *cfg, const char *name, const char *text,
		       const struct config_override *over, int n_over)
{
	SPH_ASSERT(text);
	return load_config(cfg, name, text, over, n_over, false);
}

int config_load_string_quiet(struct config *cfg, const char *name, const char *text)
{
	SPH_ASSERT(text);
	return load_config(cfg, name, text, NULL, 0, true);
}

/* ---------------------------------------------------------------------------------------- */
/* config_diff                                                                               */
/* ---------------------------------------------------------------------------------------- */

static bool entry_equal(const struct cfg_entry *e, const void *fa, const void *fb)
{
	switch (e->type) {
	case CFG_DOUBLE:
	case CFG_VECTOR:
	case CFG_POINTS:
		/* bit patterns: 0 and -0 differ, and a restart is exact only with equal bits */
		return memcmp(fa, fb, e->size) == 0;
	case CFG_NAMES: /* unused entries are zero */
		return memcmp(fa, fb, e->size) == 0;
	case CFG_INT:
	case CFG_BOOL:
	case CFG_ENUM:
		return *(const int *)fa == *(const int *)fb;
	case CFG_STRING:
		return strncmp(fa, fb, e->size) == 0;
	}
	return false;
}

/* Counts one differing key, recording its name while there is room. */
static void diff_add(int *n, char (*keys)[128], int max_keys, const char *fmt, ...)
	SPH_PRINTF(4, 5);

static void diff_add(int *n, char (*keys)[128], int max_keys, const char *fmt, ...)
{
	if (*n < max_keys) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(keys[*n], sizeof(keys[*n]), fmt, ap);
		va_end(ap);
	}
	(*n)++;
}

int config_diff(const struct config *a, const struct config *b, int ignore_restartable,
		char (*keys)[128], int max_keys)
{
	int n = 0;
	SPH_ASSERT(keys || max_keys <= 0);
	for (size_t s = 0; s < config_n_sections; s++) {
		for (size_t i = 0; i < config_sections[s].n_entries; i++) {
			const struct cfg_entry *e = &config_sections[s].entries[i];
			if (ignore_restartable && (e->flags & CFG_RESTARTABLE))
				continue;
			const char *fa = (const char *)a + e->offset;
			const char *fb = (const char *)b + e->offset;
			if (!entry_equal(e, fa, fb))
				diff_add(&n, keys, max_keys, "%s", e->key);
		}
	}
	for (int l = 0; l < CFG_N_LISTS; l++) {
		const struct cfg_list *L = &config_lists[l];
		int na, nb;
		memcpy(&na, (const char *)a + L->count, sizeof na);
		memcpy(&nb, (const char *)b + L->count, sizeof nb);
		SPH_ASSERT(na >= 0 && na <= L->max && nb >= 0 && nb <= L->max);
		const int common = na < nb ? na : nb;
		for (int k = 0; k < common; k++) {
			const size_t at = L->items + (size_t)k * L->item_size;
			for (size_t j = 0; j < L->n_entries; j++) {
				const struct cfg_entry *e = &L->entries[j];
				if (ignore_restartable && (e->flags & CFG_RESTARTABLE))
					continue;
				if (!entry_equal(e, (const char *)a + at + e->offset,
						 (const char *)b + at + e->offset))
					diff_add(&n, keys, max_keys, "%s.%d.%s", L->key, k, e->key);
			}
		}
		if (na != nb)
			diff_add(&n, keys, max_keys, "%s", L->key);
	}
	return n;
}
