/* lavaflow compare (tools/compare.c): the overlap of two inundation rasters. */
#ifndef LAVAFLOW_COMPARE_H
#define LAVAFLOW_COMPARE_H

int lavaflow_compare(int argc, char **argv);

#endif
