/* scene.c: lattice filling of particle blocks. */
#include "scene.h"

#include <math.h>
#include <string.h>

#include "config.h"
#include "log.h"
#include "mesh.h"
#include "particles.h"

/* The cylinder's unit axis. */
static void scene_unit_axis(const struct config_block *b, double a[3])
{
	const double n =
		sqrt(b->axis[0] * b->axis[0] + b->axis[1] * b->axis[1] + b->axis[2] * b->axis[2]);
	for (int d = 0; d < 3; d++)
		a[d] = b->axis[d] / n;
}

int scene_mesh_load(const struct config_block *b, struct mesh *m, char *err, size_t size)
{
	return mesh_load(m, b->path, b->scale, b->rotate, b->translate, err, size);
}

void scene_block_bounds(const struct config_block *b, const struct mesh *m, int dim, double lo[3],
			double hi[3])
{
	double a[3] = { 0, 0, 0 };
	if (b->shape == CONFIG_SHAPE_CYLINDER)
		scene_unit_axis(b, a);
	for (int d = 0; d < dim; d++) {
		switch (b->shape) {
		case CONFIG_SHAPE_BOX:
			lo[d] = b->min[d];
			hi[d] = b->max[d];
			break;
		case CONFIG_SHAPE_SPHERE:
			lo[d] = b->center[d] - b->radius;
			hi[d] = b->center[d] + b->radius;
			break;
		case CONFIG_SHAPE_CYLINDER: {
			/* the end discs' extent along d: half the length times |a_d|, plus the
			 * radius times the sine of the angle between the axis and axis d */
			const double s = 1.0 - a[d] * a[d];
			const double e = 0.5 * b->length * fabs(a[d]) +
					 b->radius * (s > 0.0 ? sqrt(s) : 0.0);
			lo[d] = b->center[d] - e;
			hi[d] = b->center[d] + e;
			break;
		}
		case CONFIG_SHAPE_POLYGON:
			lo[d] = hi[d] = b->polygon.xy[0][d];
			for (int i = 1; i < b->polygon.n; i++) {
				lo[d] = fmin(lo[d], b->polygon.xy[i][d]);
				hi[d] = fmax(hi[d], b->polygon.xy[i][d]);
			}
			break;
		case CONFIG_SHAPE_MESH:
			lo[d] = m ? m->lo[d] : INFINITY;
			hi[d] = m ? m->hi[d] : -INFINITY;
			break;
		case CONFIG_SHAPE_FILE: /* no region: its particles are where its file says */
			lo[d] = INFINITY;
			hi[d] = -INFINITY;
			break;
		}
	}
}

int scene_block_contains(const struct config_block *b, const struct mesh *m, int dim,
			 const double q[3])
{
	double e[3] = { 0, 0, 0 }, r2 = 0.0;
	switch (b->shape) {
	case CONFIG_SHAPE_BOX:
		for (int d = 0; d < dim; d++)
			if (!(q[d] >= b->min[d] && q[d] < b->max[d]))
				return 0;
		return 1;
	case CONFIG_SHAPE_SPHERE:
		for (int d = 0; d < dim; d++) {
			e[d] = q[d] - b->center[d];
			r2 += e[d] * e[d];
		}
		return r2 <= b->radius * b->radius;
	case CONFIG_SHAPE_CYLINDER: {
		/* t: the coordinate along the axis from the midpoint; the rest is radial */
		double a[3];
		scene_unit_axis(b, a);
		double t = 0.0;
		for (int d = 0; d < 3; d++) {
			e[d] = q[d] - b->center[d];
			t += e[d] * a[d];
		}
		for (int d = 0; d < 3; d++) {
			const double radial = e[d] - t * a[d];
			r2 += radial * radial;
		}
		return fabs(t) <= 0.5 * b->length && r2 <= b->radius * b->radius;
	}
	case CONFIG_SHAPE_POLYGON: {
		/* The crossing-number (even-odd) test (Shimrat 1962; Haines 1994): count the
		 * edges that a ray from q towards +x crosses. An edge spans [y_lo, y_hi) in y and
		 * is crossed when q lies left of it, so a point on a lower or left edge is inside
		 * and one on an upper or right edge outside, as for a box; horizontal edges are
		 * never crossed (no division by zero). */
		const struct config_polygon *pg = &b->polygon;
		int in = 0;
		for (int i = 0, j = pg->n - 1; i < pg->n; j = i++) {
			const double xi = pg->xy[i][0], yi = pg->xy[i][1];
			const double xj = pg->xy[j][0], yj = pg->xy[j][1];
			if ((yi > q[1]) != (yj > q[1]) &&
			    q[0] < xi + (q[1] - yi) * (xj - xi) / (yj - yi))
				in = !in;
		}
		return in;
	}
	case CONFIG_SHAPE_MESH:
		return m && mesh_contains(m, q);
	case CONFIG_SHAPE_FILE: /* claims no volume */
		return 0;
	}
	return 0;
}

