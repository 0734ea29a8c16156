/* cmd_relax.c — the 'relax' command (placeholder until implemented). */
#include <stdio.h>

#include "cli.h"

int cmd_relax(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "dryfrac: error: command 'relax' is not implemented yet\n");
    return 1;
}
