/* config_check.c: the validation of values. Every key of the tree is checked against the schema
 * tables (unknown, duplicate and misplaced keys, with a "did you mean" hint), read by its type
 * and bounds or given its default, and stored through its entry's offset into struct config;
 * then the block list is read the same way, and the checks between keys follow
 * (config_scene.c). */
#include "config_internal.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* ---------------------------------------------------------------------------------------- */
/* Small helpers                                                                             */
/* ---------------------------------------------------------------------------------------- */

/* Optimal-string-alignment distance (Levenshtein plus adjacent transpositions), or a large
 * number for strings too long to be worth a hint. */
static int edit_distance(const char *a, const char *b)
{
	enum { MAXLEN = 63 };
	size_t la = strlen(a), lb = strlen(b);
	if (la > MAXLEN || lb > MAXLEN)
		return 1000;
	int d[MAXLEN + 1][MAXLEN + 1];
	for (size_t i = 0; i <= la; i++)
		d[i][0] = (int)i;
	for (size_t j = 0; j <= lb; j++)
		d[0][j] = (int)j;
	for (size_t i = 1; i <= la; i++) {
		for (size_t j = 1; j <= lb; j++) {
			int cost = tolower((unsigned char)a[i - 1]) !=
				   tolower((unsigned char)b[j - 1]);
			int best = d[i - 1][j] + 1;
			if (d[i][j - 1] + 1 < best)
				best = d[i][j - 1] + 1;
			if (d[i - 1][j - 1] + cost < best)
				best = d[i - 1][j - 1] + cost;
			if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
			    d[i - 2][j - 2] + 1 < best)
				best = d[i - 2][j - 2] + 1;
			d[i][j] = best;
		}
	}
	return d[la][lb];
}

/* Keeps the closest candidate within hint range: at most 2 edits, and fewer edits than the
 * candidate has characters (so "xy" does not suggest "mu"). */
struct hint {
	const char *best;
	size_t best_len;
	int best_d;
};

static void hint_consider(struct hint *h, const char *word, const char *cand, size_t cand_len)
{
	char buf[64];
	if (cand_len >= sizeof(buf))
		return;
	memcpy(buf, cand, cand_len);
	buf[cand_len] = '\0';
	int d = edit_distance(word, buf);
	if (d > 2 || (size_t)d >= cand_len || (h->best && d >= h->best_d))
		return;
	h->best = cand;
	h->best_len = cand_len;
	h->best_d = d;
}

/* " (did you mean 'x'?)" or "". */
static const char *hint_text(const struct hint *h, char *buf, size_t size)
{
	if (!h->best)
		return "";
	snprintf(buf, size, " (did you mean '%.*s'?)", (int)h->best_len, h->best);
	return buf;
}

static bool parse_double(const char *s, size_t len, double *out)
{
	if (len == 0 || isspace((unsigned char)s[0]))
		return false;
	char *end;
	errno = 0;
	double v = strtod(s, &end);
	if (end != s + len || !isfinite(v))
		return false;
	*out = v;
	return true;
}

static bool parse_int(const char *s, size_t len, int *out)
{
	if (len == 0 || isspace((unsigned char)s[0]))
		return false;
	char *end;
	errno = 0;
	long v = strtol(s, &end, 10);
	if (end != s + len || errno == ERANGE || v < INT32_MIN || v > INT32_MAX)
		return false;
	*out = (int)v;
	return true;
}

static bool parse_bool(const char *s, size_t len, int *out)
{
	static const char *const yes[] = { "true", "yes", "on" };
	static const char *const no[] = { "false", "no", "off" };
	for (size_t i = 0; i < N_OF(yes); i++) {
		if (len == strlen(yes[i]) && strncasecmp(s, yes[i], len) == 0) {
			*out = 1;
			return true;
		}
		if (len == strlen(no[i]) && strncasecmp(s, no[i], len) == 0) {
			*out = 0;
			return true;
		}
	}
	return false;
}

static int enum_index(const char *const *choices, const char *s, size_t len)
{
	for (int i = 0; choices[i]; i++)
		if (strlen(choices[i]) == len && memcmp(choices[i], s, len) == 0)
			return i;
	return -1;
}

/* ---------------------------------------------------------------------------------------- */
/* Validation                                                                                */
/* ---------------------------------------------------------------------------------------- */

