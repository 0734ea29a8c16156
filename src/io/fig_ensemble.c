/* fig_ensemble.c — placeholder until the ensemble figures are implemented. */
#include "figures.h"

int fig_ensemble(const char *dir, int *made, df_error *e)
{
    (void)dir;
    (void)e;
    *made = 0;
    return DF_OK;
}