/* How deep q, a point inside block b's shape (scene_block_has asks only then), lies: its
 * distance to the surface. A box: to its nearest face; a sphere: the radius less the
 * distance to the centre; a cylinder: the smaller of the radius less the distance to the axis
 * and half the length less the distance along it; a polygon: to its nearest edge; a mesh: to
 * its nearest triangle, as far as `reach` (nearer than that is all a shell asks). For
 * b->shell only. */
static double scene_block_depth(const struct config_block *b, const struct mesh *m, int dim,
				const double q[3], double reach)
{
	double depth = INFINITY, e[3] = { 0, 0, 0 }, r2 = 0.0;
	switch (b->shape) {
	case CONFIG_SHAPE_BOX:
		for (int d = 0; d < dim; d++)
			depth = fmin(depth, fmin(q[d] - b->min[d], b->max[d] - q[d]));
		return depth;
	case CONFIG_SHAPE_SPHERE:
		for (int d = 0; d < dim; d++) {
			e[d] = q[d] - b->center[d];
			r2 += e[d] * e[d];
		}
		return b->radius - sqrt(r2);
	case CONFIG_SHAPE_CYLINDER: {
		double a[3], t = 0.0;
		scene_unit_axis(b, a);
		for (int d = 0; d < 3; d++) {
			e[d] = q[d] - b->center[d];
			t += e[d] * a[d];
		}
		for (int d = 0; d < 3; d++)
			r2 += (e[d] - t * a[d]) * (e[d] - t * a[d]);
		return fmin(b->radius - sqrt(r2), 0.5 * b->length - fabs(t));
	}
	case CONFIG_SHAPE_POLYGON: {
		const struct config_polygon *pg = &b->polygon;
		for (int i = 0, j = pg->n - 1; i < pg->n; j = i++) {
			/* the nearest point of edge j-i: the projection, clamped to the edge */
			const double ex = pg->xy[i][0] - pg->xy[j][0],
				     ey = pg->xy[i][1] - pg->xy[j][1];
			const double px = q[0] - pg->xy[j][0], py = q[1] - pg->xy[j][1];
			const double s =
				fmin(fmax((px * ex + py * ey) / (ex * ex + ey * ey), 0.0), 1.0);
			depth = fmin(depth, hypot(px - s * ex, py - s * ey));
		}
		return depth;
	}
	case CONFIG_SHAPE_MESH:
		return mesh_distance(m, q, reach);
	case CONFIG_SHAPE_FILE:
		return -INFINITY;
	}
	return -INFINITY;
}

/* Whether block b takes the lattice point q of spacing dx: inside its shape, and with a
 * shell within b->shell spacings of the surface. (Not yet whether an earlier or a subtracted
 * block has it: scene_visit.) */
static inline int scene_block_has(const struct config_block *b, const struct mesh *m, int dim,
				  double dx, const double q[3])
{
	if (!scene_block_contains(b, m, dim, q))
		return 0;
	return b->shell == 0 ||
	       scene_block_depth(b, m, dim, q, (double)b->shell * dx) < (double)b->shell * dx;
}

/* Whether a block that block b subtracts has q (`meshes`: the mesh blocks' meshes, by block
 * index). */
static int scene_subtracted(const struct config *cfg, const struct mesh *meshes,
			    const struct config_block *b, double dx, const double q[3])
{
	for (int k = 0; k < b->subtract.n; k++)
		for (int e = 0; e < cfg->n_blocks; e++) {
			const struct config_block *o = &cfg->blocks[e];
			if (o != b && strcmp(o->name, b->subtract.name[k]) == 0 &&
			    scene_block_has(o, &meshes[e], cfg->dimension, dx, q))
				return 1;
		}
	return 0;
}