void config_bounds_text(const struct cfg_entry *e, char *buf, size_t size)
{
	char lo[32], hi[32];
	config_fmt_double(lo, sizeof(lo), e->min);
	config_fmt_double(hi, sizeof(hi), e->max);
	bool has_lo = e->flags & (CFG_GT | CFG_GE), has_hi = e->flags & (CFG_LT | CFG_LE);
	if (has_lo && has_hi)
		snprintf(buf, size, "in %c%s, %s%c", e->flags & CFG_GT ? '(' : '[', lo, hi,
			 e->flags & CFG_LT ? ')' : ']');
	else if (has_lo)
		snprintf(buf, size, "%s %s", e->flags & CFG_GT ? ">" : ">=", lo);
	else if (has_hi)
		snprintf(buf, size, "%s %s", e->flags & CFG_LT ? "<" : "<=", hi);
	else
		buf[0] = '\0';
}

static bool in_bounds(const struct cfg_entry *e, double v)
{
	if ((e->flags & CFG_GT) && !(v > e->min))
		return false;
	if ((e->flags & CFG_GE) && !(v >= e->min))
		return false;
	if ((e->flags & CFG_LT) && !(v < e->max))
		return false;
	if ((e->flags & CFG_LE) && !(v <= e->max))
		return false;
	return true;
}

static int check_bounds(struct ctx *c, const struct cfg_entry *e, const char *key,
			const struct cnode *n, double v)
{
	if (in_bounds(e, v))
		return 0;
	char b[96], t[64];
	config_bounds_text(e, b, sizeof(b));
	config_error_at(c, n, "%s must be %s, got %s", key, b, config_node_text(n, t, sizeof(t)));
	return -1;
}

static int read_number(struct ctx *c, const struct cfg_entry *e, const char *key,
		       const struct cnode *n, double *out)
{
	char d[80];
	if (n->type != CNODE_SCALAR || config_node_is_null(n) ||
	    !parse_double(n->text, n->len, out)) {
		config_error_at(c, n, "%s: expected a number, got %s", key,
				config_node_describe(n, d, sizeof(d)));
		return -1;
	}
	return check_bounds(c, e, key, n, *out);
}

static int read_vector(struct ctx *c, const struct cfg_entry *e, const char *key,
		       const struct cnode *n, double *out)
{
	char d[80];
	if (n->type != CNODE_SEQUENCE || (c->dim ? n->n != c->dim : (n->n < 2 || n->n > 3))) {
		char want[32];
		if (c->dim)
			snprintf(want, sizeof(want), "%d", c->dim);
		else
			snprintf(want, sizeof(want), "2 or 3");
		if (n->type == CNODE_SEQUENCE)
			snprintf(d, sizeof(d), "a list of %d", n->n);
		else
			config_node_describe(n, d, sizeof(d));
		config_error_at(c, n, "%s: expected a list of %s numbers, got %s", key, want, d);
		return -1;
	}
	double v[3] = { 0, 0, 0 };
	int bad = 0;
	for (int i = 0; i < n->n; i++) {
		char ikey[200];
		snprintf(ikey, sizeof(ikey), "%s[%d]", key, i);
		if (read_number(c, e, ikey, n->items[i], &v[i]))
			bad = -1;
	}
	if (!bad)
		memcpy(out, v, sizeof(v));
	return bad;
}

/* What node `n` is, for a message about a list: "a list of N", or config_node_describe's. */
static const char *describe_list(const struct cnode *n, char *buf, size_t size)
{
	if (n->type != CNODE_SEQUENCE)
		return config_node_describe(n, buf, size);
	snprintf(buf, size, "a list of %d", n->n);
	return buf;
}

