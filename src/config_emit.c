/* config_emit.c: the config written back as text: the resolved YAML (every key, defaults filled
 * in, which config_load reads back to the same values) and the Markdown reference of every key
 * (docs/config.md), both walked from the schema tables. */
#include "config_internal.h"

#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------- */
/* Writing: resolved YAML and the Markdown reference                                        */
/* ---------------------------------------------------------------------------------------- */

struct sbuf {
	char *s;
	size_t len, cap;
};

static void sbuf_printf(struct sbuf *b, const char *fmt, ...) SPH_PRINTF(2, 3);

static void sbuf_printf(struct sbuf *b, const char *fmt, ...)
{
	va_list ap, ap2;
	va_start(ap, fmt);
	va_copy(ap2, ap);
	int n = vsnprintf(NULL, 0, fmt, ap);
	va_end(ap);
	SPH_ASSERT(n >= 0);
	if (b->len + (size_t)n + 1 > b->cap) {
		b->cap = (b->len + (size_t)n + 1) * 2;
		b->s = sph_realloc(b->s, b->cap, "config text");
	}
	vsnprintf(b->s + b->len, b->cap - b->len, fmt, ap2);
	va_end(ap2);
	b->len += (size_t)n;
}

/* `v` as "%.17g" writes it, so that it reads back exactly, but without the noise digits:
 * the fewest significant digits that still read back as `v` ("0.1", not
 * "0.10000000000000001"), and an exponent only where "%.17g" has one ("1000", not "1e+03"). */
void config_fmt_double(char *buf, size_t size, double v)
{
	char full[32];
	snprintf(full, sizeof(full), "%.17g", v);
	bool exp = strchr(full, 'e') != NULL;
	for (int prec = 1; prec < 17; prec++) {
		snprintf(buf, size, "%.*g", prec, v);
		if (strtod(buf, NULL) == v && (strchr(buf, 'e') != NULL) == exp)
			return;
	}
	snprintf(buf, size, "%s", full);
}

/* A complete config, shown at the top of the reference (and loaded by the tests). */
static const char config_example[] = "dimension: 2\n"
				     "domain:\n"
				     "  min: [-0.06, -0.06]\n"
				     "  max: [4.06, 3]\n"
				     "particles:\n"
				     "  spacing: 0.02\n"
				     "physics:\n"
				     "  eos:\n"
				     "    type: tait\n"
				     "    sound_speed: 40\n"
				     "  viscosity:\n"
				     "    mu: 0.05\n"
				     "time:\n"
				     "  end: 2.0\n"
				     "output:\n"
				     "  snapshot_interval: 0.02\n"
				     "blocks:\n"
				     "  - name: column\n"
				     "    kind: fluid\n"
				     "    shape: box\n"
				     "    min: [0, 0]\n"
				     "    max: [1, 2]\n"
				     "  - name: floor\n"
				     "    kind: solid\n"
				     "    shape: box\n"
				     "    min: [-0.06, -0.06]\n"
				     "    max: [4.06, 0]\n"
				     "  - name: drop\n"
				     "    kind: fluid\n"
				     "    shape: sphere\n"
				     "    center: [3, 2]\n"
				     "    radius: 0.25\n"
				     "    velocity: [0, -1]\n";

static void emit_string(struct sbuf *b, const char *s)
{
	sbuf_printf(b, "\"");
	for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
		if (*p == '"' || *p == '\\')
			sbuf_printf(b, "\\%c", *p);
		else if (*p < 0x20 || *p == 0x7f)
			sbuf_printf(b, "\\x%02x", *p);
		else
			sbuf_printf(b, "%c", *p);
	}
	sbuf_printf(b, "\"");
}

