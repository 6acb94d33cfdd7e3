/* config_scene.c: the checks between keys: the domain and the lattice spacing, each block inside
 * the domain and thick enough, periodic axes, and options that do not go together. They look
 * only at values that passed their own checks (config_check.c). */
/* realpath() is X/Open, beyond the POSIX level the Makefile asks for */
#define _XOPEN_SOURCE 700
#include "config_internal.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "mesh.h"
#include "motion.h"
#include "scene.h"

/* ---------------------------------------------------------------------------------------- */
/* Cross-checks                                                                              */
/* ---------------------------------------------------------------------------------------- */

static const char axis_names[] = "xyz";

/* The value node of `key` below `map`, or `fallback` when the value came from a default. A
 * check of several keys falls back on the next key it involves, so that a message is never
 * blamed on the file's first line when its cause is a --set or another line. */
static const struct cnode *value_node(struct cnode *map, const char *key,
				      const struct cnode *fallback)
{
	struct cnode *k = NULL;
	const struct cnode *where = NULL;
	const struct cnode *v = config_tree_lookup(map, key, &k, &where);
	return v ? v : fallback;
}

/* Reports `label` as outside the domain on axis `a`, blamed on `at`, when `v` (its `name`: the
 * block's lowest coordinate there, or with `upper` its highest) lies beyond the domain's end
 * on that side. Returns whether it did. */
static bool outside_domain(struct ctx *c, const struct cnode *at, const char *label, int a,
			   const char *name, double v, bool upper)
{
	double end = upper ? c->cfg->domain_max[a] : c->cfg->domain_min[a];
	if (!(upper ? v > end : v < end))
		return false;
	char x[32], y[32];
	config_fmt_double(x, sizeof(x), v);
	config_fmt_double(y, sizeof(y), end);
	config_error_at(c, at, "%s is outside the domain on axis %c: %s %s %s domain %s %s", label,
			axis_names[a], name, x, upper ? ">" : "<", upper ? "max" : "min", y);
	return true;
}

/* Twice the signed area of triangle a b c: > 0 when it turns left. */
static double orient(const double a[2], const double b[2], const double c[2])
{
	return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/* Whether segments p q and r s share a point (crossing, touching, or overlapping). */
static bool segments_meet(const double p[2], const double q[2], const double r[2],
			  const double s[2])
{
	const double o1 = orient(p, q, r), o2 = orient(p, q, s);
	const double o3 = orient(r, s, p), o4 = orient(r, s, q);
	if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) &&
	    ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
		return true;
	/* a point of one on the other (collinear cases) */
	const double *pts[4][3] = { { p, q, r }, { p, q, s }, { r, s, p }, { r, s, q } };
	const double os[4] = { o1, o2, o3, o4 };
	for (int k = 0; k < 4; k++) {
		const double *a = pts[k][0], *b = pts[k][1], *x = pts[k][2];
		if (os[k] == 0 && x[0] >= fmin(a[0], b[0]) && x[0] <= fmax(a[0], b[0]) &&
		    x[1] >= fmin(a[1], b[1]) && x[1] <= fmax(a[1], b[1]))
			return true;
	}
	return false;
}

/* A polygon block: 2D, an area, edges that do not meet except at their shared corners. */
static bool check_polygon(struct ctx *c, int i, const char *label)
{
	const struct config_block *b = &c->cfg->blocks[i];
	struct cnode *item = c->item_nodes[CFG_LIST_BLOCKS][i];
	const struct config_polygon *pg = &b->polygon;
	const struct cnode *nv = value_node(item, "vertices", item);
	if (c->dim != 2) {
		config_error_at(c, value_node(item, "shape", item),
				"%s: shape 'polygon' is 2D only (a 3D block needs a cylinder, a "
				"sphere or a box)",
				label);
		return false;
	}
	if (!config_field_ok(c, pg))
		return false;
	const int n = pg->n;
	double area2 = 0.0;
	for (int k = 0; k < n; k++) {
		const double *p = pg->xy[k], *q = pg->xy[(k + 1) % n];
		if (p[0] == q[0] && p[1] == q[1]) {
			config_error_at(c, nv,
					BLOCKS_KEY ".%d.vertices: vertices %d and %d are the same "
						   "point",
					i, k, (k + 1) % n);
			return false;
		}
		area2 += p[0] * q[1] - q[0] * p[1];
	}
	/* Edges k and m that are not neighbours must not meet (neighbours share a corner). */
	for (int k = 0; k < n; k++)
		for (int m = k + 2; m < n; m++) {
			if (k == 0 && m == n - 1)
				continue;
			if (segments_meet(pg->xy[k], pg->xy[(k + 1) % n], pg->xy[m],
					  pg->xy[(m + 1) % n])) {
				config_error_at(c, nv,
						BLOCKS_KEY ".%d.vertices: edges %d-%d and %d-%d "
							   "cross or touch: a polygon's edges may "
							   "meet only at their shared corners",
						i, k, (k + 1) % n, m, (m + 1) % n);
				return false;
			}
		}
	if (area2 == 0.0) {
		config_error_at(c, nv, BLOCKS_KEY ".%d.vertices enclose no area", i);
		return false;
	}
	return true;
}

