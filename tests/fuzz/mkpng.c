/*
 * mkpng: writes a small PNG of any bit depth and colour type, for the fuzz seed
 * corpus and the bad-input test (stb_image_write only does 8-bit, and CI may
 * have no python). Deflate comes from stb_image_write; the chunks are framed
 * here with correct CRCs, so the files are valid PNGs.
 *
 *   mkpng OUT.png WIDTH HEIGHT COLOUR BITS
 *
 * COLOUR is grey, rgb or greyalpha; BITS is 1, 2, 4, 8 or 16. The samples are a
 * ramp (grey where the image is RGB, unless COLOUR is rgb-colour).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The two functions stb_image_write defines without a prototype. */
unsigned char *stbi_zlib_compress(unsigned char *data, int data_len, int *out_len, int quality);
unsigned char *stbi_write_png_to_mem(const unsigned char *pixels, int stride_bytes, int x, int y,
                                     int n, int *out_len);
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBIW_ASSERT(x) ((void)0)
#include "stb_image_write.h"

static uint32_t crc32_bitwise(uint32_t crc, const unsigned char *p, size_t n)
{
    while (n--) {
        crc ^= *p++;
        for (int b = 0; b < 8; b++)
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return crc;
}

static void be32(unsigned char *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (unsigned char)(v >> (24 - 8 * i));
}

static int write_chunk(FILE *f, const char *type, const unsigned char *data, uint32_t n)
{
    unsigned char head[8], tail[4];
    be32(head, n);
    memcpy(head + 4, type, 4);
    uint32_t crc = crc32_bitwise(0xFFFFFFFFu, head + 4, 4);
    crc = crc32_bitwise(crc, data, n) ^ 0xFFFFFFFFu;
    be32(tail, crc);
    return fwrite(head, 1, 8, f) == 8 && fwrite(data, 1, n, f) == n && fwrite(tail, 1, 4, f) == 4;
}

int main(int argc, char **argv)
{
    if (argc != 6) {
        fprintf(stderr, "usage: mkpng OUT.png WIDTH HEIGHT grey|rgb|rgb-colour|greyalpha BITS\n");
        return 2;
    }
    int w = atoi(argv[2]), h = atoi(argv[3]), bits = atoi(argv[5]);
    const char *colour = argv[4];
    int type = !strcmp(colour, "grey") ? 0 : !strcmp(colour, "greyalpha") ? 4 : 2;
    int channels = type == 0 ? 1 : type == 4 ? 2 : 3;
    int colourful = !strcmp(colour, "rgb-colour");
    if (w < 1 || h < 1 || w > 4096 || h > 4096 ||
        !(bits == 1 || bits == 2 || bits == 4 || bits == 8 || bits == 16) ||
        (bits < 8 && type != 0) || (type == 2 && strcmp(colour, "rgb") && !colourful)) {
        fprintf(stderr, "mkpng: bad arguments\n");
        return 2;
    }

    /* Raw scanlines: a filter byte (0 = none), then the samples packed MSB first. */
    size_t row_bytes = ((size_t)w * (size_t)channels * (size_t)bits + 7) / 8;
    size_t raw_n = (row_bytes + 1) * (size_t)h;
    unsigned char *raw = calloc(raw_n, 1);
    if (!raw)
        return 1;
    uint32_t max = bits == 16 ? 65535u : (1u << bits) - 1u;
    for (int y = 0; y < h; y++) {
        unsigned char *row = raw + (size_t)y * (row_bytes + 1) + 1;
        size_t bit = 0;
        for (int x = 0; x < w; x++)
            for (int c = 0; c < channels; c++) {
                uint32_t v = ((uint32_t)(x + 3 * y) * (max / 7u + 1u) + (colourful ? 40u * c : 0u)) % (max + 1u);
                if (bits == 16) {
                    row[bit / 8] = (unsigned char)(v >> 8);
                    row[bit / 8 + 1] = (unsigned char)v;
                } else {
                    row[bit / 8] |= (unsigned char)(v << (8 - bits - bit % 8));
                }
                bit += (size_t)bits;
            }
    }
    int z_n = 0;
    unsigned char *z = stbi_zlib_compress(raw, (int)raw_n, &z_n, 8);
    free(raw);
    if (!z)
        return 1;

    unsigned char ihdr[13] = {0};
    be32(ihdr, (uint32_t)w);
    be32(ihdr + 4, (uint32_t)h);
    ihdr[8] = (unsigned char)bits;
    ihdr[9] = (unsigned char)type;
    FILE *f = fopen(argv[1], "wb");
    int ok = f && fwrite("\x89PNG\r\n\x1a\n", 1, 8, f) == 8 && write_chunk(f, "IHDR", ihdr, 13) &&
             write_chunk(f, "IDAT", z, (uint32_t)z_n) && write_chunk(f, "IEND", NULL, 0);
    if (f && fclose(f))
        ok = 0;
    STBIW_FREE(z);
    if (!ok) {
        fprintf(stderr, "mkpng: cannot write %s\n", argv[1]);
        return 1;
    }
    return 0;
}
