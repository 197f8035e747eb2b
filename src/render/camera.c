/* The perspective orbit camera: the eye on a sphere around the target, a
 * reverse-Z projection (depth 1 at the near plane, 0 at the far one; float
 * depth keeps a centimetre apart at kilometres, so the lava pass needs no
 * depth bias) for Vulkan clip space (y down). */
#include <math.h>
#include "render/camera.h"
#include "sim/sim_view.h"

#define DEG (3.14159265358979323846 / 180.0)

static double clampd(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }

void lf_camera_frame(const lf_camera *cam, lf_cam_frame *f)
{
    double fov = cam->fov_y_deg > 0 && cam->fov_y_deg < 179 ? cam->fov_y_deg : 45.0;
    double pitch = clampd(isfinite(cam->pitch_deg) ? cam->pitch_deg : 35.0, 0.01, 89.99) * DEG;
    double yaw = (isfinite(cam->yaw_deg) ? cam->yaw_deg : 0.0) * DEG;
    double d = cam->distance_m > 1e-3 && isfinite(cam->distance_m) ? cam->distance_m : 1e-3;
    double dir[3] = { cos(pitch) * cos(yaw), cos(pitch) * sin(yaw), sin(pitch) }; /* target -> eye */
    for (int k = 0; k < 3; k++) {
        f->eye[k] = cam->target_m[k] + d * dir[k];
        f->fwd[k] = -dir[k];
    }
    /* right = fwd x z, up = right x fwd */
    double r[3] = { f->fwd[1], -f->fwd[0], 0 };
    double rl = hypot(r[0], r[1]);
    f->right[0] = r[0] / rl, f->right[1] = r[1] / rl, f->right[2] = 0;
    f->up[0] = f->right[1] * f->fwd[2] - f->right[2] * f->fwd[1];
    f->up[1] = f->right[2] * f->fwd[0] - f->right[0] * f->fwd[2];
    f->up[2] = f->right[0] * f->fwd[1] - f->right[1] * f->fwd[0];
    f->tan_half_fov = tan(0.5 * fov * DEG);
    f->near_m = 0.01 * d;
    f->far_m = 100.0 * d;
}

void lf_camera_matrix(const lf_camera *cam, double aspect, float out[16])
{
    if (!out)
        return;
    for (int k = 0; k < 16; k++)
        out[k] = k % 5 == 0 ? 1.0f : 0.0f;
    if (!cam)
        return;
    lf_cam_frame f;
    lf_camera_frame(cam, &f);
    if (!(aspect > 0) || !isfinite(aspect))
        aspect = 1;
    double sy = 1.0 / f.tan_half_fov, sx = sy / aspect;
    double n = f.near_m, fa = f.far_m;
    double A = -n / (fa - n), B = n * fa / (fa - n); /* z_ndc = A + B / depth */
    double rows[4][4];
    const double *ax[3] = { f.right, f.up, f.fwd };
    double scale[3] = { sx, -sy, A }; /* y down in Vulkan clip space */
    for (int i = 0; i < 3; i++) {
        double t = 0;
        for (int k = 0; k < 3; k++) {
            rows[i][k] = scale[i] * ax[i][k];
            t += ax[i][k] * f.eye[k];
        }
        rows[i][3] = -scale[i] * t + (i == 2 ? B : 0);
    }
    double t = 0;
    for (int k = 0; k < 3; k++) {
        rows[3][k] = f.fwd[k];
        t += f.fwd[k] * f.eye[k];
    }
    rows[3][3] = -t;
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++)
            out[c * 4 + r] = (float)rows[r][c];
}

void lf_camera_frame_terrain(const lf_sim *sim, lf_camera *cam)
{
    if (!cam)
        return;
    *cam = (lf_camera){ .yaw_deg = -45, .pitch_deg = 35, .distance_m = 100, .fov_y_deg = 45 };
    if (!sim || !lf_sim_terrain(sim)->z)
        return;
    const lf_heightmap *hm = lf_sim_terrain(sim);
    float lo, hi;
    lf_terrain_range(hm, &lo, &hi);
    double w = hm->nx * hm->cell_m, h = hm->ny * hm->cell_m;
    cam->target_m[0] = 0.5 * w;
    cam->target_m[1] = 0.5 * h;
    cam->target_m[2] = lo + 0.3 * (hi - lo);
    /* the bounding sphere of the terrain box, a little tighter than fully inside */
    double radius = 0.5 * sqrt(w * w + h * h + (hi - lo) * (hi - lo));
    cam->distance_m = 0.9 * radius / sin(0.5 * cam->fov_y_deg * DEG);
}

void lf_terrain_range(const lf_heightmap *hm, float *lo, float *hi)
{
    *lo = INFINITY, *hi = -INFINITY;
    for (size_t k = 0; k < (size_t)hm->nx * (size_t)hm->ny; k++)
        if (isfinite(hm->z[k])) {
            *lo = fminf(*lo, hm->z[k]);
            *hi = fmaxf(*hi, hm->z[k]);
        }
    if (!isfinite(*lo))
        *lo = *hi = 0;
}
