/* test_tsv.c — the one TSV reader (src/core/tsv.c): columns by header name,
 * strict numbers, bounded lines, and every refusal a one-line DF_EINPUT naming
 * file, line, column and what was expected. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "core/tsv.h"

static char path[64];

static void put(const char *text, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(text, 1, n, f) != n || fclose(f)) {
        perror(path);
        exit(1);
    }
}

/* Read text as a table of the columns (a, b): rc, the error line and the rows. */
static int load(const char *text, size_t n, tsv_table *t, df_error *e)
{
    static const char *const COLS[] = {"a", "b"};
    put(text, n);
    df_error_clear(e);
    return tsv_table_read(path, COLS, 2, t, e);
}

/* A refused text: DF_EINPUT, one line, containing want. */
static void refused(const char *text, size_t n, const char *want)
{
    tsv_table t;
    df_error e;
    int rc = load(text, n, &t, &e);
    CHECK(rc == DF_EINPUT && e.code == DF_EINPUT, "'%s': rc %d, want DF_EINPUT", want, rc);
    CHECK(strstr(e.msg, want) != NULL, "message '%s' lacks '%s'", e.msg, want);
    CHECK(strstr(e.msg, path) != NULL, "message '%s' does not name the file", e.msg);
    CHECK(!strchr(e.msg, '\n'), "message '%s' is more than one line", e.msg);
    CHECK(t.v == NULL && t.nrow == 0, "a refused table holds rows");
}