/* A file key's value made absolute, relative to the config file's folder, so that the
 * resolved config names the same file from anywhere; even when the file is missing (a stored
 * config does not read it), so that resolving a resolved path gives it back unchanged.
 * Returns false (reported at `at`) when it does not fit. */
static bool resolve_path(struct ctx *c, char path[CONFIG_FILE_LEN], const struct cnode *at,
			 const char *label)
{
	char joined[2 * PATH_MAX + CONFIG_PATH_LEN + CONFIG_FILE_LEN], real[PATH_MAX];
	if (path[0] == '/') {
		snprintf(joined, sizeof joined, "%s", path);
	} else {
		const char *slash = strrchr(c->cfg->path, '/');
		const int dir = slash ? (int)(slash - c->cfg->path) : 1;
		char cwd[PATH_MAX] = "";
		const int rel = !slash || c->cfg->path[0] != '/';
		if (rel && !getcwd(cwd, sizeof cwd))
			snprintf(cwd, sizeof cwd, ".");
		snprintf(joined, sizeof joined, "%s%s%.*s/%s", cwd, rel ? "/" : "", dir,
			 slash ? c->cfg->path : ".", path);
	}
	const char *abs = realpath(joined, real) ? real : joined;
	if (strlen(abs) >= CONFIG_FILE_LEN) {
		config_error_at(c, at, "%s: the path '%.60s...' is longer than %d characters",
				label, abs, CONFIG_FILE_LEN - 1);
		return false;
	}
	memcpy(path, abs, strlen(abs) + 1); /* fits: checked above */
	return true;
}

/* A file block: its path made absolute, the file read, and each particle in the domain.
 * Problems with the file are blamed on `path`, naming the file's line. */
static void check_file_block(struct ctx *c, int i, const char *label, bool domain_ok)
{
	struct config_block *b = &c->cfg->blocks[i];
	struct cnode *item = c->item_nodes[CFG_LIST_BLOCKS][i];
	const struct cnode *at = value_node(item, "path", item);
	if (!config_field_ok(c, b->path) || !resolve_path(c, b->path, at, label))
		return;
	/* A config given as text is the stored config of a checkpoint (config_load_string):
	 * the restart takes the particles from the checkpoint, so the file need not be there any
	 * more. It was checked when the run started. */
	if (!c->dim || c->text)
		return;
	struct scene_points pts;
	char err[CONFIG_FILE_LEN + 256];
	if (scene_file_read(b, c->dim, &pts, err, sizeof err)) {
		config_error_at(c, at, "%s: %s", label, err);
		return;
	}
	for (size_t j = 0; domain_ok && j < pts.n; j++) {
		for (int a = 0; a < c->dim; a++) {
			char what[64];
			snprintf(what, sizeof what, "particle %zu of the file at", j + 1);
			if (outside_domain(c, at, label, a, what, pts.x[a][j], false) ||
			    outside_domain(c, at, label, a, what, pts.x[a][j], true)) {
				j = pts.n;
				break;
			}
		}
	}
	scene_points_free(&pts);
}

/* A block's motion: solid blocks only; a rotation's axis not zero, an oscillation's
 * amplitude not zero; a table's path made absolute and the table read (a stored config's
 * too: a restart needs it); the block's bounds, displaced as far as the motion takes them,
 * inside the domain (a rotation is checked as it runs: run_check). */
