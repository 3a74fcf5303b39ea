/* main.c: `veggie <command> [options]`, dispatch only. Every command lives in cmd_<name>.c. */
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"
#include "core/malloc_policy.h"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"run", vw_cmd_run, "photos, a video or a dataset to a Veggie World, every stage: veggie run INPUT -o OUT"},
    {"process", vw_cmd_process, "camera poses for photos or a video (COLMAP): veggie process PHOTOS -o DATA"},
    {"train", vw_cmd_train, "train a Gaussian splat with the veggie regularizer: veggie train DATA -o RUN"},
    {"veggify", vw_cmd_veggify, "assign vegetables to any 3DGS .ply (post hoc): veggie veggify SPLAT.ply -o VEG"},
    {"render", vw_cmd_render, "render the Veggie World: dataset views and turntables"},
    {"export", vw_cmd_export, "export glTF (instanced), an instance PLY and a Blender script"},
    {"eval", vw_cmd_eval, "PSNR/SSIM of splat and Veggie World on held-out views, fit statistics"},
    {"catalog", vw_cmd_catalog, "list the vegetables and render a contact sheet"},
    {"info", vw_cmd_info, "summarise a dataset, a splat .ply, a veggie file or a run"},
    {"demo", vw_cmd_demo, "the whole pipeline on a built-in scene, no download"},
    {"view", vw_cmd_view, "a local web viewer of the splat and the world, live while training: veggie view RUN"},
};
enum { N_COMMANDS = sizeof commands / sizeof commands[0] };

static void usage(FILE *fp) {
    fprintf(fp, "usage: veggie <command> [options]   (veggie <command> --help for its options)\n\ncommands:\n");
    for (int i = 0; i < N_COMMANDS; i++)
        fprintf(fp, "  %-9s %s\n", commands[i].name, commands[i].summary);
}

int main(int argc, char **argv) {
    vw_malloc_policy();
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return 0;
    }
    for (int i = 0; i < N_COMMANDS; i++)
        if (strcmp(argv[1], commands[i].name) == 0) return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "veggie: unknown command '%s' (veggie --help lists the commands)\n", argv[1]);
    return 2;
}
