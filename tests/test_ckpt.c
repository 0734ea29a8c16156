/* test_ckpt.c — the checkpoint file layer: bit-exact round trip of every field,
 * atomic replacement (no temporary left, old file intact if the new one cannot
 * be written), and detection of corrupt, truncated, foreign and other-version
 * files (DF_EINPUT with a message), without struct sim. */
#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "core/params.h"
#include "io/h5.h"
#include "sim/checkpoint.h"

static void fill(ckpt_data *d, size_t nn, double tag)
{
    ckpt_data_init(d);
    d->params_ini = strdup("[run]\nseed = 7\n");
    d->step = 1234;
    d->t_h = 123.4;
    d->rng[0] = 0xdeadbeefcafef00dULL;
    d->rng[1] = 1;
    d->rng[2] = UINT64_MAX;
    d->rng[3] = 42;
    d->finished = 0;
    d->water_t_h = 123.4;
    d->n_theta = 11;
    d->theta_L = malloc(d->n_theta * sizeof(double));
    for (size_t i = 0; i < d->n_theta; i++)
        d->theta_L[i] = 0.5 - 0.01 * (double)i + 1e-17 * (double)i;
    d->n_nodes = nn;
    d->positions = malloc(3 * nn * sizeof(double));
    for (size_t i = 0; i < 3 * nn; i++)
        d->positions[i] = tag + 1.0 / (3.0 + (double)i);
    d->n_slots = 9 * nn;
    d->broken = calloc(d->n_slots, 1);
    for (size_t i = 0; i < d->n_slots; i += 7)
        d->broken[i] = 1;
    ckpt_add_cursor(d, "cracks.tsv", 4096, NULL);
    ckpt_add_cursor(d, "depth_stats.tsv", 77, NULL);
    ckpt_add_time(d, "next_stats_h", 124.0, NULL);
    ckpt_add_time(d, "next_vtk_h", 200.0, NULL);
    ckpt_add_counter(d, "breaks", 999, NULL);
    double extra[3] = {1.5, -2.5, 3.25};
    ckpt_add_array(d, "solver_dir", extra, 3, NULL);
}

static int same(const ckpt_data *a, const ckpt_data *b)
{
    if (strcmp(a->params_ini, b->params_ini) || a->step != b->step || memcmp(&a->t_h, &b->t_h, 8) ||
        memcmp(a->rng, b->rng, sizeof a->rng) || a->finished != b->finished || a->n_theta != b->n_theta ||
        a->n_nodes != b->n_nodes || a->n_slots != b->n_slots || memcmp(&a->water_t_h, &b->water_t_h, 8))
        return 0;
    if (memcmp(a->theta_L, b->theta_L, a->n_theta * 8) || memcmp(a->positions, b->positions, a->n_nodes * 24) ||
        memcmp(a->broken, b->broken, a->n_slots))
        return 0;
    int64_t v;
    double t;
    if (ckpt_get_cursor(b, "cracks.tsv", &v, NULL) || v != 4096 || ckpt_get_cursor(b, "depth_stats.tsv", &v, NULL) ||
        v != 77 || ckpt_get_time(b, "next_vtk_h", &t, NULL) || t != 200.0 || ckpt_get_counter(b, "breaks", &v, NULL) ||
        v != 999)
        return 0;
    const ckpt_array *ar = ckpt_get_array(b, "solver_dir");
    if (!ar || ar->n != 3 || ar->v[2] != 3.25)
        return 0;
    return 1;
}

static long file_size(const char *p)
{
    struct stat st;
    return stat(p, &st) ? -1 : (long)st.st_size;
}

static void copy_file(const char *from, const char *to, long n)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    for (long i = 0; i < n; i++) {
        int c = fgetc(a);
        if (c == EOF)
            break;
        fputc(c, b);
    }
    fclose(a);
    fclose(b);
}

