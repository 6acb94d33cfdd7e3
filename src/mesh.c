/* mesh.c: triangle meshes from STL and OBJ files (mesh.h).
 *
 * The readers are our own rather than a library's: Debian's libassimp (5.2.5, 9.8 MB and a C++
 * runtime) reports a truncated binary STL as "Failed to determine STL storage representation",
 * an OBJ vertex "v 1 x 0" as "vertex index out of range", an ASCII number without the line, and
 * reads NaN coordinates without complaint (docs/config.md, `mesh`). STL and the geometric part
 * of OBJ are small formats; here every problem names its line or byte. */
#include "mesh.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "log.h"

/* ---- reading ---------------------------------------------------------------------------- */

/* The triangles' corners as the file gives them, three per triangle. */
struct corners {
	size_t n, cap;
	double (*x)[3];
};

static void corners_add(struct corners *c, const double x[3])
{
	if (c->n == c->cap) {
		c->cap = c->cap ? 2 * c->cap : 768;
		c->x = sph_realloc(c->x, c->cap * sizeof *c->x, "mesh");
	}
	memcpy(c->x[c->n++], x, sizeof *c->x);
}

/* The whole file, NUL-terminated (the terminator is not counted in *len). */
static int read_all(const char *path, char **buf, size_t *len, char *err, size_t size)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return log_fail(err, size, "%s: %s", path, strerror(errno));
	size_t cap = 1 << 16, n = 0, got;
	char *b = sph_malloc(cap, "mesh file");
	while ((got = fread(b + n, 1, cap - n - 1, f)) > 0) {
		n += got;
		if (n + 1 == cap)
			b = sph_realloc(b, cap *= 2, "mesh file");
	}
	const int bad = ferror(f);
	fclose(f);
	if (bad) {
		free(b);
		return log_fail(err, size, "%s: read error", path);
	}
	b[n] = '\0';
	*buf = b;
	*len = n;
	return 0;
}

