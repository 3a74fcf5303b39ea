/* Tests of src/core: status messages, atomic files, paths, the thread pool, the Gaussian block,
 * the progress bar's last line. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/gaussians.h"
#include "core/pool.h"
#include "core/progress.h"
#include "core/units.h"
#include "vw_test.h"

static void test_error_message_names_file(void) {
    vw_error err;
    vw_status s = vw_error_set(&err, VW_ERR_FORMAT, "a/b.json", "frame %d: bad", 3);
    VW_CHECK_INT(s, VW_ERR_FORMAT);
    VW_CHECK_STR(err.msg, "a/b.json: frame 3: bad");
    vw_error_prefix(&err, "outer");
    VW_CHECK_STR(err.msg, "outer: a/b.json: frame 3: bad");
}

static void test_atomic_write_and_read(void) {
    const char *dir = vw_test_tmpdir("test_core/atomic");
    VW_REQUIRE(dir);
    char path[4096];
    vw_path_join(path, sizeof path, dir, "x.txt", NULL);
    vw_error err;
    VW_REQUIRE_OK(vw_write_file(path, "hello", 5, &err), &err);
    char *data;
    size_t n;
    VW_REQUIRE_OK(vw_read_file(&data, &n, path, 0, &err), &err);
    VW_CHECK_INT(n, 5);
    VW_CHECK_STR(data, "hello");
    free(data);
    /* An aborted write leaves the old file and no temporary. */
    vw_atomic_file f;
    VW_REQUIRE_OK(vw_atomic_open(&f, path, &err), &err);
    fputs("half", f.fp);
    vw_atomic_abort(&f);
    VW_REQUIRE_OK(vw_read_file(&data, &n, path, 0, &err), &err);
    VW_CHECK_STR(data, "hello");
    free(data);
    VW_CHECK(!vw_path_is_file(f.tmp_path));
    /* A directory is not a file. */
    VW_CHECK_FAILS(vw_read_file(&data, &n, dir, 0, &err), &err, VW_ERR_IO, "is a directory");
    VW_CHECK_FAILS(vw_write_file(dir, "x", 1, &err), &err, VW_ERR_IO, "is a directory");
}

static void test_paths(void) {
    char out[64];
    vw_path_join(out, sizeof out, "a", "b.png", NULL);
    VW_CHECK_STR(out, "a/b.png");
    vw_path_join(out, sizeof out, "a/", "b.png", NULL);
    VW_CHECK_STR(out, "a/b.png");
    vw_path_join(out, sizeof out, "a", "/abs", NULL);
    VW_CHECK_STR(out, "/abs");
    vw_path_dirname(out, sizeof out, "x/y/z.json", NULL);
    VW_CHECK_STR(out, "x/y");
    vw_path_dirname(out, sizeof out, "z.json", NULL);
    VW_CHECK_STR(out, ".");
    VW_CHECK(vw_path_has_ext("a/b.PNG", "png"));
    VW_CHECK(!vw_path_has_ext("a.d/b", "d/b"));
    vw_path_dirname(out, sizeof out, "/z.json", NULL);
    VW_CHECK_STR(out, "/");
    /* Too long: a clear error naming the path, and no half path left in out. */
    vw_error err;
    VW_CHECK_FAILS(vw_path_join(out, 8, "abc", "defghij", &err), &err, VW_ERR_ARG,
                   "abc: path to defghij is 11 bytes, more than the 7 allowed");
    VW_CHECK_STR(out, "");
    VW_CHECK_INT(vw_path_join(out, 8, "abc", "def", NULL), VW_OK); /* "abc/def" fits exactly */
    VW_CHECK_STR(out, "abc/def");
    VW_CHECK_FAILS(vw_path_dirname(out, 4, "abcd/e.json", &err), &err, VW_ERR_ARG,
                   "abcd/e.json: folder part is 4 bytes, more than the 3 allowed");
    VW_CHECK_STR(out, "");
    VW_CHECK_INT(vw_path_dirname(out, 4, "abc/e.json", NULL), VW_OK);
    VW_CHECK_STR(out, "abc");
}

