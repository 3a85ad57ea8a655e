// Spectra reduced to linear RGB (linear sRGB primaries). kettle renders in RGB, so every spectral
// quantity in a scene (named spectra, lambda/value pairs, blackbodies) becomes three numbers here.
#pragma once

#include <glm/glm.hpp>

#include <optional>
#include <string>
#include <vector>

namespace kettle {

// Rec. 709 / linear sRGB luminance Y (the device's is luminance() in common/math.cl).
inline float luminance(const glm::vec3& rgb) {
    return 0.2126f * rgb.r + 0.7152f * rgb.g + 0.0722f * rgb.b;
}
// The same in double precision, for host sums in double (light power, environment importance):
// luminance(glm::dvec3(rgb)) for a float colour.
inline double luminance(const glm::dvec3& rgb) {
    return 0.2126 * rgb.r + 0.7152 * rgb.g + 0.0722 * rgb.b;
}

// The named spectra kettle knows ("metal-Cu-eta", ...), as RGB; nullopt for any other name.
std::optional<glm::vec3> namedSpectrumRGB(const std::string& name);
// The known names, comma-separated, for error messages.
std::string namedSpectrumNames();

// A piecewise-linear spectrum given as (lambda nm, value) pairs, wavelengths strictly increasing,
// held constant beyond its first and last sample (pbrt's PiecewiseLinearSpectrum does the same).
// APPROXIMATION: each channel is the spectrum's mean over one 100 nm band, B = [400,500],
// G = [500,600], R = [600,700] nm, rather than a projection onto colour-matching functions. It is
// exact for constant spectra and keeps a reflectance in [0,1] in [0,1].
glm::vec3 sampledSpectrumToRGB(const std::vector<double>& lambda, const std::vector<double>& value);

// Colour of a blackbody at `kelvin` (> 0): Planck's law through the CIE 1931 matching functions
// to linear sRGB (out-of-gamut negatives clipped), scaled so the largest channel is 1. Like pbrt-v4's
// normalised BlackbodySpectrum, it gives a colour only; brightness comes from the light's scale.
glm::vec3 blackbodyRGB(double kelvin);

}  // namespace kettle
