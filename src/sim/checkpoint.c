/* checkpoint.c — the checkpoint file (HDF5 layout in docs/checkpoint.md):
 * plain-data snapshot <-> file with a FNV-1a checksum over all fields, atomic
 * replacement (tmp + fsync + rename + fsync(dir)). No paper equations; the state
 * it stores is that of eqs. eqnP (theta_L) and eqnEne (positions, broken springs). */
#define _DEFAULT_SOURCE
#include "checkpoint.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "core/params.h"
#include "io/h5.h"
#include "core/outdir.h"
#include "sim/sim.h"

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
            if (best < 0)
                break;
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
        if (best < 0)
            break;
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
    /* built in memory, then written with plain checked write()s + fsync: a full disk
     * is an ordinary write error, never a half-closed HDF5 file */
    hid_t f = h5_create_mem(path, e);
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
    if (rc) {
        H5Fclose(f);
        return rc;
    }
    return h5_close_to_file(f, path, e);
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
    int rc = ckpt_file_write_path(tmp, d, e); /* includes the fsync of tmp */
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

/* A dataset of n elements of elem bytes, before anything is allocated for it: no
 * more than the file's size can hold (dryfrac writes every dataset in full, so a
 * larger one is a forged shape), and exactly want when want > 0. */
static int count_ok(const char *what, size_t n, size_t elem, size_t fsize, size_t want, df_error *e)
{
    if (n > fsize / elem)
        return df_error_set(e, DF_EINPUT, "%s has %zu elements, more than the file's %zu bytes can hold", what, n, fsize);
    if (want && n != want)
        return df_error_set(e, DF_EINPUT, "%s has %zu elements, the lattice of the run's params.ini needs %zu", what, n,
                            want);
    return DF_OK;
}


/* The names of a group's links, collected first: nothing of dryfrac runs, and
 * nothing is allocated, inside HDF5's iteration (so that a leak LeakSanitizer
 * finds under an HDF5 frame is HDF5's own: tests/fuzz/lsan.supp). */
typedef struct kv_names {
    int n;
    char name[CKPT_MAX_KV][CKPT_NAME_LEN];
    df_error *e;
} kv_names;

static int kv_name_one(const char *name, void *p)
{
    kv_names *c = p;
    if (c->n == CKPT_MAX_KV) {
        df_error_set(c->e, DF_EINPUT, "checkpoint: more than %d entries of one kind", CKPT_MAX_KV);
        return 1;
    }
    if (strlen(name) >= CKPT_NAME_LEN) {
        df_error_set(c->e, DF_EINPUT, "checkpoint: entry name of %zu bytes (at most %d)", strlen(name),
                     CKPT_NAME_LEN - 1);
        return 1;
    }
    strcpy(c->name[c->n++], name);
    return 0;
}

/* Entry name of group g, kind 0 cursors, 1 counters, 2 times, 3 arrays. */
static int kv_read_one(hid_t g, int kind, const char *name, size_t fsize, ckpt_data *d, df_error *e)
{
    int rc;
    if (kind == 2) {
        double v;
        rc = h5_read_f64(g, name, &v, e);
        if (!rc)
            rc = ckpt_add_time(d, name, v, e);
    } else if (kind == 3) {
        size_t n;
        rc = h5_size(g, name, &n, e);
        if (!rc)
            rc = count_ok(name, n, sizeof(double), fsize, 0, e);
        double *v = rc ? NULL : malloc((n ? n : 1) * sizeof *v);
        if (!rc && !v)
            rc = df_error_set(e, DF_EMEM, "out of memory reading checkpoint array '%s'", name);
        if (!rc)
            rc = h5_read_f64v(g, name, v, n, e);
        if (!rc)
            rc = ckpt_add_array(d, name, v, n, e);
        free(v);
    } else {
        int64_t v;
        rc = h5_read_i64(g, name, &v, e);
        if (!rc)
            rc = kind == 0 ? ckpt_add_cursor(d, name, v, e) : ckpt_add_counter(d, name, v, e);
    }
    return rc;
}

static int read_kv_group(hid_t f, const char *group, int kind, size_t fsize, ckpt_data *d, df_error *e)
{
    hid_t g = h5_group_open(f, group, e);
    if (g < 0)
        return DF_EINPUT;
    kv_names c;
    c.n = 0;
    c.e = e;
    int r = h5_iterate(g, kv_name_one, &c, e), rc = r ? DF_EINPUT : DF_OK;
    for (int i = 0; i < c.n && !rc; i++)
        rc = kv_read_one(g, kind, c.name[i], fsize, d, e);
    H5Gclose(g);
    return rc;
}

static void *xmalloc(size_t n) { return malloc(n ? n : 1); }

int ckpt_file_read(const char *path, ckpt_data *d, df_error *e) { return ckpt_file_read_expect(path, NULL, d, e); }

static int read_checked(const char *path, const df_params *expect, ckpt_data *d, df_error *e);

/* The address space of this process now, in bytes (0 if unknown): /proc/self/statm. */
static size_t vm_bytes(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    unsigned long pages = 0;
    if (!f)
        return 0;
    int n = fscanf(f, "%lu", &pages);
    fclose(f);
    long page = sysconf(_SC_PAGESIZE);
    return n == 1 && page > 0 ? (size_t)pages * (size_t)page : 0;
}

