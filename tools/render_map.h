/* `lavaflow render-map` (tools/render_map.c), called from the CLI's main with
 * argv[1] = "render-map". Returns the exit status. */
#ifndef LAVAFLOW_RENDER_MAP_H
#define LAVAFLOW_RENDER_MAP_H

int lavaflow_render_map(int argc, char **argv);

#endif