/* The initial velocity of a particle of block b at q. */
static void scene_velocity(const struct config *cfg, const struct config_block *b,
			   const double q[3], double v[3])
{
	for (int d = 0; d < 3; d++)
		v[d] = b->velocity[d];
	if (b->flow != CONFIG_FLOW_TAYLOR_GREEN)
		return;
	/* Taylor & Green (1937): the decaying vortex array, u_max(t) = U exp(-2 nu k^2 t) */
	const double pi = 3.14159265358979323846, U = b->velocity[0];
	const double k = 2.0 * pi / (cfg->domain_max[0] - cfg->domain_min[0]);
	const double x = q[0] - cfg->domain_min[0], y = q[1] - cfg->domain_min[1];
	v[0] = -U * cos(k * x) * sin(k * y);
	v[1] = U * sin(k * x) * cos(k * y);
	v[2] = 0.0;
}

/* Lattice index range [lo, hi) of block b along axis d. */
static void scene_block_range(const struct config *cfg, const struct config_block *b,
			      const struct mesh *m, int d, long *lo, long *hi)
{
	double lo_b[3], hi_b[3];
	scene_block_bounds(b, m, cfg->dimension, lo_b, hi_b);
	const double a = lo_b[d], z = hi_b[d];
	const double o = cfg->domain_min[d], dx = cfg->spacing;
	*lo = (long)floor((a - o) / dx - 0.5) - 1;
	*hi = (long)ceil((z - o) / dx - 0.5) + 2;
	const long nmax = (long)ceil((cfg->domain_max[d] - o) / dx);
	if (*lo < 0)
		*lo = 0;
	if (*hi > nmax)
		*hi = nmax;
}

_Static_assert(CONFIG_MAX_BLOCKS <= 256, "a block index fits particles.block");

/* With moving blocks, particle n's block and its position in the scene (motion.h). */
static void scene_origin(struct particles *p, size_t n, int block)
{
	if (!p->block)
		return;
	p->block[n] = (uint8_t)block;
	for (int d = 0; d < p->dim; d++)
		p->x0[d][n] = p->x[d][n];
}

/* Block b of shape file: its particles at p's index n on (with `p` NULL it only counts).
 * The file was checked when the config was loaded; one that no longer reads is fatal. */
static size_t scene_file_block(const struct config *cfg, const struct config_block *b,
			       struct particles *p, size_t n)
{
	const int dim = cfg->dimension;
	struct scene_points pts;
	char err[CONFIG_FILE_LEN + 256];
	if (scene_file_read(b, dim, &pts, err, sizeof err))
		log_fatal(SPH_EXIT_IO, "block '%s': %s", b->name, err);
	const double mass = cfg->rest_density * pow(cfg->spacing, dim);
	for (size_t j = 0; p && j < pts.n; j++, n++) {
		double q[3] = { 0, 0, 0 }, v[3];
		for (int d = 0; d < dim; d++)
			q[d] = pts.x[d][j];
		scene_velocity(cfg, b, q, v);
		for (int d = 0; d < dim; d++) {
			p->x[d][n] = q[d];
			p->v[d][n] = b->kind != CONFIG_BLOCK_FLUID ? 0.0
				     : pts.v[0]                    ? pts.v[d][j]
								   : v[d];
		}
		p->m[n] = mass;
		p->rho[n] = pts.rho ? pts.rho[j] : cfg->rest_density;
		if (p->rho_prev)
			p->rho_prev[n] = p->rho[n];
		p->kind[n] = b->kind == CONFIG_BLOCK_FLUID ? PARTICLES_FLUID : PARTICLES_SOLID;
		p->id[n] = (int64_t)n;
		scene_origin(p, n, (int)(b - cfg->blocks));
	}
	const size_t count = pts.n;
	scene_points_free(&pts);
	return count;
}

/* The mesh blocks' meshes, placed, by block index (zeroed for the other blocks). They were
 * checked when the config was loaded: one that no longer reads is fatal. */
static struct mesh *scene_meshes_load(const struct config *cfg)
{
	struct mesh *meshes = sph_calloc((size_t)cfg->n_blocks, sizeof *meshes, "scene meshes");
	for (int bi = 0; bi < cfg->n_blocks; bi++) {
		char err[CONFIG_FILE_LEN + 256];
		if (cfg->blocks[bi].shape == CONFIG_SHAPE_MESH &&
		    scene_mesh_load(&cfg->blocks[bi], &meshes[bi], err, sizeof err))
			log_fatal(SPH_EXIT_IO, "block '%s': %s", cfg->blocks[bi].name, err);
	}
	return meshes;
}

