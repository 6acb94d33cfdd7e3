/* progress.h: the run's progress report. On a terminal, a live line (simulated time, steps/s,
 * ETA) redrawn a few times a second on stderr; in batch (stderr not a TTY), a plain log line
 * every output.progress_interval seconds of wall time. */
#ifndef SPH_PROGRESS_H
#define SPH_PROGRESS_H

#include <stdint.h>

struct run;

struct progress {
	int tty;
	double wall_start;  /* s, monotonic */
	double wall_last;   /* when the last line was printed */
	int64_t step_last;  /* step count then */
	int64_t step_start; /* step count when this process started (a restart starts > 0) */
	double time_start;  /* simulated time then, s */
	double interval;    /* s between lines */
};

double progress_now(void); /* monotonic wall clock, s */
void progress_init(struct progress *pg, const struct run *r);
void progress_update(struct progress *pg, const struct run *r);
/* Wall time left, s, from this process's pace: `elapsed` s of wall time took the run from
 * simulated time t0 (where this process started: a restart's checkpoint) to t, of t_end; -1
 * while nothing has been simulated yet. (Timing only the fraction t / t_end by this process's
 * wall time made a restart at 90 % promise its end 9 times too early.) */
double progress_eta(double elapsed, double t0, double t, double t_end);
/* Close the live line and print the run summary. */
void progress_finish(struct progress *pg, const struct run *r);

#endif
