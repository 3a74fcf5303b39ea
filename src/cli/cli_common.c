#include <stdio.h>

#include "cli/commands.h"

int vw_cli_fail(const char *cmd, const char *msg) {
    fprintf(stderr, "veggie %s: %s\n", cmd, msg);
    return 1;
}

int vw_cli_not_yet(const char *cmd, const char *what) {
    fprintf(stderr, "veggie %s: not available yet: %s has not landed in this build\n", cmd, what);
    return 1;
}