static void scene_meshes_free(const struct config *cfg, struct mesh *meshes)
{
	for (int bi = 0; bi < cfg->n_blocks; bi++)
		mesh_free(&meshes[bi]);
	free(meshes);
}

/* Visit every lattice point of every block that is not claimed by an earlier block (a file
 * block: every particle of its file); `meshes` from scene_meshes_load. With `p` NULL it only
 * counts. */
static size_t scene_visit(const struct config *cfg, const struct mesh *meshes, struct particles *p,
			  size_t *n_fluid, size_t *n_solid)
{
	const int dim = cfg->dimension;
	const double dx = cfg->spacing;
	const double mass = cfg->rest_density * pow(dx, dim);
	size_t n = 0, nf = 0, ns = 0;
	for (int bi = 0; bi < cfg->n_blocks; bi++) {
		const struct config_block *b = &cfg->blocks[bi];
		const struct mesh *m = &meshes[bi];
		if (b->shape == CONFIG_SHAPE_FILE) {
			const size_t k = scene_file_block(cfg, b, p, n);
			n += k;
			*(b->kind == CONFIG_BLOCK_FLUID ? &nf : &ns) += k;
			continue;
		}
		long lo[3] = { 0, 0, 0 }, hi[3] = { 1, 1, 1 };
		for (int d = 0; d < dim; d++)
			scene_block_range(cfg, b, m, d, &lo[d], &hi[d]);
		for (long k = lo[2]; k < hi[2]; k++)
			for (long j = lo[1]; j < hi[1]; j++)
				for (long i = lo[0]; i < hi[0]; i++) {
					const long idx[3] = { i, j, k };
					double q[3] = { 0, 0, 0 };
					for (int d = 0; d < dim; d++)
						q[d] = cfg->domain_min[d] +
						       ((double)idx[d] + 0.5) * dx;
					if (!scene_block_has(b, m, dim, dx, q))
						continue;
					int taken = 0;
					for (int e = 0; e < bi && !taken; e++)
						taken = scene_block_has(&cfg->blocks[e], &meshes[e],
									dim, dx, q);
					if (taken || (b->subtract.n &&
						      scene_subtracted(cfg, meshes, b, dx, q)))
						continue;
					if (b->kind == CONFIG_BLOCK_VOID)
						continue; /* claims the point, makes nothing */
					if (p) {
						double v[3];
						scene_velocity(cfg, b, q, v);
						for (int d = 0; d < dim; d++) {
							p->x[d][n] = q[d];
							p->v[d][n] = b->kind == CONFIG_BLOCK_FLUID
									     ? v[d]
									     : 0.0;
						}
						p->m[n] = mass;
						p->rho[n] = cfg->rest_density;
						if (p->rho_prev)
							p->rho_prev[n] = cfg->rest_density;
						p->kind[n] = b->kind == CONFIG_BLOCK_FLUID
								     ? PARTICLES_FLUID
								     : PARTICLES_SOLID;
						p->id[n] = (int64_t)n;
						scene_origin(p, n, bi);
					}
					n++;
					if (b->kind == CONFIG_BLOCK_FLUID)
						nf++;
					else
						ns++;
				}
	}
	if (n_fluid)
		*n_fluid = nf;
	if (n_solid)
		*n_solid = ns;
	return n;
}

size_t scene_count(const struct config *cfg, size_t *n_fluid, size_t *n_solid)
{
	struct mesh *meshes = scene_meshes_load(cfg);
	const size_t n = scene_visit(cfg, meshes, NULL, n_fluid, n_solid);
	scene_meshes_free(cfg, meshes);
	return n;
}

void scene_create(const struct config *cfg, struct particles *p)
{
	size_t nf, ns;
	struct mesh *meshes = scene_meshes_load(cfg); /* read once for both passes */
	const size_t n = scene_visit(cfg, meshes, NULL, &nf, &ns);
	particles_init(p, cfg->dimension, n, particles_modules(cfg));
	scene_visit(cfg, meshes, p, NULL, NULL);
	scene_meshes_free(cfg, meshes);
	p->n_fluid = nf;
	p->n_solid = ns;
}