static uint32_t le32(const unsigned char *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Binary STL: an 80-byte header, a little-endian uint32 count, then per triangle a normal
 * and three corners as float32 and a uint16 attribute (50 bytes). The normal is not used:
 * the corners say where the surface is. */
static int read_stl_binary(const char *path, const unsigned char *b, size_t len, struct corners *c,
			   char *err, size_t size)
{
	const size_t n = le32(b + 80), need = 84 + 50 * n;
	if (len != need) {
		if (len < need)
			return log_fail(err, size,
					"%s: byte %zu: binary STL truncated in triangle %zu of "
					"the %zu its header gives (%zu bytes; it needs %zu)",
					path, len, (len - 84) / 50 + 1, n, len, need);
		return log_fail(err, size,
				"%s: byte %zu: %zu bytes after the %zu triangles that the binary "
				"STL header gives",
				path, need, len - need, n);
	}
	for (size_t t = 0; t < n; t++)
		for (int k = 0; k < 3; k++) {
			double x[3];
			for (int d = 0; d < 3; d++) {
				const size_t at = 84 + 50 * t + 12 + 12 * (size_t)k + 4 * (size_t)d;
				const uint32_t u = le32(b + at);
				float v;
				memcpy(&v, &u, sizeof v);
				if (!isfinite(v))
					return log_fail(err, size,
							"%s: byte %zu: coordinate %c of corner %d "
							"of triangle %zu is not a finite number",
							path, at, "xyz"[d], k + 1, t + 1);
				x[d] = v;
			}
			corners_add(c, x);
		}
	return 0;
}

/* A cursor over ASCII text that counts lines: `line` is the current one, `last` that of the
 * last token read (where the end of the file is reported). */
struct text {
	const char *s;
	long line, last;
};

/* The next blank-separated token (its length in *n), or NULL at the end. */
static const char *text_token(struct text *t, size_t *n)
{
	for (; *t->s == ' ' || *t->s == '\t' || *t->s == '\r' || *t->s == '\n'; t->s++)
		t->line += *t->s == '\n';
	if (!*t->s)
		return NULL;
	t->last = t->line;
	const char *tok = t->s;
	t->s += strcspn(t->s, " \t\r\n");
	*n = (size_t)(t->s - tok);
	return tok;
}

/* Skip to the end of the line (a solid's name). */
static void text_skip_line(struct text *t)
{
	t->s += strcspn(t->s, "\n");
}

static int token_is(const char *tok, size_t n, const char *word)
{
	return tok && n == strlen(word) && strncasecmp(tok, word, n) == 0;
}

/* A number as the whole token (with `finite`, not NaN or infinite). */
static int token_number(const char *tok, size_t n, int finite, double *x)
{
	char buf[64], *end;
	if (!tok || n >= sizeof buf)
		return -1;
	memcpy(buf, tok, n);
	buf[n] = '\0';
	errno = 0;
	*x = strtod(buf, &end);
	return end == buf + n && n > 0 && (!finite || isfinite(*x)) ? 0 : -1;
}

/* "expected WORD, found ...": the token as found, or the end of the file. */
static int expected(const char *path, const struct text *t, const char *want, const char *tok,
		    size_t n, char *err, size_t size)
{
	if (!tok)
		return log_fail(err, size, "%s:%ld: expected %s, found the end of the file", path,
				t->last, want);
	return log_fail(err, size, "%s:%ld: expected %s, found '%.*s'", path, t->line, want,
			(int)(n > 40 ? 40 : n), tok);
}

/* ASCII STL: solid NAME, then facets "facet normal nx ny nz / outer loop / vertex x y z (3) /
 * endloop / endfacet", then endsolid NAME; several solids may follow each other. */
static int read_stl_ascii(const char *path, const char *text, struct corners *c, char *err,
			  size_t size)
{
	struct text t = { text, 1, 1 };
	size_t n;
	const char *tok = text_token(&t, &n);
	if (!token_is(tok, n, "solid"))
		return expected(path, &t, "'solid'", tok, n, err, size);
	text_skip_line(&t);
	for (;;) {
		tok = text_token(&t, &n);
		if (token_is(tok, n, "endsolid")) {
			text_skip_line(&t);
			tok = text_token(&t, &n);
			if (!tok)
				return 0;
			if (!token_is(tok, n, "solid"))
				return expected(path, &t, "'solid' or the end of the file", tok, n,
						err, size);
			text_skip_line(&t);
			continue;
		}
		if (!token_is(tok, n, "facet"))
			return expected(path, &t, "'facet' or 'endsolid'", tok, n, err, size);
		/* the normal's numbers must be numbers, but are not used */
		static const char *const head[] = { "normal", NULL, NULL, NULL, "outer", "loop" };
		static const char *const want[] = { "'normal'", "a number", "a number",
						    "a number", "'outer'",  "'loop'" };
		for (int k = 0; k < 6; k++) {
			tok = text_token(&t, &n);
			double ignored;
			if (head[k] ? !token_is(tok, n, head[k])
				    : token_number(tok, n, 0, &ignored))
				return expected(path, &t, want[k], tok, n, err, size);
		}
		for (int k = 0; k < 3; k++) {
			tok = text_token(&t, &n);
			if (!token_is(tok, n, "vertex"))
				return expected(path, &t,
						k ? "'vertex'" : "'vertex' (three per facet)", tok,
						n, err, size);
			double x[3];
			for (int d = 0; d < 3; d++) {
				tok = text_token(&t, &n);
				if (token_number(tok, n, 1, &x[d]))
					return expected(path, &t, "a finite number", tok, n, err,
							size);
			}
			corners_add(c, x);
		}
		tok = text_token(&t, &n);
		if (!token_is(tok, n, "endloop"))
			return expected(path, &t, "'endloop' (a facet has three vertices)", tok, n,
					err, size);
		tok = text_token(&t, &n);
		if (!token_is(tok, n, "endfacet"))
			return expected(path, &t, "'endfacet'", tok, n, err, size);
	}
}

/* OBJ statements that carry no surface geometry and are skipped. */
static const char *const obj_skipped[] = { "vt", "vn", "vp",     "g",      "o", "s",
					   "l",  "p",  "usemtl", "mtllib", NULL };

/* OBJ: `v x y z [w]` (w, the rational weight, is not used) and `f a b c ...`, each corner
 * `i`, `i/t`, `i/t/n` or `i//n` with i from 1 (negative: counted back from the last vertex);
 * a face of k > 3 corners is the fan (1, j, j + 1). '#' starts a comment. */
static int read_obj(const char *path, char *text, struct corners *c, char *err, size_t size)
{
	size_t nv = 0, cap = 0;
	double(*v)[3] = NULL;
	long line = 0;
	int rc = -1;
	for (char *s = text, *next; *s; s = next) {
		line++;
		next = s + strcspn(s, "\n");
		if (*next)
			*next++ = '\0';
		s[strcspn(s, "#")] = '\0';
		struct text t = { s, line, line };
		size_t n;
		const char *tok = text_token(&t, &n);
		if (!tok)
			continue;
		if (token_is(tok, n, "v")) {
			double x[4];
			int k = 0;
			for (; (tok = text_token(&t, &n)); k++)
				if (k < 4 && token_number(tok, n, 1, &x[k])) {
					log_fail(err, size, "%s:%ld: '%.*s' is not a finite number",
						 path, line, (int)(n > 40 ? 40 : n), tok);
					goto out;
				}
			if (k < 3 || k > 4) {
				log_fail(err, size,
					 "%s:%ld: a vertex has 3 coordinates (and maybe a weight), "
					 "not %d numbers",
					 path, line, k);
				goto out;
			}
			if (nv == cap)
				v = sph_realloc(v, (cap = cap ? 2 * cap : 256) * sizeof *v, "mesh");
			memcpy(v[nv++], x, sizeof *v);
		} else if (token_is(tok, n, "f")) {
			size_t k = 0, first = 0, prev = 0;
			while ((tok = text_token(&t, &n))) {
				char *end;
				errno = 0;
				const long i = strtol(tok, &end, 10);
				if (end == tok ||
				    (*end && *end != '/' && *end != ' ' && *end != '\t' &&
				     *end != '\r') ||
				    errno) {
					log_fail(err, size,
						 "%s:%ld: '%.*s' is not a vertex index (i, i/t, "
						 "i/t/n or i//n)",
						 path, line, (int)(n > 40 ? 40 : n), tok);
					goto out;
				}
				const long r = i < 0 ? (long)nv + i : i - 1;
				if (i == 0 || r < 0 || r >= (long)nv) {
					log_fail(err, size,
						 "%s:%ld: vertex %ld does not exist (%zu are "
						 "defined "
						 "above this face)",
						 path, line, i, nv);
					goto out;
				}
				if (k >= 2) {
					corners_add(c, v[first]);
					corners_add(c, v[prev]);
					corners_add(c, v[r]);
				}
				if (k == 0)
					first = (size_t)r;
				prev = (size_t)r;
				k++;
			}
			if (k < 3) {
				log_fail(err, size,
					 "%s:%ld: a face has at least 3 corners, not %zu", path,
					 line, k);
				goto out;
			}
		} else {
			int k = 0;
			while (obj_skipped[k] && !token_is(tok, n, obj_skipped[k]))
				k++;
			if (!obj_skipped[k]) {
				log_fail(err, size,
					 "%s:%ld: unsupported OBJ statement '%.*s' (a mesh is read "
					 "from v and f; vt, vn, vp, g, o, s, l, p, usemtl and "
					 "mtllib "
					 "are skipped)",
					 path, line, (int)(n > 40 ? 40 : n), tok);
				goto out;
			}
		}
	}
	rc = 0;
out:
	free(v);
	return rc;
}

/* ---- welding ---------------------------------------------------------------------------- */

struct corner_ref {
	double x[3];
	size_t i; /* the corner's index */
};

/* Positions in lexicographic order; equal when every coordinate compares equal. */
static int pos_cmp(const double a[3], const double b[3])
{
	for (int d = 0; d < 3; d++)
		if (a[d] != b[d])
			return a[d] < b[d] ? -1 : 1;
	return 0;
}

static int corner_cmp(const void *pa, const void *pb)
{
	const struct corner_ref *a = pa, *b = pb;
	const int c = pos_cmp(a->x, b->x);
	return c ? c : a->i < b->i ? -1 : a->i > b->i;
}

/* One vertex per distinct position (sorted, so the numbering is the positions' order), and
 * the triangles that have three distinct vertices. */
static void weld(struct mesh *m, const struct corners *c)
{
	const size_t nc = c->n;
	struct corner_ref *r = sph_malloc(nc * sizeof *r, "mesh");
	for (size_t i = 0; i < nc; i++) {
		memcpy(r[i].x, c->x[i], sizeof r[i].x);
		r[i].i = i;
	}
	qsort(r, nc, sizeof *r, corner_cmp);
	size_t *id = sph_malloc(nc * sizeof *id, "mesh");
	m->vert = sph_malloc(nc * sizeof *m->vert, "mesh");
	m->n_vert = 0;
	for (size_t k = 0; k < nc; k++) {
		if (k == 0 || pos_cmp(r[k - 1].x, r[k].x) != 0)
			memcpy(m->vert[m->n_vert++], r[k].x, sizeof *m->vert);
		id[r[k].i] = m->n_vert - 1;
	}
	m->tri = sph_malloc((nc / 3) * sizeof *m->tri, "mesh");
	m->n_tri = 0;
	for (size_t t = 0; t < nc / 3; t++) {
		const size_t a = id[3 * t], b = id[3 * t + 1], e = id[3 * t + 2];
		if (a == b || b == e || a == e)
			continue; /* no area: not part of the surface */
		m->tri[m->n_tri][0] = a;
		m->tri[m->n_tri][1] = b;
		m->tri[m->n_tri][2] = e;
		m->n_tri++;
	}
	free(id);
	free(r);
}

static void mesh_bounds(struct mesh *m)
{
	for (int d = 0; d < 3; d++) {
		m->lo[d] = INFINITY;
		m->hi[d] = -INFINITY;
	}
	for (size_t v = 0; v < m->n_vert; v++)
		for (int d = 0; d < 3; d++) {
			m->lo[d] = fmin(m->lo[d], m->vert[v][d]);
			m->hi[d] = fmax(m->hi[d], m->vert[v][d]);
		}
}

int mesh_read(struct mesh *m, const char *path, char *err, size_t size)
{
	memset(m, 0, sizeof *m);
	const char *dot = strrchr(path, '.');
	const int stl = dot && strcasecmp(dot, ".stl") == 0,
		  obj = dot && strcasecmp(dot, ".obj") == 0;
	if (!stl && !obj)
		return log_fail(err, size, "%s: a mesh file ends in .stl or .obj", path);
	char *buf = NULL;
	size_t len = 0;
	if (read_all(path, &buf, &len, err, size))
		return -1;
	struct corners c = { 0, 0, NULL };
	const unsigned char *b = (const unsigned char *)buf;
	int rc;
	/* binary: the size its count gives; else whatever has a NUL byte or does not start as
	 * ASCII STL does (read_stl_binary then says how the size is off) */
	const char *nul = memchr(buf, '\0', len);
	const int binary = stl && len >= 84 &&
			   (len == 84 + 50 * (size_t)le32(b + 80) || nul ||
			    strncasecmp(buf + strspn(buf, " \t\r\n"), "solid", 5) != 0);
	if (binary)
		rc = read_stl_binary(path, b, len, &c, err, size);
	else if (nul)
		rc = log_fail(err, size,
			      "%s: byte %zu: a NUL byte in what is not a binary STL (%zu bytes)",
			      path, (size_t)(nul - buf), len);
	else
		rc = stl ? read_stl_ascii(path, buf, &c, err, size)
			 : read_obj(path, buf, &c, err, size);
	free(buf);
	if (rc == 0) {
		weld(m, &c);
		if (m->n_tri == 0) {
			rc = log_fail(err, size, "%s: no triangles (of non-zero area)", path);
			mesh_free(m);
		} else {
			mesh_bounds(m);
		}
	}
	free(c.x);
	return rc;
}

/* ---- closedness ------------------------------------------------------------------------- */

static int edge_cmp(const void *pa, const void *pb)
{
	const size_t *a = pa, *b = pb;
	if (a[0] != b[0])
		return a[0] < b[0] ? -1 : 1;
	return a[1] < b[1] ? -1 : a[1] > b[1];
}

int mesh_check_closed(const struct mesh *m, const char *path, char *err, size_t size)
{
	const size_t ne = 3 * m->n_tri;
	size_t(*e)[2] = sph_malloc(ne * sizeof *e, "mesh edges");
	for (size_t t = 0; t < m->n_tri; t++)
		for (int k = 0; k < 3; k++) {
			const size_t a = m->tri[t][k], b = m->tri[t][(k + 1) % 3];
			e[3 * t + (size_t)k][0] = a < b ? a : b;
			e[3 * t + (size_t)k][1] = a < b ? b : a;
		}
	qsort(e, ne, sizeof *e, edge_cmp);
	size_t open = 0, first = 0;
	for (size_t i = 0, j; i < ne; i = j) {
		for (j = i + 1; j < ne && edge_cmp(e[i], e[j]) == 0; j++)
			;
		if ((j - i) % 2 && open++ == 0)
			first = i;
	}
	int rc = 0;
	if (open) {
		const double *a = m->vert[e[first][0]], *b = m->vert[e[first][1]];
		rc = log_fail(err, size,
			      "%s: the mesh is not closed: %zu open edge%s (edges of one "
			      "triangle, or of an odd number), one from (%.9g, %.9g, %.9g) to "
			      "(%.9g, %.9g, %.9g)",
			      path, open, open == 1 ? "" : "s", a[0], a[1], a[2], b[0], b[1], b[2]);
	}
	free(e);
	return rc;
}

/* ---- placing ---------------------------------------------------------------------------- */

/* cos and sin of an angle in degrees, exact at multiples of 90 (so that a quarter turn of a
 * lattice-aligned mesh stays aligned). */
static void deg_cos_sin(double deg, double *c, double *s)
{
	const double q = deg / 90.0;
	if (q == nearbyint(q) && fabs(q) < 1e15) {
		static const double cs[4][2] = { { 1, 0 }, { 0, 1 }, { -1, 0 }, { 0, -1 } };
		const long k = ((long)q % 4 + 4) % 4;
		*c = cs[k][0];
		*s = cs[k][1];
		return;
	}
	const double r = deg * (3.14159265358979323846 / 180.0);
	*c = cos(r);
	*s = sin(r);
}

void mesh_transform(struct mesh *m, const double scale[3], const double rotate[3],
		    const double translate[3])
{
	/* R = Rz Ry Rx, applied to a vertex as Rx first */
	double c[3], s[3];
	for (int d = 0; d < 3; d++)
		deg_cos_sin(rotate[d], &c[d], &s[d]);
	const double R[3][3] = {
		{ c[1] * c[2], s[0] * s[1] * c[2] - c[0] * s[2], c[0] * s[1] * c[2] + s[0] * s[2] },
		{ c[1] * s[2], s[0] * s[1] * s[2] + c[0] * c[2], c[0] * s[1] * s[2] - s[0] * c[2] },
		{ -s[1], s[0] * c[1], c[0] * c[1] },
	};
	for (size_t v = 0; v < m->n_vert; v++) {
		double x[3], y[3];
		for (int d = 0; d < 3; d++)
			x[d] = scale[d] * m->vert[v][d];
		for (int i = 0; i < 3; i++)
			y[i] = R[i][0] * x[0] + R[i][1] * x[1] + R[i][2] * x[2] + translate[i];
		memcpy(m->vert[v], y, sizeof y);
	}
	mesh_bounds(m);
	free(m->start);
	free(m->items);
	m->start = m->items = NULL;
}

/* ---- the (y, z) index ------------------------------------------------------------------- */

/* The column along one axis of the index that coordinate x falls in, clamped to the grid:
 * the same function for a triangle's bounds and for a query, so that a triangle is listed in
 * every column that a point it covers can fall in. */
static int index_col(double x, double lo, double w, int n)
{
	const double k = floor((x - lo) / w);
	return k < 0 ? 0 : k >= n ? n - 1 : (int)k;
}

static void tri_yz_bounds(const struct mesh *m, size_t t, double lo[2], double hi[2])
{
	for (int d = 0; d < 2; d++) {
		lo[d] = hi[d] = m->vert[m->tri[t][0]][d + 1];
		for (int k = 1; k < 3; k++) {
			lo[d] = fmin(lo[d], m->vert[m->tri[t][k]][d + 1]);
			hi[d] = fmax(hi[d], m->vert[m->tri[t][k]][d + 1]);
		}
	}
}

void mesh_index(struct mesh *m)
{
	/* about sqrt(n) columns on each axis: a few triangles per column for a surface */
	int g = (int)ceil(sqrt((double)m->n_tri));
	g = g < 1 ? 1 : g > 1024 ? 1024 : g;
	m->nu = m->nv = g;
	m->du = (m->hi[1] - m->lo[1]) / g;
	m->dv = (m->hi[2] - m->lo[2]) / g;
	if (!(m->du > 0))
		m->du = 1.0, m->nu = 1;
	if (!(m->dv > 0))
		m->dv = 1.0, m->nv = 1;
	const size_t nc = (size_t)m->nu * (size_t)m->nv;
	free(m->start);
	free(m->items);
	m->start = sph_calloc(nc + 1, sizeof *m->start, "mesh index");
	for (int pass = 0; pass < 2; pass++) { /* count, then fill */
		for (size_t t = 0; t < m->n_tri; t++) {
			double lo[2], hi[2];
			tri_yz_bounds(m, t, lo, hi);
			const int u0 = index_col(lo[0], m->lo[1], m->du, m->nu),
				  u1 = index_col(hi[0], m->lo[1], m->du, m->nu),
				  v0 = index_col(lo[1], m->lo[2], m->dv, m->nv),
				  v1 = index_col(hi[1], m->lo[2], m->dv, m->nv);
			for (int v = v0; v <= v1; v++)
				for (int u = u0; u <= u1; u++) {
					const size_t col = (size_t)v * (size_t)m->nu + (size_t)u;
					if (pass == 0)
						m->start[col + 1]++;
					else
						m->items[m->start[col]++] = t;
				}
		}
		if (pass == 0) {
			for (size_t col = 0; col < nc; col++)
				m->start[col + 1] += m->start[col];
			m->items = sph_malloc((m->start[nc] ? m->start[nc] : 1) * sizeof *m->items,
					      "mesh index");
		} else {
			for (size_t col = nc; col > 0; col--) /* filling moved each start on */
				m->start[col] = m->start[col - 1];
			m->start[0] = 0;
		}
	}
}

/* ---- queries ---------------------------------------------------------------------------- */

/* The edge function of the projected edge p -> r at q: twice the signed area of (p, r, q),
 * > 0 when q lies left of the edge. Evaluated from the lexicographically smaller end, so
 * that the two triangles of an edge get exactly opposite values. */
static double edge_fn(const double *p, const double *r, const double *q)
{
	const int swap = p[0] > r[0] || (p[0] == r[0] && p[1] > r[1]);
	const double *a = swap ? r : p, *b = swap ? p : r;
	const double e = (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]);
	return swap ? -e : e;
}

