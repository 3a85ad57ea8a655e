// `kettle glint-ndf`: the P-NDF of a normal map over one footprint, drawn over the unit disk of
// projected half vectors, the kernel's and the double reference's side by side with their
// difference: the picture that shows what a glint material will do.
#pragma once

#include <string>

namespace kettle::glints {

struct GlintNdfArgs {
    std::string map;
    float u = 0.5f, v = 0.5f;          // footprint centre in uv
    float footprint = 4.0f;            // isotropic standard deviation in texels
    float sigmaR = 0.005f;
    int resolution = 128;              // per panel
    bool reference = true;             // draw the double reference (slow: one quadrature per pixel)
    std::string outfile;
    std::string device;
};

int runGlintNdf(const GlintNdfArgs& args);

}  // namespace kettle::glints
