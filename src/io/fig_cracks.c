/* fig_cracks.c — placeholder until the cracks figures are implemented. */
#include "figures.h"

int fig_cracks(const char *dir, int *made, df_error *e)
{
    (void)dir;
    (void)e;
    *made = 0;
    return DF_OK;
}
