/* commands.h: the subcommands of `veggie`, one file each (cmd_<name>.c).
 * Each takes argc/argv with argv[0] the command name and returns the process exit code:
 * 0 success, 1 failure (bad input, I/O), 2 bad usage. */
#ifndef VW_COMMANDS_H
#define VW_COMMANDS_H

#include <signal.h>

int vw_cmd_process(int argc, char **argv);
int vw_cmd_train(int argc, char **argv);
int vw_cmd_veggify(int argc, char **argv);
int vw_cmd_render(int argc, char **argv);
int vw_cmd_export(int argc, char **argv);
int vw_cmd_eval(int argc, char **argv);
int vw_cmd_catalog(int argc, char **argv);
int vw_cmd_info(int argc, char **argv);
int vw_cmd_demo(int argc, char **argv);
int vw_cmd_view(int argc, char **argv);
int vw_cmd_run(int argc, char **argv);

/* Prints "veggie <cmd>: <message>" to stderr and returns 1: the one way commands report errors. */
int vw_cli_fail(const char *cmd, const char *msg);

/* SIGINT and SIGTERM set the flag returned (cleared now) instead of killing the process, so a
 * stage can checkpoint and stop; release restores the default handlers. */
const volatile sig_atomic_t *vw_cli_catch_interrupts(void);
void vw_cli_release_interrupts(void);

#endif
