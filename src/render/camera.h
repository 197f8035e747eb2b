/* The orbit camera's frame, shared by the matrix and the picking ray, and
 * the terrain's height range, shared by the framing and the renderer. */
#ifndef LF_RENDER_CAMERA_H
#define LF_RENDER_CAMERA_H

#include "lavaflow/lavaflow.h"

typedef struct lf_cam_frame {
    double eye[3];
    double fwd[3], right[3], up[3]; /* orthonormal; up has z >= 0 */
    double tan_half_fov;
    double near_m, far_m;
} lf_cam_frame;

/* The eye and axes of cam (defaults filled: fov 45, pitch clamped to (0.01, 89.99)). */
void lf_camera_frame(const lf_camera *cam, lf_cam_frame *f);
/* Lowest and highest finite height of hm (0, 0 when it has none). */
void lf_terrain_range(const lf_heightmap *hm, float *lo, float *hi);

#endif
