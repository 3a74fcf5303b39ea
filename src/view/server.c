/* server.c: the libmicrohttpd daemon and its routes (view.h). */
#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <microhttpd.h>

#include "core/fileio.h"
#include "view/view_internal.h"

void vw_view_defaults(vw_view_options *o) {
    memset(o, 0, sizeof *o);
    o->host = VW_VIEW_HOST_DEFAULT;
    o->port = VW_VIEW_PORT_DEFAULT;
    o->max_connections = 32;
    o->timeout_s = 30;
    o->poll_s = 1.0;
}

static enum MHD_Result send_text(struct MHD_Connection *c, unsigned code, const char *text) {
    struct MHD_Response *r = MHD_create_response_from_buffer(strlen(text), (void *)text, MHD_RESPMEM_PERSISTENT);
    if (!r) return MHD_NO;
    MHD_add_response_header(r, MHD_HTTP_HEADER_CONTENT_TYPE, "text/plain; charset=utf-8");
    MHD_add_response_header(r, "X-Content-Type-Options", "nosniff");
    enum MHD_Result ok = MHD_queue_response(c, code, r);
    MHD_destroy_response(r);
    return ok;
}

static enum MHD_Result send_error(struct MHD_Connection *c, int code) {
    switch (code) {
    case 403:
        return send_text(c, MHD_HTTP_FORBIDDEN, "403 forbidden\n");
    case 405:
        return send_text(c, MHD_HTTP_METHOD_NOT_ALLOWED, "405 only GET and HEAD\n");
    case 500:
        return send_text(c, MHD_HTTP_INTERNAL_SERVER_ERROR, "500 cannot read the file\n");
    default:
        return send_text(c, MHD_HTTP_NOT_FOUND, "404 not found\n");
    }
}

static void common_headers(struct MHD_Response *r, const char *type, int no_store) {
    MHD_add_response_header(r, MHD_HTTP_HEADER_CONTENT_TYPE, type);
    MHD_add_response_header(r, "X-Content-Type-Options", "nosniff");
    MHD_add_response_header(r, "Referrer-Policy", "no-referrer");
    MHD_add_response_header(r, MHD_HTTP_HEADER_CACHE_CONTROL, no_store ? "no-store" : "no-cache");
}

/* A regular file by its resolved path; the descriptor goes to the response, which closes it. */
static enum MHD_Result send_file(struct MHD_Connection *c, const char *path, const char *type, int no_store) {
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) return send_error(c, errno == ENOENT ? 404 : 500);
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        return send_error(c, 404);
    }
    struct MHD_Response *r = MHD_create_response_from_fd64((uint64_t)st.st_size, fd);
    if (!r) {
        close(fd);
        return MHD_NO;
    }
    common_headers(r, type, no_store);
    enum MHD_Result ok = MHD_queue_response(c, MHD_HTTP_OK, r);
    MHD_destroy_response(r);
    return ok;
}

static enum MHD_Result send_json(struct MHD_Connection *c, char *text) {
    if (!text) return send_error(c, 500);
    struct MHD_Response *r = MHD_create_response_from_buffer(strlen(text), text, MHD_RESPMEM_MUST_FREE);
    if (!r) {
        free(text);
        return MHD_NO;
    }
    common_headers(r, "application/json", 1);
    enum MHD_Result ok = MHD_queue_response(c, MHD_HTTP_OK, r);
    MHD_destroy_response(r);
    return ok;
}

/* On the loopback address, only requests that name it: a page elsewhere cannot reach the server
 * through a DNS name it points at 127.0.0.1 (rebinding). */
static int host_ok(const vw_viewer *v, struct MHD_Connection *c) {
    if (strcmp(v->o.host, "127.0.0.1") != 0) return 1;
    const char *h = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST);
    if (!h) return 1; /* HTTP/1.0 without Host: no browser sends that */
    char want[64];
    static const char *const names[] = {"127.0.0.1", "localhost"};
    for (int i = 0; i < 2; i++) {
        if (strcmp(h, names[i]) == 0) return 1;
        snprintf(want, sizeof want, "%s:%d", names[i], v->port);
        if (strcmp(h, want) == 0) return 1;
    }
    return 0;
}

