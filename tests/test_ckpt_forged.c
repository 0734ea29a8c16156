/* test_ckpt_forged.c — checkpoints whose checksum is right but whose structure or
 * values are forged (found by tests/fuzz/fuzz_ckpt_meta.c): dataset shapes larger
 * than the file, non-scalar strings and attributes, sizes that do not fit the
 * run's lattice, and values the resume would use as indices or steps. Each is
 * refused with DF_EINPUT and one line before anything is allocated or touched.
 * Uses the 2x2x2 run of tests/fuzz/data/run2 (run from the repository root). */
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "sim/checkpoint.h"

#define DATA "tests/fuzz/data/run2"

static char dir[64], ck[128];

static void copy(const char *name)
{
    char from[256], to[256], buf[4096];
    snprintf(from, sizeof from, DATA "/%s", name);
    snprintf(to, sizeof to, "%s/%s", dir, name);
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    if (!a || !b) {
        fprintf(stderr, "cannot copy %s (run from the repository root)\n", from);
        exit(1);
    }
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, a)) > 0)
        fwrite(buf, 1, n, b);
    fclose(a);
    fclose(b);
}

/* Replace dataset name of ck by one of the given type and shape, chunked and
 * never written: a few hundred bytes in the file, whatever the shape says. */
static void forge_ds(const char *name, hid_t type, int rank, const hsize_t *dims)
{
    hid_t f = H5Fopen(ck, H5F_ACC_RDWR, H5P_DEFAULT);
    H5Ldelete(f, name, H5P_DEFAULT);
    hid_t sp = H5Screate_simple(rank, dims, NULL), dcpl = H5Pcreate(H5P_DATASET_CREATE);
    hsize_t one[3] = {1, 1, 1};
    H5Pset_chunk(dcpl, rank, one);
    hid_t ds = H5Dcreate2(f, name, type, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    CHECK(ds >= 0, "cannot forge %s", name);
    H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(sp);
    H5Fclose(f);
}

/* Replace root attribute name by n int64 values (a valid first one). */
static void forge_attr(const char *name, int64_t v, hsize_t n)
{
    hid_t f = H5Fopen(ck, H5F_ACC_RDWR, H5P_DEFAULT);
    H5Adelete(f, name);
    hid_t sp = H5Screate_simple(1, &n, NULL);
    hid_t a = H5Acreate2(f, name, H5T_STD_I64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    int64_t buf[8] = {v, v, v, v, v, v, v, v};
    H5Awrite(a, H5T_NATIVE_INT64, buf);
    H5Aclose(a);
    H5Sclose(sp);
    H5Fclose(f);
}

/* The load of the run directory is refused with DF_EINPUT, one line containing want. */
static void refused(const char *what, const char *want)
{
    ckpt_data d;
    df_params p;
    df_error e;
    df_error_clear(&e);
    int rc = ckpt_load_check(dir, &d, &p, -1, &e);
    CHECK(rc == DF_EINPUT, "%s: rc %d (%s), want DF_EINPUT", what, rc, e.msg);
    CHECK(strstr(e.msg, want) != NULL, "%s: message '%s' lacks '%s'", what, e.msg, want);
    CHECK(!strchr(e.msg, '\n'), "%s: more than one line", what);
    if (rc == DF_OK)
        ckpt_data_free(&d);
}

/* Write d (checksum recomputed: only the checks behind it can refuse it). */
static void put(const ckpt_data *d)
{
    df_error e;
    CHECK(ckpt_file_write_path(ck, d, &e) == DF_OK, "write: %s", e.msg);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/dryfrac_test_forged_XXXXXX");
    if (!mkdtemp(dir))
        return 1;
    snprintf(ck, sizeof ck, "%s/%s", dir, CKPT_FILE);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    const char *files[] = {"params.ini", "cracks.tsv", "depth_stats.tsv", "front.tsv", CKPT_FILE};
    for (int i = 0; i < 5; i++)
        copy(files[i]);
    ckpt_data good, d;
    df_params p;
    df_error e;
    CHECK(ckpt_load_check(dir, &d, &p, -1, &e) == DF_OK, "the valid checkpoint: %s", e.msg);
    ckpt_data_free(&d);
    CHECK(ckpt_file_read(ck, &good, &e) == DF_OK, "%s", e.msg);

    /* shapes: 2^62 doubles (the size in bytes wraps to 0), 2^40 bytes (was exit 5,
     * "out of memory reading checkpoint"), a size that does not fit the lattice */
    hsize_t huge = 1ull << 62, tb = 1ull << 40, five = 5, two = 2;
    forge_ds("water/theta_L", H5T_IEEE_F64LE, 1, &huge);
    refused("theta_L of 2^62", "water/theta_L has 4611686018427387904 elements, more than the file's");
    put(&good);
    forge_ds("lattice/broken", H5T_STD_U8LE, 1, &tb);
    refused("broken of 2^40", "lattice/broken has 1099511627776 elements, more than the file's");
    put(&good);
    forge_ds("water/theta_L", H5T_IEEE_F64LE, 1, &five);
    refused("theta_L of 5", "water/theta_L has 5 elements, the lattice of the run's params.ini needs 3");
    put(&good);
    forge_ds("arrays/layer_broken", H5T_IEEE_F64LE, 1, &huge);
    refused("an array of 2^62", "layer_broken has 4611686018427387904 elements, more than the file's");
    /* a string dataset of two strings, an attribute of four values */
    put(&good);
    {
        hid_t t = H5Tcopy(H5T_C_S1);
        H5Tset_size(t, 16);
        forge_ds("params_ini", t, 1, &two);
        H5Tclose(t);
    }
    refused("params_ini of 2 strings", "dataset 'params_ini' holds 2 strings, expected one");
    put(&good);
    forge_attr("format_version", CKPT_FORMAT_VERSION, 4);
    refused("format_version of 4 values", "attribute 'format_version' is not a single value");

    /* values behind the checksum */
    d = good;
    d.step = INT64_MAX; /* the resume would replay the water field for ever */
    put(&d);
    refused("step", "state/step = 9223372036854775807 outside 0..10");
    d = good;
    d.t_h = 0.5;
    put(&d);
    refused("t_h", "state/t_h = 0.5 is not the time of step 10");
    d = good;
    d.finished = 2;
    put(&d);
    refused("finished", "state/finished = 2 outside 0..1");
    double keep = good.positions[4];
    good.positions[4] = NAN;
    put(&good);
    good.positions[4] = keep;
    refused("positions", "lattice/positions holds a non-finite value");
    ckpt_data v = good; /* the named lists are arrays inside the struct: a copy edits them */
    for (int i = 0; i < v.n_counters; i++)
        if (!strcmp(v.counters[i].name, "next_vtk"))
            v.counters[i].v = -1; /* an index into run.vtk_times */
    put(&v);
    refused("next_vtk", "next_vtk = -1 outside 0..");
    v = good;
    for (int i = 0; i < v.n_cursors; i++)
        if (!strcmp(v.cursors[i].name, "front.tsv"))
            v.cursors[i].v = -8;
    put(&v);
    refused("cursor", "front.tsv = -8 outside 0..");
    const ckpt_array *lb = ckpt_get_array(&good, "layer_broken");
    CHECK(lb && lb->n == 3, "layer_broken");
    if (lb) {
        double k0 = lb->v[1];
        lb->v[1] = 1e300; /* cast to long by the resume */
        put(&good);
        lb->v[1] = k0;
        refused("layer_broken", "arrays/layer_broken[1] = 1e+300 is not a count of springs");
    }
    /* a checkpoint inside a cascade: its step must follow state/step, and it needs the
     * cascade state (step 9 of 10, at t = 9 x dt = 0.9 h) */
    v = good;
    CHECK(ckpt_add_counter(&v, "cascade_step", good.step + 2, &e) == DF_OK, "%s", e.msg);
    put(&v);
    refused("cascade_step", "cascade_step = 12 is not the step after state/step = 10");
    v = good;
    v.step = 9;
    v.t_h = 9 * 0.1;
    v.finished = 0;
    CHECK(ckpt_add_counter(&v, "cascade_step", 10, &e) == DF_OK && ckpt_add_counter(&v, "cascade_breaks", 3, &e) == DF_OK &&
              ckpt_add_counter(&v, "cascade_global", 0, &e) == DF_OK && ckpt_add_counter(&v, "cascade_inner", 0, &e) == DF_OK,
          "%s", e.msg);
    put(&v);
    refused("cascade without its state", "a checkpoint inside a cascade needs arrays/cascade_gradient");
    put(&good);
    CHECK(ckpt_load_check(dir, &d, &p, -1, &e) == DF_OK, "restored checkpoint: %s", e.msg);
    ckpt_data_free(&d);
    ckpt_data_free(&good);
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd))
        return 1;
    CHECK_DONE("test_ckpt_forged");
}
