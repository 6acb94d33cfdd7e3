/* config_yaml.c: the node tree of a config document. libyaml's event API builds it, and every
 * node remembers where it came from: a line and column of the file, or the --set override that
 * made it. --set overrides are grafted onto the same tree, so they meet the same validator. */
#include "config_internal.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <yaml.h>

/* ---------------------------------------------------------------------------------------- */
/* The node tree                                                                             */
/* ---------------------------------------------------------------------------------------- */

#define TREE_MAX_DEPTH 64

struct cnode *config_node_new(enum cnode_type type, int origin, int line, int col)
{
	struct cnode *n = sph_calloc(1, sizeof(*n), "config node");
	n->type = type;
	n->origin = origin;
	n->line = origin ? 0 : line;
	n->col = origin ? 0 : col;
	return n;
}

static struct cnode *node_scalar(int origin, int line, int col, const char *text, size_t len,
				 bool plain)
{
	struct cnode *n = config_node_new(CNODE_SCALAR, origin, line, col);
	n->text = sph_malloc(len + 1, "config value");
	memcpy(n->text, text, len);
	n->text[len] = '\0';
	n->len = len;
	n->plain = plain;
	return n;
}

static void node_append(struct cnode *parent, struct cnode *child)
{
	if (parent->n == parent->cap) {
		parent->cap = parent->cap ? 2 * parent->cap : 8;
		parent->items =
			sph_realloc(parent->items, (size_t)parent->cap * sizeof(*parent->items),
				    "config node list");
	}
	parent->items[parent->n++] = child;
}

void config_node_free(struct cnode *n)
{
	if (!n)
		return;
	for (int i = 0; i < n->n; i++)
		config_node_free(n->items[i]);
	free(n->items);
	free(n->text);
	free(n);
}

bool config_node_is_null(const struct cnode *n)
{
	if (n->type != CNODE_SCALAR || !n->plain)
		return false;
	return n->len == 0 || strcmp(n->text, "~") == 0 || strcmp(n->text, "null") == 0 ||
	       strcmp(n->text, "Null") == 0 || strcmp(n->text, "NULL") == 0;
}

/* The scalar's text for a message: cut at a newline or after 40 characters. */
const char *config_node_text(const struct cnode *n, char *buf, size_t size)
{
	size_t len = strcspn(n->text, "\n");
	bool cut = len < n->len;
	if (len > 40) {
		len = 40;
		cut = true;
	}
	snprintf(buf, size, "%.*s%s", (int)len, n->text, cut ? "..." : "");
	return buf;
}

/* What a node is, for "expected X, got Y". */
const char *config_node_describe(const struct cnode *n, char *buf, size_t size)
{
	if (n->type == CNODE_SEQUENCE)
		return "a list";
	if (n->type == CNODE_MAPPING)
		return "a mapping";
	if (config_node_is_null(n))
		return "nothing";
	char t[64];
	snprintf(buf, size, "'%s'", config_node_text(n, t, sizeof(t)));
	return buf;
}

static bool key_is(const struct cnode *k, const char *s, size_t len)
{
	return k->type == CNODE_SCALAR && k->len == len && memcmp(k->text, s, len) == 0;
}

/* Finds the value at dotted `key` below `map` (the first of duplicate keys). Returns it, with
 * its key node in *key_node; or NULL, and then *where is the node to blame for the missing key
 * (the innermost mapping on the way, or the key of an empty section), or NULL when a node on
 * the way is not a mapping (that is reported elsewhere). */
struct cnode *config_tree_lookup(struct cnode *map, const char *key, struct cnode **key_node,
				 const struct cnode **where)
{
	const struct cnode *prev_key = NULL;
	struct cnode *n = map;
	for (const char *s = key;;) {
		const char *dot = strchr(s, '.');
		size_t len = dot ? (size_t)(dot - s) : strlen(s);
		if (n->type != CNODE_MAPPING) {
			*where = config_node_is_null(n) ? prev_key : NULL;
			return NULL;
		}
		struct cnode *k = NULL, *v = NULL;
		for (int i = 0; i + 1 < n->n; i += 2) {
			if (key_is(n->items[i], s, len)) {
				k = n->items[i];
				v = n->items[i + 1];
				break;
			}
		}
		if (!v) {
			*where = n;
			return NULL;
		}
		if (!dot) {
			*key_node = k;
			return v;
		}
		prev_key = k;
		n = v;
		s = dot + 1;
	}
}

