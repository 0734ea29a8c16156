/* checkpoint.c — placeholder: checkpoints are not written yet. */
#include "checkpoint.h"

int ckpt_write(const struct sim *s, df_error *e)
{
    (void)s;
    (void)e;
    return DF_OK;
}
