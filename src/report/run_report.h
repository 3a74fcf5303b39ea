/* run_report.h: RUN/report.html, the page a person opens after a run, plus its figures as PNGs.
 *
 * Built from whatever the run folder holds, so `veggie train`, `veggie render`, `veggie eval` and
 * `veggie demo` all write the same report and it grows as stages are added:
 *   config.json         options (the table at the end) and the dataset
 *   metrics.csv         -> figures/loss.png, figures/psnr.png, figures/counts.png (paper Figure 3)
 *   eval.json           the splat's PSNR/SSIM per held-out view; its history joins psnr.png
 *   veggie_eval.json    the Veggie World against the photos (silhouette IoU, SSIM, PSNR)
 *   splat.ply           the final distribution table and figures/d_hist.png (histogram of D)
 *   render/compare/NAME.png photo | splat | Veggie World, three across
 *   render/turntable.gif
 *   eval/NAME.png          photo | render | error of the held-out views
 *   timings.json        seconds per stage
 * Missing pieces are left out with a note, never an error: only an unreadable run folder fails.
 */
#ifndef VW_RUN_REPORT_H
#define VW_RUN_REPORT_H

#include "core/status.h"

/* Writes run_dir/report.html and run_dir/figures/. */
vw_status vw_run_report_write(const char *run_dir, vw_error *err);

/* Adds (or replaces) one stage's time in run_dir/timings.json. */
vw_status vw_run_timing_add(const char *run_dir, const char *stage, double seconds, vw_error *err);

#endif
