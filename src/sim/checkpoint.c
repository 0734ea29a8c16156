/* checkpoint.c — the checkpoint file (HDF5 layout in docs/checkpoint.md):
 * plain-data snapshot <-> file with a FNV-1a checksum over all fields, atomic
 * replacement (tmp + fsync + rename + fsync(dir)). No paper equations; the state
 * it stores is that of eqs. eqnP (theta_L) and eqnEne (positions, broken springs). */
#define _DEFAULT_SOURCE
#include "checkpoint.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "core/params.h"
#include "io/h5.h"

void ckpt_data_init(ckpt_data *d)
{
    memset(d, 0, sizeof *d);
    snprintf(d->program_version, sizeof d->program_version, "%s", DF_VERSION);
    d->format_version = CKPT_FORMAT_VERSION;
}

void ckpt_data_free(ckpt_data *d)
{
    free(d->params_ini);
    free(d->theta_L);
    free(d->positions);
    free(d->broken);
    for (int i = 0; i < d->n_arrays; i++)
        free(d->arrays[i].v);
    memset(d, 0, sizeof *d);
}

static int name_ok(const char *name, df_error *e)
{
    if (!*name || strlen(name) >= CKPT_NAME_LEN || strchr(name, '/'))
        return df_error_set(e, DF_EINPUT, "checkpoint entry name '%s': 1-%d characters, no '/'", name,
                            CKPT_NAME_LEN - 1);
    return DF_OK;
}

#define ADD_KV(list, count, nm, val)                                                                       \
    do {                                                                                                   \
        int rc_ = name_ok(nm, e);                                                                          \
        if (rc_)                                                                                           \
            return rc_;                                                                                    \
        for (int i_ = 0; i_ < (count); i_++)                                                               \
            if (!strcmp((list)[i_].name, nm))                                                              \
                return df_error_set(e, DF_EINPUT, "checkpoint entry '%s' given twice", nm);                \
        if ((count) >= CKPT_MAX_KV)                                                                        \
            return df_error_set(e, DF_EINPUT, "checkpoint: more than %d entries of one kind", CKPT_MAX_KV); \
        snprintf((list)[count].name, CKPT_NAME_LEN, "%s", nm);                                             \
        (list)[count].v = (val);                                                                           \
        (count)++;                                                                                         \
        return DF_OK;                                                                                      \
    } while (0)

int ckpt_add_cursor(ckpt_data *d, const char *file, int64_t bytes, df_error *e)
{
    ADD_KV(d->cursors, d->n_cursors, file, bytes);
}
int ckpt_add_time(ckpt_data *d, const char *name, double t_h, df_error *e) { ADD_KV(d->times, d->n_times, name, t_h); }
int ckpt_add_counter(ckpt_data *d, const char *name, int64_t v, df_error *e)
{
    ADD_KV(d->counters, d->n_counters, name, v);
}

int ckpt_add_array(ckpt_data *d, const char *name, const double *v, size_t n, df_error *e)
{
    int rc = name_ok(name, e);
    if (rc)
        return rc;
    for (int i = 0; i < d->n_arrays; i++)
        if (!strcmp(d->arrays[i].name, name))
            return df_error_set(e, DF_EINPUT, "checkpoint array '%s' given twice", name);
    if (d->n_arrays >= CKPT_MAX_KV)
        return df_error_set(e, DF_EINPUT, "checkpoint: more than %d arrays", CKPT_MAX_KV);
    double *copy = malloc((n ? n : 1) * sizeof *copy);
    if (!copy)
        return df_error_set(e, DF_EMEM, "out of memory for checkpoint array '%s'", name);
    if (n)
        memcpy(copy, v, n * sizeof *copy);
    ckpt_array *a = &d->arrays[d->n_arrays++];
    snprintf(a->name, sizeof a->name, "%s", name);
    a->n = n;
    a->v = copy;
    return DF_OK;
}

#define GET_KV(list, count, nm, out, what)                                                      \
    do {                                                                                        \
        for (int i_ = 0; i_ < (count); i_++)                                                    \
            if (!strcmp((list)[i_].name, nm)) {                                                 \
                *(out) = (list)[i_].v;                                                          \
                return DF_OK;                                                                   \
            }                                                                                   \
        return df_error_set(e, DF_EINPUT, "checkpoint lacks %s '%s' (written by another version?)", what, nm); \
    } while (0)