static void emit_value(struct sbuf *b, const struct cfg_entry *e, const void *field, int dim)
{
	char x[32];
	switch (e->type) {
	case CFG_DOUBLE:
		config_fmt_double(x, sizeof(x), *(const double *)field);
		sbuf_printf(b, "%s", x);
		break;
	case CFG_INT:
		sbuf_printf(b, "%d", *(const int *)field);
		break;
	case CFG_BOOL:
		sbuf_printf(b, "%s", *(const int *)field ? "true" : "false");
		break;
	case CFG_ENUM: {
		int v = *(const int *)field, n = 0;
		while (e->choices[n])
			n++;
		SPH_ASSERT(v >= 0 && v < n);
		sbuf_printf(b, "%s", v >= 0 && v < n ? e->choices[v] : "?");
		break;
	}
	case CFG_STRING:
		emit_string(b, field);
		break;
	case CFG_VECTOR: {
		const double *v = field;
		sbuf_printf(b, "[");
		for (int i = 0; i < dim; i++) {
			config_fmt_double(x, sizeof(x), v[i]);
			sbuf_printf(b, "%s%s", i ? ", " : "", x);
		}
		sbuf_printf(b, "]");
		break;
	}
	case CFG_NAMES: {
		const struct config_names *names = field;
		sbuf_printf(b, "[");
		for (int i = 0; i < names->n; i++) {
			sbuf_printf(b, "%s", i ? ", " : "");
			emit_string(b, names->name[i]);
		}
		sbuf_printf(b, "]");
		break;
	}
	case CFG_POINTS: {
		const struct config_polygon *pg = field;
		sbuf_printf(b, "[");
		for (int i = 0; i < pg->n; i++) {
			config_fmt_double(x, sizeof(x), pg->xy[i][0]);
			sbuf_printf(b, "%s[%s, ", i ? ", " : "", x);
			config_fmt_double(x, sizeof(x), pg->xy[i][1]);
			sbuf_printf(b, "%s]", x);
		}
		sbuf_printf(b, "]");
		break;
	}
	}
}

/* Number of leading dotted components that `a` and `b` (each `na`, `nb` bytes) share. */
static int common_components(const char *a, size_t na, const char *b, size_t nb)
{
	int n = 0;
	size_t i = 0;
	for (;;) {
		size_t la = strcspn(a + i, "."), lb = strcspn(b + i, ".");
		if (i + la > na)
			la = na - i;
		if (i + lb > nb)
			lb = nb - i;
		if (i >= na || i >= nb || la != lb || memcmp(a + i, b + i, la) != 0)
			return n;
		n++;
		i += la + 1;
	}
}

/* Whether item key `e` of the item at `item` is written: a gated key (cfg_entry.gate) only
 * where it applies. */
static bool item_key_emitted(const struct cfg_entry *e, const char *item, int dim)
{
	return cfg_gate_open(e, item) && (!(e->flags & CFG_3D_ONLY) || dim == 3);
}

/* The lists whose key is right below section `parent` ("" for the top level), each item a
 * block sequence entry of its keys (a block's keys of its shape only). */