/* Whether a point on the edge p -> r of a counter-clockwise triangle belongs to it: the
 * top-left rule of rasterisers. Of the two triangles on either side of an edge, which run it
 * in opposite directions, exactly one owns it. */
static int edge_owned(const double *p, const double *r)
{
	const double du = r[0] - p[0], dv = r[1] - p[1];
	return dv < 0 || (dv == 0 && du > 0);
}

int mesh_contains(const struct mesh *m, const double q[3])
{
	for (int d = 0; d < 3; d++)
		if (!(q[d] >= m->lo[d] && q[d] <= m->hi[d]))
			return 0;
	const size_t col = (size_t)index_col(q[2], m->lo[2], m->dv, m->nv) * (size_t)m->nu +
			   (size_t)index_col(q[1], m->lo[1], m->du, m->nu);
	const double qp[2] = { q[1], q[2] };
	int in = 0;
	for (size_t k = m->start[col]; k < m->start[col + 1]; k++) {
		const size_t *t = m->tri[m->items[k]];
		const double *x0 = m->vert[t[0]], *x1 = m->vert[t[1]], *x2 = m->vert[t[2]];
		const double *a = x0 + 1, *b = x1 + 1, *c = x2 + 1; /* (y, z) */
		const double area = edge_fn(a, b, c);
		if (area == 0.0)
			continue; /* edge-on to the ray: its neighbours decide */
		if (area < 0) {   /* counter-clockwise in (y, z) */
			const double *s = b, *sx = x1;
			b = c, x1 = x2;
			c = s, x2 = sx;
		}
		const double wa = edge_fn(b, c, qp), wb = edge_fn(c, a, qp), wc = edge_fn(a, b, qp);
		if ((wa < 0 || (wa == 0 && !edge_owned(b, c))) ||
		    (wb < 0 || (wb == 0 && !edge_owned(c, a))) ||
		    (wc < 0 || (wc == 0 && !edge_owned(a, b))))
			continue;
		/* where the ray meets the triangle: barycentric weights from the edge functions */
		const double x = (wa * x0[0] + wb * x1[0] + wc * x2[0]) / (wa + wb + wc);
		if (x > q[0])
			in = !in;
	}
	return in;
}