/* The child's headroom over what it has at the fork: dryfrac's arrays are each checked
 * against the file's size, HDF5's caches are a few MB; a valid checkpoint of any size
 * reads in far less than this. */
static size_t ckpt_read_headroom(size_t fsize)
{
    size_t room = (size_t)256 << 20;
    return fsize < (SIZE_MAX - room) / 4 ? room + 4 * fsize : SIZE_MAX;
}

/* The HDF5 library itself can crash on a corrupt file (1.10.8: a SEGV in
 * H5F__accum_read under H5Lexists, found by tests/fuzz/fuzz_ckpt.c), and on others it
 * allocates without end (gigabytes a minute until the OOM killer). A corrupt
 * checkpoint must be bad input, never a crash, a hang or the machine's memory: the
 * file is first read by a child process, with an address-space bound (ulimit -v:
 * what it has plus ckpt_read_headroom) and for at most a minute. A child that fails
 * hands its error back through a pipe (no second read here: this process has no
 * bound); only if it succeeds does this process read the file (the same bytes, the
 * same deterministic path, within the memory the child needed). */
int ckpt_file_read_expect(const char *path, const df_params *expect, ckpt_data *d, df_error *e)
{
    ckpt_data_init(d);
    /* DRYFRAC_CKPT_NO_FORK=1 (the fuzz targets): read in this process, so that a
     * sanitizer sees a fault in dryfrac's reader instead of the child hiding it */
    const char *nf = getenv("DRYFRAC_CKPT_NO_FORK");
    if (nf && *nf == '1')
        return read_checked(path, expect, d, e);
    struct stat st;
    const size_t fsize = stat(path, &st) == 0 ? (size_t)st.st_size : 0;
    const size_t vm0 = vm_bytes(), room = ckpt_read_headroom(fsize);
    int fd[2];
    if (pipe(fd))
        return read_checked(path, expect, d, e); /* no pipe: read it here, unguarded */
    fflush(NULL); /* nothing buffered is written twice */
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        /* what the library or the C library print while failing (glibc's "malloc():
         * corrupted ..." before its abort) is not dryfrac's one line: the signal is */
        int null = open("/dev/null", O_WRONLY);
        if (null >= 0) {
            dup2(null, STDERR_FILENO);
            close(null);
        }
        ckpt_data c;
        df_error sub;
        memset(&sub, 0, sizeof sub); /* all of it goes through the pipe */
        /* and it can run away (one corrupt file: minutes of allocations, then the OOM
         * killer): a checkpoint reads in well under a second, give the child a minute */
        alarm(60);
        struct rlimit rl;
        int bounded = 0;
        if (vm0 && room < SIZE_MAX - vm0 && getrlimit(RLIMIT_AS, &rl) == 0 &&
            (rl.rlim_cur == RLIM_INFINITY || rl.rlim_cur > vm0 + room)) {
            rl.rlim_cur = (rlim_t)(vm0 + room);
            bounded = setrlimit(RLIMIT_AS, &rl) == 0;
        }
        int rc = read_checked(path, expect, &c, &sub);
        if (!rc)
            ckpt_data_free(&c);
        else if (rc != DF_EINPUT && rc != DF_EMEM)
            rc = DF_EINPUT;
        /* a failure near the bound: the library was refused memory, whatever it then said */
        if (rc && bounded) {
            size_t peak = 0;
            FILE *f = fopen("/proc/self/status", "r");
            char line[256];
            while (f && fgets(line, sizeof line, f))
                if (!strncmp(line, "VmPeak:", 7))
                    peak = (size_t)strtoull(line + 7, NULL, 10) << 10;
            if (f)
                fclose(f);
            if (peak + ((size_t)64 << 20) >= vm0 + room)
                rc = df_error_set(&sub, DF_EINPUT,
                                  "checkpoint '%s' is corrupt: the HDF5 library used more than %zu MB of memory "
                                  "reading this %zu-byte file",
                                  path, room >> 20, fsize);
        }
        sub.code = rc;
        ssize_t w = write(fd[1], &sub, sizeof sub);
        _exit(w == (ssize_t)sizeof sub ? 0 : 1);
    }
    close(fd[1]);
    if (pid < 0) {
        close(fd[0]);
        return read_checked(path, expect, d, e); /* fork failed: read it here, unguarded */
    }
    df_error res;
    size_t got = 0;
    while (got < sizeof res) {
        ssize_t r = read(fd[0], (char *)&res + got, sizeof res - got);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            break;
        got += (size_t)r;
    }
    close(fd[0]);
    int st2 = 0;
    while (waitpid(pid, &st2, 0) < 0 && errno == EINTR)
        ;
    if (WIFSIGNALED(st2) && WTERMSIG(st2) == SIGALRM)
        return df_error_set(e, DF_EINPUT, "checkpoint '%s' is corrupt: the HDF5 library did not finish reading it in 60 s",
                            path);
    if (!WIFEXITED(st2) || WEXITSTATUS(st2) != 0 || got != sizeof res)
        return df_error_set(e, DF_EINPUT, "checkpoint '%s' is corrupt: the HDF5 library failed reading it (%s %d)",
                            path, WIFSIGNALED(st2) ? "signal" : "exit status",
                            WIFSIGNALED(st2) ? WTERMSIG(st2) : WEXITSTATUS(st2));
    if (res.code != DF_OK) {
        res.msg[sizeof res.msg - 1] = '\0';
        return df_error_set(e, res.code == DF_EMEM ? DF_EMEM : DF_EINPUT, "%s", res.msg);
    }
    return read_checked(path, expect, d, e);
}