/* A list of [x, y] points (CFG_POINTS) into a struct config_polygon. */
static int read_points(struct ctx *c, const struct cfg_entry *e, const char *key,
		       const struct cnode *n, struct config_polygon *out)
{
	char d[80];
	if (n->type != CNODE_SEQUENCE || n->n < 3 || n->n > CONFIG_MAX_VERTICES) {
		config_error_at(c, n, "%s: expected a list of 3 to %d [x, y] points, got %s", key,
				CONFIG_MAX_VERTICES, describe_list(n, d, sizeof(d)));
		return -1;
	}
	struct config_polygon *pg = sph_calloc(1, sizeof *pg, "polygon");
	int bad = 0;
	for (int i = 0; i < n->n; i++) {
		const struct cnode *p = n->items[i];
		char ikey[200];
		snprintf(ikey, sizeof(ikey), "%s[%d]", key, i);
		if (p->type != CNODE_SEQUENCE || p->n != 2) {
			config_error_at(c, p, "%s: expected a point [x, y], got %s", ikey,
					describe_list(p, d, sizeof(d)));
			bad = -1;
			continue;
		}
		for (int j = 0; j < 2; j++) {
			char jkey[220];
			snprintf(jkey, sizeof(jkey), "%s[%d]", ikey, j);
			if (read_number(c, e, jkey, p->items[j], &pg->xy[i][j]))
				bad = -1;
		}
	}
	pg->n = n->n;
	if (!bad)
		memcpy(out, pg, sizeof *pg);
	free(pg);
	return bad;
}

/* A list of names (CFG_NAMES): 0 to CONFIG_MAX_SUBTRACT non-empty strings, each shorter
 * than CONFIG_NAME_LEN, none twice. */
static int read_names(struct ctx *c, const char *key, const struct cnode *n,
		      struct config_names *out)
{
	char d[80];
	if (n->type != CNODE_SEQUENCE || n->n > CONFIG_MAX_SUBTRACT) {
		config_error_at(c, n, "%s: expected a list of at most %d block names, got %s", key,
				CONFIG_MAX_SUBTRACT, describe_list(n, d, sizeof(d)));
		return -1;
	}
	struct config_names names;
	memset(&names, 0, sizeof names);
	int bad = 0;
	for (int i = 0; i < n->n; i++) {
		const struct cnode *s = n->items[i];
		if (s->type != CNODE_SCALAR || config_node_is_null(s) || s->len == 0 ||
		    s->len >= CONFIG_NAME_LEN || strlen(s->text) != s->len) {
			config_error_at(c, s, "%s[%d]: expected a block name, got %s", key, i,
					config_node_describe(s, d, sizeof(d)));
			bad = -1;
			continue;
		}
		for (int j = 0; j < i; j++)
			if (strcmp(names.name[j], s->text) == 0) {
				config_error_at(c, s, "%s[%d]: '%s' twice", key, i, s->text);
				bad = -1;
			}
		memcpy(names.name[i], s->text, s->len);
	}
	names.n = n->n;
	if (!bad)
		memcpy(out, &names, sizeof names);
	return bad;
}

/* Reads node `n` as entry `e` (full key `key`) into `field`. Returns 0, or -1 after reporting
 * why not; the field is written only when the value is valid. */
static int entry_read(struct ctx *c, const struct cfg_entry *e, const char *key,
		      const struct cnode *n, void *field)
{
	char d[80], h[96];
	bool scalar = n->type == CNODE_SCALAR && !config_node_is_null(n);

	switch (e->type) {
	case CFG_DOUBLE: {
		double v;
		if (read_number(c, e, key, n, &v))
			return -1;
		*(double *)field = v;
		return 0;
	}
	case CFG_INT: {
		int v;
		if (!scalar || !parse_int(n->text, n->len, &v)) {
			config_error_at(c, n, "%s: expected an integer, got %s", key,
					config_node_describe(n, d, sizeof(d)));
			return -1;
		}
		if (check_bounds(c, e, key, n, v))
			return -1;
		*(int *)field = v;
		return 0;
	}
	case CFG_BOOL: {
		int v;
		if (!scalar || !parse_bool(n->text, n->len, &v)) {
			config_error_at(c, n, "%s: expected true or false, got %s", key,
					config_node_describe(n, d, sizeof(d)));
			return -1;
		}
		*(int *)field = v;
		return 0;
	}
	case CFG_ENUM: {
		int v = scalar ? enum_index(e->choices, n->text, n->len) : -1;
		if (v < 0) {
			char list[128] = "";
			struct hint hint = { 0 };
			for (int i = 0; e->choices[i]; i++) {
				size_t l = strlen(list);
				snprintf(list + l, sizeof(list) - l, "%s%s", i ? ", " : "",
					 e->choices[i]);
				if (scalar)
					hint_consider(&hint, n->text, e->choices[i],
						      strlen(e->choices[i]));
			}
			config_error_at(c, n, "%s must be one of %s; got %s%s", key, list,
					config_node_describe(n, d, sizeof(d)),
					hint_text(&hint, h, sizeof(h)));
			return -1;
		}
		*(int *)field = v;
		return 0;
	}
	case CFG_STRING:
		if (n->type != CNODE_SCALAR || config_node_is_null(n)) {
			config_error_at(c, n, "%s: expected a string, got %s", key,
					config_node_describe(n, d, sizeof(d)));
			return -1;
		}
		if (n->len == 0) {
			config_error_at(c, n, "%s must not be empty", key);
			return -1;
		}
		if (strlen(n->text) != n->len) {
			config_error_at(c, n, "%s must not hold NUL characters", key);
			return -1;
		}
		if (n->len >= e->size) {
			config_error_at(c, n, "%s is too long (%zu characters, at most %zu)", key,
					n->len, e->size - 1);
			return -1;
		}
		memset(field, 0, e->size);
		memcpy(field, n->text, n->len);
		return 0;
	case CFG_VECTOR:
		return read_vector(c, e, key, n, field);
	case CFG_POINTS:
		return read_points(c, e, key, n, field);
	case CFG_NAMES:
		return read_names(c, key, n, field);
	}
	return -1;
}

