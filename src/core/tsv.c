/* tsv.c — the one reader of dryfrac's tab-separated tables (tsv.h): header by
 * names, strict numbers, bounded lines, one-line errors with file:line:column. */
#include "tsv.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct tsv {
    FILE *f;
    char path[1024];
    char what[32];
    long lineno;
    int unterminated;            /* the line just read ended at the end of the file, without '\n' */
    int ncol;
    char head[TSV_LINE_MAX];     /* the header line, split in place */
    char *names[TSV_COLS_MAX];
    char line[TSV_LINE_MAX + 1]; /* the current row, split in place */
    char *field[TSV_COLS_MAX];
};

/* Shown in messages: printable, short (a field may hold any bytes). */
static const char *tsv_show(const char *s, char *buf, size_t n)
{
    size_t j = 0;
    for (size_t i = 0; s[i] && j + 5 < n; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c >= 32 && c < 127 && c != '\'')
            buf[j++] = (char)c;
        else
            j += (size_t)snprintf(buf + j, n - j, "\\x%02x", c);
    }
    if (strlen(s) > j && j + 4 < n)
        strcpy(buf + j, "...");
    else
        buf[j] = '\0';
    return buf;
}

/* Read one line into buf (size TSV_LINE_MAX + 1) without its line end; *got = 0
 * at the end of the file. Byte by byte, so that a NUL byte (which would hide the
 * rest of the line from every string function) and an overlong line are seen. */
static int tsv_getline(tsv *t, char *buf, int *got, df_error *e)
{
    size_t len = 0;
    int c;
    *got = 0;
    while ((c = getc(t->f)) != EOF && c != '\n') {
        if (c == '\0')
            return df_error_set(e, DF_EINPUT, "%s%s:%ld: NUL byte in the line (not a text table)", t->what, t->path,
                                t->lineno + 1);
        if (len == TSV_LINE_MAX - 1)
            return df_error_set(e, DF_EINPUT, "%s%s:%ld: line longer than %d bytes", t->what, t->path, t->lineno + 1,
                                TSV_LINE_MAX - 1);
        buf[len++] = (char)c;
    }
    if (ferror(t->f))
        return df_error_set(e, DF_EINPUT, "%s%s: read error after line %ld", t->what, t->path, t->lineno);
    if (c == EOF && len == 0)
        return DF_OK;
    t->unterminated = c == EOF;
    t->lineno++;
    if (len && buf[len - 1] == '\r')
        len--;
    buf[len] = '\0';
    *got = 1;
    return DF_OK;
}

/* Split s in place at runs of tabs and spaces; returns the number of fields or -1 if > max. */
static int tsv_split(char *s, char **out, int max)
{
    int n = 0;
    while (*s) {
        while (*s == '\t' || *s == ' ')
            *s++ = '\0';
        if (!*s)
            break;
        if (n == max)
            return -1;
        out[n++] = s;
        while (*s && *s != '\t' && *s != ' ')
            s++;
    }
    return n;
}

int tsv_open(const char *path, const char *what, tsv **out, df_error *e)
{
    *out = NULL;
    tsv *t = calloc(1, sizeof *t);
    if (!t)
        return df_error_set(e, DF_EMEM, "out of memory opening %s", path);
    snprintf(t->path, sizeof t->path, "%s", path);
    snprintf(t->what, sizeof t->what, "%s", what ? what : "");
    if (!(t->f = fopen(path, "r"))) {
        int rc = df_error_set(e, DF_EINPUT, "%scannot open '%s': %s", t->what, path, strerror(errno));
        free(t);
        return rc;
    }
    int got, rc;
    char *buf = t->line;
    for (;;) {
        if ((rc = tsv_getline(t, buf, &got, e)))
            goto fail;
        if (!got) {
            rc = df_error_set(e, DF_EINPUT, "%s%s: empty file (expected a header line of column names)", t->what,
                              path);
            goto fail;
        }
        if (buf[0] != '#')
            break;
    }
    memcpy(t->head, buf, strlen(buf) + 1);
    t->ncol = tsv_split(t->head, t->names, TSV_COLS_MAX);
    if (t->ncol <= 0) {
        rc = df_error_set(e, DF_EINPUT, "%s%s:%ld: expected a header line of at most %d column names", t->what, path,
                          t->lineno, TSV_COLS_MAX);
        goto fail;
    }
    for (int i = 0; i < t->ncol; i++)
        for (int j = 0; j < i; j++)
            if (!strcmp(t->names[i], t->names[j])) {
                char s[96];
                rc = df_error_set(e, DF_EINPUT, "%s%s:%ld: column '%s' named twice in the header", t->what, path,
                                  t->lineno, tsv_show(t->names[i], s, sizeof s));
                goto fail;
            }
    *out = t;
    return DF_OK;
fail:
    tsv_free(t);
    return rc;
}

void tsv_free(tsv *t)
{
    if (!t)
        return;
    if (t->f)
        fclose(t->f);
    free(t);
}

int tsv_col(const tsv *t, const char *name, int *col, df_error *e)
{
    for (int c = 0; c < t->ncol; c++)
        if (!strcmp(t->names[c], name)) {
            *col = c;
            return DF_OK;
        }
    *col = -1;
    return df_error_set(e, DF_EINPUT, "%s%s: no column '%s' in the header (line %ld)", t->what, t->path, name,
                        t->lineno > 0 ? t->lineno : 1);
}

