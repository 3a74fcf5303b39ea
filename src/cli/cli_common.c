#include <signal.h>
#include <stdio.h>

#include "cli/commands.h"

int vw_cli_fail(const char *cmd, const char *msg) {
    fprintf(stderr, "veggie %s: %s\n", cmd, msg);
    return 1;
}

static volatile sig_atomic_t g_interrupt;

static void on_signal(int sig) {
    (void)sig;
    g_interrupt = 1;
}

const volatile sig_atomic_t *vw_cli_catch_interrupts(void) {
    g_interrupt = 0;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    return &g_interrupt;
}

void vw_cli_release_interrupts(void) {
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
}