/* Stores the default of `e` into `field`. Returns 0, or -1 when no default can be made. */
static int entry_default(struct ctx *c, const struct cfg_entry *e, int block, void *field)
{
	if (e->def_fn)
		return e->def_fn(c->cfg, block, field);
	SPH_ASSERT(e->def);
	size_t len = strlen(e->def);
	switch (e->type) {
	case CFG_DOUBLE:
		*(double *)field = strtod(e->def, NULL);
		break;
	case CFG_INT:
		*(int *)field = atoi(e->def);
		break;
	case CFG_BOOL: {
		int v = 0;
		bool ok = parse_bool(e->def, len, &v);
		SPH_ASSERT(ok);
		(void)ok;
		*(int *)field = v;
		break;
	}
	case CFG_ENUM: {
		int v = enum_index(e->choices, e->def, len);
		SPH_ASSERT(v >= 0);
		*(int *)field = v;
		break;
	}
	case CFG_STRING:
		SPH_ASSERT(len < e->size);
		memset(field, 0, e->size);
		memcpy(field, e->def, len);
		break;
	case CFG_VECTOR: {
		double *v = field, x = strtod(e->def, NULL);
		int dim = c->dim ? c->dim : 3;
		for (int i = 0; i < 3; i++)
			v[i] = i < dim && (!(e->flags & CFG_DEF_LAST_AXIS) || i == dim - 1) ? x : 0;
		break;
	}
	case CFG_POINTS: /* a shape's key: required, never defaulted */
		SPH_ASSERT(!"points have no default");
		return -1;
	case CFG_NAMES: /* "[]" */
		SPH_ASSERT(strcmp(e->def, "[]") == 0);
		memset(field, 0, e->size);
		break;
	}
	return 0;
}

/* Reads entry `e` from `map` (`prefix` names the map in messages, "" at the top level), or
 * applies its default. `shape` is the block's shape (-1 when unknown or not a block). */
static void entry_load(struct ctx *c, const struct cfg_entry *e, struct cnode *map,
		       const char *prefix, int block, int shape, void *field)
{
	char key[160];
	snprintf(key, sizeof(key), "%s%s%s", prefix, *prefix ? "." : "", e->key);
	struct cnode *k = NULL;
	const struct cnode *where = NULL;
	struct cnode *v = config_tree_lookup(map, e->key, &k, &where);
	unsigned need = e->flags & CFG_SHAPES;

	if (v && need && shape >= 0 && !(need & config_shape_flag(shape))) {
		config_error_at(c, k, "'%s' does not apply to shape '%s'", key,
				config_shape_names[shape]);
		return;
	}
	if (v) {
		if (entry_read(c, e, key, v, field) == 0)
			config_mark_ok(c, field);
		return;
	}
	if (!where)
		return;
	if (need) {
		if (!(shape >= 0 && (need & config_shape_flag(shape))))
			return;
		if (!e->def) {
			config_error_at(c, where, "missing key '%s' (required for shape '%s')", key,
					config_shape_names[shape]);
			return;
		}
	} else if (e->flags & CFG_REQUIRED) {
		config_error_at(c, where, "missing required key '%s'", key);
		return;
	}
	if (entry_default(c, e, block, field) == 0)
		config_mark_ok(c, field);
	else
		config_error_at(c, where, "cannot make a default for '%s': set it explicitly", key);
}

