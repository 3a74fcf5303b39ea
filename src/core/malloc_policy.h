/* malloc_policy.h: how the process's allocator hands large blocks back.
 *
 * glibc serves a block above its mmap threshold (128 KiB at start) with its own mapping, returned
 * to the system on free; but each such free raises the threshold to that block's size (up to
 * 32 MiB), so later blocks of image and parameter size come from the heap, whose freed middle is
 * never returned. Loading the fox's photos (decode at full size, downscale, free) then left 38 MB
 * resident that nothing reused, and each densification's remap left the old arrays' pages behind
 * (RSS grew 11 MB at a constant Gaussian count). Fixing the threshold keeps large blocks mapped
 * and returned on free.
 */
#ifndef VW_MALLOC_POLICY_H
#define VW_MALLOC_POLICY_H

/* Large blocks (at least VW_MMAP_THRESHOLD bytes) mapped on their own and returned on free;
 * call once at program start, before the first large allocation. No effect outside glibc. */
#define VW_MMAP_THRESHOLD (256 * 1024)
void vw_malloc_policy(void);

#endif