static int read_checked(const char *path, const df_params *expect, ckpt_data *d, df_error *e)
{
    ckpt_data_init(d);
    d->program_version[0] = '\0';
    struct stat st;
    if (stat(path, &st))
        return df_error_set(e, DF_EINPUT, "cannot read checkpoint '%s': %s", path, strerror(errno));
    if (!S_ISREG(st.st_mode))
        return df_error_set(e, DF_EINPUT, "cannot read checkpoint '%s': not a regular file", path);
    const size_t fsize = (size_t)st.st_size;
    size_t want_theta = 0, want_nodes = 0;
    if (expect) {
        want_theta = (size_t)expect->lattice.N_z + 1;
        want_nodes = lattice_params_nodes(expect);
    }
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
    if ((rc = h5_attr_read_u64(f, "checksum", &stored, &sub)) || (rc = h5_read_str(f, "params_ini", fsize, &d->params_ini, &sub)))
        goto bad;
    if ((g = h5_group_open(f, "state", &sub)) < 0)
        goto bad;
    if ((rc = h5_read_i64(g, "step", &d->step, &sub)) || (rc = h5_read_f64(g, "t_h", &d->t_h, &sub)) ||
        (rc = h5_read_u64v(g, "rng", d->rng, 4, &sub)) || (rc = h5_read_i64(g, "finished", &d->finished, &sub)))
        goto bad;
    H5Gclose(g);
    if ((g = h5_group_open(f, "water", &sub)) < 0)
        goto bad;
    if ((rc = h5_read_f64(g, "t_h", &d->water_t_h, &sub)) || (rc = h5_size(g, "theta_L", &d->n_theta, &sub)) ||
        (rc = count_ok("water/theta_L", d->n_theta, sizeof(double), fsize, want_theta, &sub)))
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
    if ((rc = count_ok("lattice/positions", np, sizeof(double), fsize, 3 * want_nodes, &sub)) ||
        (rc = count_ok("lattice/broken", d->n_slots, 1, fsize, 9 * want_nodes, &sub)))
        goto bad;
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
    if ((rc = read_kv_group(f, "cursors", 0, fsize, d, &sub)) || (rc = read_kv_group(f, "counters", 1, fsize, d, &sub)) ||
        (rc = read_kv_group(f, "times", 2, fsize, d, &sub)) || (rc = read_kv_group(f, "arrays", 3, fsize, d, &sub)))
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

/* ---- the time loop's entry and the resume ------------------------------ */

static char *params_text(const df_params *p, df_error *e)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&buf, &len);
    if (!m) {
        df_error_set(e, DF_EMEM, "checkpoint: cannot format the parameters");
        return NULL;
    }
    params_write(p, m);
    if (fclose(m)) {
        free(buf);
        df_error_set(e, DF_EMEM, "checkpoint: cannot format the parameters");
        return NULL;
    }
    return buf;
}

/* Counters of struct sim stored under /counters (name, field). */
#define SIM_COUNTERS(X)                                                                                   \
    X(n_initial) X(n_breaks) X(n_relax_step) X(step_iterations) X(max_cascade) X(next_stats) X(next_ckpt) \
    X(next_vtk)

