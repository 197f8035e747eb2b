/* The scene key table's internal entry points (src/io/scene.c). */
#ifndef LF_SCENE_H
#define LF_SCENE_H

#include <stdint.h>
#include <stdio.h>
#include "lavaflow/lavaflow.h"

/* Replaces the zero-means-default values of a valid scene with what they
 * mean (the key table's defaults; viscosity_ref_k 0: the first vent's
 * temperature_k), so that the simulation reads every value as is. */
void lf_scene_resolve(lf_scene *scene);

/* The initial thickness grid g against the terrain t (name: the file, for
 * messages): every value >= 0 or NODATA, lava only on the terrain (g placed
 * by its xll, yll against t's), some lava; *volume and *area (may be NULL)
 * get its integral sum h c^2 and the area of its cells with lava. */
lf_result lf_initial_check(const lf_heightmap *g, const lf_heightmap *t, const char *name, double *volume, double *area,
                           char *err, size_t err_len);

/* A 64-bit FNV-1a hash of the scene's values, read through the key table
 * (so struct padding never counts): every key of every section, each vent
 * and edit with its name. Flags leave sections out: [run] says how long
 * and how often to run, not what is simulated (a saved state continues
 * under another end_s); [ensemble] only chose a member's parameters, which
 * its scene holds. Hash a resolved scene (lf_scene_resolve), so that a
 * default and the value it means hash alike. */
#define LF_SCENE_HASH_ALL 0u
#define LF_SCENE_HASH_NO_RUN 1u
#define LF_SCENE_HASH_NO_ENSEMBLE 2u
#define LF_SCENE_HASH_SIMULATION (LF_SCENE_HASH_NO_RUN | LF_SCENE_HASH_NO_ENSEMBLE)
uint64_t lf_scene_hash(const lf_scene *scene, unsigned flags);
/* FNV-1a 64 over n bytes, continuing from h (start: LF_FNV_OFFSET). */
#define LF_FNV_OFFSET 0xcbf29ce484222325ull
uint64_t lf_fnv1a(uint64_t h, const void *data, size_t n);
/* FNV-1a 64 over a heightmap's grid size, cell size and heights, bit for bit. */
uint64_t lf_heightmap_hash(const lf_heightmap *hm);

/* A fissure vent's polyline (lf_vent_desc.points_m, terrain-local): its
 * length, its length-weighted centroid (the vent's x_m, y_m) and its
 * azimuth (first to last point, degrees clockwise from north, [0, 360)). */
double lf_fissure_length(const lf_vent_desc *v);
void lf_fissure_centroid(const lf_vent_desc *v, double c[2]);
double lf_fissure_azimuth_deg(const lf_vent_desc *v);
/* Moves the polyline's centroid to (x, y), turning it about the centroid to
 * azimuth_deg and scaling it to length_m (either NAN: kept), and sets the
 * vent's x_m, y_m to the new centroid. */
void lf_fissure_place(lf_vent_desc *v, double x, double y, double azimuth_deg, double length_m);

/* Writes the Markdown key tables of docs/FORMATS.md, one per section. */
void lf_scene_write_key_tables(FILE *f);
/* Writes docs/FORMATS.md's example scene: every key at its default, one vent. */
void lf_scene_write_example(FILE *f);

#endif
