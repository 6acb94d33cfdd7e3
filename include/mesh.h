/* mesh.h: closed triangle meshes for the `mesh` shape of a block (scene.c): read from STL
 * (ASCII or binary) or OBJ, vertices welded, checked closed, placed by a scale, rotation and
 * translation, and asked whether a point lies inside and how far it is from the surface. */
#ifndef SPH_MESH_H
#define SPH_MESH_H

#include <stddef.h>

struct mesh {
	size_t n_vert, n_tri;
	double (*vert)[3];   /* welded vertices: one per distinct position in the file */
	size_t (*tri)[3];    /* each triangle's three vertices; no two of them the same */
	double lo[3], hi[3]; /* bounds of the vertices */
	/* The (y, z) index of mesh_index: nu x nv columns of size du x dv over [lo, hi], each
	 * listing the triangles whose (y, z) bounding box meets it, items[start[c] ..
	 * start[c + 1]). */
	int nu, nv;
	double du, dv;
	size_t *start, *items;
};

/* Read `path` (.stl: binary when the file is exactly 84 + 50 n bytes for the n that its header
 * gives, ASCII otherwise; .obj: `v` and `f` statements, faces of more than three corners split
 * into a fan) into `m`, welding corners of bitwise-equal coordinates into one vertex and
 * dropping triangles that have a vertex twice. Returns 0; or -1 with nothing allocated and
 * "PATH:LINE: problem" (ASCII) or "PATH: byte N: problem" (binary STL) in err. */
int mesh_read(struct mesh *m, const char *path, char *err, size_t size);

/* 0 when every edge is shared by an even number of triangles (a closed surface); else -1
 * with the number of open edges and where one of them is in err ("PATH: ..."). */
int mesh_check_closed(const struct mesh *m, const char *path, char *err, size_t size);

/* x' = R (scale * x) + translate for every vertex, R = Rz(rotate[2]) Ry(rotate[1])
 * Rx(rotate[0]) (degrees, counter-clockwise about x, then y, then z; multiples of 90 exact);
 * then the bounds. Drops the index: call mesh_index after it. */
void mesh_transform(struct mesh *m, const double scale[3], const double rotate[3],
		    const double translate[3]);

/* Build the (y, z) index that mesh_contains and mesh_distance use. */
void mesh_index(struct mesh *m);

/* Whether q lies inside the closed mesh: the parity of the triangles that a ray from q towards
 * +x crosses. A ray through an edge or a vertex counts one of the triangles there, the same one
 * from any point (the top-left rule on the triangles' (y, z) projections, from edge functions
 * evaluated from the same end of an edge by every triangle that has it). */
int mesh_contains(const struct mesh *m, const double q[3]);

/* The distance from q to the nearest triangle, or r when none is nearer than r. */
double mesh_distance(const struct mesh *m, const double q[3], double r);

/* The enclosed volume by the divergence theorem (sum of the signed tetrahedra from the
 * origin), its absolute value: exact for a consistently oriented closed mesh. */
double mesh_volume(const struct mesh *m);

/* mesh_read, mesh_check_closed, mesh_transform and mesh_index in one: 0, or -1 with nothing
 * allocated and the problem in err. */
int mesh_load(struct mesh *m, const char *path, const double scale[3], const double rotate[3],
	      const double translate[3], char *err, size_t size);

void mesh_free(struct mesh *m);

#endif