/* A path longer than VW_PATH_MAX: every file helper refuses it with its length, none truncates. */
static void test_long_paths(void) {
    static char long_path[5001];
    memset(long_path, 'a', 5000);
    long_path[0] = '/';
    vw_error err;
    VW_CHECK_FAILS(vw_write_file(long_path, "x", 1, &err), &err, VW_ERR_ARG,
                   "path is 5000 bytes, more than the 4095 allowed");
    VW_CHECK_FAILS(vw_mkdir_p(long_path, &err), &err, VW_ERR_ARG, "path is 5000 bytes, more than the 4095 allowed");
    VW_CHECK_FAILS(vw_path_check_creatable(long_path, &err), &err, VW_ERR_ARG,
                   "path is 5000 bytes, more than the 4095 allowed");
    char out[VW_PATH_MAX];
    VW_CHECK_FAILS(vw_path_join(out, sizeof out, "dir", long_path + 1, &err), &err, VW_ERR_ARG, "dir: path to aaaa");
    /* Such a path is shown by its two ends, so the message still says what is wrong. */
    VW_CHECK_FAILS(vw_mkdir_p(long_path, &err), &err, VW_ERR_ARG, "aaa...aaa");
    VW_CHECK(strncmp(err.msg, long_path, 240) == 0 && strncmp(err.msg + 240, "...", 3) == 0);
    VW_CHECK_STR(err.msg + 243 + 120, ": path is 5000 bytes, more than the 4095 allowed");
    VW_CHECK_FAILS(vw_path_join(out, sizeof out, NULL, long_path, &err), &err, VW_ERR_ARG, "aaa...aaa");
    VW_CHECK(strncmp(err.msg, "path to /aaa", 12) == 0);
    VW_CHECK_STR(err.msg + strlen("path to ") + 120 + 3 + 60, " is 5000 bytes, more than the 4095 allowed");
    /* A prefix that does not fit cuts the message at the buffer's end. */
    vw_error_set(&err, VW_ERR_IO, NULL, "tail");
    vw_error_prefix(&err, long_path);
    VW_CHECK_INT(strlen(err.msg), VW_ERROR_MSG_SIZE - 1);
    VW_CHECK(strncmp(err.msg, long_path, VW_ERROR_MSG_SIZE - 1) == 0);
}

typedef struct sum_ctx {
    long partial[64];
} sum_ctx;

static void sum_task(void *p, int task, int thread) {
    sum_ctx *c = p;
    long s = 0;
    for (int i = task * 1000; i < (task + 1) * 1000; i++)
        s += i;
    c->partial[task] = s;
}

static void test_pool_runs_every_task_once(void) {
    for (int threads = 1; threads <= 4; threads++) {
        vw_pool *pool = vw_pool_new(threads);
        VW_REQUIRE(pool);
        VW_CHECK_INT(vw_pool_threads(pool), threads);
        for (int rep = 0; rep < 50; rep++) {
            sum_ctx c = {{0}};
            vw_pool_run(pool, 64, sum_task, &c);
            long total = 0;
            for (int t = 0; t < 64; t++)
                total += c.partial[t];
            if (total != 64000L * 63999L / 2) VW_CHECK_INT(total, 64000L * 63999L / 2);
        }
        vw_pool_free(pool);
    }
    vw_pool_run(NULL, 3, sum_task, &(sum_ctx){{0}}); /* NULL pool: serial */
    VW_CHECK(vw_cpu_count() >= 1);
}

/* Each task counts its own runs; a context lives on the stack of one run only, so a worker that
 * ran a task of a finished run (a stale context) would show up as a count off by one. */
typedef struct count_ctx {
    int runs[97];
    int bad_thread;
    int n_threads;
} count_ctx;

static void count_task(void *p, int task, int thread) {
    count_ctx *c = p;
    c->runs[task]++;
    if (thread < 0 || thread >= c->n_threads) c->bad_thread = 1;
}

/* Many short runs back to back, of 2 to 97 tasks: a run returns only when each of its tasks ran
 * exactly once, whether or not a worker woke in time to take part. */
static void test_pool_short_runs_back_to_back(void) {
    for (int threads = 2; threads <= 3; threads++) {
        vw_pool *pool = vw_pool_new(threads);
        VW_REQUIRE(pool);
        int wrong = 0;
        for (int rep = 0; rep < 20000; rep++) {
            count_ctx c = {.n_threads = threads};
            int n = 2 + rep % 96;
            vw_pool_run(pool, n, count_task, &c);
            for (int t = 0; t < 97; t++)
                wrong += c.runs[t] != (t < n) || c.bad_thread;
        }
        VW_CHECK_INT(wrong, 0);
        vw_pool_free(pool);
    }
}

