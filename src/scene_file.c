/* scene_file.c: the particles of a block of shape `file` (config.h): an sph-run snapshot, or
 * CSV with a header line. Read at config validation (config_scene.c, which reports what is
 * wrong with the file) and again when the scene is built (scene.c). */
#include "scene.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "config.h"
#include "log.h"
#include "output.h"
#include "particles.h"

/* The CSV columns a file may have, in the order of struct scene_points' arrays. */
enum { COL_X, COL_Y, COL_Z, COL_VX, COL_VY, COL_VZ, COL_RHO, COL_N };
static const char *const col_names[COL_N] = { "x", "y", "z", "vx", "vy", "vz", "rho" };

void scene_points_free(struct scene_points *pts)
{
	for (int d = 0; d < 3; d++) {
		free(pts->x[d]);
		free(pts->v[d]);
	}
	free(pts->rho);
	memset(pts, 0, sizeof *pts);
}

/* Room for `cap` points in every array the file has. */
static void points_grow(struct scene_points *pts, const int *has, size_t cap)
{
	for (int c = 0; c < COL_N; c++) {
		if (!has[c])
			continue;
		double **a = c < COL_VX    ? &pts->x[c]
			     : c < COL_RHO ? &pts->v[c - COL_VX]
					   : &pts->rho;
		*a = sph_realloc(*a, cap * sizeof **a, "file block");
	}
}

/* The next field of a CSV line: the text up to a comma or the end, blanks trimmed; *more
 * says whether a comma followed it (another field, maybe empty). */
