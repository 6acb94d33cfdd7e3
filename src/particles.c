/* particles.c: allocation, the field table and reordering of the particle arrays. */
#include "particles.h"

#include <string.h>

#include "config.h"
#include "log.h"
#include "walls.h"

#define F(member) offsetof(struct particles, member)

/* The one list of per-particle state. Snapshot output, reordering and checkpoints iterate
 * over it; a field missing here would be scrambled by the first cell sort, which the tests
 * would catch. */
const struct particles_field particles_fields[] = {
	{ "Coordinates", F(x), 3, PARTICLES_DOUBLE, PARTICLES_OUTPUT | PARTICLES_CHECKPOINT, "m",
	  "position", 0 },
	{ "Velocities", F(v), 3, PARTICLES_DOUBLE, PARTICLES_OUTPUT | PARTICLES_CHECKPOINT, "m/s",
	  "velocity", 0 },
	{ "Densities", F(rho), 1, PARTICLES_DOUBLE, PARTICLES_OUTPUT | PARTICLES_CHECKPOINT,
	  "kg/m^3", "density (summation)", 0 },
	{ "Pressures", F(p), 1, PARTICLES_DOUBLE, PARTICLES_OUTPUT, "Pa",
	  "pressure from the equation of state", 0 },
	{ "Masses", F(m), 1, PARTICLES_DOUBLE, PARTICLES_OUTPUT | PARTICLES_CHECKPOINT, "kg",
	  "mass", 0 },
	{ "Kind", F(kind), 1, PARTICLES_UINT8, PARTICLES_CHECKPOINT, "", "0 fluid, 1 solid", 0 },
	{ "Accelerations", F(a), 3, PARTICLES_DOUBLE, PARTICLES_CHECKPOINT, "m/s^2",
	  "acceleration of the last force evaluation", 0 },
	{ "DensitiesPrevious", F(rho_prev), 1, PARTICLES_DOUBLE, PARTICLES_CHECKPOINT, "kg/m^3",
	  "fused loop: density of the previous step's positions", PARTICLES_MOD_FUSED },
	{ "DensitiesNext", F(rho_next), 1, PARTICLES_DOUBLE, PARTICLES_SCRATCH, "kg/m^3",
	  "fused loop: density accumulated by the current traversal", PARTICLES_MOD_FUSED },
	{ "DensitiesPredicted", F(rho_star), 1, PARTICLES_DOUBLE, PARTICLES_SCRATCH, "kg/m^3",
	  "fused loop: density extrapolated to the current positions", PARTICLES_MOD_FUSED },
	{ "DensityRates", F(drho), 1, PARTICLES_DOUBLE, PARTICLES_OUTPUT | PARTICLES_SCRATCH,
	  "kg/m^3/s", "continuity density: drho/dt (with delta-SPH diffusion when on)",
	  PARTICLES_MOD_CONTINUITY },
	{ "XSPHVelocities", F(reg), 3, PARTICLES_DOUBLE, PARTICLES_OUTPUT | PARTICLES_SCRATCH,
	  "m/s", "XSPH correction added to the velocity that moves the particle",
	  PARTICLES_MOD_XSPH },
	{ "ConcentrationGradients", F(reg), 3, PARTICLES_DOUBLE,
	  PARTICLES_OUTPUT | PARTICLES_SCRATCH, "1/m",
	  "shifting: grad C, the particle moves by -D grad C each step", PARTICLES_MOD_SHIFT },
	{ "BackgroundPressureAccelerations", F(reg), 3, PARTICLES_DOUBLE,
	  PARTICLES_OUTPUT | PARTICLES_SCRATCH, "m/s^2",
	  "transport velocity: -(p_b / m_a) sum_b (V_a^2 + V_b^2) grad W_ab, which the transport "
	  "velocity adds to v over the drift",
	  PARTICLES_MOD_TRANSPORT },
	{ "TransportVelocityExcess", F(tv), 3, PARTICLES_DOUBLE,
	  PARTICLES_OUTPUT | PARTICLES_CHECKPOINT, "m/s",
	  "transport velocity: v~ - v of the last drift, read by the extra stress of the next "
	  "force evaluation",
	  PARTICLES_MOD_TRANSPORT },
	{ "SurfaceNormals", F(n_surf), 3, PARTICLES_DOUBLE, PARTICLES_SCRATCH, "",
	  "surface tension: Akinci normal h sum_b m_b / rho_b grad W_ab", PARTICLES_MOD_SURFACE },
	{ "VelocitiesNoSlip", F(v_noslip), 3, PARTICLES_DOUBLE, PARTICLES_SCRATCH, "m/s",
	  "no-slip walls: the velocity the viscous term reads (v for fluid, Adami's v_w for "
	  "solids)",
	  PARTICLES_MOD_NOSLIP },
	{ "PositionsAtListBuild", F(x_build), 3, PARTICLES_DOUBLE,
	  PARTICLES_CHECKPOINT | PARTICLES_SCRATCH, "m",
	  "Verlet lists: position at the last list build (set after each cell sort)",
	  PARTICLES_MOD_VERLET },
	{ "DensitiesWall", F(rho_wall), 1, PARTICLES_DOUBLE, 0, "kg/m^3",
	  "solids: the summed density's part from solid neighbours (static; summed anew on a "
	  "restart)",
	  PARTICLES_MOD_SOLID },
	{ "BlockIndices", F(block), 1, PARTICLES_UINT8, PARTICLES_OUTPUT | PARTICLES_CHECKPOINT, "",
	  "moving blocks: the index in `blocks` of the block the particle came from",
	  PARTICLES_MOD_MOTION },
	{ "CoordinatesInitial", F(x0), 3, PARTICLES_DOUBLE, PARTICLES_CHECKPOINT, "m",
	  "moving blocks: the position in the scene, from which the block's motion places it",
	  PARTICLES_MOD_MOTION },
	{ "DensitiesInverse", F(inv_rho), 1, PARTICLES_DOUBLE, PARTICLES_SCRATCH, "m^3/kg",
	  "1 / rho of the density the force pass reads", 0 },
	{ "ShiftingSpeeds", F(shift_speed), 1, PARTICLES_DOUBLE, PARTICLES_SCRATCH, "m/s",
	  "shifting: the speed in the shift distance of the current step", PARTICLES_MOD_SHIFT },
	{ "ParticleIDs", F(id), 1, PARTICLES_INT64, PARTICLES_OUTPUT | PARTICLES_CHECKPOINT, "",
	  "unique particle id", 0 },
};
const int particles_n_fields = (int)(sizeof particles_fields / sizeof particles_fields[0]);

