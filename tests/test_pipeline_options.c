/* Tests of the options tables (pipeline/options.h) and the training options' one source of
 * defaults (vw_train_defaults, vw_run_train_defaults): a value set alone leaves the others at their
 * defaults (the veggie weight without the dropout cap), zero is a value, config.json round-trips,
 * out-of-range values are refused naming the option, and a struct the defaults did not fill is
 * refused by the trainer with a message. */
#include <math.h>
#include <string.h>

#include "pipeline/train_run.h"
#include "train_fixtures.h"
#include "veggie/regularizer.h"
#include "vw_test.h"

static const vw_opt *find(const char *name) {
    for (int i = 0; i < VW_RUN_TRAIN_N_OPTS; i++)
        if (strcmp(vw_run_train_opts[i].name, name) == 0) return &vw_run_train_opts[i];
    return NULL;
}

/* Every row names a distinct option and a field inside the struct. */
static void test_table_is_sound(void) {
    for (int i = 0; i < VW_RUN_TRAIN_N_OPTS; i++) {
        const vw_opt *o = &vw_run_train_opts[i];
        VW_CHECK(o->name && o->help && o->offset < sizeof(vw_run_train_options));
        for (int j = 0; j < i; j++)
            if (strcmp(o->name, vw_run_train_opts[j].name) == 0) vw_test_fail(__FILE__, __LINE__, "%s twice", o->name);
    }
}

/* Setting only the veggie weight keeps the dropout cap and the start step at their defaults. */
static void test_one_value_keeps_the_others(void) {
    vw_run_train_options o, d;
    vw_run_train_defaults(&o);
    d = o;
    vw_error err;
    VW_REQUIRE_OK(vw_opt_set(find("veggie-weight"), &o, "0.5", &err), &err);
    VW_CHECK_NEAR(o.train.veggie.lambda, 0.5, 1e-7);
    VW_CHECK_NEAR(o.train.veggie.rho, VW_VEGGIE_DEFAULT_RHO, 0);
    VW_CHECK_INT(o.train.veggie.start_step, VW_VEGGIE_DEFAULT_START);
    VW_CHECK_NEAR(o.train.veggie.tolerance, d.train.veggie.tolerance, 0);
    /* the same through config.json: a saved file with only the weight */
    vw_run_train_defaults(&o);
    cJSON *obj = cJSON_Parse("{\"veggie-weight\": 0.25}");
    VW_REQUIRE_OK(vw_opts_from_json(vw_run_train_opts, VW_RUN_TRAIN_N_OPTS, &o, obj, "config.json", &err), &err);
    cJSON_Delete(obj);
    VW_CHECK_NEAR(o.train.veggie.lambda, 0.25, 1e-7);
    VW_CHECK_NEAR(o.train.veggie.rho, VW_VEGGIE_DEFAULT_RHO, 0);
    VW_CHECK_INT(o.train.iterations, VW_TRAIN_ITERATIONS);
}

/* Zero is a value: --sh-degree 0 and --ssim-lambda 0 stay 0 through the trainer's resolution. */
static void test_zero_is_a_value(void) {
    vw_run_train_options o;
    vw_run_train_defaults(&o);
    vw_error err;
    VW_REQUIRE_OK(vw_opt_set(find("sh-degree"), &o, "0", &err), &err);
    VW_REQUIRE_OK(vw_opt_set(find("ssim-lambda"), &o, "0", &err), &err);
    VW_REQUIRE_OK(vw_opt_set(find("no-veggie"), &o, NULL, &err), &err);
    vw_train_options_resolve(&o.train);
    VW_CHECK_INT(o.train.sh_degree, 0);
    VW_CHECK_NEAR(o.train.ssim_lambda, 0, 0);
    VW_CHECK_INT(o.train.use_veggie, 0);
}

static void test_range_and_type_errors(void) {
    vw_run_train_options o;
    vw_run_train_defaults(&o);
    vw_error err;
    VW_CHECK(vw_opt_set(find("iterations"), &o, "-5", &err) == VW_ERR_ARG);
    VW_CHECK(strstr(err.msg, "--iterations") && strstr(err.msg, "-5"));
    VW_CHECK(vw_opt_set(find("iterations"), &o, "1.5", &err) == VW_ERR_ARG);
    VW_CHECK(vw_opt_set(find("veggie-dropout"), &o, "sometimes", &err) == VW_ERR_ARG);
    VW_CHECK(strstr(err.msg, "repeated|single|none") != NULL);
    VW_CHECK(vw_opt_set(find("background"), &o, "1,2", &err) == VW_ERR_ARG);
    VW_CHECK_INT(o.train.iterations, VW_TRAIN_ITERATIONS); /* untouched by the failures */
    cJSON *obj = cJSON_Parse("{\"iterations\": \"many\"}");
    VW_CHECK(vw_opts_from_json(vw_run_train_opts, VW_RUN_TRAIN_N_OPTS, &o, obj, "RUN/config.json", &err) ==
             VW_ERR_FORMAT);
    VW_CHECK(strstr(err.msg, "RUN/config.json") && strstr(err.msg, "iterations"));
    cJSON_Delete(obj);
}