/* A copy of the current path under the lock ("" when there is none). */
static void current(vw_viewer *v, char *out, size_t size, const char *field) {
    pthread_mutex_lock(&v->lock);
    snprintf(out, size, "%s", field);
    pthread_mutex_unlock(&v->lock);
}

static enum MHD_Result route_api(vw_viewer *v, struct MHD_Connection *c, const char *rest) {
    char path[PATH_MAX];
    if (strcmp(rest, "state.json") == 0) return send_json(c, vw_view_state_json(v));
    if (strcmp(rest, "cameras.json") == 0) {
        pthread_mutex_lock(&v->lock);
        char *copy = strdup(v->cameras_json);
        pthread_mutex_unlock(&v->lock);
        return send_json(c, copy);
    }
    if (strcmp(rest, "splat.ply") == 0 || strcmp(rest, "world.glb") == 0) {
        current(v, path, sizeof path, rest[0] == 's' ? v->splat : v->world);
        if (!path[0]) return send_error(c, 404);
        return send_file(c, path, vw_view_mime(rest), 1);
    }
    if (strncmp(rest, "photo/", 6) == 0) {
        const char *num = rest + 6;
        char *end;
        long i = strtol(num, &end, 10);
        pthread_mutex_lock(&v->lock);
        int ok = v->has_scene && num[0] >= '0' && num[0] <= '9' && !*end && i >= 0 && i < v->scene.n_views;
        if (ok) snprintf(path, sizeof path, "%s", v->scene.views[i].image_path);
        pthread_mutex_unlock(&v->lock);
        if (!ok) return send_error(c, 404);
        const char *img = path;
        const char *type = vw_view_mime(img);
        if (strncmp(type, "image/", 6) != 0) return send_error(c, 404);
        return send_file(c, img, type, 0);
    }
    return send_error(c, 404);
}

static enum MHD_Result handle(void *cls, struct MHD_Connection *c, const char *url, const char *method,
                              const char *version, const char *upload_data, size_t *upload_data_size, void **req) {
    vw_viewer *v = cls;
    if (strcmp(method, MHD_HTTP_METHOD_GET) != 0 && strcmp(method, MHD_HTTP_METHOD_HEAD) != 0)
        return send_error(c, 405);
    if (!host_ok(v, c)) return send_error(c, 403);
    if (url[0] != '/') return send_error(c, 403);
    char path[PATH_MAX];
    int code;
    if (strcmp(url, "/") == 0 || strcmp(url, "/index.html") == 0) {
        code = vw_view_resolve(path, sizeof path, v->assets, "index.html", VW_VIEW_FILES_ASSETS);
        return code == 200 ? send_file(c, path, vw_view_mime(path), 0) : send_error(c, code);
    }
    if (strncmp(url, "/app/", 5) == 0) {
        code = vw_view_resolve(path, sizeof path, v->assets, url + 5, VW_VIEW_FILES_ASSETS);
        return code == 200 ? send_file(c, path, vw_view_mime(path), 0) : send_error(c, code);
    }
    if (strncmp(url, "/run/", 5) == 0) {
        code = vw_view_resolve(path, sizeof path, v->run[0] ? v->run : NULL, url + 5, VW_VIEW_FILES_RUN);
        return code == 200 ? send_file(c, path, vw_view_mime(path), 1) : send_error(c, code);
    }
    if (strncmp(url, "/api/", 5) == 0) return route_api(v, c, url + 5);
    if (strstr(url, "..") || strstr(url, "//")) return send_error(c, 403);
    return send_error(c, 404);
}

