/* verlet.c: the Verlet lists (include/verlet.h): when to rebuild, and the build. */
#include "verlet.h"

#include <math.h>
#include <omp.h>
#include <string.h>

#include "log.h"
#include "neighbours.h"
#include "run.h"

void verlet_init(struct verlet *v, double skin)
{
	memset(v, 0, sizeof *v);
	v->on = skin > 0.0;
	v->skin = skin;
}

static void verlet_scratch_free(struct verlet *v)
{
	for (int t = 0; t < v->n_scratch; t++) {
		struct verlet_scratch *sc = &v->scratch[t];
		free(sc->x);
		free(sc->y);
		free(sc->z);
		free(sc->r2);
		free(sc->idx);
		free(sc->solid);
		free(sc->in);
	}
	free(v->scratch);
	v->scratch = NULL;
	v->n_scratch = 0;
	v->scratch_cap = 0;
}

void verlet_free(struct verlet *v)
{
	verlet_scratch_free(v);
	free(v->start);
	free(v->len);
	free(v->list);
	memset(v, 0, sizeof *v);
}

int verlet_moved(const struct run *r)
{
	const struct verlet *v = &r->verlet;
	const struct particles *P = &r->parts;
	const int dim = P->dim;
	const double t = VERLET_TRIGGER * v->skin, t2 = t * t;
	const double *lo = r->cfg.domain_min, *hi = r->cfg.domain_max;
	const int moving = r->motion.on, periodic = r->cells.periodic;
	int stale = 0;
	/* an "or" over particles: the same answer for any thread count */
#pragma omp parallel for schedule(static) reduction(| : stale) if (P->n_active > r->par_min_items)
	for (size_t i = 0; i < P->n_active; i++) {
		/* fluid, and with moving blocks the solids too (a static one has x == x_build) */
		if (P->kind[i] != PARTICLES_FLUID && !moving)
			continue;
		double d2 = 0.0;
		int out = 0;
		for (int d = 0; d < dim; d++) {
			const double xi = P->x[d][i], dd = xi - P->x_build[d][i];
			d2 += dd * dd;
			/* across a periodic face it is not wrapped until the build (verlet.h) */
			out |= !((periodic >> d) & 1) && !(xi >= lo[d] && xi < hi[d]);
		}
		stale |= out | !(d2 <= t2);
	}
	return stale;
}

/* Cell ci's neighbour ranges into nr; returns their number of particles, the most entries a
 * list of one of its particles can have. */
static size_t verlet_cell_ranges(const struct cells *c, size_t ci, int d3, struct neighbours *nr)
{
	neighbours_of_cell_index(c, ci, d3, nr);
	size_t cand = 0;
	for (int k = 0; k < nr->n; k++)
		cand += nr->hi[k] - nr->lo[k];
	return cand;
}

static inline double verlet_d2(double dx, double dy, double dz)
{
	return dx * dx + dy * dy + dz * dz;
}

_Static_assert(NEIGHBOURS_SHIFTS <= 1 << (32 - VERLET_SEG_LEN_BITS),
	       "a shift code fits above the segment length");

/* A cell's candidates cut where the shift of its neighbour ranges changes (verlet.h): segment
 * s holds the candidates [end[s - 1], end[s]), all seen across the shift of code[s]. */
struct verlet_segs {
	int n;
	size_t end[NEIGHBOURS_MAX];
	uint32_t code[NEIGHBOURS_MAX];
};

static void verlet_cell_segs(const struct neighbours *nr, struct verlet_segs *sg)
{
	size_t end = 0;
	sg->n = 0;
	for (int k = 0; k < nr->n; k++) {
		const uint32_t code = neighbours_shift_code(nr->shift[k]);
		end += nr->hi[k] - nr->lo[k];
		if (sg->n == 0 || sg->code[sg->n - 1] != code) {
			sg->code[sg->n] = code;
			sg->n++;
		}
		sg->end[sg->n - 1] = end;
	}
}

/* Particle a's entries: every candidate of its cell (verlet_gather_cell) within `reach2`
 * (squared) at the build positions, in the candidates' order (rising indices away from
 * seams); written to `out` when it is not NULL, and with segments `sg` their number in each
 * segment into cnt[]. Returns their number. r^2 in one loop over the contiguous
 * candidates that the compiler vectorises, then the test without a branch
 * (neighbours_pack), as the loops do. A NaN distance is kept, as there. */
