/* outdir.c — output-directory policy (no silent overwrite) and small file helpers. */
#define _XOPEN_SOURCE 700
#include "outdir.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <sys/file.h>
#include <ftw.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int outdir_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static int is_empty_dir(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    struct dirent *ent;
    int empty = 1;
    while ((ent = readdir(d)))
        if (strcmp(ent->d_name, ".") && strcmp(ent->d_name, "..")) {
            empty = 0;
            break;
        }
    closedir(d);
    return empty;
}

static int rm_entry(const char *path, const struct stat *st, int flag, struct FTW *ftw)
{
    (void)st;
    (void)flag;
    (void)ftw;
    return remove(path);
}

int outdir_remove(const char *dir) { return nftw(dir, rm_entry, 16, FTW_DEPTH | FTW_PHYS); }

static int mkdir_p(const char *dir)
{
    char buf[4096];
    if (strlen(dir) >= sizeof buf)
        return -1;
    strcpy(buf, dir);
    for (char *p = buf + 1; *p; p++)
        if (*p == '/') {
            *p = '\0';
            if (mkdir(buf, 0777) && errno != EEXIST)
                return -1;
            *p = '/';
        }
    if (mkdir(buf, 0777) && errno != EEXIST)
        return -1;
    return 0;
}

int outdir_prepare(const char *dir, int force, df_error *e)
{
    struct stat st;
    if (stat(dir, &st) == 0) {
        if (!S_ISDIR(st.st_mode))
            return df_error_set(e, DF_EINPUT, "output '%s' exists and is not a directory", dir);
        if (!is_empty_dir(dir)) {
            if (!force)
                return df_error_set(e, DF_EINPUT, "output directory '%s' already holds results; use --force to replace them",
                                    dir);
            int rc = outdir_check_unused(dir, e); /* a running run's results are not ours to remove */
            if (rc)
                return rc;
            if (outdir_remove(dir))
                return df_error_set(e, DF_EIO, "cannot clear '%s': %s", dir, strerror(errno));
        }
    }
    if (mkdir_p(dir))
        return df_error_set(e, DF_EIO, "cannot create output directory '%s': %s", dir, strerror(errno));
    return DF_OK;
}

#define LOCK_NAME ".dryfrac.lock"

int outdir_lock(const char *dir, int *fd, df_error *e)
{
    char path[4096];
    *fd = -1;
    int rc = outdir_path(path, sizeof path, dir, LOCK_NAME, e);
    if (rc)
        return rc;
    int f = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (f < 0)
        return df_error_set(e, DF_EIO, "cannot create '%s': %s", path, strerror(errno));
    if (flock(f, LOCK_EX | LOCK_NB)) {
        int err = errno;
        close(f);
        if (err == EWOULDBLOCK)
            return df_error_set(e, DF_EINPUT, "'%s' is in use by another dryfrac process (run or resume); wait for it "
                                "or stop it (SIGTERM writes a checkpoint)", dir);
        return df_error_set(e, DF_EIO, "cannot lock '%s': %s", path, strerror(err));
    }
    *fd = f;
    return DF_OK;
}

void outdir_unlock(int fd)
{
    if (fd >= 0)
        close(fd); /* closing the descriptor releases the flock */
}

int outdir_check_unused(const char *dir, df_error *e)
{
    char path[4096];
    int rc = outdir_path(path, sizeof path, dir, LOCK_NAME, e);
    if (rc || !outdir_exists(path))
        return rc;
    int fd;
    if ((rc = outdir_lock(dir, &fd, e)))
        return rc;
    outdir_unlock(fd);
    return DF_OK;
}

int outdir_path(char *buf, size_t n, const char *dir, const char *name, df_error *e)
{
    int len = snprintf(buf, n, "%s/%s", dir, name);
    if (len < 0 || (size_t)len >= n)
        return df_error_set(e, DF_EINPUT, "path too long: %s/%s", dir, name);
    return DF_OK;
}

FILE *outdir_open(const char *dir, const char *name, const char *mode, df_error *e)
{
    char path[4096];
    if (outdir_path(path, sizeof path, dir, name, e))
        return NULL;
    FILE *f = fopen(path, mode);
    if (!f)
        df_error_set(e, DF_EIO, "cannot open '%s': %s", path, strerror(errno));
    return f;
}

int outdir_close(FILE *f, const char *what, df_error *e)
{
    int bad = ferror(f);
    if (fclose(f) || bad)
        return df_error_set(e, DF_EIO, "error writing %s (disk full?)", what);
    return DF_OK;
}

int outdir_write_params(const char *dir, const df_params *p, df_error *e)
{
    FILE *f = outdir_open(dir, "params.ini", "w", e);
    if (!f)
        return e ? e->code : DF_EIO;
    params_write(p, f);
    return outdir_close(f, "params.ini", e);
}
