/* Tier 2: `veggie veggify` on a splat trained by another tool (gsplat's train-1000.ply): the output
 * has veggie and veggie_perm, reads back, matches the library's assignment and respects the cap. */
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "data/splat_ply.h"
#include "veggie/catalog.h"
#include "veggie/regularizer.h"
#include "vw_test.h"

static void test_veggify_train1000(void) {
    const char *in = vw_test_data("gsplat_ply_train1000/train-1000.ply");
    const char *exe = getenv("VW_VEGGIE");
    if (!in || !exe) {
        printf("  (no shared data or no veggie binary: skipped)\n");
        return;
    }
    const char *dir = vw_test_tmpdir("test_data_veggify/run");
    VW_REQUIRE(dir);
    char out[4096], cmd[16384], log[4096];
    vw_path_join(out, sizeof out, dir, "veg.ply", NULL);
    vw_path_join(log, sizeof log, dir, "log.txt", NULL);
    snprintf(cmd, sizeof cmd, "'%s' veggify '%s' -o '%s' --compare > '%s' 2>&1", exe, in, out, log);
    VW_CHECK_INT(system(cmd), 0);
    vw_splat a, b;
    vw_error err;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    VW_REQUIRE_OK(vw_splat_read(&a, in, &err), &err);
    VW_REQUIRE_OK(vw_splat_read(&b, out, &err), &err);
    VW_REQUIRE(b.assign.veggie && b.assign.perm);
    VW_CHECK_INT(b.g.n, a.g.n);
    VW_CHECK_INT(b.sh_degree, a.sh_degree);
    /* Same Gaussians, bit for bit. */
    const float *la = vw_log_scales(&a.g), *lb = vw_log_scales(&b.g);
    VW_CHECK(memcmp(la, lb, (size_t)a.g.n * 3 * sizeof *la) == 0);
    vw_catalog c;
    VW_REQUIRE_OK(vw_catalog_builtin(&c, &err), &err);
    vw_assignment as = {0};
    vw_veggie_options o;
    vw_veggie_options_default(&o);
    vw_veggie_stats st;
    VW_REQUIRE_OK(vw_veggie_assign_once(&as, NULL, &st, &a.g, &c, &o, NULL, &err), &err);
    const int16_t *veg = as.veggie;
    const uint8_t *perm = as.perm;
    VW_CHECK(memcmp(veg, b.assign.veggie, (size_t)a.g.n * sizeof *veg) == 0);
    VW_CHECK(memcmp(perm, b.assign.perm, (size_t)a.g.n) == 0);
    VW_CHECK(st.max_share <= o.rho + 1e-6f);
    int counts[VW_CATALOG_MAX] = {0};
    for (int i = 0; i < b.g.n; i++) {
        VW_REQUIRE(b.assign.veggie[i] >= 0 && b.assign.veggie[i] < c.n && b.assign.perm[i] < 6);
        counts[b.assign.veggie[i]]++;
    }
    for (int v = 0; v < c.n; v++)
        VW_CHECK(counts[v] <= (int)(o.rho * b.g.n));
    printf("  mean D %.3f, median D %.3f, max share %.3f, entropy %.3f\n", (double)st.mean_d, (double)st.median_d,
           (double)st.max_share, (double)st.entropy_norm);
    /* Bad input: a missing file fails with its name, exit 1, and no output. */
    char missing[4096], out2[4096];
    vw_path_join(missing, sizeof missing, dir, "missing.ply", NULL);
    vw_path_join(out2, sizeof out2, dir, "never.ply", NULL);
    snprintf(cmd, sizeof cmd, "'%s' veggify '%s' -o '%s' > '%s' 2>&1", exe, missing, out2, log);
    int rc = system(cmd);
    VW_CHECK(rc != 0);
    VW_CHECK(!vw_path_is_file(out2));
    char *text;
    size_t size;
    VW_REQUIRE_OK(vw_read_file(&text, &size, log, 0, &err), &err);
    VW_CHECK(strstr(text, "missing.ply") != NULL);
    free(text);
    vw_assignment_free(&as);
    vw_catalog_free(&c);
    vw_splat_free(&a);
    vw_splat_free(&b);
}

int main(void) {
    VW_RUN(test_veggify_train1000);
    return vw_test_finish();
}
