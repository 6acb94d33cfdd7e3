/* scene.h: initial particles from the config's blocks. */
#ifndef SPH_SCENE_H
#define SPH_SCENE_H

#include <stddef.h>

struct config;
struct config_block;
struct mesh;
struct particles;

/* The smallest axis-aligned box [lo, hi] that holds block b (its first `dim` axes); `m` is
 * a mesh block's mesh as scene_mesh_load placed it (NULL for other shapes). */
void scene_block_bounds(const struct config_block *b, const struct mesh *m, int dim, double lo[3],
			double hi[3]);
/* Whether the point q lies in block b (`m` as for scene_block_bounds). */
int scene_block_contains(const struct config_block *b, const struct mesh *m, int dim,
			 const double q[3]);

/* The mesh of block b (shape mesh): read from b->path (absolute), checked closed, scaled,
 * rotated and translated as the block says, indexed (mesh.h). Returns 0; or -1, with nothing
 * allocated and "PATH:LINE: problem" (or "PATH: byte N: problem") in err. */
int scene_mesh_load(const struct config_block *b, struct mesh *m, char *err, size_t size);

/* The particles of a block of shape `file`: n positions, and velocities and densities when
 * the file has them (v[0], rho NULL otherwise). */
struct scene_points {
	size_t n;
	double *x[3], *v[3], *rho;
};
/* Read block b's file (b->path, absolute), for a scene of `dim` dimensions: an sph-run
 * snapshot (.h5 or .hdf5: the particles of the block's kind) or CSV (any other name).
 * Returns 0; or -1, with nothing allocated and "PATH:LINE: problem" in err. */
int scene_file_read(const struct config_block *b, int dim, struct scene_points *pts, char *err,
		    size_t size);
void scene_points_free(struct scene_points *pts);

/* Number of lattice points the blocks cover (fluid and solid), without allocating them. */
size_t scene_count(const struct config *cfg, size_t *n_fluid, size_t *n_solid);

/* Fill `p` (initialised here) with the blocks' particles: positions on the lattice
 * domain_min + (i + 1/2) dx, mass rho0 dx^dim, the block's velocity, density rho0, ids in
 * creation order. A block has the lattice points inside its shape (with a `shell`, those
 * within shell spacings of its surface); a point that several blocks have belongs to the
 * first of them, and a block leaves out the points of the blocks it `subtract`s; a `void`
 * block makes no particles of its points. A file block adds its file's particles (at the
 * lattice mass; velocities and densities from the file when it has them) and has no
 * lattice points. */
void scene_create(const struct config *cfg, struct particles *p);

#endif
