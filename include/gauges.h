/* gauges.h: run-time gauges (output.gauges, docs/output.md): pressure probes and free-surface
 * height gauges measured from the particles while the run goes, one row of gauges.csv every
 * output.gauges_interval (run.c, output.c). A scene without gauges computes nothing. */
#ifndef SPH_GAUGES_H
#define SPH_GAUGES_H

struct run;

/* Each gauge of r->cfg at the current state, into out[0 .. cfg.n_gauges - 1]: Pa for a
 * pressure probe (NaN with no fluid particle within h of its point), m for a height gauge
 * (the elevation of the free surface on its line). Each gauge sums its particles in index
 * order on one thread, so the values do not depend on the thread count. */
void gauges_measure(const struct run *r, double *out);

#endif