/* ---------------------------------------------------------------------------------------- */
/* Parsing                                                                                   */
/* ---------------------------------------------------------------------------------------- */

/* Builds the tree of the one document in `p`; nodes get `origin` (0 for the file). Returns the
 * root, NULL for an empty stream, or NULL with *failed set after reporting a syntax error. */
static struct cnode *tree_parse(struct ctx *c, yaml_parser_t *p, int origin, const char *what,
				bool *failed)
{
	struct cnode *stack[TREE_MAX_DEPTH];
	int depth = 0, docs = 0;
	struct cnode *root = NULL;

	*failed = false;
	for (;;) {
		yaml_event_t ev;
		if (!yaml_parser_parse(p, &ev)) {
			config_error_origin(c, origin, (int)p->problem_mark.line + 1,
					    (int)p->problem_mark.column + 1, "%s%s", what,
					    p->problem ? p->problem : "invalid YAML");
			goto out_fail;
		}
		int line = (int)ev.start_mark.line + 1, col = (int)ev.start_mark.column + 1;
		struct cnode *n = NULL;
		switch (ev.type) {
		case YAML_STREAM_END_EVENT:
			yaml_event_delete(&ev);
			return root;
		case YAML_DOCUMENT_START_EVENT:
			if (++docs > 1) {
				config_error_origin(c, origin, line, col,
						    "%sonly one YAML document is allowed", what);
				yaml_event_delete(&ev);
				goto out_fail;
			}
			break;
		case YAML_ALIAS_EVENT:
			config_error_origin(c, origin, line, col,
					    "%saliases (*%s) are not supported", what,
					    (const char *)ev.data.alias.anchor);
			n = node_scalar(origin, line, col, "", 0, true);
			break;
		case YAML_SCALAR_EVENT:
			n = node_scalar(origin, line, col, (const char *)ev.data.scalar.value,
					ev.data.scalar.length,
					ev.data.scalar.style == YAML_PLAIN_SCALAR_STYLE);
			break;
		case YAML_SEQUENCE_START_EVENT:
			n = config_node_new(CNODE_SEQUENCE, origin, line, col);
			break;
		case YAML_MAPPING_START_EVENT:
			n = config_node_new(CNODE_MAPPING, origin, line, col);
			break;
		case YAML_SEQUENCE_END_EVENT:
		case YAML_MAPPING_END_EVENT:
			depth--;
			break;
		default:
			break;
		}
		yaml_event_delete(&ev);
		if (!n)
			continue;
		if (depth == 0) {
			root = n;
		} else {
			struct cnode *parent = stack[depth - 1];
			if (parent->type == CNODE_MAPPING && parent->n % 2 == 0 &&
			    n->type != CNODE_SCALAR)
				config_error_origin(c, origin, line, col,
						    "%smapping keys must be scalars", what);
			node_append(parent, n);
		}
		if (n->type != CNODE_SCALAR) {
			if (depth == TREE_MAX_DEPTH) {
				config_error_origin(c, origin, line, col,
						    "%snested deeper than %d levels", what,
						    TREE_MAX_DEPTH);
				goto out_fail;
			}
			stack[depth++] = n;
		}
	}

out_fail:
	config_node_free(root);
	*failed = true;
	return NULL;
}

struct cnode *config_parse_file(struct ctx *c, bool *failed)
{
	if (c->text) {
		yaml_parser_t p;
		if (!yaml_parser_initialize(&p))
			log_fatal(SPH_EXIT_IO, "out of memory initialising the YAML parser");
		yaml_parser_set_input_string(&p, (const unsigned char *)c->text, strlen(c->text));
		struct cnode *root = tree_parse(c, &p, 0, "", failed);
		yaml_parser_delete(&p);
		return root;
	}

	FILE *f = fopen(c->path, "rb");
	if (!f) {
		config_error_origin(c, 0, 0, 0, "cannot open: %s", strerror(errno));
		*failed = true;
		return NULL;
	}
	yaml_parser_t p;
	if (!yaml_parser_initialize(&p))
		log_fatal(SPH_EXIT_IO, "out of memory initialising the YAML parser");
	yaml_parser_set_input_file(&p, f);
	struct cnode *root = tree_parse(c, &p, 0, "", failed);
	yaml_parser_delete(&p);
	fclose(f);
	return root;
}

