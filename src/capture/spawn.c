#include "capture/spawn.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/fileio.h"

extern char **environ;

int vw_program_find(char *out, size_t out_size, const char *name) {
    if (strchr(name, '/')) {
        snprintf(out, out_size, "%s", name);
        return access(name, X_OK) == 0;
    }
    const char *path = getenv("PATH");
    if (!path) path = "/usr/bin:/bin";
    while (*path) {
        size_t n = strcspn(path, ":");
        if (n > 0 && n + strlen(name) + 2 <= out_size) {
            snprintf(out, out_size, "%.*s/%s", (int)n, path, name);
            if (access(out, X_OK) == 0) return 1;
        }
        path += n + (path[n] == ':');
    }
    return 0;
}

vw_status vw_tools_check(const vw_tool *tools, int n, vw_error *err) {
    char names[256] = "", packages[256] = "", path[VW_PATH_MAX];
    int missing = 0;
    for (int i = 0; i < n; i++) {
        if (vw_program_find(path, sizeof path, tools[i].program)) continue;
        size_t a = strlen(names), b = strlen(packages);
        snprintf(names + a, sizeof names - a, "%s%s", missing ? " and " : "", tools[i].program);
        if (!strstr(packages, tools[i].package)) snprintf(packages + b, sizeof packages - b, " %s", tools[i].package);
        missing++;
    }
    if (!missing) return VW_OK;
    return vw_error_set(err, VW_ERR_UNSUPPORTED, NULL,
                        "%s %s not installed (or not on PATH); install with: sudo apt-get install%s", names,
                        missing > 1 ? "are" : "is", packages);
}

typedef struct line_buf {
    char text[8192];
    size_t n;
    char last[512]; /* the last non-empty line, for the error message */
} line_buf;

static void emit_line(line_buf *lb, const vw_spawn *sp) {
    lb->text[lb->n] = 0;
    if (sp->log) fprintf(sp->log, "%s\n", lb->text);
    /* only quoted in a message: a longer line is cut at the buffer's end */
    if (lb->n && snprintf(lb->last, sizeof lb->last, "%s", lb->text) < 0) lb->last[0] = 0;
    if (sp->line) sp->line(sp->user, lb->text);
    if (sp->capture) {
        size_t have = strlen(sp->capture); /* kept up to capture_size, the rest dropped */
        if (have + 1 < sp->capture_size && snprintf(sp->capture + have, sp->capture_size - have, "%s\n", lb->text) < 0)
            sp->capture[have] = 0;
    }
    lb->n = 0;
}

/* Reads the child's output to its end, a line at a time. */
static void drain(int fd, const vw_spawn *sp, line_buf *lb) {
    char buf[4096];
    for (;;) {
        ssize_t got = read(fd, buf, sizeof buf);
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) break;
        for (ssize_t i = 0; i < got; i++) {
            char c = buf[i];
            if (c == '\n' || c == '\r') {
                if (lb->n || c == '\n') emit_line(lb, sp);
            } else if (lb->n + 1 < sizeof lb->text) {
                lb->text[lb->n++] = c;
            }
        }
    }
    if (lb->n) emit_line(lb, sp);
    if (sp->log) fflush(sp->log);
}

static vw_status wait_child(pid_t pid, const char *prog, const line_buf *lb, vw_error *err) {
    int st = 0;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR) return vw_error_set(err, VW_ERR_IO, prog, "waitpid: %s", strerror(errno));
    if (WIFEXITED(st) && WEXITSTATUS(st) == 0) return VW_OK;
    if (WIFSIGNALED(st))
        return vw_error_set(err, VW_ERR_IO, prog, "killed by signal %d; last output: %s", WTERMSIG(st),
                            lb->last[0] ? lb->last : "(none)");
    return vw_error_set(err, VW_ERR_IO, prog, "failed (exit status %d); last output: %s", WEXITSTATUS(st),
                        lb->last[0] ? lb->last : "(none)");
}

vw_status vw_spawn_run(const vw_spawn *sp, vw_error *err) {
    const char *prog = sp->argv[0];
    if (sp->capture && sp->capture_size) sp->capture[0] = 0;
    int fds[2];
    if (pipe(fds) != 0) return vw_error_set(err, VW_ERR_IO, prog, "pipe: %s", strerror(errno));
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addclose(&fa, fds[1]);
    pid_t pid;
    int rc = posix_spawnp(&pid, prog, &fa, NULL, sp->argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    if (rc != 0) {
        close(fds[0]);
        return vw_error_set(err, VW_ERR_IO, prog, "cannot start: %s", strerror(rc));
    }
    line_buf lb = {.n = 0};
    drain(fds[0], sp, &lb);
    close(fds[0]);
    return wait_child(pid, prog, &lb, err);
}