int ckpt_get_cursor(const ckpt_data *d, const char *file, int64_t *bytes, df_error *e)
{
    GET_KV(d->cursors, d->n_cursors, file, bytes, "output cursor");
}
int ckpt_get_time(const ckpt_data *d, const char *name, double *t_h, df_error *e)
{
    GET_KV(d->times, d->n_times, name, t_h, "time");
}
int ckpt_get_counter(const ckpt_data *d, const char *name, int64_t *v, df_error *e)
{
    GET_KV(d->counters, d->n_counters, name, v, "counter");
}

const ckpt_array *ckpt_get_array(const ckpt_data *d, const char *name)
{
    for (int i = 0; i < d->n_arrays; i++)
        if (!strcmp(d->arrays[i].name, name))
            return &d->arrays[i];
    return NULL;
}

/* ---- checksum: FNV-1a 64 over the native (little-endian) bytes ---------- */

static void fnv(uint64_t *h, const void *p, size_t n)
{
    const unsigned char *b = p;
    uint64_t x = *h;
    for (size_t i = 0; i < n; i++) {
        x ^= b[i];
        x *= 1099511628211ULL;
    }
    *h = x;
}

static void fnv_u64(uint64_t *h, uint64_t v) { fnv(h, &v, sizeof v); }
static void fnv_str(uint64_t *h, const char *s)
{
    size_t n = s ? strlen(s) : 0;
    fnv_u64(h, n);
    if (n)
        fnv(h, s, n);
}

uint64_t ckpt_checksum(const ckpt_data *d)
{
    uint64_t h = 14695981039346656037ULL;
    fnv_u64(&h, (uint64_t)d->format_version);
    fnv_str(&h, d->program_version);
    fnv_str(&h, d->params_ini);
    fnv_u64(&h, (uint64_t)d->step);
    fnv(&h, &d->t_h, sizeof d->t_h);
    fnv(&h, d->rng, sizeof d->rng);
    fnv_u64(&h, (uint64_t)d->finished);
    fnv(&h, &d->water_t_h, sizeof d->water_t_h);
    fnv_u64(&h, d->n_theta);
    if (d->n_theta)
        fnv(&h, d->theta_L, d->n_theta * sizeof *d->theta_L);
    fnv_u64(&h, d->n_nodes);
    if (d->n_nodes)
        fnv(&h, d->positions, 3 * d->n_nodes * sizeof *d->positions);
    fnv_u64(&h, d->n_slots);
    if (d->n_slots)
        fnv(&h, d->broken, d->n_slots);
    /* named lists: in name order, so the order of ckpt_add_* calls does not matter
     * (HDF5 lists group members in name order on read) */
    const int nlists = 3;
    for (int l = 0; l < nlists; l++) {
        int n = l == 0 ? d->n_cursors : l == 1 ? d->n_times : d->n_counters;
        fnv_u64(&h, (uint64_t)n);
        int done[CKPT_MAX_KV] = {0};
        for (int k = 0; k < n; k++) {
            int best = -1;
            for (int i = 0; i < n; i++) {
                const char *nm = l == 0 ? d->cursors[i].name : l == 1 ? d->times[i].name : d->counters[i].name;
                const char *bn = best < 0 ? NULL
                                 : l == 0 ? d->cursors[best].name
                                 : l == 1 ? d->times[best].name
                                          : d->counters[best].name;
                if (!done[i] && (best < 0 || strcmp(nm, bn) < 0))
                    best = i;
            }
            done[best] = 1;
            if (l == 0) {
                fnv_str(&h, d->cursors[best].name);
                fnv_u64(&h, (uint64_t)d->cursors[best].v);
            } else if (l == 1) {
                fnv_str(&h, d->times[best].name);
                fnv(&h, &d->times[best].v, sizeof(double));
            } else {
                fnv_str(&h, d->counters[best].name);
                fnv_u64(&h, (uint64_t)d->counters[best].v);
            }
        }
    }
    fnv_u64(&h, (uint64_t)d->n_arrays);
    int done[CKPT_MAX_KV] = {0};
    for (int k = 0; k < d->n_arrays; k++) {
        int best = -1;
        for (int i = 0; i < d->n_arrays; i++)
            if (!done[i] && (best < 0 || strcmp(d->arrays[i].name, d->arrays[best].name) < 0))
                best = i;
        done[best] = 1;
        fnv_str(&h, d->arrays[best].name);
        fnv_u64(&h, d->arrays[best].n);
        if (d->arrays[best].n)
            fnv(&h, d->arrays[best].v, d->arrays[best].n * sizeof(double));
    }
    return h;
}

