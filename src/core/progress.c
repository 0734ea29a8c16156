/* progress.c — the progress line (stderr, at most twice a second). */
#include "progress.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

double progress_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void fmt_dur(double s, char *buf, size_t n)
{
    if (s < 0 || s > 1e7)
        snprintf(buf, n, "--:--");
    else if (s >= 3600)
        snprintf(buf, n, "%dh%02dm", (int)(s / 3600), (int)(s / 60) % 60);
    else
        snprintf(buf, n, "%dm%02ds", (int)(s / 60), (int)s % 60);
}

void progress_start(progress *pg, double frac_done, int off, double log_every, double clock0)
{
    const char *env = getenv("DRYFRAC_PROGRESS");
    pg->t0_wall = progress_now();
    pg->last_print = 0;
    pg->frac0 = frac_done;
    int tty = isatty(2);
    pg->enabled = !off && (env ? atoi(env) != 0 : tty);
    pg->log = !off && !pg->enabled && !tty && !(env && atoi(env) == 0) && log_every > 0;
    pg->log_every = log_every;
    pg->next_log = log_every > 0 ? (floor(clock0 / log_every + 1e-9) + 1) * log_every : 0;
}

void progress_log(progress *pg, double clock, double frac, const char *label)
{
    if (!pg->log || clock + 1e-9 < pg->next_log)
        return;
    pg->next_log = (floor(clock / pg->log_every + 1e-9) + 1) * pg->log_every;
    double el = progress_now() - pg->t0_wall, done = frac - pg->frac0;
    double eta = done > 1e-9 ? el * (1.0 - frac) / done : -1;
    char b1[32], b2[32];
    fmt_dur(el, b1, sizeof b1);
    fmt_dur(eta, b2, sizeof b2);
    fprintf(stderr, "dryfrac: %s wall %s ETA %s\n", label, b1, b2);
    fflush(stderr);
}

void progress_logs_only(progress *pg)
{
    if (pg->enabled) {
        pg->enabled = 0;
        pg->log = pg->log_every > 0;
    }
}

void progress_update(progress *pg, double frac, const char *label)
{
    if (!pg->enabled)
        return;
    double now = progress_now();
    if (now - pg->last_print < 0.5)
        return;
    pg->last_print = now;
    double el = now - pg->t0_wall, done = frac - pg->frac0;
    double eta = done > 1e-9 ? el * (1.0 - frac) / done : -1;
    char b1[32], b2[32];
    fmt_dur(el, b1, sizeof b1);
    fmt_dur(eta, b2, sizeof b2);
    fprintf(stderr, "\r%5.1f%% %s elapsed %s ETA %s   ", 100.0 * frac, label, b1, b2);
    fflush(stderr);
}

void progress_finish(progress *pg, const char *label)
{
    if (!pg->enabled && !pg->log)
        return;
    char b1[32];
    fmt_dur(progress_now() - pg->t0_wall, b1, sizeof b1);
    if (pg->enabled)
        fprintf(stderr, "\r100.0%% %s elapsed %s            \n", label, b1);
    else
        fprintf(stderr, "dryfrac: finished: %s wall %s\n", label, b1);
}