static char *csv_field(char **s, int *more)
{
	char *f = *s, *end = f + strcspn(f, ",");
	*more = *end == ',';
	*s = *more ? end + 1 : end;
	*end = '\0';
	while (*f == ' ' || *f == '\t')
		f++;
	for (char *e = f + strlen(f); e > f && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r');)
		*--e = '\0';
	return f;
}

/* CSV: a header naming the columns (col_names), then one particle a line. Blank lines and
 * lines starting with '#' are skipped. */
static int read_csv(const char *path, FILE *f, int dim, struct scene_points *pts, char *err,
		    size_t size)
{
	char *line = NULL;
	size_t cap_line = 0, cap = 0;
	ssize_t len;
	long lineno = 0;
	int cols[COL_N], ncol = 0, has[COL_N] = { 0 }, rc = -1;
	while ((len = getline(&line, &cap_line, f)) >= 0) {
		lineno++;
		if ((size_t)len != strlen(line)) {
			log_fail(err, size, "%s:%ld: a NUL byte: not a text file", path, lineno);
			goto out;
		}
		char *s = line;
		s[strcspn(s, "\n")] = '\0';
		if (s[strspn(s, " \t\r")] == '\0' || s[strspn(s, " \t")] == '#')
			continue;
		int more = 1;
		if (ncol == 0) { /* the header */
			while (more) {
				const char *name = csv_field(&s, &more);
				int c = 0;
				while (c < COL_N && strcmp(name, col_names[c]) != 0)
					c++;
				if (c == COL_N) {
					log_fail(err, size,
						 "%s:%ld: unknown column '%.40s' (the columns are "
						 "x, y, "
						 "z, vx, vy, vz and rho)",
						 path, lineno, name);
					goto out;
				}
				if (has[c]) {
					log_fail(err, size, "%s:%ld: column '%s' twice", path,
						 lineno, name);
					goto out;
				}
				has[c] = 1;
				cols[ncol++] = c;
			}
			const int zs = has[COL_Z] + has[COL_VZ];
			if (!has[COL_X] || !has[COL_Y] || (dim == 3 && !has[COL_Z])) {
				log_fail(err, size, "%s:%ld: the header must name x, y%s", path,
					 lineno, dim == 3 ? " and z" : "");
				goto out;
			}
			if (dim == 2 && zs) {
				log_fail(err, size, "%s:%ld: a z column in a 2D scene", path,
					 lineno);
				goto out;
			}
			const int nv = has[COL_VX] + has[COL_VY] + has[COL_VZ];
			if (nv && nv != dim) {
				log_fail(err, size,
					 "%s:%ld: velocities need every component (vx, vy%s) or "
					 "none",
					 path, lineno, dim == 3 ? ", vz" : "");
				goto out;
			}
			continue;
		}
		if (pts->n == cap) {
			cap = cap ? 2 * cap : 1024;
			points_grow(pts, has, cap);
		}
		for (int k = 0; k < ncol; k++) {
			if (!more) {
				log_fail(err, size, "%s:%ld: %d of the header's %d fields", path,
					 lineno, k, ncol);
				goto out;
			}
			const char *field = csv_field(&s, &more);
			char *stop;
			errno = 0;
			const double v = strtod(field, &stop);
			if (!*field || *stop || errno == ERANGE || !isfinite(v)) {
				log_fail(err, size,
					 "%s:%ld: column %s: '%.40s' is not a finite number", path,
					 lineno, col_names[cols[k]], field);
				goto out;
			}
			const int c = cols[k];
			double *a = c < COL_VX    ? pts->x[c]
				    : c < COL_RHO ? pts->v[c - COL_VX]
						  : pts->rho;
			a[pts->n] = v;
		}
		if (more) {
			log_fail(err, size, "%s:%ld: more fields than the header's %d", path,
				 lineno, ncol);
			goto out;
		}
		if (has[COL_RHO] && !(pts->rho[pts->n] > 0.0)) {
			log_fail(err, size, "%s:%ld: rho must be > 0", path, lineno);
			goto out;
		}
		pts->n++;
	}
	if (ferror(f))
		log_fail(err, size, "%s: cannot read: %s", path, strerror(errno));
	else if (ncol == 0)
		log_fail(err, size, "%s: no header line (x, y%s, ...)", path,
			 dim == 3 ? ", z" : "");
	else if (pts->n == 0)
		log_fail(err, size, "%s: no particle after the header", path);
	else
		rc = 0;
out:
	free(line);
	return rc;
}

/* An sph-run snapshot: the particles of the block's kind, with their velocities and
 * densities. */
static int read_snapshot(const struct config_block *b, int dim, struct scene_points *pts, char *err,
			 size_t size)
{
	struct output_header h;
	struct particles p;
	if (output_snapshot_read(b->path, &h, &p, NULL))
		return log_fail(err, size, "%s: cannot read it as an sph-run snapshot (above)",
				b->path);
	int rc = -1;
	if (h.dim != dim) {
		log_fail(err, size, "%s: a snapshot of a %dD scene, this one is %dD", b->path,
			 h.dim, dim);
		goto out;
	}
	const int kind = b->kind == CONFIG_BLOCK_FLUID ? PARTICLES_FLUID : PARTICLES_SOLID;
	size_t n = 0;
	for (size_t i = 0; i < p.n; i++)
		n += p.kind[i] == kind;
	if (n == 0) {
		log_fail(err, size, "%s: no %s particle in the snapshot", b->path,
			 kind == PARTICLES_FLUID ? "fluid" : "solid");
		goto out;
	}
	const int has[COL_N] = { 1, 1, dim == 3, 1, 1, dim == 3, 1 };
	points_grow(pts, has, n);
	for (size_t i = 0; i < p.n; i++) {
		if (p.kind[i] != kind)
			continue;
		for (int d = 0; d < dim; d++) {
			pts->x[d][pts->n] = p.x[d][i];
			pts->v[d][pts->n] = p.v[d][i];
		}
		pts->rho[pts->n] = p.rho[i];
		pts->n++;
	}
	rc = 0;
out:
	particles_free(&p);
	return rc;
}

static int ends_with(const char *s, const char *suffix)
{
	const size_t n = strlen(s), k = strlen(suffix);
	return n >= k && strcmp(s + n - k, suffix) == 0;
}

int scene_file_read(const struct config_block *b, int dim, struct scene_points *pts, char *err,
		    size_t size)
{
	memset(pts, 0, sizeof *pts);
	struct stat st;
	if (stat(b->path, &st) != 0)
		return log_fail(err, size, "%s: %s", b->path, strerror(errno));
	if (!S_ISREG(st.st_mode))
		return log_fail(err, size, "%s: not a regular file", b->path);
	int rc;
	if (ends_with(b->path, ".h5") || ends_with(b->path, ".hdf5")) {
		rc = read_snapshot(b, dim, pts, err, size);
	} else {
		FILE *f = fopen(b->path, "r");
		if (!f)
			return log_fail(err, size, "%s: %s", b->path, strerror(errno));
		rc = read_csv(b->path, f, dim, pts, err, size);
		fclose(f);
	}
	if (rc)
		scene_points_free(pts);
	return rc;
}
