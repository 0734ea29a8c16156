/* bench_ckpt_set.c — branch a run for an experiment: rewrite DIR/checkpoint.h5 (and
 * DIR/params.ini) with one parameter line replaced, e.g. to continue the same state
 * with elastic.relax = exact (bench/bench_onset.sh). A resume refuses parameters that
 * differ from the checkpoint's; this is the deliberate way around it, for copies only.
 * usage: bench_ckpt_set DIR 'relax = fast' 'relax = exact' */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim/checkpoint.h"

/* s with the first occurrence of from replaced by to (malloc'd), NULL if absent */
static char *replace_once(const char *s, const char *from, const char *to)
{
    const char *p = strstr(s, from);
    if (!p)
        return NULL;
    size_t pre = (size_t)(p - s), n = strlen(s) - strlen(from) + strlen(to) + 1;
    char *t = malloc(n);
    if (!t)
        return NULL;
    memcpy(t, s, pre);
    strcpy(t + pre, to);
    strcat(t, p + strlen(from));
    return t;
}

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: bench_ckpt_set DIR 'old line' 'new line'\n");
        return 2;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/checkpoint.h5", argv[1]);
    ckpt_data d;
    ckpt_data_init(&d);
    df_error e;
    df_error_clear(&e);
    if (ckpt_file_read(path, &d, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 2;
    }
    char *t = replace_once(d.params_ini, argv[2], argv[3]);
    if (!t) {
        fprintf(stderr, "'%s' not in the checkpoint's parameters\n", argv[2]);
        ckpt_data_free(&d);
        return 2;
    }
    free(d.params_ini);
    d.params_ini = t;
    int rc = ckpt_file_write(argv[1], &d, &e);
    ckpt_data_free(&d);
    if (rc) {
        fprintf(stderr, "%s\n", e.msg);
        return 3;
    }
    /* params.ini beside it */
    snprintf(path, sizeof path, "%s/params.ini", argv[1]);
    FILE *f = fopen(path, "rb");
    if (!f)
        return 3;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    rewind(f);
    char *ini = calloc((size_t)n + 1, 1);
    if (!ini || fread(ini, 1, (size_t)n, f) != (size_t)n) {
        fclose(f);
        free(ini);
        return 3;
    }
    fclose(f);
    char *ini2 = replace_once(ini, argv[2], argv[3]);
    free(ini);
    if (!ini2) {
        fprintf(stderr, "'%s' not in params.ini\n", argv[2]);
        return 2;
    }
    f = fopen(path, "wb");
    int ok = f && fputs(ini2, f) >= 0;
    if (f && fclose(f))
        ok = 0;
    free(ini2);
    return ok ? 0 : 3;
}