static double dot3(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The squared distance from p to the triangle (a, b, c): its closest point by the Voronoi
 * regions of the vertices, edges and face (Ericson 2005, Real-Time Collision Detection,
 * sec. 5.1.5). */
static double tri_dist2(const double p[3], const double a[3], const double b[3], const double c[3])
{
	double ab[3], ac[3], ap[3], bp[3], cp[3], y[3];
	for (int d = 0; d < 3; d++) {
		ab[d] = b[d] - a[d];
		ac[d] = c[d] - a[d];
		ap[d] = p[d] - a[d];
		bp[d] = p[d] - b[d];
		cp[d] = p[d] - c[d];
	}
	const double d1 = dot3(ab, ap), d2 = dot3(ac, ap), d3 = dot3(ab, bp), d4 = dot3(ac, bp);
	const double d5 = dot3(ab, cp), d6 = dot3(ac, cp);
	const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
	double s = 0, t = 0; /* the closest point a + s ab + t ac */
	if (d1 <= 0 && d2 <= 0) {
		/* vertex a */
	} else if (d3 >= 0 && d4 <= d3) {
		s = 1; /* vertex b */
	} else if (d6 >= 0 && d5 <= d6) {
		t = 1; /* vertex c */
	} else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
		s = d1 / (d1 - d3); /* edge ab */
	} else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
		t = d2 / (d2 - d6); /* edge ac */
	} else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
		t = (d4 - d3) / ((d4 - d3) + (d5 - d6)); /* edge bc */
		s = 1 - t;
	} else {
		const double den = 1 / (va + vb + vc); /* the face */
		s = vb * den;
		t = vc * den;
	}
	double r2 = 0;
	for (int d = 0; d < 3; d++) {
		y[d] = p[d] - (a[d] + s * ab[d] + t * ac[d]);
		r2 += y[d] * y[d];
	}
	return r2;
}

