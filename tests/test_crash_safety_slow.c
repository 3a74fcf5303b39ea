/* Crash safety of `veggie train` (the binary, via VW_VEGGIE) on a small demo dataset made here:
 *   - a run killed with SIGKILL at seeded random moments and resumed each time with --resume ends
 *     with the same splat (byte for byte) and held-out PSNR as an uninterrupted run, and the run
 *     folder is readable after every kill and holds no *.tmp.* file at the end;
 *   - SIGINT stops with a checkpoint, exit status 130 and a message naming how to go on, and the
 *     resumed run again ends where the uninterrupted one does;
 *   - a NaN injected into one step's gradient (--inject-nan-at, a testing aid) is skipped with one
 *     warning and the run ends with a finite PSNR close to the clean run's. */
#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cJSON.h>

#include "core/fileio.h"
#include "core/pool.h"
#include "core/progress.h"
#include "demo/dataset.h"
#include "train/rng.h"
#include "vw_test.h"

#define ITERATIONS "300"
#define ITERATIONS_N 300
#define N_KILLS 4

static const char *g_veggie;
static char g_data[4096], g_root[1024]; /* g_root: a temporary folder; room for the names below it */

/* The training command's arguments (NULL-terminated) for run folder `run`; extra may add two. */
static int train_argv(char **argv, const char *run, int resume, const char *x1, const char *x2) {
    static char run_copy[4][4096];
    static int slot;
    char *r = run_copy[slot++ % 4];
    snprintf(r, 4096, "%s", run);
    int n = 0;
    argv[n++] = (char *)g_veggie;
    argv[n++] = "train";
    argv[n++] = g_data;
    argv[n++] = resume ? "--resume" : "-o";
    argv[n++] = r;
    if (!resume) {
        const char *fixed[] = {"-n",
                               ITERATIONS,
                               "-j",
                               "2",
                               "--seed",
                               "5",
                               "--checkpoint-every",
                               "3",
                               "--densify-from",
                               "40",
                               "--densify-every",
                               "40",
                               "--eval-every",
                               "100",
                               "--no-eval-images",
                               "--veggie-start",
                               "50"};
        for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++)
            argv[n++] = (char *)fixed[i];
    }
    if (x1) argv[n++] = (char *)x1;
    if (x2) argv[n++] = (char *)x2;
    argv[n] = NULL;
    return n;
}

/* Starts the binary with stdout and stderr appended to log. */
static pid_t spawn(char **argv, const char *log) {
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_APPEND, 0644);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
            close(fd);
        }
        execv(argv[0], argv);
        _exit(127);
    }
    return pid;
}

/* Exit status, or 128 + signal. */
static int wait_status(pid_t pid) {
    int st;
    if (waitpid(pid, &st, 0) != pid) return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1;
}

static int run_to_end(char **argv, const char *log) {
    return wait_status(spawn(argv, log));
}