int ckpt_write(const struct sim *s, df_error *e)
{
    ckpt_data d;
    ckpt_data_init(&d);
    int rc = DF_OK;
    const df_params *p = &s->p;
    if (!(d.params_ini = params_text(p, e)))
        return DF_EMEM;
    d.step = s->step;
    d.t_h = s->t_h;
    memcpy(d.rng, s->rng.s, sizeof d.rng);
    d.finished = s->step >= s->n_steps;
    d.water_t_h = water_time_h(s->water);
    d.n_theta = (size_t)p->lattice.N_z + 1;
    d.n_nodes = lattice_n_nodes(s->lat);
    d.n_slots = lattice_n_slots(s->lat);
    /* borrow the big arrays (not copied; cleared before ckpt_data_free) */
    d.theta_L = (double *)water_theta_nodes(s->water);
    d.positions = (double *)lattice_positions_const(s->lat);
    d.broken = (uint8_t *)lattice_broken_flags(s->lat);
    double *lb = malloc(2 * (size_t)s->n_layers * sizeof *lb);
    if (!lb) {
        rc = df_error_set(e, DF_EMEM, "checkpoint: out of memory");
        goto out;
    }
    for (int i = 0; i < s->n_layers; i++) {
        lb[i] = (double)s->layer_broken[i];
        lb[s->n_layers + i] = (double)s->layer_broken_last[i];
    }
#define ADD_COUNTER(f) || (rc = ckpt_add_counter(&d, #f, (int64_t)s->f, e))
    if ((rc = ckpt_add_cursor(&d, "cracks.tsv", s->off_cracks, e)) ||
        (rc = ckpt_add_cursor(&d, "depth_stats.tsv", s->off_depth, e)) ||
        (rc = ckpt_add_cursor(&d, "front.tsv", s->off_front, e)) SIM_COUNTERS(ADD_COUNTER) ||
        (rc = ckpt_add_time(&d, "next_stats_h", (double)s->next_stats * p->run.stats_every_h, e)) ||
        (rc = ckpt_add_time(&d, "next_ckpt_h", (double)s->next_ckpt * p->run.checkpoint_every_h, e)) ||
        (rc = ckpt_add_time(&d, "next_vtk_h",
                            s->next_vtk < p->run.n_vtk_times ? p->run.vtk_times_h[s->next_vtk] : -1.0, e)) ||
        (rc = ckpt_add_array(&d, "layer_broken", lb, (size_t)s->n_layers, e)) ||
        (rc = ckpt_add_array(&d, "layer_broken_last", lb + s->n_layers, (size_t)s->n_layers, e)))
        goto out;
#undef ADD_COUNTER
    {
        const frac_stats *fs = frac_get_stats(s->frac), *fb = &s->frac_base;
#define ADD_FRAC_COUNTER(c) || (rc = ckpt_add_counter(&d, "frac_" #c, fb->c + fs->c, e))
        if (0 SIM_FRAC_COUNTERS(ADD_FRAC_COUNTER) ||
            (rc = ckpt_add_counter(&d, "precond_switch_step", s->precond_switch_step, e)) ||
            (rc = ckpt_add_counter(&d, "precond_reb_step", s->precond_reb_step, e)) ||
            (rc = ckpt_add_counter(&d, "precond_reb_breaks", s->precond_reb_breaks, e)) ||
            (rc = ckpt_add_counter(&d, "precond_rebuilds", s->n_precond_rebuilds, e)) ||
            /* the mode names mean fast (bounded error) | exact | certified (gap rule) */
            (rc = ckpt_add_counter(&d, "relax_modes", 2, e)))
            goto out;
#undef ADD_FRAC_COUNTER
    }
    /* the step predictor's state (sim.h): the previous equilibrium only when it is used */
    /* (periodic lattices: the periods after the positions, lattice_n_dof values) */
    /* (inside a cascade x_prev holds d_k, set by the step solve even when predict_ok = 0) */
    if ((rc = ckpt_add_counter(&d, "predict_ok", s->predict_ok, e)) ||
        ((s->predict_ok || s->casc_step >= 0) &&
         (rc = ckpt_add_array(&d, "positions_prev", s->x_prev, lattice_n_dof(s->lat), e))))
        goto out;
    /* inside a cascade (run.c, on_pause): the step, its counts so far and the cascade
     * state that is not a function of the lattice (frac_cascade_save); the water is at
     * that step's time already */
    if (s->casc_step >= 0) {
        double scal[FRAC_CASCADE_NSCAL], loop[FRAC_CASCADE_NINT];
        int64_t ints[FRAC_CASCADE_NINT];
        frac_cascade_save(s->frac, scal, ints);
        for (int i = 0; i < FRAC_CASCADE_NINT; i++)
            loop[i] = (double)ints[i];
        if ((rc = ckpt_add_counter(&d, "cascade_step", s->casc_step, e)) ||
            (rc = ckpt_add_counter(&d, "cascade_breaks", s->casc_breaks, e)) ||
            (rc = ckpt_add_counter(&d, "cascade_global", s->casc_global, e)) ||
            (rc = ckpt_add_counter(&d, "cascade_inner", s->casc_inner, e)) ||
            (rc = ckpt_add_array(&d, "cascade_gradient", frac_cascade_gradient(s->frac), 3 * d.n_nodes, e)) ||
            (rc = ckpt_add_array(&d, "cascade_scalars", scal, FRAC_CASCADE_NSCAL, e)) ||
            (rc = ckpt_add_array(&d, "cascade_loop", loop, FRAC_CASCADE_NINT, e)))
            goto out;
    }
    /* periodic lattices: the periods L_x, L_y (docs/periodic.md) */
    if (lattice_periodic(s->lat) &&
        (rc = ckpt_add_array(&d, "periods", lattice_positions_const(s->lat) + 3 * lattice_n_nodes(s->lat), 2, e)))
        goto out;
    /* the geometry of the current-Hessian multigrid (a function of it and the broken set) */
    {
        const double *xg, *rg;
        size_t nr;
        relax_preconditioner_geometry(s->solver, &xg, &rg, &nr);
        /* (periodic lattices: the periods of the geometry after the positions, n_dof values) */
        if (xg && ((rc = ckpt_add_array(&d, "precond_positions", xg, lattice_n_dof(s->lat), e)) ||
                   (rc = ckpt_add_array(&d, "precond_rest", rg, nr, e))))
            goto out;
    }
    rc = ckpt_file_write(s->dir, &d, e);
out:
    free(lb);
    d.theta_L = NULL;
    d.positions = NULL;
    d.broken = NULL;
    ckpt_data_free(&d);
    return rc;
}

/* Parameters from an INI text (through a private temporary file). */
static int params_from_text(const char *text, df_params *p, df_error *e)
{
    char tmpl[] = "/tmp/dryfrac_ckpt_params_XXXXXX";
    int fd = mkstemp(tmpl);
    if (fd < 0)
        return df_error_set(e, DF_EIO, "resume: cannot create a temporary file: %s", strerror(errno));
    size_t n = strlen(text);
    ssize_t w = write(fd, text, n);
    close(fd);
    int rc = DF_OK;
    df_error sub;
    df_error_clear(&sub);
    params_default(p);
    if (w != (ssize_t)n)
        rc = df_error_set(e, DF_EIO, "resume: cannot write a temporary file");
    else if (params_load_written(p, tmpl, &sub) || params_validate(p, &sub))
        rc = df_error_set(e, DF_EINPUT, "checkpoint parameters do not load: %s", sub.msg);
    unlink(tmpl);
    return rc;
}