/* In place (room enough): kept rows move down, the others come through the buffer, dropped rows
 * end up zero; with copy widths, the floats not copied keep the destination row's. */
static void test_gaussians_remap_in_place(void) {
    vw_error err;
    vw_gaussians g;
    VW_REQUIRE_OK(vw_gaussians_init(&g, 6, 10, &err), &err);
    for (int i = 0; i < 6; i++)
        for (int k = 0; k < VW_G_COUNT; k++)
            for (int c = 0; c < vw_group_width[k]; c++)
                g.group[k][i * vw_group_width[k] + c] = (float)(100 * k + 10 * i + c % 10);
    float *block = g.block;
    int idx[7] = {0, 2, 3, 5, 1, 1, 4};
    VW_REQUIRE_OK(vw_gaussians_remap(&g, idx, 7, &err), &err);
    VW_CHECK(g.block == block && g.n == 7);
    int bad = 0;
    for (int i = 0; i < 7; i++)
        for (int k = 0; k < VW_G_COUNT; k++)
            for (int c = 0; c < vw_group_width[k]; c++)
                bad += g.group[k][i * vw_group_width[k] + c] != (float)(100 * k + 10 * idx[i] + c % 10);
    VW_CHECK_INT(bad, 0);
    int keep[2] = {6, 3}; /* each row reads from a later one: both move in place */
    VW_REQUIRE_OK(vw_gaussians_remap(&g, keep, 2, &err), &err);
    VW_CHECK_NEAR(vw_means(&g)[0], 10 * idx[6], 0);
    VW_CHECK_NEAR(vw_means(&g)[3], 10 * idx[3], 0);
    for (int i = 2; i < 7; i++)
        bad += vw_sh_rest(&g)[45 * i + 7] != 0.0f || vw_opacity(&g)[i] != 0.0f;
    VW_CHECK_INT(bad, 0);
    size_t cw[VW_G_COUNT] = {3, 0, 0, 0, 0, 6};
    vw_sh_rest(&g)[45 * 1 + 20] = -1.0f;
    int swap[2] = {1, 0};
    VW_REQUIRE_OK(vw_gaussians_remap_columns(&g, swap, 2, cw, &err), &err);
    VW_CHECK_NEAR(vw_means(&g)[0], 10 * idx[3], 0);
    VW_CHECK_NEAR(vw_sh_rest(&g)[45 * 1 + 5], 500 + 10 * idx[6] + 5, 0);
    VW_CHECK_NEAR(vw_sh_rest(&g)[45 * 1 + 20], -1, 0); /* not copied: the destination's own */
    VW_CHECK_NEAR(vw_opacity(&g)[0], 300 + 10 * idx[6], 0);
    /* a row past the count gets zeros where nothing is copied, whatever it held */
    vw_log_scales(&g)[3 * 2] = 7.0f;
    int grow[3] = {0, 1, 0};
    VW_REQUIRE_OK(vw_gaussians_remap_columns(&g, grow, 3, cw, &err), &err);
    VW_CHECK_NEAR(vw_means(&g)[3 * 2], vw_means(&g)[0], 0);
    VW_CHECK_NEAR(vw_log_scales(&g)[3 * 2], 0, 0);
    vw_gaussians_free(&g);
}

static void test_gaussians_remap(void) {
    vw_error err;
    vw_gaussians g;
    VW_REQUIRE_OK(vw_gaussians_init(&g, 4, 4, &err), &err);
    VW_CHECK_INT(vw_gaussians_stride(), 59);
    for (int i = 0; i < 4; i++) {
        vw_means(&g)[3 * i] = (float)i;
        vw_sh_rest(&g)[45 * i + 44] = 10.0f + (float)i;
    }
    int idx[6] = {3, 0, 0, 2, 1, 1};
    VW_REQUIRE_OK(vw_gaussians_remap(&g, idx, 6, &err), &err);
    VW_CHECK_INT(g.n, 6);
    VW_CHECK(g.capacity >= 6);
    for (int i = 0; i < 6; i++) {
        VW_CHECK_NEAR(vw_means(&g)[3 * i], idx[i], 0);
        VW_CHECK_NEAR(vw_sh_rest(&g)[45 * i + 44], 10 + idx[i], 0);
    }
    VW_REQUIRE_OK(vw_gaussians_reserve(&g, 100, &err), &err);
    VW_CHECK_NEAR(vw_sh_rest(&g)[45 * 5 + 44], 11, 0);
    /* copies into and from empty (zeroed) sets */
    vw_gaussians empty, dst;
    memset(&empty, 0, sizeof empty);
    memset(&dst, 0, sizeof dst);
    VW_REQUIRE_OK(vw_gaussians_copy(&dst, &empty, &err), &err);
    VW_CHECK_INT(dst.n, 0);
    VW_REQUIRE_OK(vw_gaussians_copy(&dst, &g, &err), &err);
    VW_CHECK_INT(dst.n, 6);
    VW_CHECK_NEAR(vw_sh_rest(&dst)[45 * 5 + 44], 11, 0);
    vw_gaussians_free(&dst);
    vw_gaussians_free(&g);
}

