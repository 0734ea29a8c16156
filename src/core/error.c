/* error.c — the error record: formatting of one-line messages. */
#include "error.h"

#include <stdarg.h>
#include <stdio.h>

int df_error_set(df_error *e, int code, const char *fmt, ...)
{
    if (e) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(e->msg, sizeof e->msg, fmt, ap);
        va_end(ap);
        e->code = code;
    }
    return code;
}

void df_error_clear(df_error *e)
{
    if (e) {
        e->code = DF_OK;
        e->msg[0] = '\0';
    }
}
