/* The viewer's server (view.h) over real sockets on 127.0.0.1: which paths it serves and refuses
 * (traversal written plainly and percent-encoded, absolute paths, a symlink out of the run, hidden
 * and unknown files, folders), the methods and Host headers it refuses, a request flood past its
 * connection limit and clients that hang up mid-transfer; after all of it the server still serves,
 * and freeing it leaves no descriptor open (and, under ASan, no allocation). */
#include <arpa/inet.h>
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "core/fileio.h"
#include "view/view.h"
#include "vw_test.h"

static char root[PATH_MAX]; /* the test's folder: run/, assets/ and outside.json */

/* The test's world: a small file standing in for the GLB, and the counts it claims. */
static vw_status fake_world(void *user, const char *splat, const char *glb, int *n_instances, int *n_veggies,
                            vw_error *err) {
    int *calls = user;
    (*calls)++;
    *n_instances = 7, *n_veggies = 2;
    return vw_write_file(glb, "glTF-test-world", 15, err);
}

static int write_text(const char *dir, const char *name, const char *text) {
    char path[PATH_MAX + 64];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    vw_error err;
    return vw_write_file(path, text, strlen(text), &err) == VW_OK ? 0 : -1;
}

static int open_fds(void) {
    DIR *d = opendir("/proc/self/fd");
    int n = 0;
    if (!d) return -1;
    while (readdir(d))
        n++;
    closedir(d);
    return n;
}

