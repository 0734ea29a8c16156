/* cmd_run.c — the 'run' command (placeholder until implemented). */
#include <stdio.h>

#include "cli.h"

int cmd_run(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "dryfrac: error: command 'run' is not implemented yet\n");
    return 1;
}
