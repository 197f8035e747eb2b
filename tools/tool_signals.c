/* See tool_signals.h. */
#include "tool_signals.h"

#include <string.h>
#include <time.h>
#include <unistd.h>

#define REPEAT_S 1.0

volatile sig_atomic_t tool_got_signal;
lf_outdir *volatile tool_signal_dirs[2];
static struct timespec first_signal;

static void on_signal(int sig)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    if (!tool_got_signal) {
        first_signal = now;
        tool_got_signal = sig;
        return;
    }
    if ((double)(now.tv_sec - first_signal.tv_sec) + 1e-9 * (double)(now.tv_nsec - first_signal.tv_nsec) < REPEAT_S)
        return;
    lf_outdir_unlink_tmp(tool_signal_dirs[0]);
    lf_outdir_unlink_tmp(tool_signal_dirs[1]);
    static const char msg[] = "lavaflow: interrupted again: stopped at once\n";
    if (write(STDERR_FILENO, msg, sizeof msg - 1) < 0) {
        /* nothing more to do */
    }
    signal(sig, SIG_DFL);
    raise(sig);
}

void tool_catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}

const char *tool_signal_name(int sig)
{
    return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : sig == SIGHUP ? "SIGHUP" : "a signal";
}