static int connect_to(int port) {
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    struct timeval tv = {10, 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    if (connect(fd, (struct sockaddr *)&a, sizeof a) != 0) {
        close(fd);
        return -1;
    }
    return fd;
}

/* Sends a raw request and reads the whole response; returns the status code (-1: none) and the
 * body's length in *body_len. */
static int raw_request(int port, const char *request, long *body_len) {
    int fd = connect_to(port);
    if (fd < 0) return -1;
    if (send(fd, request, strlen(request), MSG_NOSIGNAL) != (ssize_t)strlen(request)) {
        close(fd);
        return -1;
    }
    static char buf[1 << 16];
    size_t got = 0;
    long total = 0;
    char head[1024] = "";
    for (;;) {
        ssize_t n = recv(fd, buf, sizeof buf, 0);
        if (n <= 0) break;
        if (got < sizeof head - 1) {
            size_t take = (size_t)n < sizeof head - 1 - got ? (size_t)n : sizeof head - 1 - got;
            memcpy(head + got, buf, take);
            head[got + take] = 0;
        }
        got += (size_t)n;
        total += n;
    }
    close(fd);
    int code = -1;
    if (sscanf(head, "HTTP/1.%*d %d", &code) != 1) return -1;
    const char *end = strstr(head, "\r\n\r\n");
    const char *cl = strstr(head, "Content-Length: ");
    if (body_len) *body_len = cl ? atol(cl + 16) : end ? total - (long)(end + 4 - head) : -1;
    return code;
}

static int get(int port, const char *path) {
    char req[2048];
    snprintf(req, sizeof req, "GET %s HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nConnection: close\r\n\r\n", path, port);
    return raw_request(port, req, NULL);
}

static int make_fixture(void) {
    const char *dir = vw_test_tmpdir("test_view");
    if (!dir || !realpath(dir, root)) return -1;
    char run[PATH_MAX + 16], assets[PATH_MAX + 16], path[PATH_MAX + 64], target[PATH_MAX + 64];
    snprintf(run, sizeof run, "%s/run", root);
    snprintf(assets, sizeof assets, "%s/assets", root);
    snprintf(path, sizeof path, "%s/sub", run);
    vw_error err;
    if (vw_mkdir_p(path, &err) != VW_OK || vw_mkdir_p(assets, &err) != VW_OK) return -1;
    if (write_text(run, "config.json", "{\"options\": {\"sh-degree\": 0}}") ||
        write_text(run, "metrics.csv", "step\n1\n") ||
        write_text(run, "splat.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\nend_header\n") ||
        write_text(run, "checkpoint.bin.tmp.1", "x") || write_text(run, "notes.txt", "x") ||
        write_text(root, "outside.json", "{\"secret\": 1}") || write_text(assets, "index.html", "<!doctype html>") ||
        write_text(assets, "view.js", "// page"))
        return -1;
    /* a symlink in the run pointing out of it, and one to a run file of another kind */
    snprintf(path, sizeof path, "%s/leak.json", run);
    snprintf(target, sizeof target, "%s/outside.json", root);
    if (symlink(target, path) != 0) return -1;
    snprintf(path, sizeof path, "%s/alias.png", run);
    if (symlink("notes.txt", path) != 0) return -1;
    /* 8 MB to hang up in the middle of */
    size_t big = 8u << 20;
    char *bytes = malloc(big);
    if (!bytes) return -1;
    for (size_t i = 0; i < big; i++)
        bytes[i] = (char)(i * 2654435761u >> 24);
    snprintf(path, sizeof path, "%s/big.png", run);
    vw_status s = vw_write_file(path, bytes, big, &err);
    free(bytes);
    return s == VW_OK ? 0 : -1;
}

static void test_resolve(void) {
    VW_REQUIRE(make_fixture() == 0);
    char run[PATH_MAX + 16], out[PATH_MAX];
    snprintf(run, sizeof run, "%s/run", root);
    VW_CHECK_INT(vw_view_resolve(out, sizeof out, run, "config.json", VW_VIEW_FILES_RUN), 200);
    VW_CHECK(strstr(out, "/run/config.json") != NULL);
    const char *forbidden[] = {"../outside.json",
                               "..",
                               "sub/../config.json",
                               "./config.json",
                               "/etc/passwd",
                               "sub//config.json",
                               ".view/world.glb",
                               "a\\b.json",
                               "sub/",
                               "",
                               "config.json/",
                               "leak.json",
                               "%2e%2e/outside.json"};
    for (int i = 0; i < (int)(sizeof forbidden / sizeof *forbidden); i++) {
        int code = vw_view_resolve(out, sizeof out, run, forbidden[i], VW_VIEW_FILES_RUN);
        if (code == 403)
            vw_test_passed_checks++;
        else
            vw_test_fail(__FILE__, __LINE__, "\"%s\" gave %d, expected 403", forbidden[i], code);
    }
    const char *absent[] = {"missing.json", "sub", "notes.txt", "checkpoint.bin.tmp.1", "alias.png", "index.html"};
    for (int i = 0; i < (int)(sizeof absent / sizeof *absent); i++) {
        int code = vw_view_resolve(out, sizeof out, run, absent[i], VW_VIEW_FILES_RUN);
        if (code == 404)
            vw_test_passed_checks++;
        else
            vw_test_fail(__FILE__, __LINE__, "\"%s\" gave %d, expected 404", absent[i], code);
    }
    VW_CHECK_INT(vw_view_resolve(out, sizeof out, NULL, "config.json", VW_VIEW_FILES_RUN), 403);
    VW_CHECK_STR(vw_view_mime("a/b.glb"), "model/gltf-binary");
    VW_CHECK_STR(vw_view_mime("a.PNG"), "image/png");
    VW_CHECK_STR(vw_view_mime("noext"), "application/octet-stream");
}

/* Opens more connections than the limit at once, each with a request; then many requests one
 * after the other. Returns how many got a 200. */
static int flood(int port, int at_once, int in_turn) {
    int ok = 0, fds[64];
    char req[256];
    snprintf(req, sizeof req, "GET /run/config.json HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nConnection: close\r\n\r\n", port);
    for (int i = 0; i < at_once; i++) {
        fds[i] = connect_to(port);
        if (fds[i] >= 0) send(fds[i], req, strlen(req), MSG_NOSIGNAL);
    }
    char buf[512];
    for (int i = 0; i < at_once; i++) {
        if (fds[i] < 0) continue;
        ssize_t n = recv(fds[i], buf, sizeof buf - 1, 0);
        if (n > 12) {
            buf[n] = 0;
            ok += strncmp(buf, "HTTP/1.1 200", 12) == 0;
        }
        close(fds[i]);
    }
    for (int i = 0; i < in_turn; i++)
        ok += get(port, "/api/state.json") == 200;
    return ok;
}

/* Holds `limit` idle connections: one more request is not served while they are open (it waits
 * in the kernel's queue or is closed), and is once they close. */
static void check_limit(int port, int limit) {
    int held[64], n = 0;
    for (int i = 0; i < limit && i < 64; i++)
        if ((held[n] = connect_to(port)) >= 0) n++;
    usleep(300 * 1000);
    int fd = connect_to(port);
    char req[256], buf[64];
    snprintf(req, sizeof req, "GET /api/state.json HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nConnection: close\r\n\r\n", port);
    ssize_t got = -1;
    if (fd >= 0) {
        struct timeval tv = {1, 0};
        setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
        send(fd, req, strlen(req), MSG_NOSIGNAL);
        got = recv(fd, buf, sizeof buf, 0);
        close(fd);
    }
    VW_CHECK(got <= 0); /* not answered past the limit */
    for (int i = 0; i < n; i++)
        close(held[i]);
    usleep(300 * 1000);
    VW_CHECK_INT(get(port, "/api/state.json"), 200);
}

/* Reads a little of the big file and hangs up, n times. */
static void hang_ups(int port, int n) {
    char req[256], buf[4096];
    snprintf(req, sizeof req, "GET /run/big.png HTTP/1.1\r\nHost: 127.0.0.1:%d\r\n\r\n", port);
    for (int i = 0; i < n; i++) {
        int fd = connect_to(port);
        if (fd < 0) continue;
        send(fd, req, strlen(req), MSG_NOSIGNAL);
        for (int k = 0; k < 4; k++)
            if (recv(fd, buf, sizeof buf, 0) <= 0) break;
        close(fd);
    }
}

static void test_server(void) {
    if (!root[0]) VW_REQUIRE(make_fixture() == 0);
    signal(SIGPIPE, SIG_IGN);
    int fds_before = open_fds();
    char run[PATH_MAX + 16], assets[PATH_MAX + 16];
    snprintf(run, sizeof run, "%s/run", root);
    snprintf(assets, sizeof assets, "%s/assets", root);
    int calls = 0;
    vw_view_options o;
    vw_view_defaults(&o);
    o.input = run, o.assets = assets, o.port = 0, o.max_connections = 8, o.timeout_s = 5;
    o.world = fake_world, o.world_user = &calls;
    vw_viewer *v;
    vw_error err;
    VW_REQUIRE_OK(vw_view_start(&v, &o, &err), &err);
    int port = vw_view_port(v);
    VW_CHECK(port > 0);
    VW_CHECK_INT(vw_view_refresh(v), 1);
    VW_CHECK_INT(calls, 1);
    VW_CHECK_INT(vw_view_refresh(v), 0); /* nothing changed */
    long len = -1;
    VW_CHECK_INT(get(port, "/"), 200);
    VW_CHECK_INT(get(port, "/app/view.js"), 200);
    VW_CHECK_INT(get(port, "/run/config.json"), 200);
    VW_CHECK_INT(get(port, "/api/state.json"), 200);
    VW_CHECK_INT(get(port, "/api/cameras.json"), 200);
    VW_CHECK_INT(get(port, "/api/splat.ply"), 200);
    char req[512];
    snprintf(req, sizeof req, "GET /api/world.glb HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nConnection: close\r\n\r\n", port);
    VW_CHECK_INT(raw_request(port, req, &len), 200);
    VW_CHECK_INT(len, 15);
    const char *forbidden[] = {"/../config.json",
                               "/run/../config.json",
                               "/run/%2e%2e/config.json",
                               "/run/%2E%2E%2Fouter",
                               "/app/..%2f..%2frun/config.json",
                               "//etc/passwd",
                               "/run//etc/passwd",
                               "/run/leak.json",
                               "/run/.view/world.glb",
                               "/app/../run/config.json",
                               "/run/sub/",
                               "/%2e%2e/outside.json"};
    for (int i = 0; i < (int)(sizeof forbidden / sizeof *forbidden); i++) {
        int code = get(port, forbidden[i]);
        if (code == 403)
            vw_test_passed_checks++;
        else
            vw_test_fail(__FILE__, __LINE__, "GET %s gave %d, expected 403", forbidden[i], code);
    }
    const char *absent[] = {"/nothing",       "/run/missing.json",         "/run/sub",
                            "/run/notes.txt", "/run/checkpoint.bin.tmp.1", "/api/photo/0",
                            "/api/nothing",   "/app/nothing.js",           "/run/alias.png"};
    for (int i = 0; i < (int)(sizeof absent / sizeof *absent); i++) {
        int code = get(port, absent[i]);
        if (code == 404)
            vw_test_passed_checks++;
        else
            vw_test_fail(__FILE__, __LINE__, "GET %s gave %d, expected 404", absent[i], code);
    }
    /* an absolute URL in the request line, other methods, a foreign Host (DNS rebinding) */
    snprintf(req, sizeof req, "GET /etc/passwd HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nConnection: close\r\n\r\n", port);
    VW_CHECK_INT(raw_request(port, req, NULL), 404);
    snprintf(req, sizeof req, "GET http://127.0.0.1:%d/../config.json HTTP/1.1\r\nHost: 127.0.0.1:%d\r\n\r\n", port,
             port);
    VW_CHECK(raw_request(port, req, NULL) >= 400);
    snprintf(req, sizeof req, "POST /run/config.json HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nContent-Length: 0\r\n\r\n",
             port);
    VW_CHECK_INT(raw_request(port, req, NULL), 405);
    snprintf(req, sizeof req, "PUT /run/x.json HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nContent-Length: 2\r\n\r\n{}", port);
    VW_CHECK_INT(raw_request(port, req, NULL), 405);
    snprintf(req, sizeof req, "GET /run/config.json HTTP/1.1\r\nHost: evil.example:%d\r\nConnection: close\r\n\r\n",
             port);
    VW_CHECK_INT(raw_request(port, req, NULL), 403);
    /* a flood past the connection limit: some are turned away, the server goes on */
    int ok = flood(port, 48, 300);
    printf("  flood: %d of %d requests answered 200\n", ok, 48 + 300);
    VW_CHECK(ok >= 300);
    check_limit(port, o.max_connections);
    hang_ups(port, 40);
    VW_CHECK_INT(get(port, "/run/config.json"), 200);
    snprintf(req, sizeof req, "GET /run/big.png HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nConnection: close\r\n\r\n", port);
    VW_CHECK_INT(raw_request(port, req, &len), 200);
    VW_CHECK_INT(len, 8 << 20);
    /* a new splat: the next look rebuilds */
    sleep(1); /* a different mtime even on coarse clocks */
    VW_CHECK_INT(write_text(run, "splat.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 5\nend_header\n"),
                 0);
    VW_CHECK_INT(vw_view_refresh(v), 1);
    VW_CHECK_INT(calls, 2);
    vw_view_free(v);
    VW_CHECK_INT(open_fds(), fds_before);
    VW_CHECK_INT(get(port, "/"), -1); /* stopped: nothing listens */
}

/* Bad input: one clear message, nothing started. */
static void test_start_errors(void) {
    if (!root[0]) VW_REQUIRE(make_fixture() == 0);
    char run[PATH_MAX + 16], assets[PATH_MAX + 16], notes[PATH_MAX + 32];
    snprintf(run, sizeof run, "%s/run", root);
    snprintf(assets, sizeof assets, "%s/assets", root);
    snprintf(notes, sizeof notes, "%s/notes.txt", run);
    vw_view_options o;
    vw_view_defaults(&o);
    o.port = 0, o.assets = assets;
    vw_viewer *v = NULL;
    vw_error err;
    o.input = "/nonexistent/run";
    VW_CHECK_FAILS(vw_view_start(&v, &o, &err), &err, VW_ERR_IO, "no such file or folder");
    o.input = notes;
    VW_CHECK_FAILS(vw_view_start(&v, &o, &err), &err, VW_ERR_ARG, "not a run folder or a splat .ply");
    o.input = run, o.assets = run;
    VW_CHECK_FAILS(vw_view_start(&v, &o, &err), &err, VW_ERR_IO, "page is missing");
    o.assets = assets, o.host = "localhost";
    VW_CHECK_FAILS(vw_view_start(&v, &o, &err), &err, VW_ERR_ARG, "numeric IPv4");
    o.host = "127.0.0.1", o.data = "/nonexistent/data";
    VW_CHECK(vw_view_start(&v, &o, &err) != VW_OK);
    VW_CHECK(v == NULL);
}

int main(void) {
    VW_RUN(test_resolve);
    VW_RUN(test_server);
    VW_RUN(test_start_errors);
    return vw_test_finish();
}