static void check_motion(struct ctx *c, int i, const char *label, bool domain_ok,
			 const struct mesh *mesh)
{
	struct config_block *b = &c->cfg->blocks[i];
	struct config_motion *m = &b->motion;
	struct cnode *item = c->item_nodes[CFG_LIST_BLOCKS][i];
	const int dim = c->dim;
	if (!config_field_ok(c, &m->type) || m->type == CONFIG_MOTION_NONE)
		return;
	const struct cnode *nt = value_node(item, "motion.type", item);
	if (b->kind != CONFIG_BLOCK_SOLID) {
		config_error_at(c, nt,
				"%s: motion applies to solid blocks only (fluid moves by "
				"its own dynamics; a void block has no particles)",
				label);
		return;
	}
	double lo_d[3] = { 0, 0, 0 }, hi_d[3] = { 0, 0, 0 }; /* the displacement's range */
	const struct cnode *at = nt;
	if (m->type == CONFIG_MOTION_ROTATE) {
		if (dim == 3 && config_field_ok(c, m->axis) && m->axis[0] == 0.0 &&
		    m->axis[1] == 0.0 && m->axis[2] == 0.0)
			config_error_at(c, value_node(item, "motion.axis", nt),
					"%s: motion.axis is zero: it must give the axis' direction",
					label);
		return;
	}
	if (m->type == CONFIG_MOTION_OSCILLATE) {
		if (!config_field_ok(c, m->amplitude) || !config_field_ok(c, &m->phase) ||
		    !config_field_ok(c, &m->ramp))
			return;
		at = value_node(item, "motion.amplitude", nt);
		bool zero = true;
		/* d = A (F - F(0)) with F in [-1, 1] */
		const double f0 = m->ramp > 0.0 ? 0.0 : sin(m->phase);
		for (int a = 0; a < dim; a++) {
			zero = zero && m->amplitude[a] == 0.0;
			const double p = m->amplitude[a] * (1.0 - f0),
				     q = m->amplitude[a] * (-1.0 - f0);
			lo_d[a] = fmin(p, q);
			hi_d[a] = fmax(p, q);
		}
		if (zero) {
			config_error_at(c, at,
					"%s: motion.amplitude is zero: the block would not "
					"move (motion.type none)",
					label);
			return;
		}
	} else {
		at = value_node(item, "motion.path", nt);
		if (!config_field_ok(c, m->path) || !resolve_path(c, m->path, at, label))
			return;
		struct motion_table tab;
		char err[CONFIG_FILE_LEN + 256];
		if (motion_table_read(m->path, dim, &tab, err, sizeof err)) {
			config_error_at(c, at, "%s: %s", label, err);
			return;
		}
		for (int a = 0; a < dim; a++) {
			lo_d[a] = hi_d[a] = tab.d[a][0];
			for (size_t k = 1; k < tab.n; k++) {
				lo_d[a] = fmin(lo_d[a], tab.d[a][k]);
				hi_d[a] = fmax(hi_d[a], tab.d[a][k]);
			}
		}
		motion_table_free(&tab);
	}
	if (!domain_ok || b->shape == CONFIG_SHAPE_FILE || (b->shape == CONFIG_SHAPE_MESH && !mesh))
		return;
	double lo[3], hi[3];
	scene_block_bounds(b, mesh, dim, lo, hi);
	for (int a = 0; a < dim; a++)
		if (outside_domain(c, at, label, a, "with its motion, its lowest point",
				   lo[a] + lo_d[a], false) ||
		    outside_domain(c, at, label, a, "with its motion, its highest point",
				   hi[a] + hi_d[a], true))
			return;
}

/* Per shape, for the domain check of its bounds (scene_block_bounds): the keys a message
 * blames and the names of the block's lowest and highest points. */
static const struct {
	const char *key_lo, *key_hi, *lo, *hi;
} shape_bounds[] = {
	[CONFIG_SHAPE_BOX] = { "min", "max", "min", "max" },
	[CONFIG_SHAPE_SPHERE] = { "center", "center", "center - radius", "center + radius" },
	[CONFIG_SHAPE_CYLINDER] = { "center", "center", "its lowest point", "its highest point" },
	[CONFIG_SHAPE_POLYGON] = { "vertices", "vertices", "a vertex", "a vertex" },
	[CONFIG_SHAPE_MESH] = { "path", "path", "its lowest point", "its highest point" },
};

/* A mesh block: 3D, its path made absolute, and the mesh read, checked closed and placed
 * into `m` (problems with the file blamed on `path`, naming the file's line or byte). A
 * config given as text (a checkpoint's) does not read it: the restart's particles come from
 * the checkpoint. Returns whether `m` holds the mesh. */
static bool check_mesh_block(struct ctx *c, int i, const char *label, struct mesh *m)
{
	struct config_block *b = &c->cfg->blocks[i];
	struct cnode *item = c->item_nodes[CFG_LIST_BLOCKS][i];
	const struct cnode *at = value_node(item, "path", item);
	if (c->dim != 3) {
		config_error_at(c, value_node(item, "shape", item),
				"%s: shape 'mesh' is 3D only (in 2D, a polygon)", label);
		return false;
	}
	if (!config_field_ok(c, b->path) || !resolve_path(c, b->path, at, label) ||
	    !config_field_ok(c, b->scale) || !config_field_ok(c, b->rotate) ||
	    !config_field_ok(c, b->translate) || c->text)
		return false;
	char err[CONFIG_FILE_LEN + 256];
	if (scene_mesh_load(b, m, err, sizeof err)) {
		config_error_at(c, at, "%s: %s", label, err);
		return false;
	}
	return true;
}

/* The checks of block i; `mesh` is a mesh block's mesh, placed (NULL for other shapes, or
 * when it was not read). */