static size_t verlet_scan(const struct run *r, size_t a, const struct verlet_scratch *sc, size_t nc,
			  double reach2, int fluid_only, uint32_t *out,
			  const struct verlet_segs *sg, uint32_t *cnt)
{
	const struct particles *P = &r->parts;
	const int d3 = P->dim == 3;
	const double xa = P->x_build[0][a], ya = P->x_build[1][a];
	const double za = d3 ? P->x_build[2][a] : 0.0;
	const double *restrict cx = sc->x, *restrict cy = sc->y, *restrict cz = sc->z;
	const double *restrict solid = sc->solid;
	double *restrict r2s = sc->r2;
	/* in 2D z and za are 0 (verlet_gather_cell): no branch in the loop. fluid_only (a
	 * solid's list with summation density) adds inf to the solid candidates' r^2, out of
	 * reach, in a loop of its own: the other scans do not pay for it. */
	if (fluid_only) {
#pragma omp simd
		for (size_t j = 0; j < nc; j++)
			r2s[j] = verlet_d2(xa - cx[j], ya - cy[j], za - cz[j]) + solid[j];
	} else {
#pragma omp simd
		for (size_t j = 0; j < nc; j++)
			r2s[j] = verlet_d2(xa - cx[j], ya - cy[j], za - cz[j]);
	}
	size_t n = 0;
	/* neighbours_pack counts in int: in pieces of at most VERLET_PACK_MAX candidates */
	for (size_t j0 = 0; j0 < nc; j0 += VERLET_PACK_MAX) {
		const int len = nc - j0 < VERLET_PACK_MAX ? (int)(nc - j0) : VERLET_PACK_MAX;
		const int nb = neighbours_pack(r2s + j0, len, reach2, sc->in);
		if (out)
			for (int i = 0; i < nb; i++)
				out[n + (size_t)i] = sc->idx[j0 + (size_t)sc->in[i]];
		/* the offsets rise: the segments are passed in order */
		for (int i = 0, s = 0; sg && i < nb; i++) {
			while (j0 + (size_t)sc->in[i] >= sg->end[s])
				s++;
			cnt[s]++;
		}
		n += (size_t)nb;
	}
	return n;
}

/* The candidates of a cell (its neighbour ranges, in order) into the thread's scratch: their
 * indices and build positions, contiguous, so that each of the cell's particles scans one
 * array instead of the 9 (3D) ranges; across a periodic seam, the positions of the images the
 * range's shift brings next to the cell (x_b + shift: the loops move a by -shift instead). */
static void verlet_gather_cell(const struct run *r, const struct neighbours *nr,
			       struct verlet_scratch *sc)
{
	const struct particles *P = &r->parts;
	const int d3 = P->dim == 3;
	size_t n = 0;
	for (int k = 0; k < nr->n; k++) {
		const double *s = nr->shift[k];
		for (size_t b = nr->lo[k]; b < nr->hi[k]; b++, n++) {
			sc->idx[n] = (uint32_t)b;
			sc->x[n] = P->x_build[0][b] + s[0];
			sc->y[n] = P->x_build[1][b] + s[1];
			sc->z[n] = d3 ? P->x_build[2][b] + s[2] : 0.0;
			sc->solid[n] = P->kind[b] == PARTICLES_FLUID ? 0.0 : INFINITY;
		}
	}
}

/* A seam list's header (verlet.h) at out[0 .. 1 + sg->n), its `k` entries after it: the
 * segments that received entries, and the entries moved up behind them. Returns the list's
 * length. */
static size_t verlet_seam_header(uint32_t *out, const struct verlet_segs *sg, const uint32_t *cnt,
				 size_t k)
{
	uint32_t g = 0;
	for (int s = 0; s < sg->n; s++) {
		SPH_ASSERT(cnt[s] <= VERLET_SEG_LEN_MAX);
		if (cnt[s])
			out[1 + g++] = verlet_seg_word(sg->code[s], cnt[s]);
	}
	out[0] = g;
	memmove(out + 1 + g, out + 1 + sg->n, k * sizeof *out);
	return 1 + (size_t)g + k;
}

/* One scan of every particle that gathers (fluid, and solid in a cell with fluid near;
 * loops_body.h: the others take no neighbours): thread t writes its particles' lists one
 * after the other into its region of the list array, [t room, (t + 1) room), and records
 * where each went (start, len). The cells go to threads in any order, so a list's place
 * varies from run to run, its content does not. Returns 0, or the room per thread that
 * would have been needed when some region was too small (nothing usable written then). */
