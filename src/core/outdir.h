/* outdir.h — output directories: refuse to overwrite results (unless forced),
 * create them only after input is validated, and write params.ini beside the data. */
#ifndef DF_OUTDIR_H
#define DF_OUTDIR_H

#include <stdio.h>

#include "params.h"

/* Create dir (and parents). If it exists and is non-empty, fail with DF_EINPUT
 * unless force, in which case its contents are removed first — but never while
 * another dryfrac process holds its lock (outdir_lock). */
int outdir_prepare(const char *dir, int force, df_error *e);

/* Write DIR/params.ini (effective parameters + version). */
int outdir_write_params(const char *dir, const df_params *p, df_error *e);

/* Open DIR/name for writing; NULL with e set on failure. */
FILE *outdir_open(const char *dir, const char *name, const char *mode, df_error *e);

/* Close a file opened for writing, reporting write errors (e.g. disk full). */
int outdir_close(FILE *f, const char *what, df_error *e);

/* Join dir and name into buf. Fails if it does not fit. */
int outdir_path(char *buf, size_t n, const char *dir, const char *name, df_error *e);

/* Remove dir and everything under it (used to undo a partial directory). */
int outdir_remove(const char *dir);

/* 1 if path exists. */
int outdir_exists(const char *path);

/* Exclusive lock of a run directory for the life of the process that writes it
 * (run, resume): flock on DIR/.dryfrac.lock, released by outdir_unlock or by the
 * process's end (kill -9 included; a left-over file is no lock). DF_EINPUT if
 * another process holds it. *fd >= 0 on success. */
int outdir_lock(const char *dir, int *fd, df_error *e);
void outdir_unlock(int fd);
/* DF_EINPUT if another process holds dir's lock; creates nothing. */
int outdir_check_unused(const char *dir, df_error *e);

#endif