/* ---- writing ----------------------------------------------------------- */

static int write_kv_group_i64(hid_t f, const char *group, const ckpt_i64 *kv, int n, df_error *e)
{
    hid_t g = h5_group_create(f, group, e);
    if (g < 0)
        return e ? e->code : DF_EIO;
    int rc = DF_OK;
    for (int i = 0; i < n && !rc; i++)
        rc = h5_write_i64(g, kv[i].name, kv[i].v, e);
    H5Gclose(g);
    return rc;
}

int ckpt_file_write_path(const char *path, const ckpt_data *d, df_error *e)
{
    hid_t f = h5_create(path, e);
    if (f < 0)
        return e ? e->code : DF_EIO;
    int rc = DF_OK;
    hid_t g = H5I_INVALID_HID;
    uint64_t sum = ckpt_checksum(d);
    if ((rc = h5_attr_write_str(f, "format", CKPT_FORMAT, e)) ||
        (rc = h5_attr_write_i64(f, "format_version", d->format_version, e)) ||
        (rc = h5_attr_write_str(f, "program_version", d->program_version, e)) ||
        (rc = h5_attr_write_u64(f, "checksum", sum, e)) ||
        (rc = h5_write_str(f, "params_ini", d->params_ini ? d->params_ini : "", e)))
        goto out;
    if ((g = h5_group_create(f, "state", e)) < 0) {
        rc = e ? e->code : DF_EIO;
        goto out;
    }
    if ((rc = h5_write_i64(g, "step", d->step, e)) || (rc = h5_write_f64(g, "t_h", d->t_h, e)) ||
        (rc = h5_write_u64v(g, "rng", d->rng, 4, e)) || (rc = h5_write_i64(g, "finished", d->finished, e)))
        goto out;
    H5Gclose(g);
    if ((g = h5_group_create(f, "water", e)) < 0) {
        rc = e ? e->code : DF_EIO;
        goto out;
    }
    if ((rc = h5_write_f64(g, "t_h", d->water_t_h, e)) ||
        (rc = h5_write_f64v(g, "theta_L", d->theta_L, d->n_theta, 0, e)))
        goto out;
    H5Gclose(g);
    if ((g = h5_group_create(f, "lattice", e)) < 0) {
        rc = e ? e->code : DF_EIO;
        goto out;
    }
    if ((rc = h5_write_f64v(g, "positions", d->positions, d->n_nodes, 3, e)) ||
        (rc = h5_write_u8v(g, "broken", d->broken, d->n_slots, e)))
        goto out;
    H5Gclose(g);
    g = H5I_INVALID_HID;
    if ((rc = write_kv_group_i64(f, "cursors", d->cursors, d->n_cursors, e)) ||
        (rc = write_kv_group_i64(f, "counters", d->counters, d->n_counters, e)))
        goto out;
    if ((g = h5_group_create(f, "times", e)) < 0) {
        rc = e ? e->code : DF_EIO;
        goto out;
    }
    for (int i = 0; i < d->n_times && !rc; i++)
        rc = h5_write_f64(g, d->times[i].name, d->times[i].v, e);
    H5Gclose(g);
    if (rc || (g = h5_group_create(f, "arrays", e)) < 0) {
        rc = rc ? rc : (e ? e->code : DF_EIO);
        g = H5I_INVALID_HID;
        goto out;
    }
    for (int i = 0; i < d->n_arrays && !rc; i++)
        rc = h5_write_f64v(g, d->arrays[i].name, d->arrays[i].v, d->arrays[i].n, 0, e);
out:
    if (g >= 0)
        H5Gclose(g);
    int rc2 = h5_close(f, path, rc ? NULL : e);
    return rc ? rc : rc2;
}

