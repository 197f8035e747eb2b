/* SIGINT, SIGTERM and SIGHUP for `lavaflow run` and `lavaflow ensemble`
 * (one process runs one of them). The first signal only sets
 * tool_got_signal: the command stops at its next safe point, after the
 * output in progress is written. The same signal can arrive twice at once
 * (timeout(1) and some batch systems signal both the process and its group),
 * so a repeat within a second of the first is ignored; a later one removes
 * the temporary file of every registered output folder (clock_gettime,
 * unlink and write are async-signal-safe) and ends the process at once, so
 * what is in those folders is still whole. */
#ifndef LF_TOOL_SIGNALS_H
#define LF_TOOL_SIGNALS_H

#include <signal.h>
#include "output.h"

extern volatile sig_atomic_t tool_got_signal; /* the first signal's number, or 0 */
extern lf_outdir *volatile tool_signal_dirs[2]; /* folders being written, or NULL */

/* Installs the handler (SA_RESTART: file writes and GPU waits carry on; the
 * flag is polled). */
void tool_catch_signals(void);
const char *tool_signal_name(int sig);

#endif
