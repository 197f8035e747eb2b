/* Compiled with the public dependency only: include/lavaflow/lavaflow.h
 * must stand on its own, with no path into src/ and nothing included first. */
#include "lavaflow/lavaflow.h"

int lf_public_header_check(void);
int lf_public_header_check(void) { return (int)sizeof(lf_scene) > 0 && LF_SUCCESS == 0; }
