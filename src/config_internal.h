/* config_internal.h: what the parts of the config module share, included by src/config*.c and
 * nothing else: the schema types and tables (config_schema.c), the node tree (config_yaml.c),
 * the loader's context and its diagnostics (config.c), and the functions that one part calls in
 * another. The public interface is include/config.h. */
#ifndef SPH_CONFIG_INTERNAL_H
#define SPH_CONFIG_INTERNAL_H

#include "config.h"
#include "log.h"

#include <stdbool.h>
#include <stddef.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------- */
/* Schema tables (config_schema.c)                                                           */
/* ---------------------------------------------------------------------------------------- */

enum cfg_type {
	CFG_DOUBLE, /* double */
	CFG_INT,    /* int */
	CFG_BOOL,   /* int, 0 or 1 */
	CFG_ENUM,   /* an enum stored as int; its value is the index into `choices` */
	CFG_STRING, /* char[size] */
	CFG_VECTOR, /* double[3]; `dimension` components are read, the others are 0 */
	CFG_POINTS, /* struct config_polygon: a list of 3 to CONFIG_MAX_VERTICES [x, y] points */
	CFG_NAMES,  /* struct config_names: a list of up to CONFIG_MAX_SUBTRACT names */
};

/* Entry flags. Bounds apply to numbers and to every component of a vector. */
#define CFG_REQUIRED 0x01u /* no default: the key must be given */
#define CFG_GT 0x02u       /* value > min */
#define CFG_GE 0x04u       /* value >= min */
#define CFG_LT 0x08u       /* value < max */
#define CFG_LE 0x10u       /* value <= max */
/* Block keys that apply to some shapes only, and are required for them unless they have a
 * default: one bit per shape, in the order of enum config_shape (config_shape_flag). */
#define CFG_BOX 0x20u
#define CFG_SPHERE 0x40u
#define CFG_CYLINDER 0x80u
#define CFG_POLYGON 0x100u
#define CFG_FILE 0x200u
#define CFG_MESH 0x400u
#define CFG_SHAPES (CFG_BOX | CFG_SPHERE | CFG_CYLINDER | CFG_POLYGON | CFG_FILE | CFG_MESH)
#define CFG_DEF_LAST_AXIS 0x800u /* vector default: `def` on the last axis, 0 on the others */
#define CFG_RESTARTABLE 0x1000u  /* may differ between a run and its restart (config_diff) */
#define CFG_3D_ONLY 0x2000u      /* an item key that applies in 3D only (a rotation's axis) */

/* Computes a default that depends on the rest of the config (`block` is the block index, or
 * -1 outside blocks). Returns 0, or -1 when no default can be made (the loader reports it). */
typedef int (*cfg_default_fn)(const struct config *cfg, int block, void *field);

/* One typed descriptor: everything the loader, the writer and the reference need to know. */
struct cfg_entry {
	const char *key; /* full dotted key ("physics.eos.type"); relative in the block table */
	enum cfg_type type;
	size_t offset; /* into struct config, or into struct config_block for block keys */
	size_t size;   /* of the field; for strings the buffer size, so the most is size - 1 */
	unsigned flags;
	double min, max;            /* bounds, used as the CFG_GT/GE/LT/LE flags say */
	const char *def;            /* default as YAML text; NULL when required or computed */
	cfg_default_fn def_fn;      /* computed default */
	const char *def_doc;        /* how a computed default is made, for the reference */
	const char *const *choices; /* enum names in enum order, NULL-terminated */
	const char *units;
	const char *doc;
	/* An item key that applies only for some values of an enum of the same item (a block's
	 * motion.type): `gate` is 1 + offsetof(item, that enum), 0 for a key that always
	 * applies; bit v of `gate_mask` set: the key applies when the enum is v. A key that does
	 * not apply is an error when given, reads as zero, and is not written out. */
	size_t gate;
	unsigned gate_mask;
};

