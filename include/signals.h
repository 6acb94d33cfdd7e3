/* signals.h: the batch queue's signals. SIGTERM, SIGINT and SIGUSR1 ask the run to finish the
 * current step, write a checkpoint and exit with SPH_EXIT_CHECKPOINTED; a second SIGINT exits
 * at once (exit code 130), for a user at a terminal who does not want to wait.
 *
 * The flag a handler sets is process state by nature (a handler has no other way to speak),
 * so it lives here as the one static besides the log's verbosity. */
#ifndef SPH_SIGNALS_H
#define SPH_SIGNALS_H

/* Called first thing in main, so that a signal during start-up is not fatal. */
void signals_install(void);
/* The first stop signal received since signals_install (0 if none). */
int signals_pending(void);
/* Forget a received signal (tests). */
void signals_clear(void);

#endif
