/* lattice_k0.inc — fine-level reference-stiffness (K0) kernels, included twice by
 * lattice.c with K0T = double and K0T = float (K0SFX names the variant): the
 * multigrid V-cycle runs in single precision, the rest in double. Not compiled alone. */
/* One row of K0 terms for an n.n. direction along axis A (n0 n0^T = e_A e_A^T). */
static inline __attribute__((always_inline)) void K0SFX(k0_row_nn)(K0T *restrict yr, const K0T *restrict ur,
                                                            const K0T *restrict un, const uint8_t *restrict bb,
                                                            int x0, int x1, K0T kd, const int A)
{
    for (int X = x0; X < x1; X++) {
        K0T f = kd * (K0T)(1 - bb[X]) * (un[3 * X + A] - ur[3 * X + A]);
        yr[3 * X + A] -= f;
    }
}

/* n.n.n. direction in the (A, B) plane, n0 = (e_A + SG e_B)/sqrt2 (kd includes the 1/2). */
static inline __attribute__((always_inline)) void K0SFX(k0_row_nnn)(K0T *restrict yr, const K0T *restrict ur,
                                                             const K0T *restrict un, const uint8_t *restrict bb,
                                                             int x0, int x1, K0T kd, const int A, const int B,
                                                             const K0T SG)
{
    for (int X = x0; X < x1; X++) {
        K0T du = (un[3 * X + A] - ur[3 * X + A]) + SG * (un[3 * X + B] - ur[3 * X + B]);
        K0T f = kd * (K0T)(1 - bb[X]) * du;
        yr[3 * X + A] -= f;
        yr[3 * X + B] -= SG * f;
    }
}

/* y = r - K0 u (r = NULL: y = K0 u), one pass; each node gathers its 18 springs:
 * interior X in one fused loop (all 18 terms, y written once), the two end
 * columns by the per-direction row loops. */
void K0SFX(lat_k0_residual)(const lattice *L, const K0T *r, const K0T *u, K0T *y)
{
    const int sx = L->sx, sy = L->sy, sz = L->sz;
    const double sgn = r ? -1.0 : 1.0;
#pragma omp parallel for schedule(static)
    for (int Z = 0; Z < sz; Z++)
        for (int Y = 0; Y < sy; Y++) {
            const size_t base = lattice_node(L, 0, Y, Z);
            K0T *restrict yr = y + 3 * base;
            const K0T *ur = u + 3 * base;
            const K0T *UN[18];
            const uint8_t *BB[18];
            K0T KD[18];
            for (int d = 0; d < LAT_NDIR; d++) {
                const long off = L->off[d];
                const uint8_t *br = L->broken + (size_t)d * L->n + base;
                const K0T kd = (K0T)(sgn * (d < 3 ? L->k[d] : 0.5 * L->k[d]));
                for (int pass = 0; pass < 2; pass++) {
                    int k = 2 * d + pass;
                    int ok = lat_st_row_inside(&L->st, d, pass ? -1 : 1, Y, Z);
                    UN[k] = ok ? (pass ? ur - 3 * off : ur + 3 * off) : ur;
                    BB[k] = ok ? (pass ? br - off : br) : br;
                    KD[k] = ok ? kd : (K0T)0;
                }
            }
            if (r)
                memcpy(yr, r + 3 * base, sizeof(K0T) * 3 * sx);
            else
                memset(yr, 0, sizeof(K0T) * 3 * sx);
            /* end columns X = 0 and X = sx-1: per-direction loops on one element */
            for (int e = 0; e < 2; e++) {
                int X = e ? sx - 1 : 0;
                for (int d = 0; d < LAT_NDIR; d++)
                    for (int pass = 0; pass < 2; pass++) {
                        int k = 2 * d + pass;
                        if (KD[k] == (K0T)0 || !lat_st_col_inside(&L->st, d, pass ? -1 : 1, X))
                            continue;
                        switch (d) {
                        case 0: K0SFX(k0_row_nn)(yr, ur, UN[k], BB[k], X, X + 1, KD[k], 0); break;
                        case 1: K0SFX(k0_row_nn)(yr, ur, UN[k], BB[k], X, X + 1, KD[k], 1); break;
                        case 2: K0SFX(k0_row_nn)(yr, ur, UN[k], BB[k], X, X + 1, KD[k], 2); break;
                        case 3: K0SFX(k0_row_nnn)(yr, ur, UN[k], BB[k], X, X + 1, KD[k], 0, 1, (K0T)1); break;
                        case 4: K0SFX(k0_row_nnn)(yr, ur, UN[k], BB[k], X, X + 1, KD[k], 0, 1, -(K0T)1); break;
                        case 5: K0SFX(k0_row_nnn)(yr, ur, UN[k], BB[k], X, X + 1, KD[k], 0, 2, (K0T)1); break;
                        case 6: K0SFX(k0_row_nnn)(yr, ur, UN[k], BB[k], X, X + 1, KD[k], 0, 2, -(K0T)1); break;
                        case 7: K0SFX(k0_row_nnn)(yr, ur, UN[k], BB[k], X, X + 1, KD[k], 1, 2, (K0T)1); break;
                        default: K0SFX(k0_row_nnn)(yr, ur, UN[k], BB[k], X, X + 1, KD[k], 1, 2, -(K0T)1); break;
                        }
                    }
            }
            /* interior: every in-plane-valid term present (invalid rows carry KD = 0) */
#define K0_NN(k, A)                                                                                                    \
    do {                                                                                                               \
        K0T f = KD[k] * (K0T)(1 - BB[k][X]) * (UN[k][3 * X + A] - ur[3 * X + A]);                                \
        y##A -= f;                                                                                                     \
    } while (0)
#define K0_NNN(k, A, B, SG)                                                                                            \
    do {                                                                                                               \
        K0T f = KD[k] * (K0T)(1 - BB[k][X]) *                                                                   \
                   ((UN[k][3 * X + A] - ur[3 * X + A]) + SG * (UN[k][3 * X + B] - ur[3 * X + B]));                    \
        y##A -= f;                                                                                                     \
        y##B -= SG * f;                                                                                                \
    } while (0)
            for (int X = 1; X < sx - 1; X++) {
                K0T y0 = yr[3 * X], y1 = yr[3 * X + 1], y2 = yr[3 * X + 2];
                K0_NN(0, 0);
                K0_NN(1, 0);
                K0_NN(2, 1);
                K0_NN(3, 1);
                K0_NN(4, 2);
                K0_NN(5, 2);
                K0_NNN(6, 0, 1, (K0T)1);
                K0_NNN(7, 0, 1, (K0T)1);
                K0_NNN(8, 0, 1, -(K0T)1);
                K0_NNN(9, 0, 1, -(K0T)1);
                K0_NNN(10, 0, 2, (K0T)1);
                K0_NNN(11, 0, 2, (K0T)1);
                K0_NNN(12, 0, 2, -(K0T)1);
                K0_NNN(13, 0, 2, -(K0T)1);
                K0_NNN(14, 1, 2, (K0T)1);
                K0_NNN(15, 1, 2, (K0T)1);
                K0_NNN(16, 1, 2, -(K0T)1);
                K0_NNN(17, 1, 2, -(K0T)1);
                yr[3 * X] = y0;
                yr[3 * X + 1] = y1;
                yr[3 * X + 2] = y2;
            }
#undef K0_NN
#undef K0_NNN
        }
}
