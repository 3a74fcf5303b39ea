#include "cli/args.h"
#include "cli/commands.h"

int vw_cmd_catalog(int argc, char **argv) {
    static const vw_cmd_spec spec = {"catalog", "[options]", "Not available yet: the vegetable catalog (issue 4).", NULL, 0, 0, VW_ARGS_MAX_POSITIONAL};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    return vw_cli_not_yet("catalog", "the vegetable catalog (issue 4)");
}
