/* The scene key table's internal entry points (src/io/scene.c). */
#ifndef LF_SCENE_H
#define LF_SCENE_H

#include <stdio.h>
#include "lavaflow/lavaflow.h"

/* Replaces the zero-means-default values of a valid scene with what they
 * mean (the key table's defaults; viscosity_ref_k 0: the first vent's
 * temperature_k), so that the simulation reads every value as is. */
void lf_scene_resolve(lf_scene *scene);

/* Writes the resolved scene (lf_scene_resolve) as INI text: every key of
 * every section, in the key table's order, each vent as its own section,
 * numbers with %.17g (exact), enum values by name, paths quoted. Two scenes
 * that simulate alike write the same text, so it is what an ensemble's
 * resume compares (by hash). */
void lf_scene_write_canonical(FILE *f, const lf_scene *scene);

/* Writes the Markdown key tables of docs/FORMATS.md, one per section. */
void lf_scene_write_key_tables(FILE *f);
/* Writes docs/FORMATS.md's example scene: every key at its default, one vent. */
void lf_scene_write_example(FILE *f);

#endif