static size_t verlet_fill(struct run *r, int threads, size_t room)
{
	struct verlet *v = &r->verlet;
	const struct cells *c = &r->cells;
	const struct particles *P = &r->parts;
	const double reach = r->k.h + v->skin, reach2 = reach * reach;
	const int d3 = P->dim == 3;
	const size_t nc = c->n_cells;
	/* A solid's list is read only by its density sum (summation: its fluid neighbours, the
	 * solid ones are in rho_wall) or its continuity rate (all of them). */
	const int solid_fluid_only = r->k.rate == LOOPS_RATE_NONE;
	size_t need = 0;
#pragma omp parallel num_threads(threads) reduction(max : need)
	{
		const size_t t = (size_t)omp_get_thread_num();
		uint32_t *const base = v->list + t * room;
		struct verlet_scratch *sc = &v->scratch[t];
		size_t used = 0, wanted = 0;
#pragma omp for schedule(dynamic, 8)
		for (size_t ci = 0; ci < nc; ci++) {
			const size_t a0 = c->start[ci], a1 = c->start[ci + 1];
			if (a0 == a1)
				continue;
			struct neighbours nr;
			const size_t cand = verlet_cell_ranges(c, ci, d3, &nr);
			/* a seam cell's lists: a header (verlet.h) of at most 1 + sg.n entries */
			struct verlet_segs sg;
			const int seam = neighbours_seam(c, ci);
			if (seam)
				verlet_cell_segs(&nr, &sg);
			const size_t hdr = seam ? 1 + (size_t)sg.n : 0;
			int gathered = 0;
			for (size_t a = a0; a < a1; a++) {
				v->start[a] = 0;
				v->len[a] = 0;
				if (P->kind[a] != PARTICLES_FLUID && !c->fluid_near[ci])
					continue;
				if (!gathered) {
					verlet_gather_cell(r, &nr, sc);
					gathered = 1;
				}
				/* out of room: only count, for the retry's size */
				const int fits = wanted == used && used + hdr + cand <= room;
				const int fo = solid_fluid_only && P->kind[a] != PARTICLES_FLUID;
				uint32_t cnt[NEIGHBOURS_MAX] = { 0 };
				uint32_t *const out = fits ? base + used : NULL;
				size_t k =
					verlet_scan(r, a, sc, cand, reach2, fo,
						    out ? out + hdr : NULL, seam ? &sg : NULL, cnt);
				if (seam)
					k = out ? verlet_seam_header(out, &sg, cnt, k) : hdr + k;
				wanted += k;
				if (fits) {
					v->start[a] = t * room + used;
					v->len[a] = (uint32_t)k;
					used += k;
				}
			}
		}
		need = wanted > used ? wanted : 0;
	}
	v->entries = 0;
	for (size_t a = 0; a < P->n_active; a++)
		v->entries += v->len[a];
	return need;
}

/* Room in every thread's scratch for the most candidates of any cell. */
static void verlet_scratch_fit(struct run *r, int threads)
{
	struct verlet *v = &r->verlet;
	const struct cells *c = &r->cells;
	const int d3 = r->parts.dim == 3;
	size_t most = 0;
	for (size_t ci = 0; ci < c->n_cells; ci++) {
		if (c->start[ci] == c->start[ci + 1])
			continue;
		struct neighbours nr;
		const size_t cand = verlet_cell_ranges(c, ci, d3, &nr);
		most = cand > most ? cand : most;
	}
	if (v->n_scratch >= threads && v->scratch_cap >= most)
		return;
	verlet_scratch_free(v);
	const size_t cap = most + most / 4 + 64;
	v->scratch = sph_calloc((size_t)threads, sizeof *v->scratch, "Verlet scan scratch");
	v->n_scratch = threads;
	v->scratch_cap = cap;
	for (int t = 0; t < threads; t++) {
		struct verlet_scratch *sc = &v->scratch[t];
		sc->x = sph_malloc(cap * sizeof *sc->x, "Verlet scan scratch");
		sc->y = sph_malloc(cap * sizeof *sc->y, "Verlet scan scratch");
		sc->z = sph_malloc(cap * sizeof *sc->z, "Verlet scan scratch");
		sc->r2 = sph_malloc(cap * sizeof *sc->r2, "Verlet scan scratch");
		sc->idx = sph_malloc(cap * sizeof *sc->idx, "Verlet scan scratch");
		sc->solid = sph_malloc(cap * sizeof *sc->solid, "Verlet scan scratch");
		/* neighbours_pack may write 8 past the packed ones */
		sc->in = sph_malloc(((cap < VERLET_PACK_MAX ? cap : VERLET_PACK_MAX) + 8) *
					    sizeof *sc->in,
				    "Verlet scan scratch");
	}
}

void verlet_build(struct run *r)
{
	struct verlet *v = &r->verlet;
	const struct particles *P = &r->parts;
	SPH_ASSERT(v->on && P->n < UINT32_MAX);
	if (v->cap < P->n) {
		free(v->start);
		free(v->len);
		v->start = sph_malloc(P->n * sizeof *v->start, "Verlet list offsets");
		v->len = sph_calloc(P->n, sizeof *v->len, "Verlet list lengths");
		v->cap = P->n;
	}
	/* lost particles (from n_active on) gather nothing */
	memset(v->len + P->n_active, 0, (P->n - P->n_active) * sizeof *v->len);
	const int threads = P->n_active > r->par_min_items / 8 ? omp_get_max_threads() : 1;
	verlet_scratch_fit(r, threads);
	for (;;) {
		const size_t room = v->list_cap / (size_t)threads;
		const size_t need = room > 0 ? verlet_fill(r, threads, room) : 1;
		if (!need)
			break;
		/* too small (the first build, or the flow packed closer): the largest thread's
		 * share and 1/4 more, for every thread, then once more */
		const size_t est =
			need > v->entries / (size_t)threads ? need : v->entries / (size_t)threads;
		const size_t cap = (size_t)threads * (est + est / 4 + 1024);
		free(v->list);
		v->list = sph_malloc(cap * sizeof *v->list, "Verlet lists");
		v->list_cap = cap;
	}
	v->built = 1;
	v->builds++;
}
