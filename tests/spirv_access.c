/* SPIR-V binding access (spirv_access.h). Opcode and enum numbers are those
 * of the SPIR-V specification (unified, 1.6). */
#include "spirv_access.h"

#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum {
    SPV_MAGIC = 0x07230203u,
    /* opcodes */
    OP_CAPABILITY = 17,
    OP_FUNCTION = 54,
    OP_FUNCTION_PARAMETER = 55,
    OP_FUNCTION_CALL = 57,
    OP_VARIABLE = 59,
    OP_IMAGE_TEXEL_POINTER = 60,
    OP_LOAD = 61,
    OP_STORE = 62,
    OP_COPY_MEMORY = 63,
    OP_COPY_MEMORY_SIZED = 64,
    OP_ACCESS_CHAIN = 65,
    OP_IN_BOUNDS_ACCESS_CHAIN = 66,
    OP_PTR_ACCESS_CHAIN = 67,
    OP_ARRAY_LENGTH = 68,
    OP_IN_BOUNDS_PTR_ACCESS_CHAIN = 70,
    OP_DECORATE = 71,
    OP_EXT_INST = 12,
    OP_COPY_OBJECT = 83,
    OP_SAMPLED_IMAGE = 86,
    OP_IMAGE_SAMPLE_FIRST = 87, /* OpImageSampleImplicitLod .. OpImageDrefGather: image at word 3 */
    OP_IMAGE_SAMPLE_LAST = 97,
    OP_IMAGE_READ = 98,
    OP_IMAGE_WRITE = 99,
    OP_IMAGE = 100,
    OP_SELECT = 169,
    OP_ATOMIC_LOAD = 227,
    OP_ATOMIC_STORE = 228,
    OP_ATOMIC_RMW_FIRST = 229, /* OpAtomicExchange .. OpAtomicXor: pointer at word 3 */
    OP_ATOMIC_RMW_LAST = 242,
    OP_PHI = 245,
    OP_IMAGE_SPARSE_FIRST = 305, /* OpImageSparseSampleImplicitLod .. OpImageSparseDrefGather */
    OP_IMAGE_SPARSE_LAST = 315,
    OP_ATOMIC_FLAG_TEST_AND_SET = 318,
    OP_ATOMIC_FLAG_CLEAR = 319,
    OP_IMAGE_SPARSE_READ = 320,
    OP_COPY_LOGICAL = 400,
    OP_ATOMIC_FMIN_EXT = 5614,
    OP_ATOMIC_FMAX_EXT = 5615,
    OP_ATOMIC_FADD_EXT = 6035,
    /* decorations */
    DEC_BINDING = 33,
    DEC_DESCRIPTOR_SET = 34,
    /* storage classes */
    SC_UNIFORM_CONSTANT = 0,
    SC_UNIFORM = 2,
    SC_STORAGE_BUFFER = 12,
    /* capabilities that let pointers come from elsewhere */
    CAP_ADDRESSES = 4,
    CAP_VARIABLE_POINTERS_STORAGE_BUFFER = 4441,
    CAP_VARIABLE_POINTERS = 4442,
    CAP_PHYSICAL_STORAGE_BUFFER_ADDRESSES = 5347,
};

typedef struct reflector {
    const uint32_t *w;
    size_t n;
    uint32_t bound;
    uint64_t *ptr;   /* per id: the variables a pointer may point into (bit k: out->b[k]) */
    uint64_t *img;   /* per id: the image variables an image value was loaded from */
    uint32_t *set, *binding;
    uint8_t *decorated; /* 1: DescriptorSet, 2: Binding */
    uint32_t *param0;   /* per function id: the index of its first parameter in params */
    uint32_t *nparam;
    uint32_t *params;
    uint64_t image_vars; /* variables of UniformConstant storage */
    char *err;
    size_t errlen;
} reflector;

static int fail(reflector *r, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->err, r->errlen, fmt, ap);
    va_end(ap);
    return -1;
}

/* Checks that every instruction fits the module and names ids below the
 * bound where this file reads them. */
static bool id_ok(const reflector *r, uint32_t id) { return id > 0 && id < r->bound; }

/* Words of instruction at i, and its opcode. */
static uint32_t op_words(const reflector *r, size_t i) { return r->w[i] >> 16; }
static uint32_t op_code(const reflector *r, size_t i) { return r->w[i] & 0xffffu; }

