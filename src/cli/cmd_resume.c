/* cmd_resume.c — the 'resume' command (placeholder until implemented). */
#include <stdio.h>

#include "cli.h"

int cmd_resume(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "dryfrac: error: command 'resume' is not implemented yet\n");
    return 1;
}
