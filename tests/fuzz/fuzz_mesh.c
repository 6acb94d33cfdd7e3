/* fuzz_mesh.c: the mesh readers (mesh.c) as a `mesh` block's file reaches them. The input's
 * first byte picks the format (even: .stl, odd: .obj); the rest is the file, written to a
 * temporary file (in /dev/shm when there is one) and read with mesh_read. What must hold,
 * besides no crash, sanitizer report or leak: a mesh that reads has triangles, each of three
 * distinct vertices that exist, bounds that hold every vertex; a closed one, placed and
 * indexed, says no point outside its bounds is inside, and its distance never exceeds the cap. */
#include <string.h>
#include <unistd.h>

#include "fuzz.h"
#include "log.h"
#include "mesh.h"

static char dir[64];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc;
	(void)argv;
	log_quiet = 1;
	snprintf(dir, sizeof dir, "%s", access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
	return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < 1)
		return 0;
	char path[128], err[2048];
	snprintf(path, sizeof path, "%s/fuzz-mesh-%ld.%s", dir, (long)getpid(),
		 data[0] & 1 ? "obj" : "stl");
	FILE *f = fopen(path, "wb");
	if (!f || fwrite(data + 1, 1, size - 1, f) != size - 1 || fclose(f))
		fuzz_fail("cannot write the temporary file");
	struct mesh m;
	const int rc = mesh_read(&m, path, err, sizeof err);
	unlink(path);
	if (rc) {
		if (!strstr(err, path))
			fuzz_fail("a read error that does not name the file");
		return 0;
	}
	if (m.n_tri == 0)
		fuzz_fail("a mesh without triangles was accepted");
	for (size_t t = 0; t < m.n_tri; t++) {
		const size_t *v = m.tri[t];
		if (v[0] >= m.n_vert || v[1] >= m.n_vert || v[2] >= m.n_vert || v[0] == v[1] ||
		    v[1] == v[2] || v[0] == v[2])
			fuzz_fail("a triangle with a missing or repeated vertex");
	}
	for (size_t v = 0; v < m.n_vert; v++)
		for (int d = 0; d < 3; d++)
			if (!(m.vert[v][d] >= m.lo[d] && m.vert[v][d] <= m.hi[d]))
				fuzz_fail("a vertex outside the bounds");
	if (mesh_check_closed(&m, path, err, sizeof err) == 0) {
		const double one[3] = { 1, 2, 0.5 }, rot[3] = { 30, 0, 90 }, tr[3] = { 1, 0, -1 };
		mesh_transform(&m, one, rot, tr);
		mesh_index(&m);
		for (size_t v = 0; v < m.n_vert && v < 64; v++) {
			const double *x = m.vert[v];
			const double q[3] = { x[0], x[1] + 1e-3, x[2] - 1e-3 };
			(void)mesh_contains(&m, q);
			if (mesh_distance(&m, q, 0.25) > 0.25)
				fuzz_fail("a distance beyond its cap");
			const double out[3] = { m.hi[0] + 1, x[1], x[2] };
			if (mesh_contains(&m, out))
				fuzz_fail("a point outside the bounds is inside");
		}
	}
	mesh_free(&m);
	return 0;
}