static long file_bytes(const char *dir, const char *name)
{
    char p[4096];
    struct stat st;
    if (outdir_path(p, sizeof p, dir, name, NULL) || stat(p, &st))
        return -1;
    return (long)st.st_size;
}

/* Water replay from t = 0 to step k in the run's own step sequence; rec may be NULL. */
static int water_replay(water_model *w, water_recorder *rec, const df_params *p, long k, df_error *e)
{
    int rc = rec ? water_recorder_step(rec, w, e) : DF_OK;
    for (long j = 1; j <= k && !rc; j++) {
        rc = water_advance(w, sim_time_of_step(p, j), e);
        if (!rc && rec)
            rc = water_recorder_step(rec, w, e);
    }
    return rc;
}

/* A value the checksum cannot vouch for (a forged file recomputes it): in [lo, hi]. */
static int count_in(const char *path, const char *what, int64_t v, int64_t lo, int64_t hi, df_error *e)
{
    if (v < lo || v > hi)
        return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': %s = %lld outside %lld..%lld", path, what,
                            (long long)v, (long long)lo, (long long)hi);
    return DF_OK;
}

static int all_finite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* Every value the resume restores, against the run's parameters: a step of the
 * run at its time, finite positions, layer counts that fit the lattice, indices
 * that stay inside their tables. */
static int check_state(const char *path, const ckpt_data *d, const df_params *p, df_error *e)
{
    int64_t v = 0;
    int rc;
    if ((rc = count_in(path, "state/step", d->step, 0, sim_n_steps(p), e)) ||
        (rc = count_in(path, "state/finished", d->finished, 0, 1, e)))
        return rc;
    if (d->t_h != sim_time_of_step(p, (long)d->step))
        return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': state/t_h = %.17g is not the time of step %lld",
                            path, d->t_h, (long long)d->step);
    if (!all_finite(d->positions, 3 * d->n_nodes))
        return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': lattice/positions holds a non-finite value", path);
    if ((rc = ckpt_get_counter(d, "next_vtk", &v, e)) || (rc = count_in(path, "next_vtk", v, 0, p->run.n_vtk_times, e)))
        return rc;
    static const char *const CUR[] = {"cracks.tsv", "depth_stats.tsv", "front.tsv"};
    for (int i = 0; i < 3; i++)
        if ((rc = ckpt_get_cursor(d, CUR[i], &v, e)) || (rc = count_in(path, CUR[i], v, 0, INT64_MAX, e)))
            return rc;
    const char *ARR[] = {"layer_broken", "layer_broken_last"};
    for (int i = 0; i < 2; i++) {
        const ckpt_array *a = ckpt_get_array(d, ARR[i]);
        for (size_t k = 0; k < a->n; k++)
            if (!(a->v[k] >= 0 && a->v[k] <= (double)d->n_slots && a->v[k] == floor(a->v[k])))
                return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': arrays/%s[%zu] = %g is not a count of springs",
                                    path, ARR[i], k, a->v[k]);
    }
    const ckpt_array *xp = ckpt_get_array(d, "positions_prev");
    if (xp && !all_finite(xp->v, xp->n))
        return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': arrays/positions_prev holds a non-finite value", path);
    /* the multigrid's geometry: both arrays or none, of the lattice's sizes, finite,
     * positive rest lengths, and only after a rebuild of a step of the run */
    const ckpt_array *xg = ckpt_get_array(d, "precond_positions"), *rg = ckpt_get_array(d, "precond_rest");
    int64_t rstep = -1;
    ckpt_get_counter(d, "precond_reb_step", &rstep, NULL);
    if ((rc = count_in(path, "precond_reb_step", rstep, -1, sim_n_steps(p), e)))
        return rc;
    /* (periodic: the geometry's periods after its positions) */
    const size_t ndof_g = 3 * d->n_nodes + (p->lattice.boundary_xy == BOUNDARY_PERIODIC ? 2 : 0);
    if (!xg != !rg || (xg && rstep < 0) || (xg && (xg->n != ndof_g || rg->n != 9 * d->n_theta)))
        return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': arrays/precond_positions, precond_rest do not fit the lattice",
                            path);
    if (xg && !all_finite(xg->v, xg->n))
        return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': arrays/precond_positions holds a non-finite value", path);
    for (size_t k = 0; rg && k < rg->n; k++)
        if (!(rg->v[k] > 0.0 && isfinite(rg->v[k])))
            return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': arrays/precond_rest[%zu] = %g is not a length", path,
                                k, rg->v[k]);
    /* inside a cascade: the step after the completed one, with its whole cascade state */
    int64_t cs = -1;
    if (!ckpt_get_counter(d, "cascade_step", &cs, NULL)) {
        if (cs != d->step + 1 || cs > sim_n_steps(p))
            return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': cascade_step = %lld is not the step after state/step = %lld",
                                path, (long long)cs, (long long)d->step);
        static const char *const CC[] = {"cascade_breaks", "cascade_global", "cascade_inner"};
        for (int i = 0; i < 3; i++)
            if ((rc = ckpt_get_counter(d, CC[i], &v, e)) || (rc = count_in(path, CC[i], v, 0, INT32_MAX, e)))
                return rc;
        const ckpt_array *cg = ckpt_get_array(d, "cascade_gradient"), *cv = ckpt_get_array(d, "cascade_scalars"),
                         *cl = ckpt_get_array(d, "cascade_loop");
        if (!cg || !cv || !cl || !xp || cg->n != 3 * d->n_nodes || cv->n != FRAC_CASCADE_NSCAL ||
            cl->n != FRAC_CASCADE_NINT || xp->n != ndof_g)
            return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': a checkpoint inside a cascade needs arrays/"
                                              "cascade_gradient, cascade_scalars, cascade_loop and positions_prev of the lattice's sizes",
                                path);
        if (!all_finite(cg->v, cg->n) || !all_finite(cv->v, cv->n))
            return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': arrays/cascade_gradient or cascade_scalars holds a non-finite value", path);
        for (size_t k = 0; k < cl->n; k++)
            if (!(cl->v[k] == floor(cl->v[k]) && fabs(cl->v[k]) <= (double)INT32_MAX * 16))
                return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': arrays/cascade_loop[%zu] = %g is not an integer", path, k, cl->v[k]);
    }
    for (int i = 0; i < d->n_times; i++)
        if (!isfinite(d->times[i].v))
            return df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': times/%s is not finite", path, d->times[i].name);
    return DF_OK;
}