static void check_block_shape(struct ctx *c, int i, bool domain_ok, bool spacing_ok,
			      const char *label, const struct mesh *mesh)
{
	const struct config *cfg = c->cfg;
	const struct config_block *b = &cfg->blocks[i];
	struct cnode *item = c->item_nodes[CFG_LIST_BLOCKS][i];
	int dim = c->dim;
	char x[32], y[32];

	check_motion(c, i, label, domain_ok, mesh);
	/* subtract: other blocks' names */
	if (config_field_ok(c, &b->subtract)) {
		for (int k = 0; k < b->subtract.n; k++) {
			int found = 0;
			for (int j = 0; j < cfg->n_blocks && !found; j++)
				found = j != i && config_field_ok(c, cfg->blocks[j].name) &&
					strcmp(cfg->blocks[j].name, b->subtract.name[k]) == 0;
			if (!found)
				config_error_at(c, value_node(item, "subtract", item),
						"%s: subtract names '%s', which is no other block",
						label, b->subtract.name[k]);
		}
	}
	if (b->shape == CONFIG_SHAPE_FILE) {
		if (b->kind == CONFIG_BLOCK_VOID)
			config_error_at(c, value_node(item, "kind", item),
					"%s: a file block of kind 'void' would do nothing (its "
					"particles claim no volume)",
					label);
		if (config_field_ok(c, &b->shell) && b->shell > 0)
			config_error_at(c, value_node(item, "shell", item),
					"%s: shell does not apply to shape 'file'", label);
		if (config_field_ok(c, &b->subtract) && b->subtract.n > 0)
			config_error_at(c, value_node(item, "subtract", item),
					"%s: subtract does not apply to shape 'file'", label);
		check_file_block(c, i, label, domain_ok);
		return;
	}
	double thin;
	int thin_axis = 0;            /* the axis a box is thinnest along */
	const char *thin_what = NULL; /* or what is thin: a diameter, a cylinder's length */
	if (b->shape == CONFIG_SHAPE_BOX) {
		if (!config_field_ok(c, b->min) || !config_field_ok(c, b->max))
			return;
		const struct cnode *nmax = value_node(item, "max", item);
		for (int a = 0; a < dim; a++) {
			if (!(b->max[a] > b->min[a])) {
				config_fmt_double(x, sizeof(x), b->max[a]);
				config_fmt_double(y, sizeof(y), b->min[a]);
				config_error_at(c, nmax,
						BLOCKS_KEY
						".%d.max must be greater than " BLOCKS_KEY
						".%d.min on axis %c (%s <= %s)",
						i, i, axis_names[a], x, y);
				return;
			}
		}
		thin = b->max[0] - b->min[0];
		for (int a = 1; a < dim; a++) {
			if (b->max[a] - b->min[a] < thin) {
				thin = b->max[a] - b->min[a];
				thin_axis = a;
			}
		}
	} else if (b->shape == CONFIG_SHAPE_MESH) {
		if (!mesh)
			return;
		/* A mesh thinner than its bounds is not caught here; a scene without fluid is
		 * refused (main) and check_scenes measures leaks. */
		thin = INFINITY;
		for (int a = 0; a < dim; a++)
			thin = fmin(thin, mesh->hi[a] - mesh->lo[a]);
		thin_what = "a bounding box of extent";
	} else if (b->shape == CONFIG_SHAPE_POLYGON) {
		if (!check_polygon(c, i, label))
			return;
		/* No thickness check: the smallest width of a polygon is not one number to
		 * compare; a scene without fluid is refused (main) and check_scenes measures
		 * leaks. */
		thin = INFINITY;
	} else {
		const bool cyl = b->shape == CONFIG_SHAPE_CYLINDER;
		if (cyl && dim != 3) {
			config_error_at(
				c, value_node(item, "shape", item),
				"%s: shape 'cylinder' is 3D only (in 2D, its cross-section is "
				"a box)",
				label);
			return;
		}
		if (!config_field_ok(c, b->center) || !config_field_ok(c, &b->radius) ||
		    (cyl && (!config_field_ok(c, b->axis) || !config_field_ok(c, &b->length))))
			return;
		if (cyl && b->axis[0] == 0.0 && b->axis[1] == 0.0 && b->axis[2] == 0.0) {
			config_error_at(c, value_node(item, "axis", item),
					BLOCKS_KEY ".%d.axis is zero: it must give the cylinder's "
						   "direction",
					i);
			return;
		}
		thin = 2 * b->radius;
		thin_what = "diameter";
		if (cyl && b->length < thin) {
			thin = b->length;
			thin_what = "length";
		}
	}

	if (domain_ok) {
		double lo[3], hi[3];
		scene_block_bounds(b, mesh, dim, lo, hi);
		const int s = (int)b->shape;
		SPH_ASSERT(s >= 0 && s < (int)N_OF(shape_bounds) && shape_bounds[s].lo);
		const struct cnode *nlo = value_node(item, shape_bounds[s].key_lo, item);
		const struct cnode *nhi = value_node(item, shape_bounds[s].key_hi, item);
		for (int a = 0; a < dim; a++)
			if (outside_domain(c, nlo, label, a, shape_bounds[s].lo, lo[a], false) ||
			    outside_domain(c, nhi, label, a, shape_bounds[s].hi, hi[a], true))
				break;
	}

	if (!spacing_ok || b->kind == CONFIG_BLOCK_VOID)
		return;
	config_fmt_double(x, sizeof(x), thin);
	/* With a relative tolerance: [10, 10.1] is one spacing of 0.1 although 10.1 - 10 is
	 * 0.09999999999999964 in floating point. */
	const double tol = 1.0 - 1e-9;
	if (thin < cfg->spacing * tol) {
		config_fmt_double(y, sizeof(y), cfg->spacing);
		if (!thin_what)
			config_error_at(
				c, item,
				"%s is %s thick on axis %c, less than one lattice spacing (%s): it "
				"would create no particles",
				label, x, axis_names[thin_axis], y);
		else
			config_error_at(
				c, item,
				"%s has %s %s, less than one lattice spacing (%s): it would "
				"create no particles",
				label, thin_what, x, y);
		return;
	}
	if (b->kind != CONFIG_BLOCK_SOLID || !config_field_ok(c, &cfg->support_factor))
		return;
	double h = cfg->support_factor * cfg->spacing;
	if (thin < h * tol) {
		config_fmt_double(y, sizeof(y), h);
		if (!thin_what)
			config_warning_at(
				c, item,
				"solid %s is %s thick on axis %c, thinner than the kernel support "
				"h = %s: fluid may leak through it",
				label, x, axis_names[thin_axis], y);
		else
			config_warning_at(
				c, item,
				"solid %s has %s %s, less than the kernel support h = %s: "
				"fluid may leak through it",
				label, thin_what, x, y);
	}
}