static void emit_lists(struct sbuf *b, const struct config *cfg, const char *parent, int dim)
{
	const size_t plen = strlen(parent);
	const int depth = plen ? 1 : 0;
	for (int l = 0; l < CFG_N_LISTS; l++) {
		const struct cfg_list *L = &config_lists[l];
		const char *leaf = strrchr(L->key, '.');
		if (plen ? !leaf || (size_t)(leaf - L->key) != plen ||
				    memcmp(L->key, parent, plen) != 0
			 : leaf != NULL)
			continue;
		leaf = leaf ? leaf + 1 : L->key;
		int n;
		memcpy(&n, (const char *)cfg + L->count, sizeof n);
		sbuf_printf(b, "%*s%s:%s\n", 2 * depth, "", leaf, n ? "" : " []");
		for (int i = 0; i < n; i++) {
			const char *item = (const char *)cfg + L->items + (size_t)i * L->item_size;
			int shape = -1;
			if (L->selector != SIZE_MAX)
				memcpy(&shape, item + L->selector, sizeof shape);
			bool first = true;
			const struct cfg_entry *prev = NULL; /* the last key written */
			for (size_t j = 0; j < L->n_entries; j++) {
				const struct cfg_entry *e = &L->entries[j];
				unsigned need = e->flags & CFG_SHAPES;
				if (need && !(shape >= 0 && (need & config_shape_flag(shape))))
					continue;
				if (!item_key_emitted(e, item, dim))
					continue;
				/* a dotted key: in its sub-mapping, whose header comes first */
				const char *dot = strchr(e->key, '.');
				const size_t sub = dot ? (size_t)(dot - e->key) : 0;
				if (sub && !(prev && strncmp(prev->key, e->key, sub + 1) == 0)) {
					sbuf_printf(b, "%*s  %s %.*s:\n", 2 * depth, "",
						    first ? "-" : " ", (int)sub, e->key);
					first = false;
				}
				prev = e;
				sbuf_printf(b, "%*s  %s %s: ", 2 * depth + (sub ? 2 : 0), "",
					    first ? "-" : " ", sub ? e->key + sub + 1 : e->key);
				emit_value(b, e, item + e->offset, dim);
				sbuf_printf(b, "\n");
				first = false;
			}
		}
	}
}

char *config_resolved_yaml(const struct config *cfg)
{
	struct sbuf b = { 0 };
	int dim = cfg->dimension;
	SPH_ASSERT(dim >= 2 && dim <= 3);
	if (dim < 1 || dim > 3)
		dim = 3;

	/* No file name in the text: the same scene gives the same text (and so bitwise the same
	 * snapshots) wherever its file lives, and a restart's text equals the original's. */
	sbuf_printf(&b, "# sph-run resolved config: every key, defaults filled in\n");

	/* The mapping headers already written are the components of `open`. */
	const char *open = "";
	size_t open_len = 0;
	for (size_t s = 0; s < config_n_sections; s++) {
		for (size_t i = 0; i < config_sections[s].n_entries; i++) {
			const struct cfg_entry *e = &config_sections[s].entries[i];
			const char *leaf = strrchr(e->key, '.');
			size_t plen = leaf ? (size_t)(leaf - e->key) : 0;
			leaf = leaf ? leaf + 1 : e->key;
			int keep = common_components(open, open_len, e->key, plen);
			int depth = 0;
			for (size_t j = 0; j < plen; j += strcspn(e->key + j, ".") + 1) {
				size_t clen = strcspn(e->key + j, ".");
				if (depth >= keep)
					sbuf_printf(&b, "%*s%.*s:\n", 2 * depth, "", (int)clen,
						    e->key + j);
				depth++;
			}
			open = e->key;
			open_len = plen;
			sbuf_printf(&b, "%*s%s: ", 2 * depth, "", leaf);
			emit_value(&b, e, (const char *)cfg + e->offset, dim);
			sbuf_printf(&b, "\n");
		}
		if (*config_sections[s].name)
			emit_lists(&b, cfg, config_sections[s].name, dim);
	}

	emit_lists(&b, cfg, "", dim);
	return b.s;
}

static void md_type(struct sbuf *b, const struct cfg_entry *e)
{
	switch (e->type) {
	case CFG_DOUBLE:
		sbuf_printf(b, "number");
		break;
	case CFG_INT:
		sbuf_printf(b, "integer");
		break;
	case CFG_BOOL:
		sbuf_printf(b, "bool");
		break;
	case CFG_ENUM:
		sbuf_printf(b, "one of");
		for (int i = 0; e->choices[i]; i++)
			sbuf_printf(b, "%s `%s`", i ? "," : "", e->choices[i]);
		break;
	case CFG_STRING:
		sbuf_printf(b, "string (at most %zu characters)", e->size - 1);
		break;
	case CFG_VECTOR:
		sbuf_printf(b, "list of `dimension` numbers");
		break;
	case CFG_POINTS:
		sbuf_printf(b, "list of 3 to %d `[x, y]` points", CONFIG_MAX_VERTICES);
		break;
	case CFG_NAMES:
		sbuf_printf(b, "list of at most %d block names", CONFIG_MAX_SUBTRACT);
		break;
	}
}