/* The value of the enum that gates item key `e` in the item at `item` (e->gate set). */
static inline int cfg_gate_value(const struct cfg_entry *e, const char *item)
{
	int v;
	memcpy(&v, item + e->gate - 1, sizeof v);
	return v;
}

/* Whether item key `e` applies to the item at `item` by its gate (a key without one always
 * does; the gating enum must have loaded). */
static inline bool cfg_gate_open(const struct cfg_entry *e, const char *item)
{
	return !e->gate || ((e->gate_mask >> cfg_gate_value(e, item)) & 1u);
}

/* The entry among `entries` (n of them) whose field gates `e`; NULL for an ungated key. */
static inline const struct cfg_entry *cfg_gate_entry(const struct cfg_entry *entries, size_t n,
						     const struct cfg_entry *e)
{
	for (size_t i = 0; e->gate && i < n; i++)
		if (entries[i].offset + 1 == e->gate)
			return &entries[i];
	return NULL;
}

struct cfg_section {
	const char *name;  /* "" for the top level */
	const char *title; /* Markdown heading */
	const char *doc;
	const struct cfg_entry *entries;
	size_t n_entries;
};

#define N_OF(a) (sizeof(a) / sizeof((a)[0]))
#define CFG_STR_(x) #x
#define CFG_STR(x) CFG_STR_(x) /* a macro's value as a string literal */

/* A list of mappings in the file, each item a struct of its own table's keys: the particle
 * blocks and the gauges. The loader, the writer, the reference and config_diff walk
 * config_lists[] the same way they walk the sections. */
struct cfg_list {
	const char *key;        /* dotted key of the list ("blocks", "output.gauges") */
	const char *items_name; /* what its items are called in messages ("blocks") */
	const char *title;      /* Markdown heading */
	const char *doc;
	const struct cfg_entry *entries; /* keys relative to an item */
	size_t n_entries;
	size_t items;     /* offsetof(struct config, the array of items) */
	size_t item_size; /* of one item */
	size_t count;     /* offsetof(struct config, the int number of items) */
	size_t line, col; /* offsets of an item's int line and col (where it starts) */
	int min, max;     /* number of items; min > 0 makes the list required */
	/* offsetof(item, the enum that selects its CFG_SHAPES keys), or SIZE_MAX: no such keys */
	size_t selector;
};
enum { CFG_LIST_BLOCKS, CFG_LIST_GAUGES, CFG_N_LISTS };
#define CFG_LIST_MAX CONFIG_MAX_BLOCKS /* the most items of any list */
_Static_assert(CONFIG_MAX_GAUGES <= CFG_LIST_MAX, "CFG_LIST_MAX bounds every list");
extern const struct cfg_list config_lists[CFG_N_LISTS];

/* The block list: required, 1 to CONFIG_MAX_BLOCKS mappings described by config_block_entries. */
#define BLOCKS_KEY "blocks"
#define GAUGES_KEY "output.gauges"

/* The sections of the file in order, each with its table, and the table of a block. */
extern const struct cfg_section config_sections[];
extern const size_t config_n_sections;
extern const struct cfg_entry config_block_entries[];
extern const size_t config_n_block_entries;
/* The list whose key is the first `len` bytes of `key`, or NULL. */
const struct cfg_list *config_list_find(const char *key, size_t len);
extern const char *const config_kernel_names[];
extern const char *const config_shape_names[];

/* CFG_BOX, CFG_SPHERE, ...: the flag of the block keys that apply to `shape`. */
unsigned config_shape_flag(int shape);

/* ---------------------------------------------------------------------------------------- */
/* The node tree (config_yaml.c)                                                             */
/* ---------------------------------------------------------------------------------------- */

enum cnode_type { CNODE_SCALAR, CNODE_SEQUENCE, CNODE_MAPPING };