/* Written out and read back, every option keeps its value (but -o, --resume and --stop-after, which
 * a resume does not take from the file). */
static void test_json_round_trip(void) {
    vw_run_train_options a, b;
    vw_run_train_defaults(&a);
    vw_error err;
    const char *set[][2] = {{"iterations", "1234"},     {"seed", "77"},         {"background", "1,0.5,0"},
                            {"veggie-dropout", "none"}, {"no-veggie", NULL},    {"assets", "meshes/"},
                            {"densify-until", "-1"},    {"inject-nan-at", "9"}, {"stop-after", "5"}};
    for (size_t i = 0; i < sizeof set / sizeof set[0]; i++)
        VW_REQUIRE_OK(vw_opt_set(find(set[i][0]), &a, set[i][1], &err), &err);
    cJSON *obj = vw_opts_to_json(vw_run_train_opts, VW_RUN_TRAIN_N_OPTS, &a);
    VW_REQUIRE(obj);
    VW_CHECK(cJSON_IsNumber(cJSON_GetObjectItem(obj, "no-veggie")) && cJSON_GetObjectItem(obj, "no-veggie")->valueint);
    vw_run_train_defaults(&b);
    VW_REQUIRE_OK(vw_opts_from_json(vw_run_train_opts, VW_RUN_TRAIN_N_OPTS, &b, obj, "config.json", &err), &err);
    for (int i = 0; i < VW_RUN_TRAIN_N_OPTS; i++) {
        const vw_opt *o = &vw_run_train_opts[i];
        if (o->flags & VW_OPT_NOT_RESUMED) continue;
        char x[128], y[128];
        vw_opt_format(x, sizeof x, o, &a);
        vw_opt_format(y, sizeof y, o, &b);
        if (strcmp(x, y) != 0) vw_test_fail(__FILE__, __LINE__, "--%s: wrote %s, read %s", o->name, x, y);
    }
    VW_CHECK_INT(b.train.stop_after, 0);
    cJSON_Delete(obj);
}

/* The defaults --help prints come from the defaults struct. */
static void test_format_defaults(void) {
    vw_run_train_options d;
    vw_run_train_defaults(&d);
    char s[64];
    vw_opt_format(s, sizeof s, find("iterations"), &d);
    VW_CHECK_STR(s, "30000");
    vw_opt_format(s, sizeof s, find("ssim-lambda"), &d);
    VW_CHECK_STR(s, "0.2");
    vw_opt_format(s, sizeof s, find("veggie-dropout"), &d);
    VW_CHECK_STR(s, "repeated");
    vw_opt_format(s, sizeof s, find("background"), &d);
    VW_CHECK_STR(s, "0");
}

/* The trainer refuses options the defaults did not fill, and keeps the cap of a weight set alone. */
static void test_trainer_checks_options(void) {
    fixture f;
    VW_REQUIRE(fixture_make(&f, 20, 3, 16, 2) == 0);
    vw_gaussians init;
    VW_REQUIRE(fixture_init(&init, &f, 20, 0.05f, 4) == 0);
    vw_catalog cat;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_builtin(&cat, &err), &err);
    vw_train_options o;
    memset(&o, 0, sizeof o);
    vw_trainer t;
    VW_CHECK(vw_trainer_init(&t, &o, &f.data, &init, NULL, &err) == VW_ERR_ARG);
    VW_CHECK(strstr(err.msg, "iterations") && strstr(err.msg, "vw_train_defaults"));
    vw_train_defaults(&o);
    o.catalog = &cat;
    o.veggie.lambda = 0.05f;
    VW_REQUIRE_OK(vw_trainer_init(&t, &o, &f.data, &init, NULL, &err), &err);
    VW_CHECK_NEAR(t.opt.veggie.rho, VW_VEGGIE_DEFAULT_RHO, 0);
    VW_CHECK_NEAR(t.opt.veggie.lambda, 0.05, 1e-7);
    vw_trainer_free(&t);
    o.veggie.rho = 0;
    VW_CHECK(vw_trainer_init(&t, &o, &f.data, &init, NULL, &err) == VW_ERR_ARG);
    VW_CHECK(strstr(err.msg, "rho") != NULL);
    vw_catalog_free(&cat);
    vw_gaussians_free(&init);
    fixture_free(&f);
}

int main(void) {
    VW_RUN(test_table_is_sound);
    VW_RUN(test_one_value_keeps_the_others);
    VW_RUN(test_zero_is_a_value);
    VW_RUN(test_range_and_type_errors);
    VW_RUN(test_json_round_trip);
    VW_RUN(test_format_defaults);
    VW_RUN(test_trainer_checks_options);
    return vw_test_finish();
}
