/* Bounded memory of `veggie train` (the binary, via VW_VEGGIE) on a demo dataset made here without
 * points (so --init-random sets the Gaussian count, and with it the memory):
 *   - under `ulimit -v` too small for the Gaussians, it fails cleanly: exit 1, one message naming
 *     the problem, no signal, no output left in the run folder;
 *   - under a limit that fits, the same command succeeds;
 *   - --max-memory below what the images need refuses before loading them, naming the size needed
 *     and a downscale that fits; --max-memory above caps the densifier's Gaussian count. */
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "core/fileio.h"
#include "core/pool.h"
#include "demo/dataset.h"
#include "vw_test.h"

static const char *g_veggie;
static char g_data[4096], g_root[1024]; /* g_root: a temporary folder; room for the names below it */

/* Runs `sh -c "ulimit -v KB; exec veggie train DATA -o RUN ARGS"` (kb 0: no ulimit), stdout and
 * stderr to log. Returns the exit status, or 128 + signal. */
static int train(long kb, const char *run, const char *args, const char *log) {
    char cmd[16384];
    char lim[64] = "";
    if (kb > 0) snprintf(lim, sizeof lim, "ulimit -v %ld; ", kb);
    snprintf(cmd, sizeof cmd, "sh -c '%sexec \"%s\" train \"%s\" -o \"%s\" -j 2 --no-eval-images %s' >\"%s\" 2>&1", lim,
             g_veggie, g_data, run, args, log);
    int st = system(cmd);
    if (st == -1 || !WIFEXITED(st)) return -1;
    return WEXITSTATUS(st); /* sh reports a signalled child as 128 + signal */
}

static int count_in(const char *text, const char *needle) {
    int n = 0;
    for (const char *p = text; p && (p = strstr(p, needle)); p++)
        n++;
    return n;
}

/* No half-finished results: none of the files a run writes, no temporaries. */
static void check_no_outputs(const char *run) {
    const char *files[] = {"checkpoint.bin", "splat.ply", "eval.json", "metrics.csv"};
    char path[4200];
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(path, sizeof path, "%s/%s", run, files[i]);
        if (vw_path_is_file(path))
            vw_test_fail(__FILE__, __LINE__, "%s was written", path);
        else
            vw_test_passed_checks++;
    }
    char cmd[4300];
    snprintf(cmd, sizeof cmd, "ls '%s' 2>/dev/null | grep -q '\\.tmp\\.'", run);
    VW_CHECK(system(cmd) != 0);
}

/* A message is one line of the log naming the command (the image loader's progress lines aside). */
static int count_messages(const char *text) {
    return count_in(text, "veggie train:");
}

#define RANDOM_ARGS "-n 3 --init-random 400000 --no-veggie"

static void test_ulimit_too_small_fails_cleanly(void) {
    char run[4096], log[4200];
    snprintf(run, sizeof run, "%s/small", g_root);
    snprintf(log, sizeof log, "%s/small.log", g_root);
    /* 400k Gaussians need ~1 GB by the estimate (the parameters and moments alone ~280 MB); the
     * program maps ~100 MB of address space before it allocates any */
    int st = train(250 * 1024, run, RANDOM_ARGS, log);
    char *text = vw_test_read(log);
    VW_REQUIRE(text);
    printf("  ulimit -v 250 MB: exit %d: %s", st, strstr(text, "veggie train:") ? strstr(text, "veggie train:") : text);
    VW_CHECK_INT(st, 1);
    VW_CHECK_INT(count_messages(text), 1);
    VW_CHECK(strstr(text, "allocate") || strstr(text, "memory"));
    VW_CHECK(!strstr(text, "Segmentation") && !strstr(text, "Abort") && !strstr(text, "core dumped"));
    free(text);
    check_no_outputs(run);
}