static vw_status resolve_input(vw_viewer *v, vw_error *err) {
    const vw_view_options *o = &v->o;
    if (!o->assets || !realpath(o->assets, v->assets))
        return vw_error_set(err, VW_ERR_IO, o->assets ? o->assets : "(no assets)",
                            "the viewer's page is not there (make builds it: npm ci in web/, then cmake --build)");
    char index[PATH_MAX + 16];
    snprintf(index, sizeof index, "%s/index.html", v->assets);
    if (!vw_path_is_file(index))
        return vw_error_set(err, VW_ERR_IO, index, "the viewer's page is missing (make builds it)");
    char real[PATH_MAX];
    if (!o->input || !realpath(o->input, real))
        return vw_error_set(err, VW_ERR_IO, o->input ? o->input : "(no input)",
                            "no such file or folder (expected a run folder or a splat .ply)");
    if (vw_path_is_dir(real)) {
        snprintf(v->run, sizeof v->run, "%s", real);
        return VW_OK;
    }
    if (!vw_path_has_ext(real, ".ply"))
        return vw_error_set(err, VW_ERR_ARG, o->input, "not a run folder or a splat .ply");
    snprintf(v->file, sizeof v->file, "%s", real);
    return VW_OK;
}

static vw_status start_daemon(vw_viewer *v, vw_error *err) {
    struct sockaddr_in addr;
    memset(&addr, 0, sizeof addr);
    addr.sin_family = AF_INET;
    addr.sin_port = htons((uint16_t)v->o.port);
    if (inet_pton(AF_INET, v->o.host, &addr.sin_addr) != 1)
        return vw_error_set(err, VW_ERR_ARG, v->o.host, "not a numeric IPv4 address");
    v->daemon = MHD_start_daemon(MHD_USE_AUTO_INTERNAL_THREAD, (uint16_t)v->o.port, NULL, NULL, handle, v,
                                 MHD_OPTION_SOCK_ADDR, (struct sockaddr *)&addr, MHD_OPTION_THREAD_POOL_SIZE, 2u,
                                 MHD_OPTION_CONNECTION_LIMIT, (unsigned)v->o.max_connections,
                                 MHD_OPTION_CONNECTION_TIMEOUT, (unsigned)v->o.timeout_s, MHD_OPTION_END);
    if (!v->daemon)
        return vw_error_set(err, VW_ERR_IO, NULL, "cannot listen on %s:%d (in use? --port N picks another)", v->o.host,
                            v->o.port);
    const union MHD_DaemonInfo *info = MHD_get_daemon_info(v->daemon, MHD_DAEMON_INFO_BIND_PORT);
    v->port = info ? info->port : v->o.port;
    return VW_OK;
}

vw_status vw_view_start(vw_viewer **out, const vw_view_options *o, vw_error *err) {
    *out = NULL;
    if (o->max_connections < 1 || o->timeout_s < 1 || o->port < 0 || o->port > 65535 || !o->host)
        return vw_error_set(err, VW_ERR_ARG, NULL, "bad server options");
    vw_viewer *v = calloc(1, sizeof *v);
    if (!v) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory");
    v->o = *o;
    v->step = -1;
    pthread_mutex_init(&v->lock, NULL);
    vw_status s = resolve_input(v, err);
    if (s == VW_OK) s = vw_view_load_cameras(v, err);
    if (s == VW_OK) s = start_daemon(v, err);
    if (s != VW_OK) {
        vw_view_free(v);
        return s;
    }
    *out = v;
    return VW_OK;
}

int vw_view_port(const vw_viewer *v) {
    return v->port;
}

void vw_view_serve(vw_viewer *v, const volatile sig_atomic_t *stop) {
    const struct timespec tick = {0, 50 * 1000 * 1000};
    while (!*stop) {
        vw_view_refresh(v);
        for (double waited = 0; waited < v->o.poll_s && !*stop; waited += 0.05)
            nanosleep(&tick, NULL);
    }
}

static void remove_cache(const vw_viewer *v) {
    static const char *const names[] = {"checkpoint.ply", "world.glb"};
    char path[PATH_MAX + 32];
    for (int i = 0; i < 2; i++) {
        snprintf(path, sizeof path, "%s/%s", v->cache, names[i]);
        unlink(path);
    }
    rmdir(v->cache);
}

void vw_view_free(vw_viewer *v) {
    if (!v) return;
    if (v->daemon) MHD_stop_daemon(v->daemon);
    if (v->cache[0] && v->cache_is_temp) remove_cache(v);
    if (v->has_scene) vw_scene_free(&v->scene);
    free(v->cameras_json);
    pthread_mutex_destroy(&v->lock);
    free(v);
}