static bool merge(uint64_t *dst, uint64_t src)
{
    if ((*dst | src) == *dst)
        return false;
    *dst |= src;
    return true;
}

/* The id operands this file follows, checked against the bound once. */
static int check_ids(reflector *r, size_t i, uint32_t wc, uint32_t first, uint32_t last)
{
    for (uint32_t k = first; k <= last && k < wc; k++)
        if (!id_ok(r, r->w[i + k]))
            return fail(r, "word %zu: id %u out of range (bound %u)", i + k, r->w[i + k], r->bound);
    return 0;
}

/* One pass over the function bodies propagating pointer and image roots;
 * returns whether anything changed, or -1 on a malformed module. */
static int propagate(reflector *r)
{
    bool changed = false;
    for (size_t i = 5; i < r->n; i += op_words(r, i)) {
        uint32_t wc = op_words(r, i), op = op_code(r, i);
        const uint32_t *w = r->w + i;
        switch (op) {
        case OP_ACCESS_CHAIN:
        case OP_IN_BOUNDS_ACCESS_CHAIN:
        case OP_PTR_ACCESS_CHAIN:
        case OP_IN_BOUNDS_PTR_ACCESS_CHAIN:
        case OP_IMAGE_TEXEL_POINTER: /* its Image operand is a pointer to the image variable */
            if (wc < 4 || check_ids(r, i, wc, 2, 3))
                return fail(r, "word %zu: malformed pointer instruction %u", i, op);
            changed |= merge(&r->ptr[w[2]], r->ptr[w[3]]);
            break;
        case OP_COPY_OBJECT:
        case OP_COPY_LOGICAL:
        case OP_SAMPLED_IMAGE:
        case OP_IMAGE:
            if (wc < 4 || check_ids(r, i, wc, 2, 3))
                return fail(r, "word %zu: malformed copy %u", i, op);
            changed |= merge(&r->ptr[w[2]], r->ptr[w[3]]);
            changed |= merge(&r->img[w[2]], r->img[w[3]]);
            break;
        case OP_LOAD:
            /* loading an image variable gives the image value the image
             * instructions take; it is not itself an access */
            if (wc < 4 || check_ids(r, i, wc, 2, 3))
                return fail(r, "word %zu: malformed OpLoad", i);
            changed |= merge(&r->img[w[2]], r->ptr[w[3]] & r->image_vars);
            break;
        case OP_SELECT:
            if (wc < 6 || check_ids(r, i, wc, 2, 5))
                return fail(r, "word %zu: malformed OpSelect", i);
            for (int k = 4; k <= 5; k++) {
                changed |= merge(&r->ptr[w[2]], r->ptr[w[k]]);
                changed |= merge(&r->img[w[2]], r->img[w[k]]);
            }
            break;
        case OP_PHI:
            if (wc < 3 || check_ids(r, i, wc, 2, 2))
                return fail(r, "word %zu: malformed OpPhi", i);
            for (uint32_t k = 3; k + 1 < wc; k += 2) {
                if (!id_ok(r, w[k]))
                    return fail(r, "word %zu: malformed OpPhi", i);
                changed |= merge(&r->ptr[w[2]], r->ptr[w[k]]);
                changed |= merge(&r->img[w[2]], r->img[w[k]]);
            }
            break;
        case OP_FUNCTION_CALL: {
            if (wc < 4 || check_ids(r, i, wc, 2, wc - 1))
                return fail(r, "word %zu: malformed OpFunctionCall", i);
            uint32_t f = w[3], nargs = wc - 4;
            if (r->nparam[f] != nargs)
                return fail(r, "word %zu: call of function %u with %u arguments, it has %u parameters", i, f, nargs,
                            r->nparam[f]);
            for (uint32_t a = 0; a < nargs; a++) {
                uint32_t p = r->params[r->param0[f] + a];
                changed |= merge(&r->ptr[p], r->ptr[w[4 + a]]);
                changed |= merge(&r->img[p], r->img[w[4 + a]]);
            }
            break;
        }
        default:
            break;
        }
    }
    return changed;
}

static void mark(spv_access *out, uint64_t vars, unsigned access)
{
    for (int k = 0; k < out->n; k++)
        if (vars & (1ull << k))
            out->b[k].access |= access;
}