static void md_default(struct sbuf *b, const struct cfg_entry *e, const struct cfg_entry *table,
		       size_t n)
{
	unsigned need = e->flags & CFG_SHAPES;
	const struct cfg_entry *g = cfg_gate_entry(table, n, e); /* the enum that gates e */
	if (g) {
		sbuf_printf(b, "%s for", e->flags & CFG_REQUIRED ? "required" : "applies");
		const char *sep = " ";
		for (int v = 0; g->choices[v]; v++)
			if ((e->gate_mask >> v) & 1u) {
				sbuf_printf(b, "%s`%s: %s`", sep, g->key, g->choices[v]);
				sep = ", ";
			}
		if (e->flags & CFG_3D_ONLY)
			sbuf_printf(b, " in 3D");
		if (!(e->flags & CFG_REQUIRED))
			sbuf_printf(b, "; default `%s`", e->def);
	} else if (need) {
		sbuf_printf(b, "%s", e->def ? "applies to" : "required for");
		const char *sep = " ";
		for (int s = 0; config_shape_names[s]; s++)
			if (need & config_shape_flag(s)) {
				sbuf_printf(b, "%s`%s`", sep, config_shape_names[s]);
				sep = ", ";
			}
		if (e->def)
			sbuf_printf(b, "; default `%s`%s", e->def,
				    e->type == CFG_VECTOR ? " on every axis" : "");
	} else if (e->flags & CFG_REQUIRED)
		sbuf_printf(b, "required");
	else if (e->def_doc)
		sbuf_printf(b, "%s", e->def_doc);
	else if (e->type == CFG_VECTOR && (e->flags & CFG_DEF_LAST_AXIS))
		sbuf_printf(b, "`%s` on the last axis (y in 2D, z in 3D), 0 on the others", e->def);
	else if (e->type == CFG_VECTOR)
		sbuf_printf(b, "`%s` on every axis", e->def);
	else
		sbuf_printf(b, "`%s`", e->def);
}

static void md_table(struct sbuf *b, const struct cfg_entry *entries, size_t n, const char *prefix)
{
	sbuf_printf(b, "| key | type | default | bounds | units | on restart | description |\n");
	sbuf_printf(b, "|---|---|---|---|---|---|---|\n");
	for (size_t i = 0; i < n; i++) {
		const struct cfg_entry *e = &entries[i];
		char bounds[96];
		config_bounds_text(e, bounds, sizeof(bounds));
		const char *bt = strncmp(bounds, "in ", 3) == 0 ? bounds + 3 : bounds;
		sbuf_printf(b, "| `%s%s` | ", prefix, e->key);
		md_type(b, e);
		sbuf_printf(b, " | ");
		md_default(b, e, entries, n);
		sbuf_printf(b, " | %s | %s | %s | %s |\n", *bt ? bt : "", e->units ? e->units : "",
			    e->flags & CFG_RESTARTABLE ? "may change" : "fixed", e->doc);
	}
	sbuf_printf(b, "\n");
}

