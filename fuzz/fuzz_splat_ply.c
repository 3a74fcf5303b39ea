/* Fuzz target: the splat PLY reader (binary both endians and ASCII), then a write and re-read of
 * whatever it accepted (the writer must round-trip anything the reader lets through). */
#include "data/splat_ply.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *path = fuzz_write("in.ply", data, size);
    vw_splat s;
    vw_error err;
    if (vw_splat_read(&s, path, &err) == VW_OK) {
        char out[600];
        snprintf(out, sizeof out, "%s/out.ply", fuzz_dir());
        if (vw_splat_write(out, &s, &err) == VW_OK) {
            vw_splat back;
            if (vw_splat_read(&back, out, &err) != VW_OK) abort();
            if (back.g.n != s.g.n || back.sh_degree != s.sh_degree) abort();
            vw_splat_free(&back);
        }
        vw_splat_free(&s);
    }
    return 0;
}