static int record(reflector *r, spv_access *out)
{
    for (size_t i = 5; i < r->n; i += op_words(r, i)) {
        uint32_t wc = op_words(r, i), op = op_code(r, i);
        const uint32_t *w = r->w + i;
        /* the pointer operand's word, and what the instruction does there */
        uint32_t at = 0;
        unsigned acc = 0;
        bool image = false;
        if (op == OP_LOAD || op == OP_ATOMIC_LOAD)
            at = 3, acc = SPV_ACCESS_READ;
        else if (op == OP_STORE || op == OP_ATOMIC_STORE || op == OP_ATOMIC_FLAG_CLEAR)
            at = 1, acc = SPV_ACCESS_WRITE;
        else if ((op >= OP_ATOMIC_RMW_FIRST && op <= OP_ATOMIC_RMW_LAST) || op == OP_ATOMIC_FLAG_TEST_AND_SET ||
                 op == OP_ATOMIC_FMIN_EXT || op == OP_ATOMIC_FMAX_EXT || op == OP_ATOMIC_FADD_EXT)
            at = 3, acc = SPV_ACCESS_READ | SPV_ACCESS_WRITE;
        else if (op == OP_IMAGE_READ || op == OP_IMAGE_SPARSE_READ ||
                 (op >= OP_IMAGE_SAMPLE_FIRST && op <= OP_IMAGE_SAMPLE_LAST) ||
                 (op >= OP_IMAGE_SPARSE_FIRST && op <= OP_IMAGE_SPARSE_LAST))
            at = 3, acc = SPV_ACCESS_READ, image = true;
        else if (op == OP_IMAGE_WRITE)
            at = 1, acc = SPV_ACCESS_WRITE, image = true;
        else if (op == OP_COPY_MEMORY || op == OP_COPY_MEMORY_SIZED) {
            if (wc < 3 || check_ids(r, i, wc, 1, 2))
                return fail(r, "word %zu: malformed OpCopyMemory", i);
            mark(out, r->ptr[w[1]], SPV_ACCESS_WRITE);
            mark(out, r->ptr[w[2]], SPV_ACCESS_READ);
            continue;
        } else if (op == OP_EXT_INST) {
            /* GLSL.std.450's pointer operands (modf, frexp) would be accesses
             * this file does not classify: refuse them */
            for (uint32_t k = 5; k < wc; k++)
                if (id_ok(r, w[k]) && (r->ptr[w[k]] & ~r->image_vars))
                    return fail(r, "word %zu: a descriptor pointer passed to an extended instruction", i);
            continue;
        } else
            continue;
        if (wc <= at || check_ids(r, i, wc, at, at))
            return fail(r, "word %zu: malformed access instruction %u", i, op);
        if (image)
            mark(out, r->img[w[at]], acc);
        else if (op == OP_LOAD)
            mark(out, r->ptr[w[at]] & ~r->image_vars, acc); /* an image variable's load is not an access */
        else
            mark(out, r->ptr[w[at]], acc); /* atomics on an image texel pointer included */
    }
    return 0;
}