char *config_reference_markdown(void)
{
	struct sbuf b = { 0 };
	sbuf_printf(
		&b,
		"# sph-run configuration reference\n"
		"\n"
		"<!-- Generated by `sph-run --config-reference` (`make docs`) from the schema "
		"tables in src/config_schema.c. Do not edit by hand. -->\n"
		"\n"
		"A run is described by one YAML file: a few top-level sections of keys and a "
		"list of particle blocks. SI units throughout. Every key below is checked: an "
		"unknown or misspelt key is an error, never silently ignored. Keys without a "
		"default are required. A complete example (a 2D dam break with a falling "
		"drop):\n"
		"\n"
		"```yaml\n%s```\n"
		"\n"
		"Vectors are flow lists with exactly `dimension` components (`[x, y]` in 2D, "
		"`[x, y, z]` in 3D). Booleans are `true`/`false`, `yes`/`no` or `on`/`off`. "
		"Numbers must be finite (`nan`, `inf` and trailing garbage such as `1.0abc` are "
		"rejected). Bounds are written `> 0`, `>= 0`, or as intervals such as `(0, 1]` "
		"(a parenthesis excludes the end, a bracket includes it).\n"
		"\n"
		"## Overrides: `--set`\n"
		"\n"
		"`sph-run --set KEY=VALUE config.yaml` changes one key before validation; it "
		"may be repeated. KEY is a dotted path (`time.end`, `physics.eos.type`); an "
		"integer component indexes a list (`blocks.0.radius`, `output.gauges.1.point`; the "
		"index one past the end appends an item). VALUE is YAML: a scalar or a flow list, "
		"e.g. "
		"`--set time.end=0.5`, `--set domain.max=[4,3]`, `--set physics.eos.type=linear`. "
		"Missing sections are created. Overrides are validated exactly like the file.\n"
		"\n"
		"## Errors\n"
		"\n"
		"Every problem is reported at once, sorted by position, one per line, and "
		"nothing is run or written:\n"
		"\n"
		"```\n"
		"config.yaml:7:5: error: unknown key 'sound_sped' in 'physics.eos' (did you mean "
		"'sound_speed'?)\n"
		"config.yaml:12:8: error: time.end must be > 0, got -1\n"
		"--set time.dt=abc: error: time.dt: expected a number, got 'abc'\n"
		"```\n"
		"\n"
		"Line and column point at the offending key (unknown, duplicate or inapplicable "
		"keys), at the offending value (wrong type, out of range), or at the mapping "
		"that lacks a required key. A YAML syntax error is reported alone. Problems "
		"that do not stop the run (a solid block thinner than the kernel support) are "
		"printed as `warning:` instead.\n"
		"\n"
		"The checks between keys: `domain.max` > `domain.min` on every axis; "
		"`particles.spacing` no larger than the smallest domain extent; each block "
		"inside the domain, a box with `max` > `min`, and at least one lattice spacing "
		"thick; at least one fluid block; at most %d blocks; each gauge's point inside the "
		"domain (a height gauge's below its top), its name unique and fit for a CSV "
		"header.\n"
		"\n"
		"## Restart\n"
		"\n"
		"`sph-run --restart FILE.h5` continues a run from a checkpoint with the config "
		"stored in it. Given a config as well "
		"(`sph-run --restart FILE.h5 CONFIG.yaml`), only the keys marked *may change* "
		"in the column \"on restart\" below may differ from the stored config (the end "
		"time, the output and checkpoint settings, the "
		"wall-time limit); any other difference is an error that lists each changed "
		"key, since the restarted run would not continue the same simulation.\n"
		"\n",
		config_example, CONFIG_MAX_BLOCKS);

	for (size_t s = 0; s < config_n_sections; s++) {
		sbuf_printf(&b, "## %s\n\n", config_sections[s].title);
		if (*config_sections[s].doc)
			sbuf_printf(&b, "%s\n\n", config_sections[s].doc);
		md_table(&b, config_sections[s].entries, config_sections[s].n_entries, "");
	}
	for (int l = 0; l < CFG_N_LISTS; l++) {
		const struct cfg_list *L = &config_lists[l];
		char prefix[96];
		snprintf(prefix, sizeof prefix, "%s.<i>.", L->key);
		sbuf_printf(&b, "## %s\n\n%s\n\n", L->title, L->doc);
		md_table(&b, L->entries, L->n_entries, prefix);
	}
	b.s[--b.len] = '\0'; /* one newline at the end */
	return b.s;
}
