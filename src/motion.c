/* motion.c: the moving blocks' poses (include/motion.h), and their tables' CSV. */
#include "motion.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cells.h"
#include "log.h"
#include "particles.h"

void motion_table_free(struct motion_table *tab)
{
	free(tab->t);
	for (int c = 0; c < 3; c++)
		free(tab->d[c]);
	memset(tab, 0, sizeof *tab);
}

/* The fields of one CSV line into f[0..n): blanks around each trimmed; returns their number
 * (at most max + 1: one more than max means too many). */
static int table_split(char *s, char **f, int max)
{
	int n = 0;
	for (;;) {
		char *end = s + strcspn(s, ",");
		const int more = *end == ',';
		*end = '\0';
		while (*s == ' ' || *s == '\t')
			s++;
		for (char *e = s + strlen(s);
		     e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r');)
			*--e = '\0';
		if (n <= max)
			f[n] = s;
		n++;
		if (!more || n > max)
			return n;
		s = end + 1;
	}
}

int motion_table_read(const char *path, int dim, struct motion_table *tab, char *err, size_t size)
{
	static const char *const names[4] = { "t", "x", "y", "z" };
	memset(tab, 0, sizeof *tab);
	FILE *f = fopen(path, "r");
	if (!f)
		return log_fail(err, size, "%s: cannot open the motion table: %s", path,
				strerror(errno));
	char *line = NULL, *fld[5];
	size_t cap_line = 0, cap = 0;
	ssize_t len;
	long lineno = 0;
	int header = 0, rc = -1;
	const int cols = dim + 1;
	while ((len = getline(&line, &cap_line, f)) >= 0) {
		lineno++;
		if ((size_t)len != strlen(line)) {
			log_fail(err, size, "%s:%ld: a NUL byte: not a text file", path, lineno);
			goto out;
		}
		line[strcspn(line, "\n")] = '\0';
		if (line[strspn(line, " \t\r")] == '\0' || line[strspn(line, " \t")] == '#')
			continue;
		const int n = table_split(line, fld, 4);
		if (n != cols) {
			log_fail(err, size, "%s:%ld: %d columns, expected %d (t, x, y%s)", path,
				 lineno, n, cols, dim == 3 ? ", z" : "");
			goto out;
		}
		if (!header) {
			for (int c = 0; c < cols; c++)
				if (strcmp(fld[c], names[c]) != 0) {
					log_fail(err, size,
						 "%s:%ld: the header must be 't, x, y%s', column "
						 "%d is '%.40s'",
						 path, lineno, dim == 3 ? ", z" : "", c + 1,
						 fld[c]);
					goto out;
				}
			header = 1;
			continue;
		}
		if (tab->n == cap) {
			cap = cap ? 2 * cap : 64;
			tab->t = sph_realloc(tab->t, cap * sizeof *tab->t, "motion table");
			for (int c = 0; c < dim; c++)
				tab->d[c] = sph_realloc(tab->d[c], cap * sizeof *tab->d[c],
							"motion table");
		}
		for (int c = 0; c < cols; c++) {
			char *end;
			errno = 0;
			const double v = strtod(fld[c], &end);
			if (end == fld[c] || *end || errno == ERANGE || !isfinite(v)) {
				log_fail(err, size,
					 "%s:%ld: column %s: '%.40s' is not a finite number", path,
					 lineno, names[c], fld[c]);
				goto out;
			}
			if (c == 0)
				tab->t[tab->n] = v;
			else
				tab->d[c - 1][tab->n] = v;
		}
		if (tab->n > 0 && !(tab->t[tab->n] > tab->t[tab->n - 1])) {
			log_fail(err, size, "%s:%ld: t = %.17g is not after the row before's %.17g",
				 path, lineno, tab->t[tab->n], tab->t[tab->n - 1]);
			goto out;
		}
		tab->n++;
	}
	if (ferror(f))
		log_fail(err, size, "%s: read error: %s", path, strerror(errno));
	else if (!header)
		log_fail(err, size, "%s: no header line 't, x, y%s'", path, dim == 3 ? ", z" : "");
	else if (tab->n == 0)
		log_fail(err, size, "%s:%ld: no rows after the header", path, lineno);
	else
		rc = 0;
out:
	free(line);
	fclose(f);
	if (rc)
		motion_table_free(tab);
	return rc;
}

int motion_init(struct motion *m, const struct config *cfg, char *err, size_t size)
{
	memset(m, 0, sizeof *m);
	m->dim = cfg->dimension;
	m->out_block = -1;
	for (int d = 0; d < 3; d++) {
		m->lo[d] = cfg->domain_min[d];
		m->hi[d] = cfg->domain_max[d];
	}
	for (int i = 0; i < cfg->n_blocks; i++) {
		const struct config_motion *c = &cfg->blocks[i].motion;
		struct motion_block *b = &m->blk[i];
		b->type = (int)c->type;
		if (c->type == CONFIG_MOTION_NONE)
			continue;
		m->on = 1;
		for (int d = 0; d < 3; d++) {
			b->amp[d] = c->amplitude[d];
			b->center[d] = c->center[d];
		}
		b->angle = c->angle;
		/* the unit axis; in 2D the plane's normal z */
		if (cfg->dimension == 2) {
			b->axis[2] = 1.0;
		} else {
			const double n = sqrt(c->axis[0] * c->axis[0] + c->axis[1] * c->axis[1] +
					      c->axis[2] * c->axis[2]);
			for (int d = 0; d < 3; d++)
				b->axis[d] = n > 0.0 ? c->axis[d] / n : 0.0;
		}
		b->omega = c->period > 0.0 ? 2.0 * MOTION_PI / c->period : 0.0;
		b->phase = c->phase;
		b->ramp = c->ramp;
		b->f0 = b->ramp > 0.0 ? 0.0 : sin(b->phase);
		if (c->type == CONFIG_MOTION_TABLE) {
			char e[CONFIG_FILE_LEN + 256];
			if (motion_table_read(c->path, cfg->dimension, &b->tab, e, sizeof e)) {
				log_fail(err, size, "block '%s': %s", cfg->blocks[i].name, e);
				motion_free(m);
				return -1;
			}
		}
	}
	return 0;
}

void motion_free(struct motion *m)
{
	for (int i = 0; i < CONFIG_MAX_BLOCKS; i++)
		motion_table_free(&m->blk[i].tab);
	free(m->near);
	free(m->near_prev);
	free(m->resum);
	m->near = m->near_prev = m->resum = NULL;
	m->n_cells = 0;
}

void motion_mark(struct motion *m, const struct cells *c, const struct particles *P)
{
	const size_t nc = c->n_cells;
	if (m->n_cells != nc) {
		free(m->near);
		free(m->near_prev);
		free(m->resum);
		m->near = sph_calloc(nc, 1, "moving-block cell flags");
		m->near_prev = sph_calloc(nc, 1, "moving-block cell flags");
		m->resum = sph_calloc(nc, 1, "wall density cell flags");
		m->n_cells = nc;
	}
	uint8_t *t = m->near_prev; /* the last call's flags become near_prev */
	m->near_prev = m->near;
	m->near = t;
	/* has: the cell holds a moving particle (resum as scratch) */
	for (size_t ci = 0; ci < nc; ci++) {
		int moving = 0;
		for (size_t i = c->start[ci]; i < c->start[ci + 1] && !moving; i++)
			moving = m->blk[P->block[i]].type != CONFIG_MOTION_NONE;
		m->resum[ci] = (uint8_t)moving;
	}
	cells_mark_near(c, m->resum, m->near);
	for (size_t ci = 0; ci < nc; ci++)
		m->resum[ci] = c->fluid_near[ci] && (m->near[ci] || m->near_prev[ci]);
}

void motion_place(struct motion *m, struct particles *P, double t, size_t par_min_items)
{
	const int dim = P->dim;
	const size_t n = P->n;
	size_t first_out = n;
	/* each particle writes only its own entries: the same for any thread count; the first
	 * one out is a min over indices */
#pragma omp parallel for schedule(static) reduction(min : first_out) if (n > par_min_items)
	for (size_t i = 0; i < n; i++) {
		const struct motion_block *b = &m->blk[P->block[i]];
		if (b->type == CONFIG_MOTION_NONE)
			continue;
		double x0[3] = { 0, 0, 0 }, x[3], v[3], a[3];
		for (int d = 0; d < dim; d++)
			x0[d] = P->x0[d][i];
		motion_point(b, dim, t, x0, x, v, a);
		int out = 0;
		for (int d = 0; d < dim; d++) {
			P->x[d][i] = x[d];
			P->v[d][i] = v[d];
			P->a[d][i] = a[d];
			out |= !(x[d] >= m->lo[d] && x[d] < m->hi[d]);
		}
		if (out && i < first_out)
			first_out = i;
	}
	m->out_block = -1;
	if (first_out < n) {
		m->out_block = P->block[first_out];
		m->out_id = (long long)P->id[first_out];
		for (int d = 0; d < 3; d++)
			m->out_x[d] = d < dim ? P->x[d][first_out] : 0.0;
	}
}