int spv_access_reflect(const uint32_t *words, size_t nwords, spv_access *out, char *err, size_t errlen)
{
    reflector r = { .w = words, .n = nwords, .err = err, .errlen = errlen };
    memset(out, 0, sizeof *out);
    if (err && errlen)
        err[0] = 0;
    if (!words || nwords < 5 || words[0] != SPV_MAGIC)
        return fail(&r, "not a SPIR-V module (%zu words)", nwords);
    r.bound = words[3];
    if (r.bound == 0 || r.bound > (1u << 22))
        return fail(&r, "id bound %u", r.bound);
    /* instruction framing, capabilities, decorations, functions */
    uint32_t nparams = 0;
    for (size_t i = 5; i < nwords;) {
        uint32_t wc = words[i] >> 16;
        if (wc == 0 || i + wc > nwords)
            return fail(&r, "word %zu: instruction of %u words overruns the module", i, wc);
        nparams += (words[i] & 0xffffu) == OP_FUNCTION_PARAMETER;
        i += wc;
    }
    r.ptr = calloc(r.bound, sizeof *r.ptr);
    r.img = calloc(r.bound, sizeof *r.img);
    r.set = calloc(r.bound, sizeof *r.set);
    r.binding = calloc(r.bound, sizeof *r.binding);
    r.decorated = calloc(r.bound, 1);
    r.param0 = calloc(r.bound, sizeof *r.param0);
    r.nparam = calloc(r.bound, sizeof *r.nparam);
    r.params = calloc(nparams + 1, sizeof *r.params);
    int rc = 0;
    if (!r.ptr || !r.img || !r.set || !r.binding || !r.decorated || !r.param0 || !r.nparam || !r.params) {
        rc = fail(&r, "out of memory");
        goto done;
    }
    uint32_t fn = 0, np = 0;
    for (size_t i = 5; i < nwords && rc == 0; i += words[i] >> 16) {
        uint32_t wc = words[i] >> 16, op = words[i] & 0xffffu;
        const uint32_t *w = words + i;
        if (op == OP_CAPABILITY && wc >= 2 &&
            (w[1] == CAP_ADDRESSES || w[1] == CAP_VARIABLE_POINTERS || w[1] == CAP_VARIABLE_POINTERS_STORAGE_BUFFER ||
             w[1] == CAP_PHYSICAL_STORAGE_BUFFER_ADDRESSES))
            rc = fail(&r, "capability %u: pointers this reflector does not follow", w[1]);
        else if (op == OP_DECORATE && wc >= 4 && (w[2] == DEC_DESCRIPTOR_SET || w[2] == DEC_BINDING)) {
            if (!id_ok(&r, w[1]))
                rc = fail(&r, "word %zu: decoration of id %u", i, w[1]);
            else if (w[2] == DEC_DESCRIPTOR_SET)
                r.set[w[1]] = w[3], r.decorated[w[1]] |= 1;
            else
                r.binding[w[1]] = w[3], r.decorated[w[1]] |= 2;
        } else if (op == OP_FUNCTION) {
            if (wc < 5 || !id_ok(&r, w[2]))
                rc = fail(&r, "word %zu: malformed OpFunction", i);
            else
                fn = w[2], r.param0[fn] = np;
        } else if (op == OP_FUNCTION_PARAMETER) {
            if (wc < 3 || !id_ok(&r, w[2]) || fn == 0)
                rc = fail(&r, "word %zu: malformed OpFunctionParameter", i);
            else
                r.params[np++] = w[2], r.nparam[fn]++;
        }
    }
    if (rc)
        goto done;
    /* the descriptor variables */
    for (size_t i = 5; i < nwords && rc == 0; i += words[i] >> 16) {
        uint32_t wc = words[i] >> 16, op = words[i] & 0xffffu;
        const uint32_t *w = words + i;
        if (op != OP_VARIABLE)
            continue;
        if (wc < 4 || !id_ok(&r, w[2])) {
            rc = fail(&r, "word %zu: malformed OpVariable", i);
            break;
        }
        uint32_t id = w[2], sc = w[3];
        if (r.decorated[id] != 3)
            continue;
        if (sc != SC_STORAGE_BUFFER && sc != SC_UNIFORM && sc != SC_UNIFORM_CONSTANT) {
            rc = fail(&r, "variable %u: set %u binding %u in storage class %u", id, r.set[id], r.binding[id], sc);
            break;
        }
        if (out->n == SPV_ACCESS_MAX_BINDINGS) {
            rc = fail(&r, "more than %d descriptor variables", SPV_ACCESS_MAX_BINDINGS);
            break;
        }
        for (int k = 0; k < out->n; k++)
            if (out->b[k].set == r.set[id] && out->b[k].binding == r.binding[id]) {
                rc = fail(&r, "two variables at set %u binding %u", r.set[id], r.binding[id]);
                break;
            }
        if (rc)
            break;
        r.ptr[id] = 1ull << out->n;
        if (sc == SC_UNIFORM_CONSTANT)
            r.image_vars |= 1ull << out->n;
        out->b[out->n++] = (spv_binding_access){ .set = r.set[id], .binding = r.binding[id], .storage = sc };
    }
    if (rc)
        goto done;
    /* roots flow forward through the body and into callees; callees may
     * come before or after their callers, so to a fixed point */
    int changed;
    while ((changed = propagate(&r)) > 0)
        ;
    if (changed < 0)
        rc = -1;
    else
        rc = record(&r, out);
done:
    free(r.ptr);
    free(r.img);
    free(r.set);
    free(r.binding);
    free(r.decorated);
    free(r.param0);
    free(r.nparam);
    free(r.params);
    return rc;
}