static void test_ulimit_that_fits_succeeds(void) {
    char run[4096], log[4200], path[4200];
    snprintf(run, sizeof run, "%s/fits", g_root);
    snprintf(log, sizeof log, "%s/fits.log", g_root);
    int st = train(3L * 1024 * 1024, run, RANDOM_ARGS, log);
    char *text = vw_test_read(log);
    VW_REQUIRE(text);
    const char *peak = strstr(text, "peak resident");
    printf("  ulimit -v 3 GB: exit %d; %.*s\n", st, peak ? (int)strcspn(peak, "\n") : 0, peak ? peak : "");
    VW_CHECK_INT(st, 0);
    VW_CHECK(peak != NULL);
    free(text);
    snprintf(path, sizeof path, "%s/splat.ply", run);
    VW_CHECK(vw_path_is_file(path));
}

static void test_max_memory_refuses_images(void) {
    char run[4096], log[4200];
    snprintf(run, sizeof run, "%s/refused", g_root);
    snprintf(log, sizeof log, "%s/refused.log", g_root);
    int st = train(0, run, "-n 3 --max-memory 20M", log);
    char *text = vw_test_read(log);
    VW_REQUIRE(text);
    printf("  --max-memory 20M: exit %d: %s", st, text);
    VW_CHECK_INT(st, 1);
    VW_CHECK_INT(count_messages(text), 1);
    VW_CHECK(strstr(text, "before any Gaussian") && strstr(text, "--max-memory 20 MiB"));
    VW_CHECK(!strstr(text, "loading")); /* refused before reading a single image */
    free(text);
    VW_CHECK(!vw_path_is_dir(run));
    /* not a size: a usage error */
    VW_CHECK_INT(train(0, run, "-n 3 --max-memory lots", log), 2);
}

static void test_max_memory_caps_gaussians(void) {
    char run[4096], log[4200];
    snprintf(run, sizeof run, "%s/capped", g_root);
    snprintf(log, sizeof log, "%s/capped.log", g_root);
    /* 2000 initial Gaussians that densify fast, capped by 45 MiB (32 MiB of it is the base) */
    int st = train(0, run,
                   "-n 300 --init-random 2000 --densify-from 20 --densify-every 20 --densify-grad 0.00002 "
                   "--prune-opacity -1 --max-memory 45M",
                   log);
    char *text = vw_test_read(log);
    VW_REQUIRE(text);
    VW_CHECK_INT(st, 0);
    const char *cap = strstr(text, "caps the Gaussian count at ");
    VW_REQUIRE(cap);
    long n_cap = strtol(cap + strlen("caps the Gaussian count at "), NULL, 10);
    const char *most = strstr(text, "most Gaussians reached (");
    VW_REQUIRE(most);
    long n_most = strtol(most + strlen("most Gaussians reached ("), NULL, 10);
    printf("  --max-memory 45M: cap %ld Gaussians, the most reached %ld\n", n_cap, n_most);
    VW_CHECK(n_cap > 2000 && n_cap < 10000);
    VW_CHECK(n_most <= n_cap);
    VW_CHECK(n_most > 2000); /* it did densify, up to the cap */
    free(text);
}

int main(void) {
    g_veggie = getenv("VW_VEGGIE");
    if (!g_veggie) {
        printf("VW_VEGGIE is not set: run through ctest\n");
        return 1;
    }
    const char *root = vw_test_tmpdir("test_memory_limit");
    if (!root) return 1;
    if (snprintf(g_root, sizeof g_root, "%s", root) >= (int)sizeof g_root) {
        printf("%s: temporary folder path too long\n", root);
        return 1;
    }
    snprintf(g_data, sizeof g_data, "%s/sheep", g_root);
    vw_demo_dataset_options o = {.n_train = 8, .n_test = 2, .size = 64, .spp = 2, .detail = 8, .n_points = -1};
    vw_pool *pool = vw_pool_new(2);
    vw_error err;
    if (!pool || vw_demo_make_dataset(g_data, &o, pool, &err) != VW_OK) {
        printf("cannot make the dataset\n");
        return 1;
    }
    vw_pool_free(pool);
    VW_RUN(test_ulimit_too_small_fails_cleanly);
    VW_RUN(test_ulimit_that_fits_succeeds);
    VW_RUN(test_max_memory_refuses_images);
    VW_RUN(test_max_memory_caps_gaussians);
    return vw_test_finish();
}