int main(void)
{
    snprintf(path, sizeof path, "/tmp/dryfrac_test_tsv_%ld.tsv", (long)getpid());
    tsv_table t;
    df_error e;

    /* columns by name, in the order asked for; comments, CRLF, spaces, empty lines */
    const char ok[] = "# a comment\n# another\nb\tx\ta\n2\tfoo\t1\r\n\n4 bar  3\n";
    CHECK(load(ok, strlen(ok), &t, &e) == DF_OK, "valid table refused: %s", e.msg);
    CHECK(t.nrow == 2 && t.ncol == 2, "rows %zu cols %d", t.nrow, t.ncol);
    if (t.nrow == 2) {
        CHECK(TSV_AT(&t, 0, 0) == 1 && TSV_AT(&t, 0, 1) == 2, "row 1: %g %g", TSV_AT(&t, 0, 0), TSV_AT(&t, 0, 1));
        CHECK(TSV_AT(&t, 1, 0) == 3 && TSV_AT(&t, 1, 1) == 4, "row 2: %g %g", TSV_AT(&t, 1, 0), TSV_AT(&t, 1, 1));
    }
    tsv_table_free(&t);
    /* a last line without a newline still counts */
    CHECK(load("a\tb\n1\t2", 7, &t, &e) == DF_OK && t.nrow == 1, "last line without newline: %s", e.msg);
    tsv_table_free(&t);

    /* refusals */
    refused("", 0, "empty file");
    refused("# only a comment\n", 17, "empty file");
    refused("a\tc\n1\t2\n", 8, "no column 'b'");
    refused("a\ta\tb\n1\t2\t3\n", 12, ":1: column 'a' named twice");
    refused("a\tb\n1\n", 6, ":2: malformed row: 1 fields, expected 2");
    refused("a\tb\n1\t2\t3\n", 10, ":2: malformed row: 3 fields, expected 2");
    /* a row cut off by a run still writing the table: said so; a complete short row is not */
    refused("a\tb\n1\t2\n3", 9, ":3: malformed row: 1 fields, expected 2 (one per column of the header); it is the last line and has no line end");
    {
        tsv_table t;
        df_error e;
        CHECK(load("a\tb\n1\n", 6, &t, &e) == DF_EINPUT && !strstr(e.msg, "no line end"), "a terminated short row: %s", e.msg);
    }
    refused("a\tb\n1\tx\n", 8, ":2:2: column 'b': expected one finite number, got 'x'");
    refused("a\tb\n1\t2x\n", 9, ":2:2: column 'b': expected one finite number, got '2x'");
    refused("a\tb\nnan\t2\n", 10, ":2:1: column 'a': expected one finite number, got 'nan'");
    refused("a\tb\n1\tinf\n", 10, "got 'inf'");
    refused("a\tb\n1e999\t2\n", 12, "got '1e999'");
    refused("a\tb\n1\t2\n\0\0\n", 11, ":3: NUL byte in the line");
    refused("a\tb\n1\t\x01\n", 8, "got '\\x01'");
    {
        size_t n = TSV_LINE_MAX + 16;
        char *big = malloc(n);
        memcpy(big, "a\tb\n1\t", 6);
        memset(big + 6, '7', n - 7);
        big[n - 1] = '\n';
        refused(big, n, ":2: line longer than 4095 bytes");
        free(big);
    }
    {
        char wide[TSV_LINE_MAX];
        size_t k = 0;
        for (int c = 0; c < TSV_COLS_MAX + 1; c++)
            k += (size_t)snprintf(wide + k, sizeof wide - k, "c%d\t", c);
        wide[k - 1] = '\n';
        refused(wide, k, "expected a header line of at most 64 column names");
    }
    /* integer columns: whole numbers within bounds, refused otherwise (cast to int by the readers) */
    {
        static const char *const C2[] = {"a", "b"};
        put("a\tb\n7\t-3\n", 9);
        CHECK(tsv_table_read_ints(path, C2, 2, 0x3, &t, &e) == DF_OK && t.nrow == 1 && TSV_AT(&t, 0, 1) == -3,
              "integers: %s", e.msg);
        tsv_table_free(&t);
        const char *bad[] = {"a\tb\n7\t2.5\n", "a\tb\n7\t1e300\n", "a\tb\n7\t99999999999\n"};
        for (int i = 0; i < 3; i++) {
            put(bad[i], strlen(bad[i]));
            CHECK(tsv_table_read_ints(path, C2, 2, 0x2, &t, &e) == DF_EINPUT &&
                      strstr(e.msg, ":2:2: column 'b': expected an integer in [-1000000000, 1000000000]"),
                  "integer column '%s': %s", bad[i], e.msg);
        }
    }
    /* cannot open */
    unlink(path);
    CHECK(tsv_table_read(path, (const char *const[]){"a"}, 1, &t, &e) == DF_EINPUT && strstr(e.msg, "cannot open"),
          "missing file: %s", e.msg);

    /* the row API: integers in a range, semantic errors at a column */
    put("Z\tv\n3\t0.5\n12\t1\n", 15);
    tsv *r;
    int col[2], got;
    long Z;
    double v;
    CHECK(tsv_open(path, "--x ", &r, &e) == DF_OK, "open: %s", e.msg);
    CHECK(tsv_cols(r, (const char *const[]){"Z", "v"}, 2, col, &e) == DF_OK && col[0] == 0 && col[1] == 1, "cols");
    CHECK(tsv_next(r, &got, &e) == DF_OK && got, "row 1");
    CHECK(tsv_int(r, col[0], 0, 10, &Z, &e) == DF_OK && Z == 3, "Z = %ld", Z);
    CHECK(tsv_num(r, col[1], &v, &e) == DF_OK && v == 0.5, "v = %g", v);
    CHECK(tsv_next(r, &got, &e) == DF_OK && got, "row 2");
    CHECK(tsv_int(r, col[0], 0, 10, &Z, &e) == DF_EINPUT && strstr(e.msg, "--x ") == e.msg &&
              strstr(e.msg, ":3:1: column 'Z': expected an integer in [0, 10], got '12'"),
          "Z out of range: %s", e.msg);
    CHECK(tsv_fail(r, col[1], &e, "too %s", "big") == DF_EINPUT && strstr(e.msg, ":3:2: column 'v': too big"), "fail: %s",
          e.msg);
    CHECK(tsv_next(r, &got, &e) == DF_OK && !got, "end");
    tsv_free(r);
    unlink(path);
    CHECK_DONE("test_tsv");
}