int main(void)
{
    char dir[] = "/tmp/dryfrac_test_ckpt_XXXXXX";
    if (!mkdtemp(dir))
        return 1;
    char path[512], tmp[512], bad[512];
    snprintf(path, sizeof path, "%s/%s", dir, CKPT_FILE);
    snprintf(tmp, sizeof tmp, "%s/%s", dir, CKPT_TMP);
    snprintf(bad, sizeof bad, "%s/bad.h5", dir);
    df_error e;
    df_error_clear(&e);

    /* round trip */
    ckpt_data a, b;
    fill(&a, 200, 0.0);
    CHECK(ckpt_file_write(dir, &a, &e) == DF_OK, "%s", e.msg);
    CHECK(access(tmp, F_OK) != 0, "temporary file left behind");
    CHECK(ckpt_file_read(path, &b, &e) == DF_OK, "%s", e.msg);
    CHECK(same(&a, &b), "round trip differs");
    CHECK(b.checksum == ckpt_checksum(&a), "checksum");
    ckpt_data_free(&b);

    /* the checksum covers the data: one changed bit in the positions changes it */
    uint64_t s0 = ckpt_checksum(&a);
    a.positions[17] = nextafter(a.positions[17], 2.0);
    CHECK(ckpt_checksum(&a) != s0, "checksum blind to a 1-ulp change");
    a.positions[17] = nextafter(a.positions[17], -2.0);
    a.broken[5] ^= 1;
    CHECK(ckpt_checksum(&a) != s0, "checksum blind to a broken flag");
    a.broken[5] ^= 1;
    CHECK(ckpt_checksum(&a) == s0, "checksum not restored");

    /* a second write replaces the first atomically; a stale .tmp (kill -9 mid-write) is harmless */
    ckpt_data c;
    fill(&c, 200, 1.0);
    FILE *stale = fopen(tmp, "wb");
    fputs("half a checkpoint", stale);
    fclose(stale);
    CHECK(ckpt_file_read(path, &b, &e) == DF_OK, "stale tmp disturbs read: %s", e.msg);
    ckpt_data_free(&b);
    CHECK(ckpt_file_write(dir, &c, &e) == DF_OK, "%s", e.msg);
    CHECK(ckpt_file_read(path, &b, &e) == DF_OK && b.positions[0] == 1.0 + 1.0 / 3.0, "second write not visible");
    ckpt_data_free(&b);

    /* a write that cannot complete leaves the old checkpoint intact */
    char nodir[600];
    snprintf(nodir, sizeof nodir, "%s/missing", dir);
    CHECK(ckpt_file_write(nodir, &a, &e) != DF_OK, "write into a missing dir succeeded");
    CHECK(ckpt_file_read(path, &b, &e) == DF_OK && b.positions[0] == 1.0 + 1.0 / 3.0, "old checkpoint damaged");
    ckpt_data_free(&b);

    /* corrupt data bytes on disk: find a stored double and flip one bit */
    CHECK(ckpt_file_write_path(bad, &a, &e) == DF_OK, "%s", e.msg);
    {
        long n = file_size(bad);
        CHECK(n > 0, "no file written");
        if (n <= 0)
            n = 1;
        unsigned char *buf = malloc((size_t)n);
        FILE *f = fopen(bad, "rb");
        CHECK(fread(buf, 1, (size_t)n, f) == (size_t)n, "read");
        fclose(f);
        long at = -1;
        for (long i = 0; i + 8 <= n; i++)
            if (!memcmp(buf + i, &a.positions[100], 8)) {
                at = i;
                break;
            }
        CHECK(at >= 0, "stored position not found in file");
        if (at >= 0) {
            buf[at + 3] ^= 0x10;
            f = fopen(bad, "wb");
            fwrite(buf, 1, (size_t)n, f);
            fclose(f);
            df_error_clear(&e);
            CHECK(ckpt_file_read(bad, &b, &e) == DF_EINPUT, "flipped bit not detected");
            CHECK(strstr(e.msg, "corrupt") != NULL, "message: %s", e.msg);
        }
        free(buf);
    }

    /* truncated files: every prefix length tried at coarse steps must fail cleanly */
    {
        long n = file_size(path);
        int undetected = 0;
        for (int k = 0; k < 20; k++) {
            long len = n * k / 20;
            copy_file(path, bad, len);
            df_error_clear(&e);
            if (ckpt_file_read(bad, &b, &e) != DF_EINPUT)
                undetected++;
            else if (!e.msg[0])
                undetected++;
        }
        CHECK(undetected == 0, "%d truncated files read without error", undetected);
    }

    /* foreign files: text, and an HDF5 file of someone else */
    {
        FILE *f = fopen(bad, "w");
        fputs("[run]\nseed = 1\n", f);
        fclose(f);
        CHECK(ckpt_file_read(bad, &b, &e) == DF_EINPUT && strstr(e.msg, "not an HDF5"), "text file: %s", e.msg);
        hid_t h = h5_create(bad, &e);
        h5_write_f64(h, "x", 1.0, &e);
        h5_close(h, "x", &e);
        CHECK(ckpt_file_read(bad, &b, &e) == DF_EINPUT && strstr(e.msg, "not a dryfrac checkpoint"),
              "foreign HDF5: %s", e.msg);
        CHECK(ckpt_file_read("/nonexistent/checkpoint.h5", &b, &e) == DF_EINPUT, "missing file");
    }

    /* other format version / other program version */
    a.format_version = CKPT_FORMAT_VERSION + 1;
    CHECK(ckpt_file_write_path(bad, &a, &e) == DF_OK, "%s", e.msg);
    CHECK(ckpt_file_read(bad, &b, &e) == DF_EINPUT && strstr(e.msg, "format version"), "format version: %s", e.msg);
    a.format_version = CKPT_FORMAT_VERSION;
    snprintf(a.program_version, sizeof a.program_version, "0.0.0-other");
    CHECK(ckpt_file_write_path(bad, &a, &e) == DF_OK, "%s", e.msg);
    CHECK(ckpt_file_read(bad, &b, &e) == DF_EINPUT && strstr(e.msg, "0.0.0-other"), "program version: %s", e.msg);

    /* a dataset of the wrong shape (a checkpoint hand-edited with h5py) */
    snprintf(a.program_version, sizeof a.program_version, "%s", DF_VERSION);
    a.n_nodes = 199; /* positions now 199 x 3 but checksum consistent: shape mismatch is not an error by itself */
    CHECK(ckpt_file_write_path(bad, &a, &e) == DF_OK, "%s", e.msg);
    CHECK(ckpt_file_read(bad, &b, &e) == DF_OK && b.n_nodes == 199, "consistent smaller file: %s", e.msg);
    ckpt_data_free(&b);
    a.n_nodes = 200;

    /* name list rules */
    CHECK(ckpt_add_cursor(&a, "cracks.tsv", 1, &e) == DF_EINPUT, "duplicate cursor accepted");
    CHECK(ckpt_add_counter(&a, "a/b", 1, &e) == DF_EINPUT, "name with '/' accepted");
    CHECK(ckpt_get_time(&a, "nope", &(double){0}, &e) == DF_EINPUT, "missing time found");

    ckpt_data_free(&a);
    ckpt_data_free(&c);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd))
        return 1;
    CHECK_DONE("test_ckpt");
}