/* What the dotted key `full` (its first `len` bytes) is in the section tables: a key with a
 * value, a mapping that holds keys, or unknown. */
enum key_kind { KEY_UNKNOWN, KEY_LEAF, KEY_SECTION };

static enum key_kind schema_classify(const char *full, size_t len)
{
	for (size_t s = 0; s < config_n_sections; s++) {
		for (size_t i = 0; i < config_sections[s].n_entries; i++) {
			const char *key = config_sections[s].entries[i].key;
			if (strncmp(key, full, len) != 0)
				continue;
			if (key[len] == '\0')
				return KEY_LEAF;
			if (key[len] == '.')
				return KEY_SECTION;
		}
	}
	return KEY_UNKNOWN;
}

/* Offers every key valid right below `path` ("" for the top level) as a hint for `name`. */
static void schema_hint(struct hint *h, const char *path, const char *name)
{
	size_t plen = strlen(path);
	for (size_t s = 0; s < config_n_sections; s++) {
		for (size_t i = 0; i < config_sections[s].n_entries; i++) {
			const char *key = config_sections[s].entries[i].key;
			if (plen && (strncmp(key, path, plen) != 0 || key[plen] != '.'))
				continue;
			const char *child = key + (plen ? plen + 1 : 0);
			hint_consider(h, name, child, strcspn(child, "."));
		}
	}
	for (int l = 0; l < CFG_N_LISTS; l++) {
		const char *key = config_lists[l].key;
		if (plen && (strncmp(key, path, plen) != 0 || key[plen] != '.'))
			continue;
		const char *child = key + (plen ? plen + 1 : 0);
		if (!strchr(child, '.'))
			hint_consider(h, name, child, strlen(child));
	}
}

/* Reports a duplicate of key `i` of `map` (an earlier key with the same text). */
static bool key_duplicate(struct ctx *c, const struct cnode *map, int i, const char *full)
{
	const struct cnode *k = map->items[i];
	for (int j = 0; j < i; j += 2) {
		const struct cnode *o = map->items[j];
		if (o->type == CNODE_SCALAR && o->len == k->len &&
		    memcmp(o->text, k->text, k->len) == 0) {
			if (o->origin == 0)
				config_error_at(c, k,
						"duplicate key '%s' (first defined at line %d)",
						full, o->line);
			else
				config_error_at(c, k, "duplicate key '%s'", full);
			return true;
		}
	}
	return false;
}

/* Reports unknown, duplicate and misplaced keys of a top-level mapping at `path`. */
static void check_keys(struct ctx *c, const struct cnode *map, const char *path)
{
	char d[80], h[96];
	for (int i = 0; i + 1 < map->n; i += 2) {
		const struct cnode *k = map->items[i], *v = map->items[i + 1];
		if (k->type != CNODE_SCALAR)
			continue; /* reported by the parser */
		char full[256];
		int n = snprintf(full, sizeof(full), "%s%s%s", path, *path ? "." : "", k->text);
		if (n < 0 || (size_t)n >= sizeof(full) || strlen(k->text) != k->len) {
			config_error_at(c, k, "unknown key '%s'",
					config_node_text(k, d, sizeof(d)));
			continue;
		}
		/* "eos.type: x" inside physics would pass the schema but never be looked up */
		if (strchr(k->text, '.')) {
			config_error_at(
				c, k,
				"unknown key '%s': nest the mapping instead of writing dots in "
				"a key",
				config_node_text(k, d, sizeof(d)));
			continue;
		}
		if (key_duplicate(c, map, i, full))
			continue;
		if (config_list_find(full, strlen(full)))
			continue;
		switch (schema_classify(full, strlen(full))) {
		case KEY_LEAF:
			break;
		case KEY_SECTION:
			if (v->type == CNODE_MAPPING)
				check_keys(c, v, full);
			else if (!config_node_is_null(v))
				config_error_at(c, v, "%s: expected a mapping, got %s", full,
						config_node_describe(v, d, sizeof(d)));
			break;
		case KEY_UNKNOWN: {
			struct hint hint = { 0 };
			schema_hint(&hint, path, k->text);
			if (*path)
				config_error_at(c, k, "unknown key '%s' in '%s'%s", k->text, path,
						hint_text(&hint, h, sizeof(h)));
			else
				config_error_at(c, k, "unknown key '%s' at the top level%s",
						k->text, hint_text(&hint, h, sizeof(h)));
			break;
		}
		}
	}
}