#undef F

unsigned particles_modules(const struct config *cfg)
{
	unsigned solid = 0;
	for (int i = 0; i < cfg->n_blocks; i++) {
		solid |= cfg->blocks[i].kind == CONFIG_BLOCK_SOLID ? PARTICLES_MOD_SOLID : 0u;
		solid |= cfg->blocks[i].motion.type != CONFIG_MOTION_NONE ? PARTICLES_MOD_MOTION
									  : 0u;
	}
	return solid | (cfg->loop == CONFIG_LOOP_FUSED ? PARTICLES_MOD_FUSED : 0u) |
	       (cfg->density == CONFIG_DENSITY_CONTINUITY ? PARTICLES_MOD_CONTINUITY : 0u) |
	       (cfg->xsph_epsilon > 0.0 ? PARTICLES_MOD_XSPH : 0u) |
	       (cfg->shifting_coefficient > 0.0 ? PARTICLES_MOD_SHIFT : 0u) |
	       (cfg->transport_background > 0.0 ? PARTICLES_MOD_TRANSPORT : 0u) |
	       (cfg->surface_tension == CONFIG_SURFACE_AKINCI ? PARTICLES_MOD_SURFACE : 0u) |
	       (cfg->verlet_skin > 0.0 ? PARTICLES_MOD_VERLET : 0u) |
	       (walls_no_slip_on(cfg) ? PARTICLES_MOD_NOSLIP : 0u) |
	       (cfg->n_gauges > 0 ? PARTICLES_MOD_GAUGES : 0u);
}

size_t particles_type_size(enum particles_type t)
{
	switch (t) {
	case PARTICLES_DOUBLE:
		return sizeof(double);
	case PARTICLES_INT64:
		return sizeof(int64_t);
	case PARTICLES_UINT8:
		return sizeof(uint8_t);
	}
	return 0;
}

static int field_ncomp(const struct particles *p, const struct particles_field *f)
{
	if (f->module && !(p->modules & f->module))
		return 0;
	return f->components == 3 ? p->dim : 1;
}

void *particles_field_ptr(const struct particles *p, const struct particles_field *f, int c)
{
	if (c >= field_ncomp(p, f))
		return NULL;
	void *const *slot = (void *const *)((const char *)p + f->offset);
	return slot[c];
}

void particles_init(struct particles *p, int dim, size_t n, unsigned modules)
{
	memset(p, 0, sizeof *p);
	p->dim = dim;
	p->modules = modules;
	p->n = n;
	p->n_active = n;
	size_t widest = 0;
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		void **slot = (void **)((char *)p + f->offset);
		size_t sz = particles_type_size(f->type);
		if (sz > widest)
			widest = sz;
		for (int c = 0; c < field_ncomp(p, f); c++)
			slot[c] = sph_calloc(n, sz, f->name);
	}
	p->scratch = sph_malloc(n * widest, "particle reorder scratch");
}

void particles_free(struct particles *p)
{
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		void **slot = (void **)((char *)p + f->offset);
		for (int c = 0; c < f->components; c++) {
			free(slot[c]);
			slot[c] = NULL;
		}
	}
	free(p->scratch);
	p->scratch = NULL;
}

void particles_permute(struct particles *p, const size_t *perm)
{
	const size_t n = p->n;
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		const size_t sz = particles_type_size(f->type);
		if (f->flags & PARTICLES_SCRATCH)
			continue;
		for (int c = 0; c < field_ncomp(p, f); c++) {
			char *src = particles_field_ptr(p, f, c);
			char *dst = p->scratch;
			/* Gather into scratch, then copy back: each element is written by exactly
			 * one iteration, so the result does not depend on the thread count. */
			switch (sz) {
			case 8: {
				uint64_t *d = (uint64_t *)(void *)dst;
				const uint64_t *s = (const uint64_t *)(void *)src;
#pragma omp parallel for schedule(static) if (n > SPH_OMP_MIN_ITEMS)
				for (size_t j = 0; j < n; j++)
					d[j] = s[perm[j]];
				break;
			}
			default:
				for (size_t j = 0; j < n; j++)
					memcpy(dst + j * sz, src + perm[j] * sz, sz);
				break;
			}
			memcpy(src, dst, n * sz);
		}
	}
}
