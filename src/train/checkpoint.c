/* checkpoint.c: the trainer's state in one binary file (native little-endian floats).
 *
 * Layout: magic "VWCKPT" 0 1, u32 version, u32 floats per Gaussian (59), i64 step, i64 Adam t,
 * u64 PCG state, u64 PCG increment, i32 n, f64 seconds, i32 metrics rows, i32 evaluation points,
 * f32 beta1 beta2 eps; then for the parameters, the first and the second moments each group's
 * n * width floats in group order; then the densification accumulators (grad_sum f32[n],
 * vis_count i32[n], max_screen f32[n]); the metrics rows and evaluation points as records; last,
 * u64 FNV-1a of every byte before it. Written through vw_atomic_* (never half a file).
 */
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "train/train.h"

static const char MAGIC[8] = {'V', 'W', 'C', 'K', 'P', 'T', 0, 1};
#define VERSION 1u
#define FNV_OFFSET 1469598103934665603ULL /* FNV-1a 64-bit */
#define FNV_PRIME 1099511628211ULL
#define MAX_GAUSSIANS 200000000

typedef struct hashed_file {
    FILE *fp;
    uint64_t hash;
    int failed;
} hashed_file;

static void hash_bytes(uint64_t *h, const void *data, size_t n) {
    const unsigned char *p = data;
    uint64_t x = *h;
    for (size_t i = 0; i < n; i++)
        x = (x ^ p[i]) * FNV_PRIME;
    *h = x;
}

static void put(hashed_file *f, const void *data, size_t n) {
    if (f->failed || n == 0) return;
    hash_bytes(&f->hash, data, n);
    if (fwrite(data, 1, n, f->fp) != n) f->failed = 1;
}

static void get(hashed_file *f, void *data, size_t n) {
    if (f->failed || n == 0) return;
    if (fread(data, 1, n, f->fp) != n) {
        f->failed = 1;
        return;
    }
    hash_bytes(&f->hash, data, n);
}

typedef struct header {
    char magic[8];
    uint32_t version, stride;
    int64_t step, adam_t;
    uint64_t rng_state, rng_inc;
    int32_t n;
    double seconds;
    int32_t n_metrics, n_evals;
    float beta1, beta2, eps;
} header;

static void io(hashed_file *f, void *data, size_t n, int writing) {
    if (writing)
        put(f, data, n);
    else
        get(f, data, n);
}

static void io_header(hashed_file *f, header *h, int w) {
    io(f, h->magic, 8, w);
    io(f, &h->version, 4, w);
    io(f, &h->stride, 4, w);
    io(f, &h->step, 8, w);
    io(f, &h->adam_t, 8, w);
    io(f, &h->rng_state, 8, w);
    io(f, &h->rng_inc, 8, w);
    io(f, &h->n, 4, w);
    io(f, &h->seconds, 8, w);
    io(f, &h->n_metrics, 4, w);
    io(f, &h->n_evals, 4, w);
    io(f, &h->beta1, 4, w);
    io(f, &h->beta2, 4, w);
    io(f, &h->eps, 4, w);
}

static void put_gaussians(hashed_file *f, const vw_gaussians *g) {
    for (int k = 0; k < VW_G_COUNT; k++)
        put(f, g->group[k], (size_t)g->n * vw_group_width[k] * sizeof(float));
}

static void get_gaussians(hashed_file *f, vw_gaussians *g) {
    for (int k = 0; k < VW_G_COUNT; k++)
        get(f, g->group[k], (size_t)g->n * vw_group_width[k] * sizeof(float));
}