/* One node of the parsed document. A mapping keeps its keys and values interleaved in `items`
 * (key 2i, value 2i + 1); a sequence keeps its entries. */
struct cnode {
	enum cnode_type type;
	int origin;    /* 0: the file; k > 0: the k-th --set override */
	int line, col; /* 1-based in the file; 0 for nodes from an override */
	char *text;    /* scalar value, NUL-terminated (a quoted "\0" inside ends it early) */
	size_t len;
	bool plain; /* scalar written without quotes, so that ``, `~` and `null` mean nothing */
	struct cnode **items;
	int n, cap;
};

struct cnode *config_node_new(enum cnode_type type, int origin, int line, int col);
void config_node_free(struct cnode *n);
bool config_node_is_null(const struct cnode *n);
const char *config_node_text(const struct cnode *n, char *buf, size_t size);
const char *config_node_describe(const struct cnode *n, char *buf, size_t size);
struct cnode *config_tree_lookup(struct cnode *map, const char *key, struct cnode **key_node,
				 const struct cnode **where);

/* ---------------------------------------------------------------------------------------- */
/* The loader's context and its diagnostics (config.c)                                       */
/* ---------------------------------------------------------------------------------------- */

struct diag {
	int origin, line, col; /* as in struct cnode; line 0 in the file: no position */
	int seq;               /* report order, to keep the sort stable */
	bool warning;
	char *msg;
};

struct ctx {
	const char *path; /* the file, or the name that stands for `text` in messages */
	const char *text; /* the config itself (config_load_string), or NULL to read `path` */
	const struct config_override *over;
	struct config *cfg;
	struct cnode *root;
	struct cnode *item_nodes[CFG_N_LISTS][CFG_LIST_MAX]; /* each list's item mappings */
	int dim;          /* 0 while `dimension` is unknown or invalid */
	bool errors_only; /* print errors, not warnings (config_load_string_quiet) */
	int n_errors;
	struct diag *diags;
	int n_diags, cap_diags;
	/* ok[i] is set when the field at byte offset i of struct config holds a valid value:
	 * the cross-checks look only at fields that passed their own checks, so one mistake does
	 * not cascade into several messages. */
	unsigned char ok[sizeof(struct config)];
};

void config_error_origin(struct ctx *c, int origin, int line, int col, const char *fmt, ...)
	SPH_PRINTF(5, 6);
void config_error_at(struct ctx *c, const struct cnode *at, const char *fmt, ...) SPH_PRINTF(3, 4);
void config_warning_at(struct ctx *c, const struct cnode *at, const char *fmt, ...)
	SPH_PRINTF(3, 4);
void config_diags_print(struct ctx *c);
void config_diags_free(struct ctx *c);
void config_mark_ok(struct ctx *c, const void *field);
bool config_field_ok(const struct ctx *c, const void *field);

/* ---------------------------------------------------------------------------------------- */
/* Parsing and overrides (config_yaml.c)                                                     */
/* ---------------------------------------------------------------------------------------- */

/* The tree of the file (or of c->text); NULL for an empty one, or NULL with *failed set after
 * reporting why it cannot be read. */
struct cnode *config_parse_file(struct ctx *c, bool *failed);
/* Grafts --set override number `k` onto c->root. */
void config_override_apply(struct ctx *c, int k);

/* ---------------------------------------------------------------------------------------- */
/* Validation (config_check.c) and the checks between keys (config_scene.c)                  */
/* ---------------------------------------------------------------------------------------- */

/* Checks c->root against the schema tables and stores every valid value into c->cfg. */
void config_validate(struct ctx *c);
void config_bounds_text(const struct cfg_entry *e, char *buf, size_t size);
void config_check_scene(struct ctx *c);

/* ---------------------------------------------------------------------------------------- */
/* Writing (config_emit.c)                                                                   */
/* ---------------------------------------------------------------------------------------- */

void config_fmt_double(char *buf, size_t size, double v);

#endif
