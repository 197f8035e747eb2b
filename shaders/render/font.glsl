/* The HUD font: ASCII 32..126, 5x8 pixels (shaders/common/lf_font5x8.h,
 * shared with the CPU plan map). */
const uint lf_font5x8[190] = uint[190](
#include "lf_font5x8.h"
);
