/* signals.c: stop requests from the batch queue or the terminal. */
#include "signals.h"

#include <signal.h>
#include <string.h>
#include <unistd.h>

static volatile sig_atomic_t signals_received;

static void signals_handler(int sig)
{
	if (sig == SIGINT && signals_received) {
		static const char msg[] = "\nsph-run: second SIGINT: exiting now, no checkpoint\n";
		ssize_t w = write(STDERR_FILENO, msg, sizeof msg - 1);
		(void)w;
		_exit(130);
	}
	if (!signals_received)
		signals_received = sig;
}

void signals_install(void)
{
	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = signals_handler;
	sigemptyset(&sa.sa_mask);
	sa.sa_flags = SA_RESTART;
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGUSR1, &sa, NULL);
	/* Past a file size limit (`ulimit -f`, a batch queue's) a write then fails with EFBIG,
	 * reported and survived as a full disk is, instead of killing the run with a core. */
	signal(SIGXFSZ, SIG_IGN);
}

int signals_pending(void)
{
	return signals_received;
}

void signals_clear(void)
{
	signals_received = 0;
}
