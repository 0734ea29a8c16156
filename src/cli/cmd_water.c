/* cmd_water.c — the 'water' command (placeholder until implemented). */
#include <stdio.h>

#include "cli.h"

int cmd_water(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "dryfrac: error: command 'water' is not implemented yet\n");
    return 1;
}
