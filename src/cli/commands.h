/* commands.h: the subcommands of `veggie`, one file each (cmd_<name>.c).
 * Each takes argc/argv with argv[0] the command name and returns the process exit code:
 * 0 success, 1 failure (bad input, I/O), 2 bad usage. */
#ifndef VW_COMMANDS_H
#define VW_COMMANDS_H

int vw_cmd_train(int argc, char **argv);
int vw_cmd_veggify(int argc, char **argv);
int vw_cmd_render(int argc, char **argv);
int vw_cmd_export(int argc, char **argv);
int vw_cmd_eval(int argc, char **argv);
int vw_cmd_catalog(int argc, char **argv);
int vw_cmd_info(int argc, char **argv);
int vw_cmd_demo(int argc, char **argv);
int vw_cmd_view(int argc, char **argv);

/* Prints "veggie <cmd>: <message>" to stderr and returns 1: the one way commands report errors. */
int vw_cli_fail(const char *cmd, const char *msg);

#endif
