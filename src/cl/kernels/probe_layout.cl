// Reports the device's sizes and member offsets of the shared structs, in the order of
// shared/layout_fields.h, so a test can compare them with the host's.
#include "shared/types.h"
#include "common/kernel.h"
#include "shared/layout_fields.h"

#define PROBE_SIZE(T) if (i < capacity) values[i] = (uint)sizeof(T); ++i;
#define PROBE_OFFSET(T, m) if (i < capacity) values[i] = (uint)((size_t) & (((__global T*)0)->m)); ++i;

// out[0] = number of entries, out[1 ...] = the entries (at most `capacity`).
KETTLE_KERNEL void probe_layout(__global uint* out, uint capacity) {
    if (get_global_id(0) != 0) return;
    __global uint* values = out + 1;
    uint i = 0;
    KETTLE_LAYOUT_FIELDS(PROBE_SIZE, PROBE_OFFSET)
    out[0] = i;
}