/* run_stats.tsv is written only after the last step's outputs are complete (sim_finish),
 * and it says how many steps ran. */
int ckpt_finished_without_file(const char *mdir)
{
    char p[4096];
    if (outdir_path(p, sizeof p, mdir, CKPT_FILE, NULL) || outdir_exists(p))
        return 0;
    const char *need[] = {"cracks.tsv", "depth_stats.tsv", "front.tsv"};
    for (int i = 0; i < 3; i++)
        if (outdir_path(p, sizeof p, mdir, need[i], NULL) || !outdir_exists(p))
            return 0;
    df_params par;
    df_error e;
    df_error_clear(&e);
    params_default(&par);
    if (outdir_path(p, sizeof p, mdir, "params.ini", NULL) || params_load_written(&par, p, &e) ||
        params_validate(&par, &e) || outdir_path(p, sizeof p, mdir, "run_stats.tsv", NULL))
        return 0;
    FILE *f = fopen(p, "r");
    if (!f)
        return 0;
    char line[256];
    long steps = -1, v;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "steps\t%ld", &v) == 1)
            steps = v;
    fclose(f);
    return steps >= 0 && steps == sim_n_steps(&par);
}

int ckpt_load_check(const char *dir, ckpt_data *d, df_params *p, int relax_override, df_error *e)
{
    char path[4096];
    df_params p_ini;
    int rc = outdir_path(path, sizeof path, dir, "params.ini", e);
    if (rc)
        return rc;
    if (!outdir_exists(dir))
        return df_error_set(e, DF_EINPUT, "resume: '%s' does not exist", dir);
    if (!outdir_exists(path))
        return df_error_set(e, DF_EINPUT, "resume: '%s' is not a dryfrac run directory (no params.ini)", dir);
    params_default(&p_ini);
    df_error sub;
    df_error_clear(&sub);
    if (params_load_written(&p_ini, path, &sub) || params_validate(&p_ini, &sub))
        return df_error_set(e, DF_EINPUT, "resume: %s", sub.msg);
    if ((rc = outdir_path(path, sizeof path, dir, CKPT_FILE, e)))
        return rc;
    if (!outdir_exists(path))
        return df_error_set(e, DF_EINPUT,
                            "resume: '%s' has no checkpoint (killed before the first one?): start it again with "
                            "dryfrac run -c %s/params.ini -o %s --force",
                            dir, dir, dir);
    if ((rc = ckpt_file_read_expect(path, &p_ini, d, e)))
        return rc; /* DF_EINPUT, or DF_EMEM for an allocation the file's size allowed */
    if ((rc = params_from_text(d->params_ini, p, e)))
        goto fail;
    {
        int64_t modes = 0;
        if (ckpt_get_counter(d, "relax_modes", &modes, NULL) && p->elastic.relax == RELAX_FAST && relax_override < 0) {
            rc = df_error_set(e, DF_EINPUT,
                              "resume: %s was checkpointed when elastic.relax = fast meant today's 'certified' (the gap "
                              "rule); continue it with 'dryfrac resume %s --relax certified' (or --relax fast for the "
                              "bounded-error rule)",
                              dir, dir);
            goto fail;
        }
    }
    if (relax_override >= 0)
        p->elastic.relax = p_ini.elastic.relax = (relax_mode)relax_override;
    df_params a = p_ini, b = *p;
    a.run.threads = b.run.threads = 0; /* the outputs do not depend on the thread count */
    df_error_clear(&sub);
    if (params_compare(&a, &b, &sub)) {
        rc = df_error_set(e, DF_EINPUT, "resume: %s/params.ini differs from the checkpoint's parameters (%s)", dir,
                          sub.msg);
        goto fail;
    }
    p->run.threads = p_ini.run.threads;
    size_t nn = lattice_params_nodes(p);
    if (d->n_theta != (size_t)p->lattice.N_z + 1 || d->n_nodes != nn || d->n_slots != 9 * nn) {
        rc = df_error_set(e, DF_EINPUT, "resume: checkpoint arrays do not fit the %dx%dx%d lattice of its parameters",
                          p->lattice.N_x, p->lattice.N_y, p->lattice.N_z);
        goto fail;
    }
    const char *need[] = {"cracks.tsv", "depth_stats.tsv", "front.tsv"};
    for (int i = 0; i < 3; i++) {
        int64_t off = 0;
        if ((rc = ckpt_get_cursor(d, need[i], &off, e)))
            goto fail;
        long have = file_bytes(dir, need[i]);
        if (have < 0) {
            rc = df_error_set(e, DF_EINPUT, "resume: %s/%s is missing (the checkpoint recorded %lld bytes of it)", dir,
                              need[i], (long long)off);
            goto fail;
        }
        if (have < off) {
            rc = df_error_set(e, DF_EINPUT,
                              "resume: %s/%s has %ld bytes, fewer than the %lld the checkpoint recorded (modified "
                              "or lost?)",
                              dir, need[i], have, (long long)off);
            goto fail;
        }
    }
    const ckpt_array *a1 = ckpt_get_array(d, "layer_broken"), *a2 = ckpt_get_array(d, "layer_broken_last");
    if (!a1 || !a2 || a1->n != d->n_theta || a2->n != d->n_theta) {
        rc = df_error_set(e, DF_EINPUT, "resume: checkpoint lacks the per-layer crack counters");
        goto fail;
    }
    int64_t v = 0;
#define CHECK_COUNTER(f) || (rc = ckpt_get_counter(d, #f, &v, e)) || (rc = count_in(path, #f, v, 0, INT32_MAX, e))
    if (0 SIM_COUNTERS(CHECK_COUNTER))
        goto fail;
#undef CHECK_COUNTER
    if ((rc = check_state(path, d, p, e)))
        goto fail;
    return DF_OK;
fail:
    ckpt_data_free(d);
    return rc;
}

