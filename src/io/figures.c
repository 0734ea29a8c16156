/* figures.c — shared figure plumbing: run gnuplot on a script in DIR/figures. */
#include "figures.h"

#include <stdio.h>
#include <stdlib.h>

int fig_run_gnuplot(const char *fig_dir, const char *name, df_error *e)
{
    char cmd[8192];
    int n = snprintf(cmd, sizeof cmd, "cd '%s' && gnuplot '%s.gp' 2> '%s.log'", fig_dir, name, name);
    if (n < 0 || (size_t)n >= sizeof cmd)
        return df_error_set(e, DF_EINPUT, "figure path too long");
    int rc = system(cmd);
    if (rc != 0)
        return df_error_set(e, DF_EIO, "gnuplot failed for %s/%s.gp (see %s.log; is gnuplot installed?)", fig_dir, name,
                            name);
    return DF_OK;
}
