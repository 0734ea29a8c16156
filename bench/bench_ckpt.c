/* bench_ckpt.c — cost of one checkpoint at the paper's scale (50^3 cells: 51^3
 * nodes, 9 x 51^3 spring slots): atomic write (tmp + fsync + rename + fsync dir),
 * read + checksum verification, file size. Median of 5. Usage: bench_ckpt [N] [DIR]. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "sim/checkpoint.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    int N = argc > 1 ? atoi(argv[1]) : 50;
    const char *dir = argc > 2 ? argv[2] : "/tmp";
    size_t nn = (size_t)(N + 1) * (N + 1) * (N + 1);
    ckpt_data d;
    ckpt_data_init(&d);
    d.params_ini = strdup("[lattice]\nN_x = 50\n");
    d.n_theta = (size_t)N + 1;
    d.theta_L = calloc(d.n_theta, sizeof(double));
    d.n_nodes = nn;
    d.positions = malloc(3 * nn * sizeof(double));
    d.n_slots = 9 * nn;
    d.broken = calloc(d.n_slots, 1);
    if (!d.positions || !d.broken || !d.theta_L)
        return 1;
    for (size_t i = 0; i < 3 * nn; i++)
        d.positions[i] = (double)(i % 51) + 1e-3 * (double)(i % 7);
    for (size_t i = 0; i < d.n_slots; i += 97)
        d.broken[i] = 1;
    double lb[64] = {0};
    ckpt_add_array(&d, "layer_broken", lb, (size_t)N + 1, NULL);
    ckpt_add_cursor(&d, "cracks.tsv", 123456, NULL);
    df_error e;
    df_error_clear(&e);
    double tw[5], tr[5], tc[5];
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, CKPT_FILE);
    for (int r = 0; r < 5; r++) {
        double t0 = now();
        if (ckpt_file_write(dir, &d, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
        double t1 = now();
        ckpt_data b;
        if (ckpt_file_read(path, &b, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
        double t2 = now();
        ckpt_checksum(&b);
        tc[r] = now() - t2;
        ckpt_data_free(&b);
        tw[r] = t1 - t0;
        tr[r] = t2 - t1;
    }
    qsort(tw, 5, sizeof(double), cmp_d);
    qsort(tr, 5, sizeof(double), cmp_d);
    qsort(tc, 5, sizeof(double), cmp_d);
    struct stat st;
    stat(path, &st);
    printf("checkpoint %d^3 (%zu nodes, %zu slots): %.2f MB, write+fsync+rename %.1f ms, read+verify %.1f ms "
           "(checksum alone %.1f ms), median of 5, dir %s\n",
           N, nn, d.n_slots, st.st_size / 1e6, 1e3 * tw[2], 1e3 * tr[2], 1e3 * tc[2], dir);
    remove(path);
    ckpt_data_free(&d);
    return 0;
}
