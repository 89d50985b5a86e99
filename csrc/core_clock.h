/* The clock and the Ctrl-C check of every long loop in the compiled core.
 *
 * A call gets a deadline and a poll function (the Python side's signal check); each loop that can
 * run long calls clock_stop at a bounded interval (a few hundred microseconds of work at most), so
 * that a call returns within its time limit and a Ctrl-C stops it within milliseconds.  Once
 * stopped, clock_stop keeps answering 1 without looking again (why: in `stopped`).
 */
#ifndef CORE_CLOCK_H
#define CORE_CLOCK_H

#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200112L /* clock_gettime and pthreads under -std=c99 */
#endif

#ifdef _WIN32
#include <windows.h>
static inline double now_s(void)
{
    LARGE_INTEGER count, frequency;
    QueryPerformanceCounter(&count);
    QueryPerformanceFrequency(&frequency);
    return (double)count.QuadPart / (double)frequency.QuadPart;
}
#else
#include <time.h>
static inline double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
#endif

/* why a call stopped; the same numbers as the lattice statuses LA_TIMEOUT and LA_INTERRUPTED */
enum { CLOCK_RUNNING = 0, CLOCK_TIMEOUT = 1, CLOCK_INTERRUPTED = -2 };

typedef struct {
    double deadline;          /* now_s() value after which the call stops */
    int (*poll)(void *);      /* nonzero: stop at once (a pending Ctrl-C); may be NULL */
    void *poll_arg;
    int stopped;              /* CLOCK_RUNNING, or why the call stopped */
} core_clock;

static inline core_clock clock_for(double time_left_s, int (*poll)(void *), void *poll_arg)
{
    core_clock c = {now_s() + time_left_s, poll, poll_arg, CLOCK_RUNNING};
    return c;
}

/* 1 when the call must stop (poll first, then the clock), else 0 */
static inline int clock_stop(core_clock *c)
{
    if (c->stopped)
        return 1;
    if (c->poll && c->poll(c->poll_arg))
        c->stopped = CLOCK_INTERRUPTED;
    else if (now_s() > c->deadline)
        c->stopped = CLOCK_TIMEOUT;
    return c->stopped != CLOCK_RUNNING;
}

/* clock_stop every `every`-th time this is called with the same counter (a power of two) */
static inline int clock_every(core_clock *c, unsigned long long *counter, unsigned long long every)
{
    if (c->stopped)
        return 1;
    return (++*counter & (every - 1)) == 0 && clock_stop(c);
}

#endif