double mesh_distance(const struct mesh *m, const double q[3], double r)
{
	const int u0 = index_col(q[1] - r, m->lo[1], m->du, m->nu),
		  u1 = index_col(q[1] + r, m->lo[1], m->du, m->nu),
		  v0 = index_col(q[2] - r, m->lo[2], m->dv, m->nv),
		  v1 = index_col(q[2] + r, m->lo[2], m->dv, m->nv);
	double best = r * r;
	for (int v = v0; v <= v1; v++)
		for (int u = u0; u <= u1; u++) {
			const size_t col = (size_t)v * (size_t)m->nu + (size_t)u;
			for (size_t k = m->start[col]; k < m->start[col + 1]; k++) {
				const size_t *t = m->tri[m->items[k]];
				const double *a = m->vert[t[0]], *b = m->vert[t[1]],
					     *c = m->vert[t[2]];
				if (fmin(a[0], fmin(b[0], c[0])) > q[0] + r ||
				    fmax(a[0], fmax(b[0], c[0])) < q[0] - r)
					continue;
				best = fmin(best, tri_dist2(q, a, b, c));
			}
		}
	return sqrt(best);
}

double mesh_volume(const struct mesh *m)
{
	/* sum of a . (b x c) / 6 over the triangles, in a fixed order */
	double v = 0;
	for (size_t t = 0; t < m->n_tri; t++) {
		const double *a = m->vert[m->tri[t][0]], *b = m->vert[m->tri[t][1]],
			     *c = m->vert[m->tri[t][2]];
		v += a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
		     a[2] * (b[0] * c[1] - b[1] * c[0]);
	}
	return fabs(v) / 6.0;
}

int mesh_load(struct mesh *m, const char *path, const double scale[3], const double rotate[3],
	      const double translate[3], char *err, size_t size)
{
	if (mesh_read(m, path, err, size))
		return -1;
	if (mesh_check_closed(m, path, err, size)) {
		mesh_free(m);
		return -1;
	}
	mesh_transform(m, scale, rotate, translate);
	mesh_index(m);
	return 0;
}

void mesh_free(struct mesh *m)
{
	free(m->vert);
	free(m->tri);
	free(m->start);
	free(m->items);
	memset(m, 0, sizeof *m);
}