static void check_block_scene(struct ctx *c, int i, bool domain_ok, bool spacing_ok)
{
	const struct config_block *b = &c->cfg->blocks[i];
	char label[CONFIG_NAME_LEN + 40];
	if (!c->item_nodes[CFG_LIST_BLOCKS][i] || !config_field_ok(c, &b->kind) ||
	    !config_field_ok(c, &b->shape))
		return;
	if (config_field_ok(c, b->name))
		snprintf(label, sizeof(label), "block '%s' (" BLOCKS_KEY ".%d)", b->name, i);
	else
		snprintf(label, sizeof(label), BLOCKS_KEY ".%d", i);
	/* a mesh block whose mesh is not read (a checkpoint's config, or a problem already
	 * reported) gets the checks that need no mesh */
	struct mesh mesh;
	memset(&mesh, 0, sizeof mesh);
	const bool read = b->shape == CONFIG_SHAPE_MESH && check_mesh_block(c, i, label, &mesh);
	check_block_shape(c, i, domain_ok, spacing_ok, label, read ? &mesh : NULL);
	mesh_free(&mesh);
}

/* Gauge `i`: a name that can head a CSV column and is its own, a point inside the domain, and
 * for a height gauge room above it. */
static void check_gauge(struct ctx *c, int i, bool domain_ok)
{
	const struct config *cfg = c->cfg;
	const struct config_gauge *g = &cfg->gauges[i];
	struct cnode *item = c->item_nodes[CFG_LIST_GAUGES][i];
	const int dim = c->dim;
	char label[CONFIG_NAME_LEN + 40];
	if (!item)
		return;
	snprintf(label, sizeof(label), "gauge '%s' (" GAUGES_KEY ".%d)", g->name, i);
	if (config_field_ok(c, g->name)) {
		const struct cnode *at = value_node(item, "name", item);
		const char *bad = g->name + strspn(g->name, "abcdefghijklmnopqrstuvwxyz"
							    "ABCDEFGHIJKLMNOPQRSTUVWXYZ"
							    "0123456789_-.");
		if (!g->name[0] || *bad)
			config_error_at(c, at,
					GAUGES_KEY ".%d.name '%s': use letters, digits, '_', '-' "
						   "and '.' only (it heads a column of gauges.csv)",
					i, g->name);
		else if (strcmp(g->name, "time") == 0 || strcmp(g->name, "step") == 0)
			config_error_at(c, at,
					GAUGES_KEY ".%d.name '%s' is taken by a column of "
						   "gauges.csv",
					i, g->name);
		for (int j = 0; j < i; j++)
			if (config_field_ok(c, cfg->gauges[j].name) &&
			    strcmp(cfg->gauges[j].name, g->name) == 0) {
				config_error_at(c, at,
						GAUGES_KEY ".%d.name '%s' is the name of "
							   "" GAUGES_KEY ".%d too",
						i, g->name, j);
				break;
			}
	} else {
		snprintf(label, sizeof(label), GAUGES_KEY ".%d", i);
	}
	if (!domain_ok || !config_field_ok(c, g->point))
		return;
	const struct cnode *at = value_node(item, "point", item);
	for (int a = 0; a < dim; a++)
		if (outside_domain(c, at, label, a, "point", g->point[a], false) ||
		    outside_domain(c, at, label, a, "point", g->point[a], true))
			return;
	if (config_field_ok(c, &g->type) && g->type == CONFIG_GAUGE_HEIGHT &&
	    !(g->point[dim - 1] < cfg->domain_max[dim - 1]))
		config_error_at(
			c, at,
			"%s: a height gauge's point is the foot of its vertical line, below "
			"domain.max on axis %c",
			label, axis_names[dim - 1]);
}

