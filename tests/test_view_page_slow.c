/* `veggie view` on the demo run, end to end: the server as a user starts it (stopped by SIGINT, as
 * Ctrl-C does), the page in headless Chromium (tests/view_page.mjs): the world's instance count the
 * page reports equals `veggie export`'s, neither canvas is blank, and the splat the page draws
 * through a held-out camera covers the sheep where our own rasterizer's alpha does (silhouette
 * IoU), and a click on another camera's frustum looks through it with its photo. The screenshots stay in the build
 * (tmp/test_view_page/). Then a training run into a folder the server already watches: its checkpoints and its finished
 * splat.ply reach the page's state (new splat and world versions) while metrics.csv grows. */
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cJSON.h>

#include "core/fileio.h"
#include "data/image.h"
#include "data/scene.h"
#include "data/scene_load.h"
#include "data/splat_ply.h"
#include "splat/raster.h"
#include "vw_test.h"

#define SIZE 320         /* the page's canvases (twice the demo's 160-pixel views) */
#define IOU_MIN 0.85     /* page splat vs our rasterizer: silhouettes must overlap this much */
#define GREEN_DIST 0.40f /* a page pixel this far from the green background is the subject */

static char dir[PATH_MAX], run[PATH_MAX + 8];

static int sh(const char *cmd) {
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* `veggie export`'s count, from the line it prints. */
static int export_count(const char *veggie) {
    char cmd[3 * PATH_MAX], line[512];
    snprintf(cmd, sizeof cmd, "'%s' export '%s' -o '%s/export' 2>/dev/null", veggie, run, dir);
    FILE *p = popen(cmd, "r");
    int n = -1;
    while (p && fgets(line, sizeof line, p))
        if (strncmp(line, "exported ", 9) == 0) n = atoi(line + 9);
    if (p) pclose(p);
    return n;
}

/* Starts `veggie view RUN --port 0`; returns its pid and the URL it prints. */
static pid_t start_view(const char *veggie, const char *run_dir, char *url, size_t size) {
    int fds[2];
    if (pipe(fds) != 0) return -1;
    pid_t pid = fork();
    if (pid == 0) {
        dup2(fds[1], 1);
        close(fds[0]);
        execl(veggie, veggie, "view", run_dir, "--port", "0", (char *)NULL);
        _exit(127);
    }
    close(fds[1]);
    FILE *fp = fdopen(fds[0], "r");
    char line[512] = "";
    if (!fp || !fgets(line, sizeof line, fp)) line[0] = 0;
    if (fp) fclose(fp);
    const char *h = strstr(line, "http://"), *end = h ? strchr(h, ' ') : NULL;
    snprintf(url, size, "%.*s", h ? (int)(end ? end - h : (long)strlen(h)) : 0, h ? h : "");
    return pid;
}

static double spread(const vw_image *img) {
    double s = 0, s2 = 0;
    size_t n = (size_t)img->width * img->height * 3;
    for (size_t i = 0; i < n; i++)
        s += img->rgb[i], s2 += (double)img->rgb[i] * img->rgb[i];
    return sqrt(fmax(0, s2 / (double)n - (s / (double)n) * (s / (double)n)));
}

/* Our rasterizer's alpha through view `index` at SIZE x SIZE. */
static float *own_alpha(int index, vw_error *err) {
    vw_scene scene;
    char path[PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/scene", dir);
    if (vw_scene_load(&scene, path, NULL, err) != VW_OK) return NULL;
    vw_camera cam = scene.views[index].cam;
    vw_scene_free(&scene);
    double f = (double)SIZE / cam.width;
    cam.fx *= f, cam.fy *= f, cam.cx *= f, cam.cy *= f, cam.width = SIZE, cam.height = SIZE;
    vw_splat sp;
    snprintf(path, sizeof path, "%s/splat.ply", run);
    if (vw_splat_read(&sp, path, err) != VW_OK) return NULL;
    vw_raster_settings rs = {.sh_degree = sp.sh_degree, .background = {0, 1, 0}, .no_backward = 1};
    vw_raster_desc desc = vw_raster_desc_defaults();
    desc.threads = 2;
    vw_raster *r = NULL;
    vw_raster_tape *tape = NULL;
    vw_raster_out out;
    float *alpha = NULL;
    if (vw_raster_new(&r, &desc, err) == VW_OK && (tape = vw_raster_tape_new(r)) != NULL &&
        vw_raster_forward(r, &out, tape, &sp.g, &cam, &rs, err) == VW_OK) {
        alpha = malloc((size_t)SIZE * SIZE * sizeof *alpha);
        if (alpha) memcpy(alpha, out.alpha, (size_t)SIZE * SIZE * sizeof *alpha);
    }
    vw_raster_tape_free(tape);
    vw_raster_free(r);
    vw_splat_free(&sp);
    return alpha;
}

/* The first held-out view of the demo's scene (the page numbers views in the same order). */
static int test_view_index(void) {
    vw_scene scene;
    vw_error err;
    char path[PATH_MAX + 32];
    snprintf(path, sizeof path, "%s/scene", dir);
    if (vw_scene_load(&scene, path, NULL, &err) != VW_OK) return -1;
    int k = -1;
    for (int i = 0; i < scene.n_views && k < 0; i++)
        if (scene.views[i].split == VW_SPLIT_TEST) k = i;
    vw_scene_free(&scene);
    return k;
}

static void check_silhouette(const char *splat_png, int view) {
    vw_image img;
    vw_error err;
    VW_REQUIRE_OK(vw_image_read(&img, splat_png, &err), &err);
    VW_CHECK_INT(img.width, SIZE);
    float *alpha = own_alpha(view, &err);
    if (!alpha) vw_test_fail(__FILE__, __LINE__, "own render: %s", err.msg);
    if (!alpha || img.width != SIZE || img.height != SIZE) {
        vw_image_free(&img);
        free(alpha);
        return;
    }
    long both = 0, either = 0, page_n = 0, own_n = 0;
    for (int p = 0; p < SIZE * SIZE; p++) {
        const float *c = img.rgb + 3 * p;
        float d = fmaxf(fabsf(c[0]), fmaxf(fabsf(c[1] - 1), fabsf(c[2])));
        int a = d > GREEN_DIST, b = alpha[p] > 0.5f;
        both += a && b, either += a || b, page_n += a, own_n += b;
    }
    double iou = either ? (double)both / (double)either : 0;
    printf("  splat silhouette: page %ld px, ours %ld px, IoU %.3f (needs > %.2f)\n", page_n, own_n, iou, IOU_MIN);
    VW_CHECK(own_n > SIZE * SIZE / 50); /* the sheep is in view */
    VW_CHECK(iou > IOU_MIN);
    vw_image_free(&img);
    free(alpha);
}

static void test_view_page(void) {
    const char *veggie = getenv("VW_VEGGIE"), *src = getenv("VW_SOURCE");
    const char *tmp = vw_test_tmpdir("test_view_page");
    VW_REQUIRE(veggie && src && tmp && realpath(tmp, dir));
    VW_REQUIRE(vw_path_is_file("/usr/bin/chromium")); /* make test installs it (scripts/install-deps.sh test) */
    char cmd[4 * PATH_MAX], url[256], path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/web/node_modules/playwright-core/package.json", src);
    VW_REQUIRE(vw_path_is_file(path)); /* make runs npm ci in web/ */
    snprintf(cmd, sizeof cmd, "'%s' demo --quick --no-mp4 -o '%s' > '%s/demo.txt' 2>&1", veggie, dir, dir);
    VW_REQUIRE(sh(cmd) == 0);
    snprintf(run, sizeof run, "%s/run", dir);
    int n_export = export_count(veggie), view = test_view_index();
    VW_REQUIRE(n_export > 0 && view >= 0);
    pid_t pid = start_view(veggie, run, url, sizeof url);
    VW_REQUIRE(pid > 0);
    printf("  %s, dataset view %d, export: %d instances\n", url, view, n_export);
    snprintf(cmd, sizeof cmd,
             "timeout 780 node '%s/tests/view_page.mjs' '%s' '%s' %d %d back=1.25 > '%s/browser.txt' 2>&1", src, url,
             dir, view, SIZE, dir);
    int rc = url[0] ? sh(cmd) : -1;
    kill(pid, SIGINT); /* as Ctrl-C */
    int st = 0;
    waitpid(pid, &st, 0);
    VW_CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0); /* stopped cleanly */
    snprintf(cmd, sizeof cmd, "cat '%s/browser.txt'", dir);
    sh(cmd);
    VW_REQUIRE(rc == 0);
    char *text = NULL;
    size_t n;
    vw_error err;
    snprintf(path, sizeof path, "%s/status.json", dir);
    VW_REQUIRE_OK(vw_read_file(&text, &n, path, 0, &err), &err);
    const char *p = strstr(text, "\"worldInstances\":");
    int n_page = p ? atoi(p + 17) : -1;
    free(text);
    printf("  page: %d instances, export: %d\n", n_page, n_export);
    VW_CHECK_INT(n_page, n_export);
    const char *names[] = {"splat.png", "world.png", "page.png"};
    for (int i = 0; i < 3; i++) {
        vw_image img;
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        VW_REQUIRE_OK(vw_image_read(&img, path, &err), &err);
        double s = spread(&img);
        printf("  %s: %dx%d, spread %.3f\n", names[i], img.width, img.height, s);
        VW_CHECK(s > 0.05); /* not blank */
        vw_image_free(&img);
    }
    snprintf(path, sizeof path, "%s/splat.png", dir);
    check_silhouette(path, view);
    /* the click on another camera's frustum: the page looks through it and shows its photo */
    snprintf(path, sizeof path, "%s/click.json", dir);
    VW_REQUIRE_OK(vw_read_file(&text, &n, path, 0, &err), &err);
    const char *ti = strstr(text, "\"i\":"), *tv = strstr(text, "\"view\":"), *tw = strstr(text, "\"photoWidth\":");
    int aimed = ti ? atoi(ti + 4) : -2, looked = tv ? atoi(tv + 7) : -3, width = tw ? atoi(tw + 13) : 0;
    printf("  click: aimed at camera %d, page looks through %d, photo %d px wide\n", aimed, looked, width);
    free(text);
    VW_CHECK(aimed >= 0 && aimed != view);
    VW_CHECK_INT(looked, aimed);
    VW_CHECK(width > 0);
}

/* GET path from the server at url; the body (NUL-terminated, truncated to size) into out.
 * Returns the body's length, or -1. */
static long http_get(const char *url, const char *path, char *out, size_t size) {
    int port = 0;
    if (sscanf(url, "http://127.0.0.1:%d", &port) != 1) return -1;
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET, a.sin_port = htons((uint16_t)port), a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    struct timeval tv = {10, 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    if (connect(fd, (struct sockaddr *)&a, sizeof a) != 0) {
        close(fd);
        return -1;
    }
    char req[512];
    snprintf(req, sizeof req, "GET %s HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nConnection: close\r\n\r\n", path, port);
    send(fd, req, strlen(req), MSG_NOSIGNAL);
    static char buf[1 << 20];
    size_t got = 0;
    ssize_t n;
    while (got < sizeof buf - 1 && (n = recv(fd, buf + got, sizeof buf - 1 - got, 0)) > 0)
        got += (size_t)n;
    close(fd);
    buf[got] = 0;
    const char *body = strstr(buf, "\r\n\r\n");
    if (strncmp(buf, "HTTP/1.1 200", 12) != 0 || !body) return -1;
    snprintf(out, size, "%s", body + 4);
    return (long)(got - (size_t)(body + 4 - buf));
}

static int json_int(const char *text, const char *key) {
    char needle[64];
    snprintf(needle, sizeof needle, "\"%s\":", key);
    const char *p = strstr(text, needle);
    return p ? atoi(p + strlen(needle)) : -1;
}

static void test_view_follows_training(void) {
    const char *veggie = getenv("VW_VEGGIE");
    VW_REQUIRE(veggie && dir[0]);
    char live[PATH_MAX + 16], page[PATH_MAX + 16], cmd[4 * PATH_MAX], url[256], state[4096];
    snprintf(live, sizeof live, "%s/live", dir);
    snprintf(page, sizeof page, "%s/live-page", dir); /* the page's files: outside the run, which must stay empty */
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(live, &err), &err);
    VW_REQUIRE_OK(vw_mkdir_p(page, &err), &err);
    pid_t view = start_view(veggie, live, url, sizeof url);
    VW_REQUIRE(view > 0 && url[0]);
    const char *src = getenv("VW_SOURCE");
    snprintf(cmd, sizeof cmd, "timeout 700 node '%s/tests/view_page.mjs' --live '%s' '%s' > '%s/live.txt' 2>&1 &", src,
             url, page, dir);
    VW_CHECK_INT(sh(cmd), 0);
    char ready[PATH_MAX + 32];
    snprintf(ready, sizeof ready, "%s/ready", page);
    for (int i = 0; i < 480 && !vw_path_is_file(ready); i++) /* the page is open and polling */
        usleep(500 * 1000);
    VW_CHECK(vw_path_is_file(ready));
    snprintf(cmd, sizeof cmd,
             "'%s' train '%s/scene' -o '%s' --iterations 400 --checkpoint-every 100 --threads 1 --assets builtin:full "
             "> '%s/train.txt' 2>&1 &",
             veggie, dir, live, dir);
    VW_CHECK_INT(sh(cmd), 0);
    int saw_checkpoint = 0, saw_final = 0, world_at_checkpoint = 0, metrics_sizes = 0;
    long last_metrics = -1;
    static char metrics[1 << 20];
    for (int i = 0; i < 1200 && !saw_final; i++) { /* up to 10 minutes */
        usleep(500 * 1000);
        if (http_get(url, "/api/state.json", state, sizeof state) < 0) continue;
        if (strstr(state, "\"splat_kind\":\"checkpoint\"") && json_int(state, "step") > 0) {
            saw_checkpoint = 1;
            if (json_int(state, "world_version") > 0 && json_int(state, "instances") > 0) world_at_checkpoint = 1;
        }
        saw_final = strstr(state, "\"splat_kind\":\"splat.ply\"") != NULL &&
                    json_int(state, "world_version") == json_int(state, "splat_version"); /* its world built too */
        long m = http_get(url, "/run/metrics.csv", metrics, sizeof metrics);
        if (m > 0 && m != last_metrics) metrics_sizes++, last_metrics = m;
    }
    printf("  live: %s; checkpoint seen %d (its world %d), finished splat %d, metrics.csv seen at %d sizes\n", state,
           saw_checkpoint, world_at_checkpoint, saw_final, metrics_sizes);
    /* the page followed: it loaded more than one splat and world, its training panel moved on */
    char path[PATH_MAX + 32], *text = NULL;
    size_t n;
    snprintf(path, sizeof path, "%s/live.json", page);
    for (int i = 0; i < 240 && !vw_path_is_file(path); i++)
        usleep(500 * 1000);
    kill(view, SIGINT);
    int st = 0;
    waitpid(view, &st, 0);
    VW_CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    snprintf(cmd, sizeof cmd, "cat '%s/live.txt'; tail -n 3 '%s/train.txt'", dir, dir);
    sh(cmd);
    cJSON *seen = vw_read_file(&text, &n, path, 0, &err) == VW_OK ? cJSON_Parse(text) : NULL;
    free(text);
    VW_CHECK(seen != NULL);
    int splats = cJSON_GetArraySize(cJSON_GetObjectItem(seen, "splat"));
    int worlds = cJSON_GetArraySize(cJSON_GetObjectItem(seen, "world"));
    int steps = cJSON_GetArraySize(cJSON_GetObjectItem(seen, "steps"));
    int errors = seen ? cJSON_GetArraySize(cJSON_GetObjectItem(seen, "errors")) : -1;
    printf("  page live: %d splats, %d worlds, %d training lines, %d errors\n", splats, worlds, steps, errors);
    VW_CHECK(splats >= 2 && worlds >= 2); /* reloaded at a checkpoint and at the end */
    VW_CHECK(steps >= 2);                 /* the curves' panel moved on */
    VW_CHECK_INT(errors, 0);
    cJSON_Delete(seen);
    VW_CHECK(saw_checkpoint && world_at_checkpoint); /* in the run's pantry (builtin:full, from its config.json) */
    VW_CHECK(json_int(state, "veggies") > 16);
    VW_CHECK(saw_final);
    VW_CHECK(metrics_sizes >= 2);
    VW_CHECK(json_int(state, "splat_version") >= 2);
}

int main(void) {
    VW_RUN(test_view_page);
    VW_RUN(test_view_follows_training);
    return vw_test_finish();
}
