// Host view of the shared struct layouts (src/cl/shared/types.h): sizes and offsets in the order
// of shared/layout_fields.h, for comparison with what the probe kernel reports.
#pragma once

#include "shared/types.h"

#include <cstdint>
#include <string>
#include <vector>

namespace kettle {

struct LayoutEntry {
    std::string what;  // "sizeof(BvhNode)" or "BvhNode.lmax"
    uint32_t value;
};

std::vector<LayoutEntry> hostLayout();

}  // namespace kettle
