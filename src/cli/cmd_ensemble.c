/* cmd_ensemble.c — the 'ensemble' command (placeholder until implemented). */
#include <stdio.h>

#include "cli.h"

int cmd_ensemble(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "dryfrac: error: command 'ensemble' is not implemented yet\n");
    return 1;
}