static int fsync_path(const char *path, int dir, df_error *e)
{
    int fd = open(path, dir ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
    if (fd < 0)
        return df_error_set(e, DF_EIO, "cannot open '%s' to sync it: %s", path, strerror(errno));
    int r = fsync(fd);
    int err = errno;
    close(fd);
    if (r)
        return df_error_set(e, DF_EIO, "fsync '%s': %s", path, strerror(err));
    return DF_OK;
}

static void test_delay(void)
{
    const char *s = getenv("DRYFRAC_CKPT_DELAY_MS");
    if (!s || !*s)
        return;
    long ms = strtol(s, NULL, 10);
    if (ms <= 0)
        return;
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    while (nanosleep(&ts, &ts) && errno == EINTR)
        ;
}

int ckpt_file_write(const char *dir, const ckpt_data *d, df_error *e)
{
    char tmp[4096], dst[4096];
    if (snprintf(tmp, sizeof tmp, "%s/%s", dir, CKPT_TMP) >= (int)sizeof tmp ||
        snprintf(dst, sizeof dst, "%s/%s", dir, CKPT_FILE) >= (int)sizeof dst)
        return df_error_set(e, DF_EINPUT, "path too long: %s/%s", dir, CKPT_FILE);
    int rc = ckpt_file_write_path(tmp, d, e);
    if (!rc)
        rc = fsync_path(tmp, 0, e);
    if (rc) {
        unlink(tmp);
        return rc;
    }
    test_delay();
    if (rename(tmp, dst)) {
        int err = errno;
        unlink(tmp);
        return df_error_set(e, DF_EIO, "cannot rename '%s' to '%s': %s", tmp, dst, strerror(err));
    }
    return fsync_path(dir, 1, e);
}

/* ---- reading ----------------------------------------------------------- */

typedef struct kv_read_ctx {
    hid_t g;
    ckpt_data *d;
    int kind; /* 0 cursors, 1 counters, 2 times, 3 arrays */
    df_error *e;
    int rc;
} kv_read_ctx;

static int kv_read_one(const char *name, void *p)
{
    kv_read_ctx *c = p;
    int rc;
    if (c->kind == 2) {
        double v;
        rc = h5_read_f64(c->g, name, &v, c->e);
        if (!rc)
            rc = ckpt_add_time(c->d, name, v, c->e);
    } else if (c->kind == 3) {
        size_t n;
        rc = h5_size(c->g, name, &n, c->e);
        double *v = rc ? NULL : malloc((n ? n : 1) * sizeof *v);
        if (!rc && !v)
            rc = df_error_set(c->e, DF_EMEM, "out of memory reading checkpoint array '%s'", name);
        if (!rc)
            rc = h5_read_f64v(c->g, name, v, n, c->e);
        if (!rc)
            rc = ckpt_add_array(c->d, name, v, n, c->e);
        free(v);
    } else {
        int64_t v;
        rc = h5_read_i64(c->g, name, &v, c->e);
        if (!rc)
            rc = c->kind == 0 ? ckpt_add_cursor(c->d, name, v, c->e) : ckpt_add_counter(c->d, name, v, c->e);
    }
    c->rc = rc;
    return rc ? 1 : 0;
}

static int read_kv_group(hid_t f, const char *group, int kind, ckpt_data *d, df_error *e)
{
    hid_t g = h5_group_open(f, group, e);
    if (g < 0)
        return DF_EINPUT;
    kv_read_ctx c = {g, d, kind, e, DF_OK};
    int r = h5_iterate(g, kv_read_one, &c, e);
    H5Gclose(g);
    if (c.rc)
        return c.rc;
    return r < 0 ? DF_EINPUT : DF_OK;
}

static void *xmalloc(size_t n) { return malloc(n ? n : 1); }

int ckpt_file_read(const char *path, ckpt_data *d, df_error *e)
{
    ckpt_data_init(d);
    d->program_version[0] = '\0';
    hid_t f = h5_open_ro(path, e);
    if (f < 0)
        return DF_EINPUT;
    int rc = DF_OK;
    hid_t g = H5I_INVALID_HID;
    char fmt[64];
    uint64_t stored = 0;
    df_error sub;
    df_error_clear(&sub);
    if (h5_attr_read_str(f, "format", fmt, sizeof fmt, &sub) || strcmp(fmt, CKPT_FORMAT)) {
        rc = df_error_set(e, DF_EINPUT, "'%s' is not a dryfrac checkpoint (HDF5 file without format '%s')", path,
                          CKPT_FORMAT);
        goto out;
    }
    if ((rc = h5_attr_read_i64(f, "format_version", &d->format_version, &sub)) ||
        (rc = h5_attr_read_str(f, "program_version", d->program_version, sizeof d->program_version, &sub))) {
        rc = df_error_set(e, DF_EINPUT, "checkpoint '%s': %s", path, sub.msg);
        goto out;
    }
    if (d->format_version != CKPT_FORMAT_VERSION) {
        rc = df_error_set(e, DF_EINPUT,
                          "checkpoint '%s' has format version %lld (written by dryfrac %s); this dryfrac %s reads "
                          "version %d only",
                          path, (long long)d->format_version, d->program_version, DF_VERSION, CKPT_FORMAT_VERSION);
        goto out;
    }
    if (strcmp(d->program_version, DF_VERSION)) {
        rc = df_error_set(e, DF_EINPUT,
                          "checkpoint '%s' was written by dryfrac %s; this is dryfrac %s (resume with the same "
                          "version: results would not be bit-identical)",
                          path, d->program_version, DF_VERSION);
        goto out;
    }
    if ((rc = h5_attr_read_u64(f, "checksum", &stored, &sub)) || (rc = h5_read_str(f, "params_ini", &d->params_ini, &sub)))
        goto bad;
    if ((g = h5_group_open(f, "state", &sub)) < 0)
        goto bad;
    if ((rc = h5_read_i64(g, "step", &d->step, &sub)) || (rc = h5_read_f64(g, "t_h", &d->t_h, &sub)) ||
        (rc = h5_read_u64v(g, "rng", d->rng, 4, &sub)) || (rc = h5_read_i64(g, "finished", &d->finished, &sub)))
        goto bad;
    H5Gclose(g);
    if ((g = h5_group_open(f, "water", &sub)) < 0)
        goto bad;
    if ((rc = h5_read_f64(g, "t_h", &d->water_t_h, &sub)) || (rc = h5_size(g, "theta_L", &d->n_theta, &sub)))
        goto bad;
    if (!(d->theta_L = xmalloc(d->n_theta * sizeof *d->theta_L))) {
        rc = df_error_set(e, DF_EMEM, "out of memory reading checkpoint");
        goto out;
    }
    if ((rc = h5_read_f64v(g, "theta_L", d->theta_L, d->n_theta, &sub)))
        goto bad;
    H5Gclose(g);
    if ((g = h5_group_open(f, "lattice", &sub)) < 0)
        goto bad;
    size_t np = 0;
    if ((rc = h5_size(g, "positions", &np, &sub)) || (rc = h5_size(g, "broken", &d->n_slots, &sub)))
        goto bad;
    if (np % 3) {
        df_error_set(&sub, DF_EINPUT, "lattice/positions has %zu values, not a multiple of 3", np);
        goto bad;
    }
    d->n_nodes = np / 3;
    d->positions = xmalloc(np * sizeof *d->positions);
    d->broken = xmalloc(d->n_slots);
    if (!d->positions || !d->broken) {
        rc = df_error_set(e, DF_EMEM, "out of memory reading checkpoint");
        goto out;
    }
    if ((rc = h5_read_f64v(g, "positions", d->positions, np, &sub)) ||
        (rc = h5_read_u8v(g, "broken", d->broken, d->n_slots, &sub)))
        goto bad;
    H5Gclose(g);
    g = H5I_INVALID_HID;
    if ((rc = read_kv_group(f, "cursors", 0, d, &sub)) || (rc = read_kv_group(f, "counters", 1, d, &sub)) ||
        (rc = read_kv_group(f, "times", 2, d, &sub)) || (rc = read_kv_group(f, "arrays", 3, d, &sub)))
        goto bad;
    d->checksum = ckpt_checksum(d);
    if (d->checksum != stored) {
        rc = df_error_set(e, DF_EINPUT, "checkpoint '%s' is corrupt: checksum %016llx, stored %016llx", path,
                          (unsigned long long)d->checksum, (unsigned long long)stored);
        goto out;
    }
    goto out;
bad:
    rc = df_error_set(e, DF_EINPUT, "checkpoint '%s' is corrupt or incomplete: %s", path, sub.msg);
out:
    if (g >= 0)
        H5Gclose(g);
    H5Fclose(f);
    if (rc) {
        ckpt_data_free(d);
        ckpt_data_init(d);
    }
    return rc;
}

/* ---- the time loop's entry ------------------------------------------- */

int ckpt_write(const struct sim *s, df_error *e)
{
    /* filled in when src/sim/sim.h lands (needs the run state) */
    (void)s;
    (void)e;
    return DF_OK;
}
