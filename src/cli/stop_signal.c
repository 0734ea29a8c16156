/* stop_signal.c — the one SIGINT/SIGTERM handler of the commands that run
 * simulations: it only sets a flag, which the time loop and the ensemble
 * driver poll between steps and after each break of a cascade (then checkpoint and exit 6). A signal handler can
 * only reach file-scope state, hence the single static flag here. */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"

static volatile sig_atomic_t stop_flag = 0;

static void on_signal(int sig)
{
    (void)sig;
    stop_flag = 1;
}

volatile sig_atomic_t *cli_install_stop_handler(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    if (sigaction(SIGINT, &sa, NULL) || sigaction(SIGTERM, &sa, NULL))
        fprintf(stderr, "dryfrac: warning: SIGINT/SIGTERM not caught (%s): a stop will not write a checkpoint\n",
                strerror(errno));
    return &stop_flag;
}
