/* A small SPIR-V reflector for the tests: which descriptor bindings a module
 * reads and writes. It finds the variables decorated with DescriptorSet and
 * Binding (storage and uniform buffers, storage images), follows the
 * pointers derived from them (access chains, copies, the parameters of the
 * functions they are passed to) and records, per binding:
 *   OpLoad, OpAtomicLoad, OpImageRead (and sampling)        read
 *   OpStore, OpAtomicStore, OpImageWrite                     write
 *   every other OpAtomic* (exchange, add, min, ...)          read and write
 *   OpCopyMemory                                             write the target, read the source
 *   OpArrayLength, image queries                             nothing
 * The whole module is scanned: glslang emits only the functions reachable
 * from the entry point. Logical addressing only: a module that declares the
 * Addresses, VariablePointers or PhysicalStorageBufferAddresses capability
 * is refused (pointers could then come from places this does not follow). */
#ifndef LF_SPIRV_ACCESS_H
#define LF_SPIRV_ACCESS_H

#include <stddef.h>
#include <stdint.h>

#define SPV_ACCESS_READ 1u
#define SPV_ACCESS_WRITE 2u
#define SPV_ACCESS_MAX_BINDINGS 64

typedef struct spv_binding_access {
    uint32_t set, binding;
    uint32_t storage; /* the variable's SPIR-V storage class */
    unsigned access;  /* SPV_ACCESS_* bits */
} spv_binding_access;

typedef struct spv_access {
    int n; /* bindings declared (used or not), in declaration order */
    spv_binding_access b[SPV_ACCESS_MAX_BINDINGS];
} spv_access;

/* Reflects the module of `nwords` words. Returns 0, or -1 with a reason in
 * err (a malformed module, or a construct this reflector does not follow). */
int spv_access_reflect(const uint32_t *words, size_t nwords, spv_access *out, char *err, size_t errlen);

#endif
