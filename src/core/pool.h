/* pool.h: a fixed pool of worker threads that sleep when idle (no spinning).
 *
 * Why not OpenMP: libgomp's default wait policy spins, and on a shared 2-core machine a spinning
 * trainer slowed 10x whenever another process held a core (docs/benchmarks.md); its policy is read from the
 * environment before main() runs, so a program cannot reliably set it for itself.
 *
 * vw_pool_run(pool, n_tasks, fn, ctx) calls fn(ctx, task, thread) once for each task in
 * [0, n_tasks), spread over the threads (the caller is thread 0), and returns when all are done.
 * Tasks are handed out in order from an atomic counter. For reproducible results, reduce per TASK
 * (each task writes its own slot, then sum the slots in task order), never per thread: which
 * thread runs a task depends on timing.
 */
#ifndef VW_POOL_H
#define VW_POOL_H

typedef struct vw_pool vw_pool;

typedef void (*vw_task_fn)(void *ctx, int task, int thread);

/* n_threads: total threads including the caller; 0 means the number of online CPUs.
 * Returns NULL when threads cannot be created. */
vw_pool *vw_pool_new(int n_threads);
void vw_pool_free(vw_pool *pool);
int vw_pool_threads(const vw_pool *pool);

/* pool may be NULL: then the tasks run serially on the caller. Not reentrant: fn must not call
 * vw_pool_run on the same pool. */
void vw_pool_run(vw_pool *pool, int n_tasks, vw_task_fn fn, void *ctx);

/* Online CPU count (at least 1). */
int vw_cpu_count(void);

#endif
