/* bigmem.h — zeroed allocations of the lattice-sized arrays (positions, work
 * vectors, multigrid stencils) on 2 MB boundaries with transparent huge pages
 * requested: far fewer page faults and TLB misses for the solver's sweeps. */
#ifndef DF_BIGMEM_H
#define DF_BIGMEM_H

#include <stddef.h>

/* Zeroed memory for n bytes, its pages committed (NULL on failure); release with
 * bigmem_free. */
void *bigmem_alloc(size_t n);
void bigmem_free(void *p);

#endif