/* Whether list L has a key `sub.<something>` for the `len` bytes `sub`: a sub-mapping of its
 * items (a block's `motion`). */
static bool item_has_submap(const struct cfg_list *L, const char *sub, size_t len)
{
	for (size_t j = 0; j < L->n_entries; j++)
		if (strncmp(L->entries[j].key, sub, len) == 0 && L->entries[j].key[len] == '.')
			return true;
	return false;
}

/* Reports unknown and duplicate keys of item `map` of list `L` (at `path`, "blocks.3"), or
 * of its sub-mapping `sub` ("motion"; NULL for the item itself). */
static void check_item_keys(struct ctx *c, const struct cfg_list *L, const struct cnode *map,
			    const char *path, const char *sub)
{
	char d[80], h[96];
	const size_t slen = sub ? strlen(sub) + 1 : 0;
	for (int i = 0; i + 1 < map->n; i += 2) {
		const struct cnode *k = map->items[i], *v = map->items[i + 1];
		if (k->type != CNODE_SCALAR)
			continue;
		char full[256];
		snprintf(full, sizeof(full), "%s.%s", path, config_node_text(k, d, sizeof(d)));
		if (key_duplicate(c, map, i, full))
			continue;
		if (!sub && item_has_submap(L, k->text, k->len)) {
			if (v->type == CNODE_MAPPING)
				check_item_keys(c, L, v, full, k->text);
			else if (!config_node_is_null(v))
				config_error_at(c, v, "%s: expected a mapping, got %s", full,
						config_node_describe(v, d, sizeof(d)));
			continue;
		}
		bool known = false;
		struct hint hint = { 0 };
		for (size_t j = 0; j < L->n_entries && !known; j++) {
			const char *key = L->entries[j].key;
			if (sub ? strncmp(key, sub, slen - 1) != 0 || key[slen - 1] != '.'
				: strchr(key, '.') != NULL)
				continue;
			key += slen;
			known = strlen(key) == k->len && strcmp(key, k->text) == 0;
			hint_consider(&hint, k->text, key, strlen(key));
		}
		if (!known)
			config_error_at(c, k, "unknown key '%s' in '%s'%s",
					config_node_text(k, d, sizeof(d)), path,
					hint_text(&hint, h, sizeof(h)));
	}
}

/* Whether gated key `e` (cfg_entry.gate) applies to the item at `base`: 1, 0, or -1 when it
 * cannot tell (the gating enum or the dimension did not load; that error is reported). */
static int item_key_applies(struct ctx *c, const struct cfg_entry *e, const char *base)
{
	if (e->gate && !config_field_ok(c, base + e->gate - 1))
		return -1;
	if (!cfg_gate_open(e, base))
		return 0;
	if (e->flags & CFG_3D_ONLY)
		return c->dim ? c->dim == 3 : -1;
	return 1;
}

/* Gated key `e` does not apply to the item at `base`: an error where it is given; it reads as
 * zero. */
static void item_key_inapplicable(struct ctx *c, const struct cfg_list *L,
				  const struct cfg_entry *e, struct cnode *item, const char *path,
				  const char *base, void *field, int applies)
{
	struct cnode *k = NULL;
	const struct cnode *where = NULL;
	if (applies == 0 && config_tree_lookup(item, e->key, &k, &where)) {
		const struct cfg_entry *g = cfg_gate_entry(L->entries, L->n_entries, e);
		if (g && !cfg_gate_open(e, base))
			config_error_at(c, k, "'%s.%s' does not apply to %s '%s'", path, e->key,
					g->key, g->choices[cfg_gate_value(e, base)]);
		else
			config_error_at(c, k, "'%s.%s' applies in 3D only", path, e->key);
	}
	memset(field, 0, e->size);
	config_mark_ok(c, field);
}

