/* bigmem.c — 2 MB-aligned anonymous mappings with MADV_HUGEPAGE (Linux), committed
 * at allocation; the mapping start and length sit in a header just below the
 * returned pointer. */
#define _DEFAULT_SOURCE
#include "lattice/bigmem.h"

#include <stdint.h>
#include <stdlib.h>
#include <sys/mman.h>

#define BIG_ALIGN ((size_t)2 << 20)
#define BIG_HEAD ((size_t)4096)

typedef struct big_head {
    void *base;
    size_t len;
} big_head;

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BIGMEM_PLAIN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define BIGMEM_PLAIN 1
#endif

#ifdef BIGMEM_PLAIN /* AddressSanitizer builds: plain heap, so bounds are checked */
void *bigmem_alloc(size_t n) { return calloc(n ? n : 1, 1); }
void bigmem_free(void *p) { free(p); }
#else
void *bigmem_alloc(size_t n)
{
    if (n == 0)
        n = 1;
    size_t len = n + BIG_ALIGN + BIG_HEAD;
    void *base = mmap(NULL, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (base == MAP_FAILED)
        return NULL;
    uintptr_t a = ((uintptr_t)base + BIG_HEAD + BIG_ALIGN - 1) & ~(uintptr_t)(BIG_ALIGN - 1);
    big_head *h = (big_head *)(a - sizeof(big_head));
    h->base = base;
    h->len = len;
#if defined(MADV_HUGEPAGE) && !defined(BIGMEM_NO_HUGE)
    madvise((void *)a, n, MADV_HUGEPAGE); /* a hint: failure is harmless */
#endif
    /* commit the pages now (one write per 4 KB page, of the zero already there):
     * the faults and the kernel's zeroing belong to the allocation, not to the
     * first sweep of whatever solve comes next */
    for (size_t o = 0; o < n; o += 4096)
        ((volatile char *)a)[o] = 0;
    return (void *)a;
}

void bigmem_free(void *p)
{
    if (!p)
        return;
    big_head *h = (big_head *)((uintptr_t)p - sizeof(big_head));
    munmap(h->base, h->len);
}
#endif