vw_status vw_checkpoint_write(const char *path, const vw_trainer *t, vw_error *err) {
    vw_atomic_file af;
    vw_status s = vw_atomic_open(&af, path, err);
    if (s != VW_OK) return s;
    hashed_file f = {af.fp, FNV_OFFSET, 0};
    header h;
    memset(&h, 0, sizeof h);
    memcpy(h.magic, MAGIC, 8);
    h.version = VERSION;
    h.stride = (uint32_t)vw_gaussians_stride();
    h.step = t->step;
    h.adam_t = t->adam.t;
    h.rng_state = t->rng.state;
    h.rng_inc = t->rng.inc;
    h.n = t->params.n;
    h.seconds = t->seconds;
    h.n_metrics = t->n_metrics;
    h.n_evals = t->n_evals;
    h.beta1 = t->adam.beta1;
    h.beta2 = t->adam.beta2;
    h.eps = t->adam.eps;
    io_header(&f, &h, 1);
    put_gaussians(&f, &t->params);
    put_gaussians(&f, &t->adam.m);
    put_gaussians(&f, &t->adam.v);
    put(&f, t->dens.grad_sum, (size_t)h.n * sizeof(float));
    put(&f, t->dens.vis_count, (size_t)h.n * sizeof(int32_t));
    put(&f, t->dens.max_screen, (size_t)h.n * sizeof(float));
    put(&f, t->metrics, (size_t)t->n_metrics * sizeof *t->metrics);
    put(&f, t->evals, (size_t)t->n_evals * sizeof *t->evals);
    uint64_t sum = f.hash;
    if (!f.failed && fwrite(&sum, 8, 1, af.fp) != 1) f.failed = 1;
    if (f.failed) {
        vw_atomic_abort(&af);
        return vw_error_set(err, VW_ERR_IO, path, "write failed (disk full?)");
    }
    return vw_atomic_commit(&af, err);
}

static vw_status resize_state(vw_trainer *t, int n, int n_metrics, int n_evals, vw_error *err) {
    vw_status s;
    if ((s = vw_gaussians_reserve(&t->params, n, err)) != VW_OK) return s;
    if ((s = vw_gaussians_reserve(&t->adam.m, n, err)) != VW_OK) return s;
    if ((s = vw_gaussians_reserve(&t->adam.v, n, err)) != VW_OK) return s;
    if ((s = vw_gaussians_reserve(&t->grads, n, err)) != VW_OK) return s;
    t->params.n = t->adam.m.n = t->adam.v.n = n;
    if ((s = vw_densify_state_reset(&t->dens, n, err)) != VW_OK) return s;
    if (n_metrics > t->cap_metrics) {
        void *p = realloc(t->metrics, (size_t)n_metrics * sizeof *t->metrics);
        if (!p) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate %d metrics rows", n_metrics);
        t->metrics = p;
        t->cap_metrics = n_metrics;
    }
    if (n_evals > t->cap_evals) {
        void *p = realloc(t->evals, (size_t)n_evals * sizeof *t->evals);
        if (!p) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate %d evaluation points", n_evals);
        t->evals = p;
        t->cap_evals = n_evals;
    }
    return VW_OK;
}

/* 1 when the three floats at p are not all +0 (bit for bit: a -0 moment would change sign under
 * an update with a zero gradient). */
static int any_bits(const float *p) {
    uint32_t u[3];
    memcpy(u, p, sizeof u);
    return (u[0] | u[1] | u[2]) != 0;
}

/* The SH-rest coefficients whose moments are not all +0 (a prefix count), so that the trainer
 * keeps updating them whatever degree the run is at (train.h sh_rest_live). */
static int live_rest_coeffs(const vw_adam *a) {
    int live = 0;
    size_t w = (size_t)vw_group_width[VW_G_SH_REST];
    for (int i = 0; i < a->m.n; i++) {
        const float *m = a->m.group[VW_G_SH_REST] + (size_t)i * w, *v = a->v.group[VW_G_SH_REST] + (size_t)i * w;
        for (int k = VW_SH_REST_COEFFS - 1; k >= live; k--)
            if (any_bits(m + 3 * k) || any_bits(v + 3 * k)) {
                live = k + 1;
                break;
            }
    }
    return live;
}

