/* progress.c: live progress line or periodic batch log. */
#include "progress.h"

#include <stdio.h>
#include <time.h>
#include <unistd.h>

#include "log.h"
#include "run.h"

double progress_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void progress_init(struct progress *pg, const struct run *r)
{
	pg->tty = isatty(STDERR_FILENO) && !log_quiet;
	pg->wall_start = pg->wall_last = progress_now();
	pg->step_last = pg->step_start = r->step;
	pg->time_start = r->time;
	pg->interval = pg->tty ? 0.25 : r->cfg.progress_interval;
}

double progress_eta(double elapsed, double t0, double t, double t_end)
{
	const double done = t - t0;
	return done > 0.0 ? elapsed * (t_end - t) / done : -1.0;
}

static void progress_hms(char *buf, size_t n, double s)
{
	if (!(s >= 0.0) || s > 1e7) {
		snprintf(buf, n, "--:--:--");
		return;
	}
	long t = (long)(s + 0.5);
	snprintf(buf, n, "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
}

void progress_update(struct progress *pg, const struct run *r)
{
	if (log_quiet)
		return;
	const double now = progress_now();
	if (now - pg->wall_last < pg->interval)
		return;
	const double rate = (double)(r->step - pg->step_last) / (now - pg->wall_last);
	const double elapsed = now - pg->wall_start;
	char eta[32];
	progress_hms(eta, sizeof eta, progress_eta(elapsed, pg->time_start, r->time, r->cfg.t_end));
	if (pg->tty)
		fprintf(stderr,
			"\r  t = %.4f / %.4f s  step %lld  dt %.2e s  %.1f steps/s  ETA %s   ",
			r->time, r->cfg.t_end, (long long)r->step, r->dt, rate, eta);
	else
		fprintf(stderr,
			"sph-run: t = %.6g / %.6g s, step %lld, dt %.3e s, %.1f steps/s, ETA %s\n",
			r->time, r->cfg.t_end, (long long)r->step, r->dt, rate, eta);
	fflush(stderr);
	pg->wall_last = now;
	pg->step_last = r->step;
}

void progress_finish(struct progress *pg, const struct run *r)
{
	if (pg->tty)
		fputc('\n', stderr);
	const double wall = progress_now() - pg->wall_start;
	const double psteps = (double)r->parts.n_active * (double)(r->step - pg->step_start);
	log_info("sph-run: %lld steps to t = %.6g s in %.2f s wall (%.3g particle-steps/s, %d "
		 "threads, %zu particles, %llu lost)",
		 (long long)(r->step - pg->step_start), r->time, wall,
		 wall > 0.0 ? psteps / wall : 0.0, r->threads, r->parts.n_active,
		 (unsigned long long)r->lost_total);
	const struct run_timers *t = &r->timers;
	log_info("sph-run: wall time split: cells %.2f s, density %.2f s, force %.2f s, fused %.2f "
		 "s, "
		 "integrate %.2f s, output %.2f s",
		 t->cells, t->density, t->force, t->fused, t->integrate, t->output);
	const struct output *o = &r->out;
	if (o->snap_written > 0)
		log_info("sph-run: %d snapshots, %.1f MB in %.2f s: %.0f MB/s (slowest %.0f MB/s)",
			 o->snap_written, (double)o->snap_bytes / 1e6, o->snap_s,
			 output_snapshot_mbps(o), o->snap_mbps_min);
}