int ckpt_resume(const char *dir, int quiet, double until_h, int relax_override, volatile sig_atomic_t *stop,
                int *finished, df_error *e)
{
    ckpt_data d;
    df_params p;
    *finished = 0;
    int rc;
    /* a directory another process is writing: say so before anything else (the
     * lock itself is taken with the run state, sim_alloc) */
    if ((rc = outdir_check_unused(dir, e)))
        return rc;
    if (ckpt_finished_without_file(dir)) {
        *finished = 1; /* its checkpoint was deleted: the results stay as they are */
        return DF_OK;
    }
    if ((rc = ckpt_load_check(dir, &d, &p, relax_override, e)))
        return rc;
    if (d.finished) {
        *finished = 1;
        ckpt_data_free(&d);
        return DF_OK;
    }
    struct sim *s = NULL;
    water_model *wv = NULL;
    /* 1. replay the water field (it ignores the cracks) and compare bit for bit,
     *    before anything in dir is touched */
    int64_t casc = -1; /* a checkpoint inside the cascade of step casc: the water is at that step */
    ckpt_get_counter(&d, "cascade_step", &casc, NULL);
    if ((rc = water_create(&p, &wv, e)) || (rc = water_replay(wv, NULL, &p, casc >= 0 ? (long)casc : (long)d.step, e)))
        goto out;
    if (memcmp(water_theta_nodes(wv), d.theta_L, d.n_theta * sizeof(double)) ||
        water_time_h(wv) != d.water_t_h) {
        rc = df_error_set(e, DF_EINPUT,
                          "resume: the water field replayed to t = %g h differs from the checkpoint's (another "
                          "build or machine?); cannot continue bit for bit",
                          d.t_h);
        goto out;
    }
    water_free(wv);
    wv = NULL;
    /* 2. rebuild the run: objects, state, outputs truncated to the checkpoint */
    if ((rc = sim_alloc(&p, dir, &s, e)))
        goto out;
    s->quiet = quiet;
    s->stop = stop;
    s->until_h = until_h;
    s->step = (long)d.step;
    s->t_h = d.t_h;
    s->ckpt_t_h = d.t_h; /* the checkpoint on disk a stop inside a cascade falls back to */
    memcpy(s->rng.s, d.rng, sizeof d.rng);
    int64_t v = 0;
#define GET_COUNTER(f)                    \
    ckpt_get_counter(&d, #f, &v, NULL); \
    s->f = (__typeof__(s->f))v;
    SIM_COUNTERS(GET_COUNTER)
#undef GET_COUNTER
    /* cascade counters so far (reported in run_stats.tsv as base + new) */
#define GET_FRAC_COUNTER(c)                            \
    if (!ckpt_get_counter(&d, "frac_" #c, &v, NULL)) \
        s->frac_base.c = (long)v;
    SIM_FRAC_COUNTERS(GET_FRAC_COUNTER)
#undef GET_FRAC_COUNTER
    /* absent from checkpoints older than the switch: not switched */
    s->precond_switch_step = ckpt_get_counter(&d, "precond_switch_step", &v, NULL) ? -1 : (long)v;
    s->precond_reb_step = ckpt_get_counter(&d, "precond_reb_step", &v, NULL) ? -1 : (long)v;
    s->precond_reb_breaks = ckpt_get_counter(&d, "precond_reb_breaks", &v, NULL) ? 0 : (long)v;
    s->n_precond_rebuilds = ckpt_get_counter(&d, "precond_rebuilds", &v, NULL) ? 0 : (long)v;
    int64_t off = 0;
    ckpt_get_cursor(&d, "cracks.tsv", &off, NULL);
    s->off_cracks = (long)off;
    ckpt_get_cursor(&d, "depth_stats.tsv", &off, NULL);
    s->off_depth = (long)off;
    ckpt_get_cursor(&d, "front.tsv", &off, NULL);
    s->off_front = (long)off;
    const ckpt_array *a1 = ckpt_get_array(&d, "layer_broken"), *a2 = ckpt_get_array(&d, "layer_broken_last");
    for (int i = 0; i < s->n_layers; i++) {
        s->layer_broken[i] = (long)a1->v[i];
        s->layer_broken_last[i] = (long)a2->v[i];
    }
    memcpy(lattice_positions(s->lat), d.positions, 3 * d.n_nodes * sizeof(double));
    if (lattice_periodic(s->lat)) {
        const ckpt_array *pa = ckpt_get_array(&d, "periods");
        if (!pa || pa->n != 2 || !(pa->v[0] > 0 && pa->v[0] < INFINITY) || !(pa->v[1] > 0 && pa->v[1] < INFINITY)) {
            rc = df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': a periodic run needs arrays/periods (2 finite "
                                            "values > 0)", dir);
            goto out;
        }
        memcpy(lattice_positions(s->lat) + 3 * d.n_nodes, pa->v, 2 * sizeof(double));
    }
    if ((rc = lattice_set_broken_flags(s->lat, d.broken, d.n_slots))) {
        rc = df_error_set(e, DF_EINPUT, "resume: the checkpoint's broken flags do not fit the lattice");
        goto out;
    }
    /* from here on dir is modified: outputs back to the checkpoint's byte offsets,
     * water files regenerated by the replay; a mode named on the command line is
     * recorded in params.ini (and in the next checkpoint) */
    if (relax_override >= 0 && (rc = outdir_write_params(dir, &p, e)))
        goto out;
    if ((rc = sim_reopen_outputs(s, e)) || (rc = water_recorder_create(dir, &p, &s->wrec, e)) ||
        (rc = water_replay(s->water, s->wrec, &p, s->step, e)))
        goto out;
    /* inside a cascade: the water of its step (recorded when the step completes) */
    if (casc >= 0 && (rc = water_advance(s->water, sim_time_of_step(&p, (long)casc), e)))
        goto out;
    lattice_set_theta(s->lat, water_theta_nodes(s->water), p.water.theta_S, p.elastic.kappa);
    if (casc < 0) /* inside a cascade frac_cascade_restore refreshes the caches below */
        frac_refresh(s->frac);
    {
        const ckpt_array *xp = ckpt_get_array(&d, "positions_prev");
        int64_t ok = 0;
        if (!ckpt_get_counter(&d, "predict_ok", &ok, NULL) && ok && xp && xp->n == lattice_n_dof(s->lat))
            s->predict_ok = 1;
        if ((s->predict_ok || casc >= 0) && xp && xp->n == lattice_n_dof(s->lat))
            memcpy(s->x_prev, xp->v, xp->n * sizeof(double));
        const ckpt_array *xg = ckpt_get_array(&d, "precond_positions"), *rg = ckpt_get_array(&d, "precond_rest");
        if (xg && rg && (rc = relax_restore_preconditioner(s->solver, xg->v, rg->v, e)))
            goto out;
    }
    if (casc >= 0) {
        const ckpt_array *cl = ckpt_get_array(&d, "cascade_loop");
        int64_t ints[FRAC_CASCADE_NINT], v3[3] = {0, 0, 0};
        for (int i = 0; i < FRAC_CASCADE_NINT; i++)
            ints[i] = (int64_t)cl->v[i];
        ckpt_get_counter(&d, "cascade_breaks", &v3[0], NULL);
        ckpt_get_counter(&d, "cascade_global", &v3[1], NULL);
        ckpt_get_counter(&d, "cascade_inner", &v3[2], NULL);
        df_error sub;
        df_error_clear(&sub);
        if (frac_cascade_restore(s->frac, ckpt_get_array(&d, "cascade_gradient")->v, ckpt_get_array(&d, "cascade_scalars")->v,
                                 ints, &sub)) {
            rc = df_error_set(e, DF_EINPUT, "resume: checkpoint '%s': %s", dir, sub.msg);
            goto out;
        }
        s->casc_step = (long)casc;
        s->casc_breaks = (long)v3[0];
        s->casc_global = (long)v3[1];
        s->casc_inner = (long)v3[2];
    }
    ckpt_data_free(&d);
    progress_start(&s->pg, s->n_steps ? (double)s->step / (double)s->n_steps : 1.0, p.run.progress == PROGRESS_OFF,
                   SIM_LOG_EVERY_H, s->t_h);
    if (s->quiet == SIM_QUIET_MEMBER)
        progress_logs_only(&s->pg);
    /* 3. continue */
    rc = sim_run_close(s, e);
out:
    ckpt_data_free(&d);
    water_free(wv);
    sim_free(s);
    return rc;
}
