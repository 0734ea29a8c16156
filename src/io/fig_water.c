/* fig_water.c — placeholder until the water figures are implemented. */
#include "figures.h"

int fig_water(const char *dir, int *made, df_error *e)
{
    (void)dir;
    (void)e;
    *made = 0;
    return DF_OK;
}
