/* cmd_figures.c — the 'figures' command (placeholder until implemented). */
#include <stdio.h>

#include "cli.h"

int cmd_figures(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "dryfrac: error: command 'figures' is not implemented yet\n");
    return 1;
}
