#include <stdio.h>

#include "cli/commands.h"

int vw_cli_fail(const char *cmd, const char *msg) {
    fprintf(stderr, "veggie %s: %s\n", cmd, msg);
    return 1;
}
