/* rng.h — xoshiro256** pseudo-random generator with an explicit, serialisable
 * state (checkpoints store the four words), seeded through splitmix64. */
#ifndef DF_RNG_H
#define DF_RNG_H

#include <stdint.h>

typedef struct rng_state {
    uint64_t s[4];
} rng_state;

void rng_seed(rng_state *r, uint64_t seed);
uint64_t rng_next(rng_state *r);
/* Uniform double in [0,1) with 53 random bits. */
double rng_uniform(rng_state *r);
/* Uniform integer in [0,n), unbiased (rejection). n > 0. */
uint64_t rng_below(rng_state *r, uint64_t n);

#endif
