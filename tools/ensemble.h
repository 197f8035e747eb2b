/* `lavaflow ensemble` (tools/ensemble.c), called from the CLI's main with
 * argv[1] = "ensemble". Returns the exit status. */
#ifndef LAVAFLOW_ENSEMBLE_H
#define LAVAFLOW_ENSEMBLE_H

int lavaflow_ensemble(int argc, char **argv);

#endif