/* What the bar printed to a stream that is no terminal (one plain line at the end). */
static void read_back(char *buf, size_t size, FILE *f) {
    rewind(f);
    size_t n = fread(buf, 1, size - 1, f);
    buf[n] = 0;
}

/* The end line says the step reached: an interrupted bar its step, not the total; a finished one
 * the total; a resumed one counts only its own steps in the rate. */
static void test_progress_end_line(void) {
    char buf[512];
    FILE *f = tmpfile();
    VW_REQUIRE(f != NULL);
    vw_progress p;
    vw_progress_begin(&p, f, "train", 600, "it");
    vw_progress_update(&p, 109, NULL); /* no line: a plain one every 10 s */
    vw_progress_stop(&p, 109, "interrupted");
    read_back(buf, sizeof buf, f);
    VW_CHECK(strncmp(buf, "train 109/600 ", 14) == 0);
    VW_CHECK(strstr(buf, "interrupted\n") != NULL && strstr(buf, "600/600") == NULL);
    fclose(f);
    VW_REQUIRE((f = tmpfile()) != NULL);
    vw_progress_begin(&p, f, "frames", 10, "frames");
    vw_progress_update(&p, 7, NULL);
    vw_progress_end(&p, NULL);
    read_back(buf, sizeof buf, f);
    VW_CHECK(strncmp(buf, "frames 10/10 ", 13) == 0);
    fclose(f);
    VW_REQUIRE((f = tmpfile()) != NULL);
    vw_progress_begin(&p, f, "train", 1000, "it");
    p.done = p.first = 500; /* resumed at step 500, stopped before another */
    vw_progress_stop(&p, 500, "interrupted");
    read_back(buf, sizeof buf, f);
    VW_CHECK(strncmp(buf, "train 500/1000 0.00 it/s ", 25) == 0);
    fclose(f);
}

/* Sizes as people write them; what is no size is refused with why. */
static void test_parse_size(void) {
    double b = -1;
    vw_error err;
    VW_REQUIRE_OK(vw_parse_size(&b, "512M", &err), &err);
    VW_CHECK_NEAR(b, 512.0 * 1024 * 1024, 0);
    VW_REQUIRE_OK(vw_parse_size(&b, "1.5GiB", &err), &err);
    VW_CHECK_NEAR(b, 1.5 * 1024 * 1024 * 1024, 0);
    VW_REQUIRE_OK(vw_parse_size(&b, "100000000", &err), &err);
    VW_CHECK_NEAR(b, 1e8, 0);
    VW_CHECK_FAILS(vw_parse_size(&b, "lots", &err), &err, VW_ERR_ARG, "'lots' is not a size (e.g. 2G");
    VW_CHECK_FAILS(vw_parse_size(&b, "-2G", &err), &err, VW_ERR_ARG, "'-2G': a size must be above 0");
    VW_CHECK_FAILS(vw_parse_size(&b, "2X", &err), &err, VW_ERR_ARG, "'2X': 'X' is no unit (K, M, G or T");
    VW_CHECK_NEAR(b, 1e8, 0); /* untouched by a refusal */
}

int main(void) {
    VW_RUN(test_error_message_names_file);
    VW_RUN(test_parse_size);
    VW_RUN(test_atomic_write_and_read);
    VW_RUN(test_paths);
    VW_RUN(test_long_paths);
    VW_RUN(test_pool_runs_every_task_once);
    VW_RUN(test_pool_short_runs_back_to_back);
    VW_RUN(test_gaussians_remap);
    VW_RUN(test_gaussians_remap_in_place);
    VW_RUN(test_progress_end_line);
    return vw_test_finish();
}
