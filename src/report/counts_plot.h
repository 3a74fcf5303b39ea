/* counts_plot.h: the per-vegetable count curves against training steps (the paper's Figure 3),
 * read from a run's metrics.csv and drawn with core/plot.h.
 *
 * metrics.csv: a header row of column names, then one row of numbers per logging step. The x axis
 * is the column "step" (else the first column); one curve per column named count_<vegetable>.
 * Other columns (max_share, mean_d, frac_fit, loss, ...) are ignored here.
 */
#ifndef VW_COUNTS_PLOT_H
#define VW_COUNTS_PLOT_H

#include "core/status.h"

/* Writes png_path (atomically). Fails naming csv_path when it cannot be read, has no count_
 * columns, or a row has the wrong number of fields or a field that is not a number. */
vw_status vw_counts_plot(const char *png_path, const char *csv_path, const char *title, vw_error *err);

#endif
