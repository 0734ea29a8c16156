/* progress.h — progress on stderr with ETA: on a terminal one self-overwriting
 * line (simulated time, a caller-supplied counter such as breaks, elapsed, ETA);
 * otherwise (a batch job, nohup, a log file) one line per log interval of the
 * caller's clock (simulated hours) and a summary line at the end. */
#ifndef DF_PROGRESS_H
#define DF_PROGRESS_H

typedef struct progress {
    double t0_wall;     /* wall clock at start [s] */
    double last_print;  /* wall clock of the last print [s] */
    double frac0;       /* fraction done at start (resume) */
    int enabled;        /* live line: when stderr is a terminal or DRYFRAC_PROGRESS=1 */
    int log;            /* log lines: stderr not a terminal (and not DRYFRAC_PROGRESS=0) */
    double next_log;    /* next log point on the caller's clock */
    double log_every;   /* log interval on the caller's clock */
} progress;

/* off = 1: nothing at all. log_every: interval of the log lines (e.g. 10 h);
 * clock0: the caller's clock at the start (log lines at its next multiple). */
void progress_start(progress *pg, double frac_done, int off, double log_every, double clock0);
/* frac in [0,1]; prints at most every 0.5 s. label e.g. "t=12.3 h breaks=456". */
void progress_update(progress *pg, double frac, const char *label);
/* Log line when the caller's clock has reached the next log point (log mode only). */
void progress_log(progress *pg, double clock, double frac, const char *label);
void progress_finish(progress *pg, const char *label);
/* After progress_start: log lines instead of the live line, even on a terminal
 * (processes that share one: an ensemble's members); nothing if it was off. */
void progress_logs_only(progress *pg);

/* Monotonic wall clock in seconds. */
double progress_now(void);

#endif
