/* cmd_train.c: `veggie train DATA -o RUN`: the training stage (pipeline/train_run.h) from the
 * command line. `--resume RUN` reads RUN/config.json first as the defaults (options given on the
 * command line still win), then RUN/checkpoint.bin, and goes on from the saved step.
 */
#include <stdio.h>
#include <string.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "core/progress.h"
#include "core/units.h"
#include "pipeline/train_run.h"

static const vw_opt_group groups[] = {VW_OPT_GROUP(vw_run_train_opts, 0)};

static void print_result(const vw_run_train_result *r, const char *run) {
    if (!r->finished) {
        printf("stopped after step %ld of %d; checkpoint in %s\n", r->step, r->iterations, run);
        return;
    }
    char dur[32];
    vw_format_duration(dur, sizeof dur, r->seconds);
    printf("trained %ld steps in %s (%.1f ms/step), %d Gaussians", r->step, dur,
           r->seconds * 1000.0 / (double)(r->step > 0 ? r->step : 1), r->n_gaussians);
    if (r->n_eval > 0) printf("; held-out PSNR %.2f dB, SSIM %.4f over %d views", r->psnr, r->ssim, r->n_eval);
    printf("; wrote %s/\n", run);
}

int vw_cmd_train(int argc, char **argv) {
    const vw_cmd_spec spec = {
        "train",
        "DATA -o RUN [options]",
        "Train a Gaussian splat with the veggie regularizer on a posed scene (transforms.json or COLMAP).",
        groups,
        1,
        1,
        1};
    vw_run_train_options o, defaults;
    vw_run_train_defaults(&o);
    defaults = o;
    vw_run_config cfg = {0};
    vw_error err;
    const char *resume = vw_args_peek(argc, argv, "resume");
    if (resume && vw_run_train_resume_options(&o, &cfg, resume, &err) != VW_OK) return vw_cli_fail("train", err.msg);
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &o, &defaults, argc, argv);
    double bytes;
    if (rc == 0 && !o.run && !o.resume) {
        fprintf(stderr, "veggie train: -o RUN is required\nusage: veggie train %s\n", spec.usage);
        rc = 2;
    } else if (rc == 0 && o.max_memory && vw_parse_size(&bytes, o.max_memory, &err) != VW_OK) {
        fprintf(stderr, "veggie train: --max-memory: %s\n", err.msg);
        rc = 2;
    }
    if (rc) {
        vw_run_config_free(&cfg);
        return rc == 1 ? 0 : rc;
    }
    o.data = args.positional[0];
    o.log = stderr;
    o.interrupt = vw_cli_catch_interrupts();
    vw_run_train_result res;
    vw_status s = vw_run_train(&res, &o, &err);
    vw_cli_release_interrupts();
    const char *run = o.run ? o.run : o.resume;
    if (s == VW_ERR_INTERRUPTED)
        fprintf(stderr, "veggie train: %s; go on with: veggie train %s --resume %s\n", err.msg, o.data, run);
    else if (s != VW_OK)
        vw_cli_fail("train", err.msg);
    else
        print_result(&res, run);
    vw_run_config_free(&cfg);
    return s == VW_OK ? 0 : s == VW_ERR_INTERRUPTED ? 130 : 1;
}