/* Item `i` of list `L` from mapping `item`. Keys flagged for a shape apply only when the
 * item's selector (a block's shape) is known and is that shape. */
static void load_item(struct ctx *c, const struct cfg_list *L, int i, struct cnode *item)
{
	char *base = (char *)c->cfg + L->items + (size_t)i * L->item_size;
	char path[96];
	snprintf(path, sizeof(path), "%s.%d", L->key, i);
	check_item_keys(c, L, item, path, NULL);
	memcpy(base + L->line, &item->line, sizeof(int));
	memcpy(base + L->col, &item->col, sizeof(int));
	int shape = -1;
	for (size_t j = 0; j < L->n_entries; j++) {
		const struct cfg_entry *e = &L->entries[j];
		void *field = base + e->offset;
		const int applies = item_key_applies(c, e, base);
		if (applies != 1) {
			item_key_inapplicable(c, L, e, item, path, base, field, applies);
			continue;
		}
		entry_load(c, e, item, path, i, shape, field);
		if (e->offset == L->selector && config_field_ok(c, field))
			memcpy(&shape, field, sizeof shape);
	}
}

/* List `L` from the tree: its items, or none when it is absent, null or [] and may be empty. */
static void load_list(struct ctx *c, int l)
{
	const struct cfg_list *L = &config_lists[l];
	char d[80];
	struct cnode *k = NULL;
	const struct cnode *where = NULL;
	struct cnode *list = config_tree_lookup(c->root, L->key, &k, &where);
	int *count = (int *)((char *)c->cfg + L->count);
	*count = 0;
	if (!list || (L->min == 0 && config_node_is_null(list))) {
		if (L->min > 0 && where)
			config_error_at(c, where, "missing required key '%s'", L->key);
		if (L->min == 0)
			config_mark_ok(c, count);
		return;
	}
	if (list->type != CNODE_SEQUENCE) {
		config_error_at(c, list, "%s: expected a list of %s, got %s", L->key, L->items_name,
				config_node_describe(list, d, sizeof(d)));
		return;
	}
	int n = list->n;
	if (n > L->max) {
		config_error_at(c, list, "too many %s (%d, at most %d)", L->items_name, n, L->max);
		n = L->max;
	}
	*count = n;
	config_mark_ok(c, count);
	for (int i = 0; i < n; i++) {
		struct cnode *item = list->items[i];
		if (item->type != CNODE_MAPPING) {
			config_error_at(c, item, "%s.%d: expected a mapping, got %s", L->key, i,
					config_node_describe(item, d, sizeof(d)));
			continue;
		}
		c->item_nodes[l][i] = item;
		load_item(c, L, i, item);
	}
}

static void load_lists(struct ctx *c)
{
	for (int l = 0; l < CFG_N_LISTS; l++)
		load_list(c, l);
	/* at least one fluid block (when every block's kind is known) */
	const struct config *cfg = c->cfg;
	if (!config_field_ok(c, &cfg->n_blocks))
		return;
	for (int i = 0; i < cfg->n_blocks; i++)
		if (!config_field_ok(c, &cfg->blocks[i].kind) ||
		    cfg->blocks[i].kind == CONFIG_BLOCK_FLUID)
			return;
	struct cnode *k = NULL;
	const struct cnode *where = NULL;
	config_error_at(c, config_tree_lookup(c->root, BLOCKS_KEY, &k, &where),
			"no fluid block: at least one block needs kind 'fluid'");
}

void config_validate(struct ctx *c)
{
	check_keys(c, c->root, "");
	for (size_t s = 0; s < config_n_sections; s++) {
		for (size_t i = 0; i < config_sections[s].n_entries; i++) {
			const struct cfg_entry *e = &config_sections[s].entries[i];
			void *field = (char *)c->cfg + e->offset;
			entry_load(c, e, c->root, "", -1, -1, field);
			if (field == &c->cfg->dimension && config_field_ok(c, field))
				c->dim = c->cfg->dimension;
		}
	}
	load_lists(c);
	config_check_scene(c);
}
