/* test_outliers.c: the floater filter (world/outliers.h) and the connected pieces
 * (world/components.h) on point sets whose answer is known, and both without memory: a
 * VW_ERR_NOMEM naming the work at every block they ask for, and nothing left allocated. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "world/components.h"
#include "world/outliers.h"
#include "vw_test.h"

enum { N_GRID = 6, N_BALL = N_GRID * N_GRID * N_GRID, N_FAR = 3, N_PTS = N_BALL + N_FAR };

/* A 6 x 6 x 6 lattice of spacing 0.1 from the origin, and N_FAR lone points far out. */
static void lattice_and_floaters(float *pts) {
    int i = 0;
    for (int z = 0; z < N_GRID; z++)
        for (int y = 0; y < N_GRID; y++)
            for (int x = 0; x < N_GRID; x++, i++) {
                pts[3 * i] = 0.1f * x;
                pts[3 * i + 1] = 0.1f * y;
                pts[3 * i + 2] = 0.1f * z;
            }
    static const float far[N_FAR][3] = {{5, 0, 0}, {0, -6, 0}, {0, 0, 7}};
    for (int k = 0; k < N_FAR; k++, i++)
        memcpy(pts + 3 * i, far[k], sizeof far[k]);
}

static void test_outliers_marks_floaters(void) {
    float pts[3 * N_PTS], knn = -1;
    uint8_t out[N_PTS];
    lattice_and_floaters(pts);
    vw_error err;
    vw_test_counting cnt = {0, 0, 0};
    vw_allocator alloc = vw_test_counting_allocator(&cnt);
    VW_REQUIRE_OK(vw_outliers(out, &knn, pts, N_PTS, VW_OUTLIER_STD_DEFAULT, &alloc, &err), &err);
    int n_marked = 0;
    for (int i = 0; i < N_PTS; i++)
        n_marked += out[i];
    VW_CHECK_INT(n_marked, N_FAR);
    for (int i = N_BALL; i < N_PTS; i++)
        VW_CHECK_INT(out[i], 1);
    /* Half the lattice's points have their 8 nearest within about 0.14. */
    VW_CHECK(knn > 0.09f && knn < 0.15f);
    VW_CHECK(cnt.calls > 0);
    VW_CHECK_INT(cnt.live, 0);
    /* Too few points to judge: nothing marked, no memory asked for. */
    cnt.calls = 0;
    VW_REQUIRE_OK(vw_outliers(out, &knn, pts, VW_OUTLIER_NEIGHBOURS, 2.0f, &alloc, &err), &err);
    VW_CHECK_INT(cnt.calls, 0);
    VW_CHECK(knn == 0 && out[0] == 0);
}

static void test_components_two_pieces(void) {
    float pts[3 * N_PTS];
    int label[N_PTS], sizes[N_PTS], n_labels = -1;
    lattice_and_floaters(pts);
    vw_error err;
    vw_test_counting cnt = {0, 0, 0};
    vw_allocator alloc = vw_test_counting_allocator(&cnt);
    /* Cells of 0.15: the lattice is one piece, each far point its own. */
    VW_REQUIRE_OK(vw_components(label, &n_labels, sizes, pts, N_PTS, 0.15f, &alloc, &err), &err);
    VW_CHECK_INT(n_labels, 1 + N_FAR);
    for (int i = 0; i < N_BALL; i++)
        VW_CHECK_INT(label[i], label[0]);
    VW_CHECK_INT(sizes[label[0]], N_BALL);
    for (int i = N_BALL; i < N_PTS; i++)
        VW_CHECK_INT(sizes[label[i]], 1);
    VW_CHECK_INT(cnt.live, 0);
}

/* Every block either asks for, refused in turn: VW_ERR_NOMEM with a message, nothing left. */
static void test_without_memory(void) {
    float pts[3 * N_PTS], knn = -1;
    uint8_t out[N_PTS];
    int label[N_PTS], sizes[N_PTS], n_labels = -1;
    lattice_and_floaters(pts);
    vw_error err;
    long blocks[2] = {0, 0};
    for (int which = 0; which < 2; which++) {
        vw_test_counting cnt = {0, 0, 0};
        vw_allocator alloc = vw_test_counting_allocator(&cnt);
        vw_status s = which == 0 ? vw_outliers(out, &knn, pts, N_PTS, 2.0f, &alloc, &err)
                                 : vw_components(label, &n_labels, sizes, pts, N_PTS, 0.15f, &alloc, &err);
        VW_REQUIRE_OK(s, &err);
        blocks[which] = cnt.calls;
    }
    VW_CHECK(blocks[0] >= 2 && blocks[1] >= 2);
    for (long f = 1; f <= blocks[0]; f++) {
        vw_test_counting cnt = {0, 0, f};
        vw_allocator alloc = vw_test_counting_allocator(&cnt);
        memset(out, 7, sizeof out);
        VW_CHECK_FAILS(vw_outliers(out, &knn, pts, N_PTS, 2.0f, &alloc, &err), &err, VW_ERR_NOMEM,
                       "no memory for the outlier filter over 219 points");
        VW_CHECK_INT(cnt.live, 0);
        VW_CHECK(out[0] == 0 && out[N_PTS - 1] == 0 && knn == 0);
    }
    for (long f = 1; f <= blocks[1]; f++) {
        vw_test_counting cnt = {0, 0, f};
        vw_allocator alloc = vw_test_counting_allocator(&cnt);
        n_labels = -1;
        VW_CHECK_FAILS(vw_components(label, &n_labels, sizes, pts, N_PTS, 0.15f, &alloc, &err), &err, VW_ERR_NOMEM,
                       "no memory to find the connected pieces of 219 points");
        VW_CHECK_INT(cnt.live, 0);
        VW_CHECK_INT(n_labels, 0);
    }
}

int main(void) {
    VW_RUN(test_outliers_marks_floaters);
    VW_RUN(test_components_two_pieces);
    VW_RUN(test_without_memory);
    return vw_test_finish();
}