int tsv_cols(const tsv *t, const char *const *names, int n, int *cols, df_error *e)
{
    for (int i = 0; i < n; i++) {
        int rc = tsv_col(t, names[i], &cols[i], e);
        if (rc)
            return rc;
    }
    return DF_OK;
}

int tsv_ncols(const tsv *t) { return t->ncol; }
const char *tsv_name(const tsv *t, int col) { return t->names[col]; }
long tsv_lineno(const tsv *t) { return t->lineno; }
const char *tsv_path(const tsv *t) { return t->path; }
const char *tsv_str(const tsv *t, int col) { return t->field[col]; }

int tsv_next(tsv *t, int *got, df_error *e)
{
    for (;;) {
        int rc = tsv_getline(t, t->line, got, e);
        if (rc || !*got)
            return rc;
        int n = tsv_split(t->line, t->field, TSV_COLS_MAX);
        if (n == 0)
            continue; /* an empty line */
        if (n != t->ncol) {
            *got = 0;
            /* a run still writing the table leaves its last row cut off, without a line end */
            return df_error_set(e, DF_EINPUT, "%s%s:%ld: malformed row: %s%d fields, expected %d (one per column of the header)%s",
                                t->what, t->path, t->lineno, n < 0 ? "more than " : "", n < 0 ? TSV_COLS_MAX : n,
                                t->ncol, t->unterminated ? "; it is the last line and has no line end: is a run still writing the file?" : "");
        }
        return DF_OK;
    }
}

int tsv_fail(const tsv *t, int col, df_error *e, const char *fmt, ...)
{
    char msg[640], where[1200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (col >= 0 && col < t->ncol)
        snprintf(where, sizeof where, "%s%s:%ld:%d: column '%s'", t->what, t->path, t->lineno, col + 1,
                 t->names[col]);
    else
        snprintf(where, sizeof where, "%s%s:%ld", t->what, t->path, t->lineno);
    return df_error_set(e, DF_EINPUT, "%s: %s", where, msg);
}

int tsv_num(const tsv *t, int col, double *v, df_error *e)
{
    const char *s = t->field[col];
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (end == s || *end || !isfinite(x)) {
        char b[96];
        return tsv_fail(t, col, e, "expected one finite number, got '%s'", tsv_show(s, b, sizeof b));
    }
    *v = x;
    return DF_OK;
}

int tsv_num_or_nan(const tsv *t, int col, double *v, df_error *e)
{
    if (!strcmp(t->field[col], "nan")) {
        *v = NAN;
        return DF_OK;
    }
    return tsv_num(t, col, v, e);
}

int tsv_int(const tsv *t, int col, long lo, long hi, long *v, df_error *e)
{
    const char *s = t->field[col];
    char *end;
    errno = 0;
    long x = strtol(s, &end, 10);
    if (end == s || *end || errno || x < lo || x > hi) {
        char b[96];
        return tsv_fail(t, col, e, "expected an integer in [%ld, %ld], got '%s'", lo, hi, tsv_show(s, b, sizeof b));
    }
    *v = x;
    return DF_OK;
}

int tsv_table_read(const char *path, const char *const *names, int n, tsv_table *tab, df_error *e)
{
    return tsv_table_read_ints(path, names, n, 0, tab, e);
}

int tsv_table_read_ints(const char *path, const char *const *names, int n, unsigned long ints, tsv_table *tab,
                        df_error *e)
{
    memset(tab, 0, sizeof *tab);
    if (n <= 0 || n > TSV_COLS_MAX)
        return df_error_set(e, DF_EINPUT, "%s: %d columns asked for", path, n);
    tsv *t;
    int cols[TSV_COLS_MAX], rc = tsv_open(path, "", &t, e), got = 0;
    if (rc)
        return rc;
    if ((rc = tsv_cols(t, names, n, cols, e)))
        goto out;
    size_t cap = 0;
    tab->ncol = n;
    while (!(rc = tsv_next(t, &got, e)) && got) {
        if (tab->nrow == cap) { /* doubling: bounded by the rows the file really holds */
            size_t nc = cap ? 2 * cap : 256;
            double *nv = realloc(tab->v, nc * (size_t)n * sizeof *nv);
            if (!nv) {
                rc = df_error_set(e, DF_EMEM, "out of memory reading %s (%zu rows)", path, tab->nrow);
                break;
            }
            tab->v = nv;
            cap = nc;
        }
        double *row = tab->v + tab->nrow * (size_t)n;
        for (int c = 0; c < n && !rc; c++) {
            long l;
            if (c < (int)(8 * sizeof ints) && (ints >> c & 1UL)) {
                if (!(rc = tsv_int(t, cols[c], -TSV_INT_MAX, TSV_INT_MAX, &l, e)))
                    row[c] = (double)l;
            } else
                rc = tsv_num(t, cols[c], &row[c], e);
        }
        if (rc)
            break;
        tab->nrow++;
    }
out:
    tsv_free(t);
    if (rc)
        tsv_table_free(tab);
    return rc;
}

void tsv_table_free(tsv_table *tab)
{
    free(tab->v);
    memset(tab, 0, sizeof *tab);
}
