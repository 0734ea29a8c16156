/* error.h — status codes and the error record every fallible call fills.
 * Convention (SUNDIALS/PETSc style): functions return DF_OK or a DF_E* code and,
 * on failure, leave one human-readable line in a caller-owned df_error. */
#ifndef DF_ERROR_H
#define DF_ERROR_H

#include <stddef.h>

enum {
    DF_OK = 0,
    DF_EINPUT = 2,   /* bad user input: exit status 2, nothing written */
    DF_EIO = 3,      /* file system failure */
    DF_ENUM = 4,     /* numerical failure (solver did not converge, NaN) */
    DF_EMEM = 5,     /* allocation failure */
    DF_EINTR = 6     /* interrupted by a signal after a clean checkpoint */
};

typedef struct df_error {
    int code;
    char msg[1024];
} df_error;

/* Record an error (printf-style) and return its code, so callers can write
 * `return df_error_set(e, DF_EINPUT, "...")`. A NULL e is allowed. */
int df_error_set(df_error *e, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Clear an error record. */
void df_error_clear(df_error *e);

#endif