/* Checks between keys, made only on values that passed their own checks. */
void config_check_scene(struct ctx *c)
{
	const struct config *cfg = c->cfg;
	int dim = c->dim;
	char x[32], y[32];
	if (!dim)
		return;

	bool domain_ok = config_field_ok(c, cfg->domain_min) && config_field_ok(c, cfg->domain_max);
	for (int a = 0; a < dim && domain_ok; a++) {
		if (!(cfg->domain_max[a] > cfg->domain_min[a])) {
			config_fmt_double(x, sizeof(x), cfg->domain_max[a]);
			config_fmt_double(y, sizeof(y), cfg->domain_min[a]);
			config_error_at(
				c, value_node(c->root, "domain.max", c->root),
				"domain.max must be greater than domain.min on axis %c (%s <= %s)",
				axis_names[a], x, y);
			domain_ok = false;
		}
	}

	bool spacing_ok = config_field_ok(c, &cfg->spacing);
	if (domain_ok && spacing_ok) {
		int amin = 0;
		for (int a = 1; a < dim; a++)
			if (cfg->domain_max[a] - cfg->domain_min[a] <
			    cfg->domain_max[amin] - cfg->domain_min[amin])
				amin = a;
		double ext = cfg->domain_max[amin] - cfg->domain_min[amin];
		if (cfg->spacing > ext) {
			config_fmt_double(x, sizeof(x), cfg->spacing);
			config_fmt_double(y, sizeof(y), ext);
			config_error_at(
				c, value_node(c->root, "particles.spacing", c->root),
				"particles.spacing (%s) is larger than the smallest domain extent "
				"(%s on axis %c)",
				x, y, axis_names[amin]);
		}
	}

	for (int i = 0; i < cfg->n_blocks; i++)
		check_block_scene(c, i, domain_ok, spacing_ok);
	for (int i = 0; i < cfg->n_gauges; i++)
		check_gauge(c, i, domain_ok);

	/* A periodic axis needs three cells, so that a cell's neighbours on either side of the
	 * seam are different cells: three kernel supports, with Verlet lists three times the
	 * support and the skin (their cells' side). */
	if (domain_ok && spacing_ok && config_field_ok(c, &cfg->periodic) &&
	    config_field_ok(c, &cfg->support_factor) && config_field_ok(c, &cfg->verlet_skin)) {
		const double h = cfg->support_factor * cfg->spacing;
		const double side = h * (1.0 + cfg->verlet_skin);
		for (int a = 0; a < dim; a++) {
			if (!(cfg->periodic & (1 << a)))
				continue;
			const double ext = cfg->domain_max[a] - cfg->domain_min[a];
			if (ext < 3.0 * side) {
				config_fmt_double(x, sizeof(x), ext);
				config_fmt_double(y, sizeof(y), 3.0 * side);
				config_error_at(
					c, value_node(c->root, "domain.periodic", c->root),
					cfg->verlet_skin > 0.0
						? "periodic axis %c is %s long, less than 3 kernel "
						  "supports with the Verlet skin (%s); lower "
						  "solver.verlet_skin or lengthen the axis"
						: "periodic axis %c is %s long, less than 3 kernel "
						  "supports (%s)",
					axis_names[a], x, y);
			}
		}
		if (dim == 2 && (cfg->periodic & 4))
			config_error_at(c, value_node(c->root, "domain.periodic", c->root),
					"axis z cannot be periodic in 2D");
	}
	if (config_field_ok(c, &cfg->density) && cfg->density == CONFIG_DENSITY_CONTINUITY &&
	    config_field_ok(c, &cfg->loop) && cfg->loop == CONFIG_LOOP_FUSED)
		config_error_at(
			c, value_node(c->root, "solver.loop", c->root),
			"solver.loop fused fuses the density summation into the force pass; "
			"physics.density.method continuity already needs one pass (use two_pass)");
	if (config_field_ok(c, &cfg->density) && cfg->density == CONFIG_DENSITY_SUMMATION &&
	    config_field_ok(c, &cfg->diffusion) && cfg->diffusion != CONFIG_DIFFUSION_NONE)
		config_error_at(
			c, value_node(c->root, "physics.density.diffusion", c->root),
			"physics.density.diffusion is a term of the continuity equation: it needs "
			"physics.density.method continuity");
	if (config_field_ok(c, &cfg->xsph_epsilon) &&
	    config_field_ok(c, &cfg->shifting_coefficient) && cfg->xsph_epsilon > 0.0 &&
	    cfg->shifting_coefficient > 0.0)
		config_error_at(
			c, value_node(c->root, "physics.shifting.coefficient", c->root),
			"physics.xsph and physics.shifting both correct how particles move: "
			"switch one of them off");
	/* Measured (docs/accuracy.md): the fused loop's density prediction diverged at
	 * time.safety 0.5 on both 2D validation cases, and at 0.25 still water was 9-14 %
	 * off (diverged with Wendland kernels); at 0.1 it matched two_pass. */
	if (config_field_ok(c, &cfg->loop) && cfg->loop == CONFIG_LOOP_FUSED &&
	    config_field_ok(c, &cfg->dt_safety) && cfg->dt_safety > 0.1 && cfg->dt_fixed == 0.0)
		config_warning_at(
			c,
			value_node(c->root, "time.safety",
				   value_node(c->root, "solver.loop", c->root)),
			"solver.loop fused above time.safety 0.1 was inaccurate (0.25) or "
			"diverged (0.5) in our measurements (docs/accuracy.md)");
	/* Measured on tests/data/tiny_dam_2d.yaml with walls h thick (docs/physics.md): at
	 * support_factor 6 the muller and cubic_spline kernels let 27 and 5 of 200 fluid
	 * particles through the floor within 1 s (pairing instability), wendland_c4 none. */
	if (config_field_ok(c, &cfg->support_factor) && config_field_ok(c, &cfg->kernel) &&
	    cfg->support_factor > 4.0 &&
	    (cfg->kernel == CONFIG_KERNEL_MULLER || cfg->kernel == CONFIG_KERNEL_CUBIC_SPLINE)) {
		config_fmt_double(x, sizeof(x), cfg->support_factor);
		config_warning_at(
			c, value_node(c->root, "particles.support_factor", c->root),
			"particles.support_factor %s with the %s kernel: above 4 the fluid "
			"clumped (pairing instability) and leaked through walls in our "
			"measurements, wendland_c4 did not (docs/physics.md)",
			x, config_kernel_names[cfg->kernel]);
	}
	/* Measured (make validate, energy_2d; docs/accuracy.md): with no viscosity to dissipate
	 * it, the muller kernel set gained 246 % of the initial kinetic energy in 0.5 s of an
	 * inviscid collision; cubic_spline and the Wendland kernels stayed within 1-8 %. */
	if (config_field_ok(c, &cfg->kernel) && cfg->kernel == CONFIG_KERNEL_MULLER &&
	    config_field_ok(c, &cfg->viscosity) && config_field_ok(c, &cfg->viscosity_mu) &&
	    config_field_ok(c, &cfg->viscosity_alpha) && config_field_ok(c, &cfg->viscosity_beta) &&
	    (cfg->viscosity == CONFIG_VISCOSITY_NONE ||
	     (cfg->viscosity == CONFIG_VISCOSITY_ARTIFICIAL && cfg->viscosity_alpha == 0.0 &&
	      cfg->viscosity_beta == 0.0) ||
	     ((cfg->viscosity == CONFIG_VISCOSITY_MULLER ||
	       cfg->viscosity == CONFIG_VISCOSITY_MORRIS) &&
	      cfg->viscosity_mu == 0.0)))
		config_warning_at(
			c,
			value_node(c->root, "physics.kernel",
				   value_node(c->root, "physics.viscosity.type", c->root)),
			"physics.kernel muller without viscosity does not conserve energy: it sums "
			"density with poly6 but takes the pressure force from the spiky gradient, "
			"so "
			"the force is not the gradient of the energy; an inviscid collision gained "
			"246 %% of its kinetic energy in 0.5 s in our measurement "
			"(docs/accuracy.md). "
			"with cubic_spline, wendland_c2 or wendland_c4 it stayed within 8 %%");
	/* The Adami wall pass runs between the density and the force pass, which the fused
	 * loop does in one traversal. */
	if (config_field_ok(c, &cfg->loop) && cfg->loop == CONFIG_LOOP_FUSED &&
	    config_field_ok(c, &cfg->wall_model) && cfg->wall_model == CONFIG_WALL_ADAMI)
		config_error_at(
			c, value_node(c->root, "physics.wall.model", c->root),
			"physics.wall.model adami needs solver.loop two_pass: the wall pressure is "
			"extrapolated between the density and the force pass, which the fused loop "
			"does in one traversal");
	/* Measured (docs/physics.md, "Corrected pressure gradient"): the corrected form with
	 * continuity density threw particles out of every free surface we ran (a dam break in
	 * 0.03 s, the still tank at 0.25 s); with every axis periodic there is none, and with
	 * the symmetric form at the surface (physics.corrected_surface) neither blew up. */
	if (config_field_ok(c, &cfg->pressure_form) &&
	    cfg->pressure_form == CONFIG_PRESSURE_CORRECTED && config_field_ok(c, &cfg->density) &&
	    cfg->density == CONFIG_DENSITY_CONTINUITY && config_field_ok(c, &cfg->periodic) &&
	    cfg->periodic != (1 << cfg->dimension) - 1 &&
	    config_field_ok(c, &cfg->corrected_surface) && cfg->corrected_surface == 0.0)
		config_error_at(
			c, value_node(c->root, "physics.pressure_form", c->root),
			"physics.pressure_form corrected with physics.density.method "
			"continuity needs every axis periodic (domain.periodic) or "
			"physics.corrected_surface (0.75): at a free surface the pair blew up "
			"in every run we made (docs/physics.md)");
	/* The surface threshold chooses where the corrected form gives way: nothing without it. */
	if (config_field_ok(c, &cfg->corrected_surface) && cfg->corrected_surface > 0.0 &&
	    config_field_ok(c, &cfg->pressure_form) &&
	    cfg->pressure_form != CONFIG_PRESSURE_CORRECTED)
		config_error_at(c, value_node(c->root, "physics.corrected_surface", c->root),
				"physics.corrected_surface chooses where the corrected pressure "
				"gradient gives way to the symmetric form and needs "
				"physics.pressure_form corrected");
	/* The delta+ weight is a factor of the shift's sum: without the shift it does nothing. */
	if (config_field_ok(c, &cfg->shifting_repulsion) && cfg->shifting_repulsion > 0.0 &&
	    config_field_ok(c, &cfg->shifting_coefficient) && cfg->shifting_coefficient == 0.0)
		config_error_at(c, value_node(c->root, "physics.shifting.repulsion", c->root),
				"physics.shifting.repulsion weights the shift's pairs and needs "
				"physics.shifting.coefficient > 0");
	/* The transport velocity moves the particles itself (Adami, Hu & Adams 2013): a second
	 * correction of the motion on top of it would count the regularisation twice; and its
	 * density is the summed one (the continuity rate would need the transport velocity;
	 * with the plain rate the Taylor-Green run at dx = 0.005 gained energy, docs/accuracy.md). */
	if (config_field_ok(c, &cfg->transport_background) && cfg->transport_background > 0.0) {
		const struct cnode *at = value_node(
			c->root, "physics.transport_velocity.background_pressure", c->root);
		if (config_field_ok(c, &cfg->xsph_epsilon) && cfg->xsph_epsilon > 0.0)
			config_error_at(c, at,
					"physics.transport_velocity and physics.xsph both correct "
					"how particles move: switch one of them off");
		if (config_field_ok(c, &cfg->shifting_coefficient) &&
		    cfg->shifting_coefficient > 0.0)
			config_error_at(c, at,
					"physics.transport_velocity and physics.shifting both "
					"correct how particles move: switch one of them off");
		if (config_field_ok(c, &cfg->density) && cfg->density == CONFIG_DENSITY_CONTINUITY)
			config_error_at(c, at,
					"physics.transport_velocity needs physics.density.method "
					"summation: the continuity rate would have to follow the "
					"transport velocity (Adami et al. 2013 sum the density)");
	}
	/* The no-slip velocity is an extrapolation of the Adami pass and enters only the
	 * Laplacian viscosity: anywhere else the key would be silently ignored. */
	if (config_field_ok(c, &cfg->wall_no_slip) && cfg->wall_no_slip &&
	    config_field_ok(c, &cfg->wall_model) && config_field_ok(c, &cfg->viscosity)) {
		if (cfg->wall_model != CONFIG_WALL_ADAMI)
			config_error_at(c, value_node(c->root, "physics.wall.no_slip", c->root),
					"physics.wall.no_slip needs physics.wall.model adami: the "
					"no-slip velocity is extrapolated in the Adami wall pass");
		else if (cfg->viscosity != CONFIG_VISCOSITY_MULLER &&
			 cfg->viscosity != CONFIG_VISCOSITY_MORRIS)
			config_error_at(
				c, value_node(c->root, "physics.wall.no_slip", c->root),
				"physics.wall.no_slip needs physics.viscosity.type muller or "
				"morris: the no-slip velocity enters the viscous Laplacian "
				"term (Adami et al. 2012, eq. 23)");
	}
	if (config_field_ok(c, &cfg->eos) && cfg->eos == CONFIG_EOS_TAIT &&
	    config_field_ok(c, &cfg->eos_sound_speed) && config_field_ok(c, &cfg->eos_max_speed) &&
	    cfg->eos_sound_speed == 0 && cfg->eos_max_speed == 0)
		config_error_at(c,
				value_node(c->root, "physics.eos.sound_speed",
					   value_node(c->root, "physics.eos.max_speed", c->root)),
				"physics.eos.sound_speed is 0, which derives it from "
				"physics.eos.max_speed, but that is 0 too");
}