vw_status vw_checkpoint_read(vw_trainer *t, const char *path, vw_error *err) {
    FILE *fp = fopen(path, "rb");
    if (!fp) return vw_error_set(err, VW_ERR_IO, path, "cannot open the checkpoint");
    hashed_file f = {fp, FNV_OFFSET, 0};
    header h;
    memset(&h, 0, sizeof h);
    io_header(&f, &h, 0);
    vw_status s = VW_OK;
    if (f.failed || memcmp(h.magic, MAGIC, 8) != 0) {
        s = vw_error_set(err, VW_ERR_FORMAT, path, "not a veggie checkpoint");
    } else if (h.version != VERSION) {
        s = vw_error_set(err, VW_ERR_UNSUPPORTED, path, "checkpoint version %u, this build reads %u", h.version,
                         VERSION);
    } else if (h.stride != (uint32_t)vw_gaussians_stride()) {
        s = vw_error_set(err, VW_ERR_FORMAT, path, "%u floats per Gaussian, expected %d", h.stride,
                         vw_gaussians_stride());
    } else if (h.n < 0 || h.n > MAX_GAUSSIANS || h.step < 0 || h.n_metrics < 0 || h.n_evals < 0 ||
               h.n_metrics > h.step + 1 || h.n_evals > h.step + 1 || !(h.rng_inc & 1)) {
        s = vw_error_set(err, VW_ERR_FORMAT, path, "corrupt header (n %d, step %lld)", h.n, (long long)h.step);
    }
    if (s == VW_OK) s = resize_state(t, h.n, h.n_metrics, h.n_evals, err);
    if (s == VW_OK) {
        get_gaussians(&f, &t->params);
        get_gaussians(&f, &t->adam.m);
        get_gaussians(&f, &t->adam.v);
        get(&f, t->dens.grad_sum, (size_t)h.n * sizeof(float));
        get(&f, t->dens.vis_count, (size_t)h.n * sizeof(int32_t));
        get(&f, t->dens.max_screen, (size_t)h.n * sizeof(float));
        get(&f, t->metrics, (size_t)h.n_metrics * sizeof *t->metrics);
        get(&f, t->evals, (size_t)h.n_evals * sizeof *t->evals);
        uint64_t sum = 0, expect = f.hash;
        if (f.failed || fread(&sum, 8, 1, fp) != 1)
            s = vw_error_set(err, VW_ERR_FORMAT, path, "truncated checkpoint");
        else if (sum != expect)
            s = vw_error_set(err, VW_ERR_FORMAT, path, "checksum mismatch: the checkpoint is corrupt");
        else if (fgetc(fp) != EOF)
            s = vw_error_set(err, VW_ERR_FORMAT, path, "trailing bytes after the checksum");
    }
    fclose(fp);
    if (s != VW_OK) {
        /* leave a consistent (empty) state rather than half a checkpoint */
        t->params.n = t->adam.m.n = t->adam.v.n = t->grads.n = 0;
        t->n_metrics = t->n_evals = 0;
        vw_densify_state_reset(&t->dens, 0, NULL);
        return s;
    }
    t->step = h.step;
    t->adam.t = h.adam_t;
    t->adam.beta1 = h.beta1;
    t->adam.beta2 = h.beta2;
    t->adam.eps = h.eps;
    t->rng.state = h.rng_state;
    t->rng.inc = h.rng_inc;
    t->seconds = h.seconds;
    t->n_metrics = h.n_metrics;
    t->n_evals = h.n_evals;
    if (t->n_metrics > 0) t->last = t->metrics[t->n_metrics - 1];
    int live = live_rest_coeffs(&t->adam);
    if (live > t->sh_rest_live) t->sh_rest_live = live;
    t->adam.sh_rest_live = t->sh_rest_live;
    t->grads.n = 0;
    t->work_capacity = 0; /* the next step sizes the work buffers (train.c grow_work) */
    return VW_OK;
}
