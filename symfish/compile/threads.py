"""The threaded driver of a SIMD kernel, in C: its states in chunks on POSIX threads.

:func:`driver_source` is appended to a kernel ``void symbol(const double** in, double** out,
long lo, long hi, long n)`` (:func:`symfish.compile.simd.simd_source`) and adds

* ``void symbol_threads(const double** in, double** out, long n, long threads)`` — all ``n``
  states on up to ``threads`` threads: ``threads − 1`` detached threads started for the call,
  the caller the last; each takes the next :data:`CHUNK` states from a shared counter until none
  are left, so a thread that starts late (a sleeping core's wake-up, or a core another process
  holds) or is preempted does less of the work. The caller returns once every chunk is done,
  waiting only for the threads still inside one, not for those yet to start: they find no work
  and leave; the job lives on the heap until the last of them has left. On Linux each thread is
  bound to one of the process's allowed cores other than the caller's (left to the scheduler, a
  thread created after the cores had idled a few ms landed on the caller's own core 54–86 % of
  the time on a 2-core VM, and ran only once the caller waited), and where the affinity allows
  the caller's core alone, no thread is started. Where the affinity cannot be read the threads
  run unbound. A thread that cannot be started leaves its share to the others.
* ``long symbol_workers(long threads)`` — how many threads such a call runs on.

Each state is evaluated in the same lane and block position whatever the number of threads, so
the results do not depend on it.
"""

from __future__ import annotations

__all__ = ["CHUNK", "driver_source"]

#: states per chunk a thread takes at a time (a multiple of :data:`symfish.compile.simd.BLOCK` and
#: of every vector width: each state keeps its lane and block position whatever the thread count)
CHUNK = 1024

_DRIVER = """
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>
struct {symbol}_job {{ const double** in; double** out; long n; long next; long active; long refs; }};
static void {symbol}_leave(struct {symbol}_job* job) {{
  if (__atomic_sub_fetch(&job->refs, 1, __ATOMIC_ACQ_REL) == 0) free(job);
}}
static void {symbol}_take(struct {symbol}_job* job) {{
  for (;;) {{
    __atomic_add_fetch(&job->active, 1, __ATOMIC_SEQ_CST);
    long lo = __atomic_fetch_add(&job->next, {chunk}, __ATOMIC_SEQ_CST);
    if (lo >= job->n) {{
      __atomic_sub_fetch(&job->active, 1, __ATOMIC_RELEASE);
      return;
    }}
    {symbol}(job->in, job->out, lo, lo + {chunk} < job->n ? lo + {chunk} : job->n, job->n);
    __atomic_sub_fetch(&job->active, 1, __ATOMIC_RELEASE);
  }}
}}
static void* {symbol}_worker(void* p) {{
  {symbol}_take(p);
  {symbol}_leave(p);
  return 0;
}}
/* how many threads a call asking for ``threads`` runs on; on Linux ``*others`` the allowed cores
   but ``self`` (-1: the affinity cannot be read, the threads run unbound) */
static long {symbol}_plan(long threads, int self, int* others, void* allowed) {{
  *others = -1;
  if (threads <= 1) return 1;
#ifdef __linux__
  if (sched_getaffinity(0, sizeof(cpu_set_t), allowed) == 0) {{
    *others = 0;
    for (int c = 0; c < CPU_SETSIZE; ++c) *others += c != self && CPU_ISSET(c, (cpu_set_t*)allowed);
    if (CPU_COUNT((cpu_set_t*)allowed) <= 1) *others = 0;  /* also where sched_getcpu failed (-1) */
  }}
  if (*others == 0) return 1;  /* the caller's core alone: a thread would only take turns with it */
#else
  (void)self; (void)allowed;
#endif
  return threads;
}}
long {symbol}_workers(long threads) {{
  int others, self = -1;
#ifdef __linux__
  cpu_set_t allowed;
  self = sched_getcpu();
#else
  char allowed;
#endif
  return {symbol}_plan(threads, self, &others, &allowed);
}}
void {symbol}_threads(const double** in, double** out, long n, long threads) {{
  int others, self = -1;
#ifdef __linux__
  cpu_set_t allowed, one;
  self = sched_getcpu();
#else
  char allowed;
#endif
  threads = {symbol}_plan(threads, self, &others, &allowed);
  struct {symbol}_job* job = malloc(sizeof *job);
  if (!job) {{ {symbol}(in, out, 0, n, n); return; }}
  job->in = in; job->out = out; job->n = n; job->next = 0; job->active = 0; job->refs = threads > 1 ? threads : 1;
  pthread_attr_t attr;
  int detached = threads > 1 && pthread_attr_init(&attr) == 0;
  if (detached) pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
  for (long t = 1; t < threads; ++t) {{
    pthread_t thread;
#ifdef __linux__
    if (detached && others > 0) {{  /* thread t on the ((t - 1) mod others)-th allowed core but the caller's */
      for (int c = 0, k = (int)((t - 1) % others); c < CPU_SETSIZE; ++c)
        if (c != self && CPU_ISSET(c, &allowed) && k-- == 0) {{
          CPU_ZERO(&one);
          CPU_SET(c, &one);
          pthread_attr_setaffinity_np(&attr, sizeof one, &one);
          break;
        }}
    }}
#endif
    if (!detached || pthread_create(&thread, &attr, {symbol}_worker, job) != 0) {symbol}_leave(job);
  }}
  if (detached) pthread_attr_destroy(&attr);
  {symbol}_take(job);
  while (__atomic_load_n(&job->active, __ATOMIC_SEQ_CST) != 0) sched_yield();
  {symbol}_leave(job);
}}
"""


def driver_source(symbol: str) -> str:
    """C of ``symbol_threads`` and ``symbol_workers`` for the kernel ``symbol`` (module docstring);
    the translation unit defines ``_GNU_SOURCE`` before its first header."""
    return _DRIVER.format(symbol=symbol, chunk=CHUNK)