/* ---------------------------------------------------------------------------------------- */
/* Overrides                                                                                 */
/* ---------------------------------------------------------------------------------------- */

static bool is_index(const char *s, size_t len)
{
	if (len == 0 || len > 9)
		return false;
	for (size_t i = 0; i < len; i++)
		if (!isdigit((unsigned char)s[i]))
			return false;
	return true;
}

/* Grafts override number `k` ("a.b.c=value") onto the tree. Missing mappings on the way are
 * made (a list when the next component is an index); an index equal to the length of a list
 * appends to it. The value and every node made here carry the override as their origin. */
void config_override_apply(struct ctx *c, int k)
{
	const char *text = c->over[k].text;
	int origin = k + 1;
	const char *eq = strchr(text, '=');
	if (!eq || eq == text) {
		config_error_origin(c, origin, 0, 0,
				    "expected KEY=VALUE, as in --set time.end=0.5");
		return;
	}
	size_t klen = (size_t)(eq - text);
	bool empty = text[0] == '.' || eq[-1] == '.';
	for (size_t i = 0; i + 1 < klen; i++)
		empty = empty || (text[i] == '.' && text[i + 1] == '.');
	if (empty) {
		config_error_origin(c, origin, 0, 0, "empty component in key '%.*s'", (int)klen,
				    text);
		return;
	}

	const char *value = eq + 1;
	yaml_parser_t p;
	if (!yaml_parser_initialize(&p))
		log_fatal(SPH_EXIT_IO, "out of memory initialising the YAML parser");
	yaml_parser_set_input_string(&p, (const unsigned char *)value, strlen(value));
	bool failed;
	struct cnode *v = tree_parse(c, &p, origin, "cannot parse the value: ", &failed);
	yaml_parser_delete(&p);
	if (failed)
		return;
	if (!v)
		v = node_scalar(origin, 0, 0, "", 0, true);

	struct cnode *n = c->root;
	for (const char *s = text;;) {
		const char *dot = memchr(s, '.', (size_t)(eq - s));
		size_t len = dot ? (size_t)(dot - s) : (size_t)(eq - s);
		struct cnode **slot = NULL;
		if (n->type == CNODE_MAPPING) {
			for (int i = 0; i + 1 < n->n && !slot; i += 2)
				if (key_is(n->items[i], s, len))
					slot = &n->items[i + 1];
			if (!slot) {
				node_append(n, node_scalar(origin, 0, 0, s, len, true));
				node_append(n, NULL);
				slot = &n->items[n->n - 1];
			}
		} else if (n->type == CNODE_SEQUENCE) {
			int idx = -1;
			if (is_index(s, len))
				idx = atoi(s);
			if (idx < 0 || idx > n->n) {
				config_error_origin(
					c, origin, 0, 0,
					"'%.*s' is a list of %d: expected an index from 0 to %d, "
					"got '%.*s'",
					(int)(s - text - 1), text, n->n, n->n, (int)len, s);
				goto out_free_value;
			}
			if (idx == n->n)
				node_append(n, NULL);
			slot = &n->items[idx];
		} else {
			config_error_origin(c, origin, 0, 0,
					    "cannot set '%.*s': '%.*s' is not a mapping", (int)klen,
					    text, (int)(s - text - 1), text);
			goto out_free_value;
		}

		if (!dot) {
			config_node_free(*slot);
			*slot = v;
			return;
		}
		if (!*slot || config_node_is_null(*slot)) {
			const char *next = dot + 1;
			const char *next_dot = memchr(next, '.', (size_t)(eq - next));
			size_t next_len =
				next_dot ? (size_t)(next_dot - next) : (size_t)(eq - next);
			config_node_free(*slot);
			*slot = config_node_new(is_index(next, next_len) ? CNODE_SEQUENCE
									 : CNODE_MAPPING,
						origin, 0, 0);
		}
		n = *slot;
		s = dot + 1;
	}

out_free_value:
	config_node_free(v);
}
