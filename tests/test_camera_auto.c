/*
 * --camera auto's framing (tool_camera_frame_lava, tools/tool_common.h) on
 * the CPU, through the public camera matrix (lf_camera_matrix): a straight
 * flow 300 m long and 12 m wide down a valley on a 10 m DEM, at 30 degrees
 * to the east, framed at 1280 x 720 from a default yaw end-on to it.
 *
 * - The camera looks across the flow: its yaw is within 5 degrees of
 *   perpendicular to the flow's axis.
 * - Every corner of every lava texel projects inside the frame, and the
 *   lava's projected bounding box spans at least half the frame's width.
 * - The box framing it replaces (tool_camera_frame_box, at the same angles
 *   as given) is printed beside it for comparison.
 */
#include <string.h>
#include "testutil.h"
#include "tool_common.h"

#define NX 200
#define NY 200
#define CELL 10.0
#define FW 1280
#define FH 720

/* The projected bounding box of the lava's texel corners; false if a corner leaves the frame. */
static bool lava_extent(const lf_camera *cam, const lf_heightmap *hm, const float *thick, double *w_px, double *h_px)
{
    float m[16];
    lf_camera_matrix(cam, (double)FW / FH, m);
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
    bool inside = true;
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++) {
            float h = thick[j * NX + i];
            if (!(h > 0))
                continue;
            for (int q = 0; q < 4; q++) {
                double x = (i + (q & 1)) * CELL, y = (j + (q >> 1)) * CELL, z = hm->z[j * NX + i] + h;
                double cx = m[0] * x + m[4] * y + m[8] * z + m[12], cy = m[1] * x + m[5] * y + m[9] * z + m[13];
                double cw = m[3] * x + m[7] * y + m[11] * z + m[15];
                double px = (cx / cw + 1) * 0.5 * FW, py = (cy / cw + 1) * 0.5 * FH;
                inside = inside && cw > 0 && px >= 0 && px <= FW && py >= 0 && py <= FH;
                x0 = fmin(x0, px), x1 = fmax(x1, px), y0 = fmin(y0, py), y1 = fmax(y1, py);
            }
        }
    *w_px = x1 - x0, *h_px = y1 - y0;
    return inside;
}

int main(void)
{
    static lf_scene sc;
    lf_scene_defaults(&sc);
    lf_heightmap hm = { .nx = NX, .ny = NY, .cell_m = CELL };
    hm.z = calloc(NX * NY, sizeof(float));
    float *thick = calloc(NX * NY, sizeof(float));
    const double deg = M_PI / 180, axis = 30 * deg, x0 = 800, y0 = 900;
    int n = 0;
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++) {
            double x = (i + 0.5) * CELL - x0, y = (j + 0.5) * CELL - y0;
            double along = x * cos(axis) + y * sin(axis), across = -x * sin(axis) + y * cos(axis);
            /* a valley along the axis: 60 m deep walls 100 m out */
            hm.z[j * NX + i] = (float)(1000 - 0.1 * along + 60 * fmin(fabs(across) / 100, 1));
            if (along >= 0 && along <= 300 && fabs(across) <= 6) {
                thick[j * NX + i] = 2.0f;
                n++;
            }
        }
    sc.n_vents = 1;
    sc.vents[0].x_m = x0, sc.vents[0].y_m = y0;
    /* from the side of the flow's far end: end-on */
    lf_camera cam = { .yaw_deg = 210, .pitch_deg = 35, .fov_y_deg = 45 }, old = cam;
    double box[4] = { 1, 1, 0, 0 };
    for (int j = 0; j < NY; j++)
        for (int i = 0; i < NX; i++)
            if (thick[j * NX + i] > 0) {
                double x = i * CELL, y = j * CELL;
                if (box[0] > box[2])
                    box[0] = x, box[1] = y, box[2] = x + CELL, box[3] = y + CELL;
                box[0] = fmin(box[0], x), box[1] = fmin(box[1], y), box[2] = fmax(box[2], x + CELL), box[3] = fmax(box[3], y + CELL);
            }
    tool_camera_frame_lava(&sc, &hm, thick, box, (double)FW / FH, &cam);
    tool_camera_frame_box(&sc, &hm, box, &old);
    double w, h, ow, oh;
    bool in = lava_extent(&cam, &hm, thick, &w, &h), oin = lava_extent(&old, &hm, thick, &ow, &oh);
    double off = fabs(remainder(cam.yaw_deg - 30 - 90, 180));
    printf("%d lava texels along 30 deg: yaw %.1f (%.1f deg from across), distance %.0f m, lava %.0f x %.0f px of %d x %d "
           "(%s the frame); the box framing at yaw 210: %.0f x %.0f px (%s)\n",
           n, cam.yaw_deg, off, cam.distance_m, w, h, FW, FH, in ? "inside" : "not inside", ow, oh, oin ? "inside" : "not inside");
    REQUIRE(n > 20);
    REQUIRE(off < 5);
    REQUIRE(in);
    REQUIRE(w > 0.5 * FW);
    free(hm.z);
    free(thick);
    return TEST_SUMMARY();
}