/* The child has ended (left unreaped for wait_status). */
static int exited(pid_t pid) {
    siginfo_t info;
    memset(&info, 0, sizeof info);
    return waitid(P_PID, (id_t)pid, &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid;
}

static void sleep_ms(double ms) {
    struct timespec ts = {(time_t)(ms / 1000), (long)(fmod(ms, 1000) * 1e6)};
    nanosleep(&ts, NULL);
}

/* Files in dir whose name contains ".tmp." */
static int count_temporaries(const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        n += strstr(e->d_name, ".tmp.") != NULL;
    closedir(d);
    return n;
}

/* The step saved in a checkpoint (its header: 8-byte magic, u32 version, u32 stride, i64 step;
 * train/checkpoint.c), -1 when there is none. */
static long checkpoint_step(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    unsigned char h[24];
    long step = -1;
    if (fread(h, 1, sizeof h, f) == sizeof h) {
        int64_t s;
        memcpy(&s, h + 16, sizeof s);
        step = (long)s;
    }
    fclose(f);
    return step;
}

static char *slurp(const char *path, size_t *size) {
    char *text = NULL;
    vw_error err;
    size_t sz = 0;
    if (vw_read_file(&text, &sz, path, 0, &err) != VW_OK) return NULL;
    if (size) *size = sz;
    return text;
}

/* The final held-out PSNR of RUN/eval.json ("mean_psnr"), NaN when absent. */
static double eval_psnr(const char *run) {
    char path[4096];
    snprintf(path, sizeof path, "%s/eval.json", run);
    char *text = slurp(path, NULL);
    if (!text) return NAN;
    cJSON *j = cJSON_Parse(text);
    free(text);
    const cJSON *p = cJSON_GetObjectItemCaseSensitive(j, "mean_psnr");
    double v = cJSON_IsNumber(p) ? p->valuedouble : NAN;
    cJSON_Delete(j);
    return v;
}

static int count_in(const char *path, const char *needle) {
    char *text = slurp(path, NULL);
    if (!text) return 0;
    int n = 0;
    for (const char *p = text; (p = strstr(p, needle)); p++)
        n++;
    free(text);
    return n;
}

/* Waits until log holds `count` lines with needle (training began), up to 120 s. */
static int wait_for(const char *log, const char *needle, int count) {
    double t0 = vw_time_now();
    while (count_in(log, needle) < count) {
        if (vw_time_now() - t0 > 120) return -1;
        sleep_ms(5);
    }
    return 0;
}

static double g_ref_seconds; /* of the uninterrupted run's training loop (after loading) */
static double g_ref_psnr;

static void test_make_reference(void) {
    char run[4096], log[4200], *argv[40];
    snprintf(run, sizeof run, "%s/ref", g_root);
    snprintf(log, sizeof log, "%s/ref.log", g_root);
    train_argv(argv, run, 0, NULL, NULL);
    pid_t pid = spawn(argv, log);
    VW_CHECK_INT(wait_for(log, "training views", 1), 0);
    double t0 = vw_time_now();
    VW_CHECK_INT(wait_status(pid), 0);
    g_ref_seconds = vw_time_now() - t0;
    g_ref_psnr = eval_psnr(run);
    printf("  uninterrupted: %.1f s training, held-out PSNR %.3f dB\n", g_ref_seconds, g_ref_psnr);
    VW_CHECK(isfinite(g_ref_psnr) && g_ref_psnr > 10);
    VW_CHECK_INT(count_temporaries(run), 0);
    /* resuming a finished run (its checkpoint is at the last step) rewrites the same outputs; it
     * used to crash on an unset progress string */
    char ply[4200], copy[4200];
    snprintf(ply, sizeof ply, "%s/splat.ply", run);
    snprintf(copy, sizeof copy, "%s/ref-splat.ply", g_root);
    size_t n;
    char *bytes = slurp(ply, &n);
    VW_REQUIRE(bytes);
    vw_error err;
    VW_CHECK_OK(vw_write_file(copy, bytes, n, &err), &err);
    free(bytes);
    train_argv(argv, run, 1, NULL, NULL);
    VW_CHECK_INT(run_to_end(argv, log), 0);
    VW_CHECK(vw_test_same_file(ply, copy));
}

static void test_sigkill_and_resume(void) {
    VW_REQUIRE(g_ref_seconds > 0);
    char run[4096], log[4200], ref[4200], path[4200], *argv[40];
    snprintf(run, sizeof run, "%s/killed", g_root);
    snprintf(log, sizeof log, "%s/killed.log", g_root);
    snprintf(ref, sizeof ref, "%s/ref/splat.ply", g_root);
    vw_rng rng;
    vw_rng_seed(&rng, 2026, 7);
    int started = 0, resumes = 0, tmp_seen = 0, killed = 0;
    while (killed < N_KILLS) {
        snprintf(path, sizeof path, "%s/checkpoint.bin", run);
        int has_ckpt = vw_path_is_file(path);
        train_argv(argv, run, started && has_ckpt, NULL, NULL);
        resumes += started && has_ckpt;
        started = 1;
        pid_t pid = spawn(argv, log);
        /* kill k lands once the checkpoint has passed a random step in the k-th of N_KILLS + 1
         * equal parts of the run (so the kills are spread whatever the machine's load), then a
         * random 0-20 ms later: inside a step or a checkpoint write */
        int per = ITERATIONS_N / (N_KILLS + 1);
        long target = (long)killed * per + 1 + (long)(vw_rng_uniform(&rng) * (float)(per - 2));
        double ms = 20 * vw_rng_uniform(&rng), t0 = vw_time_now();
        while (checkpoint_step(path) < target && vw_time_now() - t0 < 120 && !exited(pid))
            sleep_ms(1);
        sleep_ms(ms);
        kill(pid, SIGKILL);
        int st = wait_status(pid);
        if (st == 0) break; /* finished before the kill: nothing more to interrupt */
        VW_CHECK_INT(st, 128 + SIGKILL);
        killed++;
        int tmps = count_temporaries(run);
        tmp_seen += tmps;
        size_t size = 0;
        char *ck = slurp(path, &size);
        printf("  kill %d past step %ld (+%.0f ms): checkpoint at step %ld (%zu bytes), %d temporaries\n", killed,
               target, ms, checkpoint_step(path), size, tmps);
        free(ck);
        snprintf(path, sizeof path, "%s/splat.ply", run);
        VW_CHECK(!vw_path_is_file(path)); /* only the finished run writes it */
    }
    VW_CHECK_INT(killed, N_KILLS);
    snprintf(path, sizeof path, "%s/checkpoint.bin", run);
    VW_REQUIRE(vw_path_is_file(path));
    train_argv(argv, run, 1, NULL, NULL);
    VW_CHECK_INT(run_to_end(argv, log), 0);
    double psnr = eval_psnr(run);
    snprintf(path, sizeof path, "%s/splat.ply", run);
    int identical = vw_test_same_file(path, ref);
    printf("  %d kills, %d resumes, %d leftover temporaries seen after kills; final PSNR %.3f dB vs %.3f "
           "(diff %.4f), splat.ply %s\n",
           killed, resumes + 1, tmp_seen, psnr, g_ref_psnr, psnr - g_ref_psnr, identical ? "bit-identical" : "DIFFERS");
    VW_CHECK_NEAR(psnr, g_ref_psnr, 0.1);
    VW_CHECK(identical);
    VW_CHECK_INT(count_temporaries(run), 0);
    VW_CHECK_INT(count_in(log, "resuming"), resumes + 1);
}

static void test_sigint_saves_and_resumes(void) {
    VW_REQUIRE(g_ref_seconds > 0);
    char run[4096], log[4200], ref[4200], path[4200], *argv[40];
    snprintf(run, sizeof run, "%s/sigint", g_root);
    snprintf(log, sizeof log, "%s/sigint.log", g_root);
    snprintf(ref, sizeof ref, "%s/ref/splat.ply", g_root);
    train_argv(argv, run, 0, NULL, NULL);
    pid_t pid = spawn(argv, log);
    /* wait until training has begun (the handler is installed then), then a little more */
    VW_CHECK_INT(wait_for(log, "training views", 1), 0);
    sleep_ms(0.2 * g_ref_seconds * 1000);
    kill(pid, SIGINT);
    int st = wait_status(pid);
    VW_CHECK_INT(st, 130);
    VW_CHECK_INT(count_in(log, "interrupted at step"), 1);
    VW_CHECK_INT(count_in(log, "--resume"), 1);
    snprintf(path, sizeof path, "%s/checkpoint.bin", run);
    VW_CHECK(vw_path_is_file(path));
    VW_CHECK_INT(count_temporaries(run), 0);
    train_argv(argv, run, 1, NULL, NULL);
    VW_CHECK_INT(run_to_end(argv, log), 0);
    snprintf(path, sizeof path, "%s/splat.ply", run);
    int identical = vw_test_same_file(path, ref);
    double psnr = eval_psnr(run);
    printf("  SIGINT then resume: PSNR %.3f dB vs %.3f, splat.ply %s\n", psnr, g_ref_psnr,
           identical ? "bit-identical" : "DIFFERS");
    VW_CHECK(identical);
    VW_CHECK_NEAR(psnr, g_ref_psnr, 0.1);
}

static void test_nan_step_is_skipped(void) {
    VW_REQUIRE(g_ref_seconds > 0);
    char run[4096], log[4200], path[4200], *argv[40];
    snprintf(run, sizeof run, "%s/nan", g_root);
    snprintf(log, sizeof log, "%s/nan.log", g_root);
    train_argv(argv, run, 0, "--inject-nan-at", "120");
    VW_CHECK_INT(run_to_end(argv, log), 0);
    VW_CHECK_INT(count_in(log, "non-finite"), 1);
    VW_CHECK_INT(count_in(log, "step 120: non-finite"), 1);
    double psnr = eval_psnr(run);
    printf("  NaN at step 120 skipped: PSNR %.3f dB vs %.3f clean\n", psnr, g_ref_psnr);
    VW_CHECK(isfinite(psnr));
    VW_CHECK_NEAR(psnr, g_ref_psnr, 1.0);
    snprintf(path, sizeof path, "%s/splat.ply", run);
    VW_CHECK(vw_path_is_file(path));
}

int main(void) {
    g_veggie = getenv("VW_VEGGIE");
    if (!g_veggie) {
        printf("VW_VEGGIE is not set: run through ctest\n");
        return 1;
    }
    const char *root = vw_test_tmpdir("test_crash_safety");
    if (!root) return 1;
    if (snprintf(g_root, sizeof g_root, "%s", root) >= (int)sizeof g_root) {
        printf("%s: temporary folder path too long\n", root);
        return 1;
    }
    snprintf(g_data, sizeof g_data, "%s/sheep", g_root);
    vw_demo_dataset_options o = {.n_train = 16, .n_test = 2, .size = 64, .spp = 2, .detail = 8, .n_points = 2000};
    vw_pool *pool = vw_pool_new(2);
    vw_error err;
    if (!pool || vw_demo_make_dataset(g_data, &o, pool, &err) != VW_OK) {
        printf("cannot make the dataset\n");
        return 1;
    }
    vw_pool_free(pool);
    VW_RUN(test_make_reference);
    VW_RUN(test_sigkill_and_resume);
    VW_RUN(test_sigint_saves_and_resumes);
    VW_RUN(test_nan_step_is_skipped);
    return vw_test_finish();
}
