#include "bench/bench_glints.h"

#include "cl/runtime.h"
#include "glints/glint_device.h"
#include "glints/glint_map.h"
#include "glints/normalmap_generator.h"
#include "reference/glint_reference.h"

#include <OpenImageIO/imageio.h>
#include <glm/glm.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace kettle {
namespace {

using Clock = std::chrono::steady_clock;
using glints::NdfQuery;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

// =================================================================================================
// Charts: a small raster plotter (filled rectangles, thick lines, a 5x7 upper-case bitmap font)
// writing 8-bit sRGB PNGs through OpenImageIO.
// =================================================================================================

struct Rgb8 {
    uint8_t r = 0, g = 0, b = 0;
};
constexpr Rgb8 kWhite{255, 255, 255}, kBlack{0, 0, 0}, kGrey{128, 128, 128}, kLightGrey{225, 225, 225};
const Rgb8 kPalette[] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44}, {255, 127, 14}, {148, 103, 189}, {140, 86, 75}};

// Glyph rows top to bottom, bit 4 = leftmost column. Lower case is drawn as upper case.
struct Glyph {
    char c;
    uint8_t rows[7];
};
const Glyph kFont[] = {
    {' ', {0, 0, 0, 0, 0, 0, 0}},
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
    {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
    {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
    {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
    {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x0A, 0x04, 0x04, 0x04, 0x04}},
    {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {'.', {0, 0, 0, 0, 0, 0x0C, 0x0C}},
    {',', {0, 0, 0, 0, 0x0C, 0x04, 0x08}},
    {':', {0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0}},
    {';', {0, 0x0C, 0x0C, 0, 0x0C, 0x04, 0x08}},
    {'-', {0, 0, 0, 0x1F, 0, 0, 0}},
    {'+', {0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0}},
    {'=', {0, 0, 0x1F, 0, 0x1F, 0, 0}},
    {'/', {0, 0x01, 0x02, 0x04, 0x08, 0x10, 0}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'[', {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E}},
    {']', {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E}},
    {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {'^', {0x04, 0x0A, 0x11, 0, 0, 0, 0}},
    {'_', {0, 0, 0, 0, 0, 0, 0x1F}},
    {'<', {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}},
    {'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}},
    {'*', {0, 0x04, 0x15, 0x0E, 0x15, 0x04, 0}},
    {'|', {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'?', {0x0E, 0x11, 0x01, 0x02, 0x04, 0, 0x04}},
    {'!', {0x04, 0x04, 0x04, 0x04, 0x04, 0, 0x04}},
    {'\'', {0x04, 0x04, 0x08, 0, 0, 0, 0}},
    {'~', {0, 0, 0x08, 0x15, 0x02, 0, 0}},
};

const Glyph* glyph(char c) {
    if (c >= 'a' && c <= 'z') c = char(c - 'a' + 'A');
    for (const Glyph& g : kFont)
        if (g.c == c) return &g;
    return c == '?' ? &kFont[0] : glyph('?');
}

class Canvas {
public:
    Canvas(int w, int h) : w_(w), h_(h), px_(size_t(w) * size_t(h), kWhite) {}
    int width() const { return w_; }
    int height() const { return h_; }

    void set(int x, int y, Rgb8 c) {
        if (x >= 0 && y >= 0 && x < w_ && y < h_) px_[size_t(y) * size_t(w_) + size_t(x)] = c;
    }
    // Filled [x0, x1) x [y0, y1).
    void rect(int x0, int y0, int x1, int y1, Rgb8 c) {
        for (int y = std::max(y0, 0); y < std::min(y1, h_); ++y)
            for (int x = std::max(x0, 0); x < std::min(x1, w_); ++x) px_[size_t(y) * size_t(w_) + size_t(x)] = c;
    }
    void frame(int x0, int y0, int x1, int y1, Rgb8 c) {
        rect(x0, y0, x1, y0 + 1, c);
        rect(x0, y1 - 1, x1, y1, c);
        rect(x0, y0, x0 + 1, y1, c);
        rect(x1 - 1, y0, x1, y1, c);
    }
    // A line `thick` pixels wide; dashed: 6 on, 4 off.
    void line(double x0, double y0, double x1, double y1, Rgb8 c, int thick = 1, bool dashed = false) {
        double len = std::hypot(x1 - x0, y1 - y0);
        int steps = std::max(1, int(std::ceil(len * 2.0)));
        for (int i = 0; i <= steps; ++i) {
            double t = double(i) / steps;
            if (dashed && std::fmod(t * len, 10.0) >= 6.0) continue;
            int x = int(std::lround(x0 + t * (x1 - x0))), y = int(std::lround(y0 + t * (y1 - y0)));
            rect(x - thick / 2, y - thick / 2, x - thick / 2 + thick, y - thick / 2 + thick, c);
        }
    }
    static int textWidth(const std::string& s, int scale = 2) { return int(s.size()) * 6 * scale - scale; }
    static int textHeight(int scale = 2) { return 7 * scale; }
    // Top-left at (x, y).
    void text(int x, int y, const std::string& s, Rgb8 c, int scale = 2) {
        for (size_t k = 0; k < s.size(); ++k) {
            const Glyph* g = glyph(s[k]);
            int gx = x + int(k) * 6 * scale;
            for (int r = 0; r < 7; ++r)
                for (int col = 0; col < 5; ++col)
                    if (g->rows[r] & (0x10 >> col)) rect(gx + col * scale, y + r * scale, gx + (col + 1) * scale, y + (r + 1) * scale, c);
        }
    }
    void textCentred(int cx, int y, const std::string& s, Rgb8 c, int scale = 2) {
        text(cx - textWidth(s, scale) / 2, y, s, c, scale);
    }
    void textRight(int x, int y, const std::string& s, Rgb8 c, int scale = 2) { text(x - textWidth(s, scale), y, s, c, scale); }

    void save(const std::string& path) const {
        std::vector<uint8_t> bytes(px_.size() * 3);
        for (size_t i = 0; i < px_.size(); ++i) {
            bytes[3 * i] = px_[i].r;
            bytes[3 * i + 1] = px_[i].g;
            bytes[3 * i + 2] = px_[i].b;
        }
        auto out = OIIO::ImageOutput::create(path);
        if (!out) throw std::runtime_error("cannot write " + path + ": " + OIIO::geterror());
        OIIO::ImageSpec spec(w_, h_, 3, OIIO::TypeDesc::UINT8);
        if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, bytes.data()) || !out->close())
            throw std::runtime_error("cannot write " + path + ": " + out->geterror());
    }

private:
    int w_, h_;
    std::vector<Rgb8> px_;
};

// 1234 -> "1234", 12345 -> "12.3K", 2e6 -> "2M", 0.05 -> "0.05".
std::string compactNumber(double v) {
    char buf[32];
    double a = std::fabs(v);
    if (a >= 1e9) std::snprintf(buf, sizeof buf, "%.3gG", v / 1e9);
    else if (a >= 1e6) std::snprintf(buf, sizeof buf, "%.3gM", v / 1e6);
    else if (a >= 1e4) std::snprintf(buf, sizeof buf, "%.3gK", v / 1e3);
    else std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

struct Series {
    std::string name;
    std::vector<double> x, y;
    Rgb8 colour;
    bool dashed = false;
};

struct ChartSpec {
    std::string title, xLabel, yLabel;
    bool logX = true, logY = true;
    std::vector<double> xTicks;  // where x labels go (empty: the first series' x)
    std::vector<std::pair<double, std::string>> hlines;  // dashed horizontal reference lines
    double yMin = kNaN, yMax = kNaN;                     // forced range (NaN: from the data)
};

// Tick values for a log axis over [lo, hi]: decades, else 1-2-5, else 1..9 per decade.
std::vector<double> logTicks(double lo, double hi) {
    for (const std::vector<double>& mant : {std::vector<double>{1}, {1, 2, 5}, {1, 2, 3, 4, 5, 6, 7, 8, 9}}) {
        std::vector<double> t;
        for (int e = int(std::floor(std::log10(lo))) - 1; e <= int(std::ceil(std::log10(hi))); ++e)
            for (double m : mant) {
                double v = m * std::pow(10.0, e);
                if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) t.push_back(v);
            }
        if (t.size() >= 3 || mant.size() == 9) return t;
    }
    return {};
}
std::vector<double> linearTicks(double lo, double hi) {
    double step = std::pow(10.0, std::floor(std::log10((hi - lo) / 4)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if ((hi - lo) / (m * step) <= 6) {
            step *= m;
            break;
        }
    std::vector<double> t;
    for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(std::fabs(v) < 1e-12 * step ? 0.0 : v);
    return t;
}

// One chart panel with its top-left corner at (px, py), w x h pixels in all.
void lineChart(Canvas& cv, int px, int py, int w, int h, const ChartSpec& spec, const std::vector<Series>& series) {
    const int left = 92, right = 16, top = 52, bottom = 58;
    const int x0 = px + left, x1 = px + w - right, y0 = py + top, y1 = py + h - bottom;
    auto tx = [&](double v) { return spec.logX ? std::log10(v) : v; };
    auto ty = [&](double v) { return spec.logY ? std::log10(v) : v; };
    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
    for (const Series& s : series)
        for (size_t i = 0; i < s.x.size(); ++i) {
            if (!std::isfinite(s.y[i]) || (spec.logY && s.y[i] <= 0)) continue;
            xlo = std::min(xlo, s.x[i]);
            xhi = std::max(xhi, s.x[i]);
            ylo = std::min(ylo, s.y[i]);
            yhi = std::max(yhi, s.y[i]);
        }
    for (const auto& hl : spec.hlines) {
        ylo = std::min(ylo, hl.first);
        yhi = std::max(yhi, hl.first);
    }
    if (!std::isfinite(ylo)) { ylo = 1; yhi = 10; xlo = 1; xhi = 10; }
    if (std::isfinite(spec.yMin)) ylo = spec.yMin;
    if (std::isfinite(spec.yMax)) yhi = spec.yMax;
    double txlo = tx(xlo), txhi = tx(xhi), tylo = ty(ylo), tyhi = ty(yhi);
    if (txhi <= txlo) { txlo -= 0.5; txhi += 0.5; }
    if (tyhi <= tylo) { tylo -= 0.5; tyhi += 0.5; }
    double padX = 0.06 * (txhi - txlo), padY = 0.10 * (tyhi - tylo);
    if (!std::isfinite(spec.yMin)) tylo -= padY;
    if (!std::isfinite(spec.yMax)) {
        // Headroom for the legend: the data stay below it.
        tyhi += padY;
        double legend = 20.0 * double(series.size()) + 16.0, plot = double(y1 - y0);
        if (legend < 0.6 * plot) tyhi = tylo + (tyhi - tylo) * plot / (plot - legend);
    }
    txlo -= padX;
    txhi += padX;
    auto X = [&](double v) { return x0 + (tx(v) - txlo) / (txhi - txlo) * (x1 - x0); };
    auto Y = [&](double v) { return y1 - (ty(v) - tylo) / (tyhi - tylo) * (y1 - y0); };

    cv.text(px + 10, py + 8, spec.title, kBlack, 2);
    cv.text(px + 10, py + 30, spec.yLabel, kGrey, 2);
    cv.textCentred((x0 + x1) / 2, y1 + 36, spec.xLabel, kGrey, 2);
    // Grid and ticks.
    double yl = spec.logY ? std::pow(10.0, tylo) : tylo, yh = spec.logY ? std::pow(10.0, tyhi) : tyhi;
    for (double v : spec.logY ? logTicks(yl, yh) : linearTicks(yl, yh)) {
        int y = int(std::lround(Y(v)));
        cv.rect(x0, y, x1, y + 1, kLightGrey);
        cv.textRight(x0 - 8, y - 7, compactNumber(v), kBlack, 2);
    }
    std::vector<double> xt = spec.xTicks;
    if (xt.empty() && !series.empty()) xt = series[0].x;
    for (double v : xt) {
        int x = int(std::lround(X(v)));
        cv.rect(x, y0, x + 1, y1, kLightGrey);
        cv.textCentred(x, y1 + 10, compactNumber(v), kBlack, 2);
    }
    cv.frame(x0, y0, x1 + 1, y1 + 1, kBlack);
    for (const auto& hl : spec.hlines) {
        double y = Y(hl.first);
        cv.line(x0, y, x1, y, kGrey, 2, true);
        cv.textRight(x1 - 6, int(y) - 18, hl.second, kGrey, 2);
    }
    // Series.
    for (const Series& s : series) {
        bool have = false;
        double lx = 0, ly = 0;
        for (size_t i = 0; i < s.x.size(); ++i) {
            if (!std::isfinite(s.y[i]) || (spec.logY && s.y[i] <= 0)) { have = false; continue; }
            double x = X(s.x[i]), y = Y(s.y[i]);
            if (have) cv.line(lx, ly, x, y, s.colour, 3, s.dashed);
            cv.rect(int(x) - 4, int(y) - 4, int(x) + 5, int(y) + 5, s.colour);
            lx = x;
            ly = y;
            have = true;
        }
    }
    // Legend, top left inside the frame.
    int ly = y0 + 10;
    for (const Series& s : series) {
        cv.rect(x0 + 10, ly + 2, x0 + 34, ly + 12, kWhite);
        cv.line(x0 + 10, ly + 7, x0 + 34, ly + 7, s.colour, 3, s.dashed);
        cv.rect(x0 + 38, ly - 2, x0 + 44 + Canvas::textWidth(s.name, 2), ly + 16, kWhite);
        cv.text(x0 + 41, ly, s.name, s.colour, 2);
        ly += 20;
    }
}

// Colour of log10(relative error): green (<= 1e-7) .. yellow (1e-4) .. red (1e-1) .. purple (>= 10).
Rgb8 errorColour(double lg) {
    struct Stop { double v; double r, g, b; };
    const Stop stops[] = {{-8, 0, 90, 50},     {-6, 60, 170, 90},  {-4, 235, 225, 80},
                          {-2, 245, 130, 40}, {0, 200, 25, 30},    {2, 90, 0, 70}};
    if (lg <= stops[0].v) return {0, 90, 50};
    for (size_t i = 1; i < std::size(stops); ++i)
        if (lg <= stops[i].v) {
            double t = (lg - stops[i - 1].v) / (stops[i].v - stops[i - 1].v);
            auto mix = [&](double a, double b) { return uint8_t(std::lround(a + t * (b - a))); };
            return {mix(stops[i - 1].r, stops[i].r), mix(stops[i - 1].g, stops[i].g), mix(stops[i - 1].b, stops[i].b)};
        }
    return {90, 0, 70};
}

struct HeatmapSpec {
    std::string title, rowLabel, colLabel;
    std::vector<std::string> rows, cols;  // rows bottom to top
    std::vector<double> value;            // log10 error, rows x cols, row-major from the bottom row; NaN: not run
    std::vector<int> nonfinite;           // NaN/Inf outputs in the cell (drawn black)
};

// Cells cw x ch; returns the panel's height. Left block of 96 px for the row labels.
int heatmap(Canvas& cv, int px, int py, int cw, int ch, const HeatmapSpec& hm) {
    const int left = 96, top = 30;
    cv.text(px + 4, py + 4, hm.title, kBlack, 2);
    const int R = int(hm.rows.size()), C = int(hm.cols.size());
    for (int r = 0; r < R; ++r) {
        int y = py + top + (R - 1 - r) * ch;
        cv.textRight(px + left - 8, y + ch / 2 - 7, hm.rows[r], kBlack, 2);
        for (int c = 0; c < C; ++c) {
            int x = px + left + c * cw;
            double v = hm.value[size_t(r) * C + c];
            int bad = hm.nonfinite.empty() ? 0 : hm.nonfinite[size_t(r) * C + c];
            Rgb8 col = bad ? kBlack : std::isnan(v) ? kLightGrey : errorColour(v);
            cv.rect(x, y, x + cw - 2, y + ch - 2, col);
            char buf[16];
            if (bad) std::snprintf(buf, sizeof buf, "NAN");
            else if (std::isnan(v)) std::snprintf(buf, sizeof buf, "-");
            else std::snprintf(buf, sizeof buf, "%.1f", v);
            double lum = 0.3 * col.r + 0.59 * col.g + 0.11 * col.b;
            cv.textCentred(x + cw / 2 - 1, y + ch / 2 - 7, buf, lum < 110 ? kWhite : kBlack, 2);
        }
    }
    int yb = py + top + R * ch + 4;
    for (int c = 0; c < C; ++c) cv.textCentred(px + left + c * cw + cw / 2, yb, hm.cols[c], kBlack, 2);
    cv.textCentred(px + left + C * cw / 2, yb + 20, hm.colLabel, kGrey, 2);
    cv.text(px + 4, py + top - 2 + R * ch + 4, hm.rowLabel, kGrey, 2);
    return top + R * ch + 44;
}

// =================================================================================================
// Maps, query batches and the bench kernels
// =================================================================================================

SceneNormalMap sceneMap(const glints::NormalmapImage& img, const std::string& name) {
    SceneNormalMap m;
    m.filename = name;
    m.width = img.width;
    m.height = img.height;
    m.normals.resize(img.rgb.size());
    for (size_t i = 0; i < img.rgb.size(); i += 3) {
        glm::vec3 n = glm::normalize(2.0f * glm::vec3(img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]) - 1.0f);
        m.normals[i] = n.x;
        m.normals[i + 1] = n.y;
        m.normals[i + 2] = n.z;
    }
    return m;
}

// Queries and half vectors for one launch (records of kernels/bench_glints.cl).
struct Batch {
    std::vector<dev::int4> bases;
    std::vector<dev::float4> recs;
    std::vector<dev::float2> s;
    void add(const NdfQuery& q, glm::vec2 sv) {
        bases.push_back(q.baseRecord());
        recs.push_back(q.record0());
        recs.push_back(q.record1());
        s.push_back({sv.x, sv.y});
    }
    size_t size() const { return s.size(); }
};

class GlintBench {
public:
    GlintBench(ocl::Context& ctx, const glints::GlintArrays& arrays)
        : ctx_(ctx), buffers_(ctx, arrays),
          ndf_(ctx.kernel("kernels/bench_glints.cl", "bench_glint_ndf")),
          naive_(ctx.kernel("kernels/bench_glints.cl", "bench_glint_naive")),
          count_(ctx.kernel("kernels/bench_glints.cl", "bench_glint_count")) {}

    // D per query through glint_ndf_eval; seconds (if given) = the best of `repeat` launches after
    // a warm-up launch. local = work-group size (1 spreads uneven queries over the cores).
    std::vector<float> ndf(const Batch& b, size_t local = 64, int repeat = 0, double* seconds = nullptr) {
        Uploaded u(ctx_, b, sizeof(float));
        cl_uint i = buffers_.setArgs(ndf_);
        ndf_.arg(i, u.bases).arg(i + 1, u.recs).arg(i + 2, u.s).arg(i + 3, u.out).arg(i + 4, u.n);
        ndf_.run(u.n, local);
        double best = INFINITY;
        for (int r = 0; r < repeat; ++r) {
            auto t0 = Clock::now();
            ndf_.run(u.n, local);
            best = std::min(best, since(t0));
        }
        if (seconds) *seconds = best;
        return u.out.readVector<float>(u.n);
    }
    // A batch kept on the device, to time one launch of it at a time (interleaved with others).
    struct Uploaded {
        ocl::Buffer bases, recs, s, out;
        cl_uint n;
        Uploaded(ocl::Context& ctx, const Batch& b, size_t outBytes)
            : bases(ocl::Buffer::fromVector(ctx, b.bases)), recs(ocl::Buffer::fromVector(ctx, b.recs)),
              s(ocl::Buffer::fromVector(ctx, b.s)), out(ctx, std::max<size_t>(1, b.size()) * outBytes),
              n(cl_uint(b.size())) {}
    };
    std::unique_ptr<Uploaded> upload(const Batch& b) { return std::make_unique<Uploaded>(ctx_, b, sizeof(float)); }
    // Seconds of one launch of bench_glint_ndf over `u`.
    double timeNdf(const Uploaded& u, size_t local = 64) {
        cl_uint i = buffers_.setArgs(ndf_);
        ndf_.arg(i, u.bases).arg(i + 1, u.recs).arg(i + 2, u.s).arg(i + 3, u.out).arg(i + 4, u.n);
        auto t0 = Clock::now();
        ndf_.run(u.n, local);
        return since(t0);
    }
    // The naive form over the whole window (absolute: float absolute positions).
    std::vector<float> naive(const Batch& b, bool absolute, size_t local = 1) {
        Uploaded u(ctx_, b, sizeof(float));
        cl_uint i = buffers_.setArgs(naive_);
        naive_.arg(i, u.bases).arg(i + 1, u.recs).arg(i + 2, u.s).arg(i + 3, cl_uint(absolute ? 1 : 0)).arg(i + 4, u.out).arg(i + 5, u.n);
        naive_.run(u.n, local);
        return u.out.readVector<float>(u.n);
    }
    // (window, passing the box test, lanes computed, contributing = term >= fraction D) per query.
    std::vector<dev::uint4> count(const Batch& b, float fraction, size_t local = 8) {
        Uploaded u(ctx_, b, sizeof(dev::uint4));
        cl_uint i = buffers_.setArgs(count_);
        count_.arg(i, u.bases).arg(i + 1, u.recs).arg(i + 2, u.s).arg(i + 3, fraction).arg(i + 4, u.out).arg(i + 5, u.n);
        count_.run(u.n, local);
        return u.out.readVector<dev::uint4>(u.n);
    }

private:
    ocl::Context& ctx_;
    glints::GlintDeviceBuffers buffers_;
    ocl::Kernel ndf_, naive_, count_;
};

void parallelFor(size_t n, int threads, const std::function<void(size_t)>& f) {
    std::atomic<size_t> next{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < std::max(1, threads); ++t)
        pool.emplace_back([&] {
            for (size_t i; (i = next++) < n;) f(i);
        });
    for (std::thread& t : pool) t.join();
}

int wrapIndex(int64_t i, int n) {
    int64_t m = i % n;
    return int(m < 0 ? m + n : m);
}

// The element data of one map as the kernel sees it (float), for host-side sampling and sums.
struct HostElements {
    int w = 0, h = 0;
    const dev::float2* n = nullptr;
    const dev::float4* j = nullptr;  // (dnx/dU, dnx/dV, dny/dU, dny/dV)
    HostElements(const glints::GlintArrays& a, int map) {
        const dev::GlintMap& m = a.maps[size_t(map)];
        w = int(m.width);
        h = int(m.height);
        n = &a.normals[m.element_offset];
        j = &a.jacobians[m.element_offset];
    }
    size_t index(int64_t ix, int64_t iy) const { return size_t(wrapIndex(iy, h)) * size_t(w) + size_t(wrapIndex(ix, w)); }
};

// The closed form of glints.md in double: per query, then per element.
struct QueryD {
    int64_t bx = 0, by = 0;
    double fx = 0, fy = 0, sr = 0;
    double si00 = 0, si01 = 0, si11 = 0;  // S^-1
    double k00 = 0, k01 = 0, k11 = 0;     // K = h^2 S^-1
    double L[2][2] = {{0, 0}, {0, 0}};    // L L^T = Sigma_u
    double detL = 0;
    double wNorm = 0;                     // 1 / (2 pi sqrt det S)
    double boxX = 0, boxY = 0;            // the kernel's window half-widths (GLINT_WINDOW_SIGMAS sqrt S_aa)
};

constexpr double kMahal2 = 64.472382603833282;  // 2 ln 1e14: weights below 1e-14 of the peak left out

QueryD prepareD(const NdfQuery& q) {
    QueryD d;
    d.bx = q.base.x;
    d.by = q.base.y;
    d.fx = q.frac.x;
    d.fy = q.frac.y;
    d.sr = q.sigmaR;
    const double h2 = double(GLINT_SIGMA_H) * double(GLINT_SIGMA_H);
    const double p00 = q.s00, p01 = q.s01, p11 = q.s11;
    const double detP = std::max(0.0, p00 * p11 - p01 * p01);  // products of floats: exact in double
    const double detS = h2 * h2 + h2 * (p00 + p11) + detP;
    d.si00 = (h2 + p11) / detS;
    d.si01 = -p01 / detS;
    d.si11 = (h2 + p00) / detS;
    d.k00 = h2 * d.si00;
    d.k01 = h2 * d.si01;
    d.k11 = h2 * d.si11;
    d.wNorm = 1.0 / (2 * kPi * std::sqrt(detS));
    // Sigma_p = V diag(l1, l2) V^T; Sigma_u has eigenvalues h2 l / (h2 + l) on the same axes.
    const double ht = 0.5 * (p00 + p11), hd = 0.5 * (p00 - p11);
    const double l1 = ht + std::hypot(hd, p01), l2 = l1 > 0 ? detP / l1 : 0.0;
    double ex = p01, ey = l1 - p00;  // eigenvector of l1
    if (std::hypot(l1 - p11, p01) > std::hypot(ex, ey)) { ex = l1 - p11; ey = p01; }
    double en = std::hypot(ex, ey);
    if (en > 0) { ex /= en; ey /= en; } else { ex = 1; ey = 0; }
    const double m1 = std::sqrt(h2 * l1 / (h2 + l1)), m2 = std::sqrt(h2 * l2 / (h2 + l2));
    d.L[0][0] = m1 * ex;
    d.L[1][0] = m1 * ey;
    d.L[0][1] = -m2 * ey;
    d.L[1][1] = m2 * ex;
    d.detL = m1 * m2;
    d.boxX = double(GLINT_WINDOW_SIGMAS) * std::sqrt(h2 + p00);
    d.boxY = double(GLINT_WINDOW_SIGMAS) * std::sqrt(h2 + p11);
    return d;
}

// The kernel's window, elements (glint_query_make's rectangle).
double kernelWindow(const QueryD& d) {
    double nx = std::floor(d.fx - 0.5 + d.boxX) - std::ceil(d.fx - 0.5 - d.boxX) + 1;
    double ny = std::floor(d.fy - 0.5 + d.boxY) - std::ceil(d.fy - 0.5 - d.boxY) + 1;
    return nx * ny;
}
// Elements of the reference's elliptical window (N(.; 0, S) >= 1e-14 of its peak).
double ellipseWindow(const QueryD& d) { return kPi * kMahal2 / std::sqrt(d.si00 * d.si11 - d.si01 * d.si01); }

// =================================================================================================
// Cost
// =================================================================================================

struct CostRow {
    std::string kind;
    int size = 0;
    double resolution = 0;  // = size, as a chart coordinate
    double sigma = 0;     // footprint std. dev. (texels) across; sigma / cos(view) along
    double view = 0;      // view angle (degrees): the footprint is stretched 1/cos along one axis
    std::string sDist;    // "D" (s drawn like the glint sampler: from the footprint's P-NDF), "Dr" (the
                          // same with centres in raster order, like a tile of pixels) or "disk"
                          // (uniform in |s| < kDiskRadius: half vectors that mostly miss the glints)
    size_t queries = 0;   // timed per launch
    double qps = 0;       // queries per second
    // Elements per query (means): in the window, passing the box test (evaluated), computed in
    // float4 lanes (4 x leaf rows with a passing element), term >= 1e-4 D (contributing).
    double window = 0, evaluated = 0, lanes = 0, contributing = 0;
};

// Footprint covariance (s00, s01, s11): std. dev. sigma / cos(view) along the direction at `rot`
// degrees to +U, sigma across.
glm::dvec3 footprintCov(double sigma, double viewDeg, double rotDeg) {
    double c = std::cos(viewDeg * kPi / 180.0);
    double a = sigma * sigma / (c * c), b = sigma * sigma;
    double cr = std::cos(rotDeg * kPi / 180.0), sr = std::sin(rotDeg * kPi / 180.0);
    return {a * cr * cr + b * sr * sr, (a - b) * cr * sr, a * sr * sr + b * cr * cr};
}

constexpr double kDiskRadius = 0.25;  // about the normals' range of the generated maps

constexpr int kRasterWidth = 128;     // "Dr": queries per raster row

// n queries with footprint cov and sigma_r at random centres of the map (raster: on a grid of
// kRasterWidth columns at sqrt(cov.x) texels spacing from a random origin, consecutive queries
// neighbours, like the pixels of a tile); s drawn either like the glint sampler (u ~ footprint, the
// element under it, its normal there, + sigma_r noise) or uniformly in the disk |s| < kDiskRadius.
Batch costQueries(const HostElements& el, size_t n, glm::dvec3 cov, float sigmaR, bool fromD, uint64_t seed,
                  bool raster = false) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::normal_distribution<double> N(0.0, 1.0);
    double l00 = std::sqrt(cov.x), l10 = l00 > 0 ? cov.y / l00 : 0.0;
    double l11 = std::sqrt(std::max(0.0, cov.z - l10 * l10));
    Batch b;
    const double spacing = std::max(1.0, std::sqrt(cov.x));
    const double ox = U(rng) * el.w, oy = U(rng) * el.h;
    for (size_t k = 0; k < n; ++k) {
        NdfQuery q;
        if (raster) {
            double ux = ox + double(k % kRasterWidth) * spacing + U(rng), uy = oy + double(k / kRasterWidth) * spacing + U(rng);
            ux = std::fmod(ux, double(el.w));
            uy = std::fmod(uy, double(el.h));
            q.base = {int(ux), int(uy)};
            q.frac = {float(ux - std::floor(ux)), float(uy - std::floor(uy))};
        } else {
            q.base = {int(U(rng) * el.w), int(U(rng) * el.h)};
            q.frac = {float(U(rng)), float(U(rng))};
        }
        q.s00 = float(cov.x);
        q.s01 = float(cov.y);
        q.s11 = float(cov.z);
        q.sigmaR = sigmaR;
        glm::vec2 s;
        if (fromD) {
            double z0 = N(rng), z1 = N(rng);
            double ux = q.base.x + double(q.frac.x) + l00 * z0, uy = q.base.y + double(q.frac.y) + l10 * z0 + l11 * z1;
            int64_t ix = int64_t(std::floor(ux)), iy = int64_t(std::floor(uy));
            size_t i = el.index(ix, iy);
            double dx = ux - (double(ix) + 0.5), dy = uy - (double(iy) + 0.5);
            const dev::float4& j = el.j[i];
            s = {float(el.n[i].x + j.x * dx + j.y * dy + sigmaR * N(rng)),
                 float(el.n[i].y + j.z * dx + j.w * dy + sigmaR * N(rng))};
        } else {
            double r = kDiskRadius * std::sqrt(U(rng)), phi = 2 * kPi * U(rng);
            s = {float(r * std::cos(phi)), float(r * std::sin(phi))};
        }
        b.add(q, s);
    }
    return b;
}

struct CostOptions {
    double targetSeconds = 0.25;  // per timed launch
    int repeat = 5;               // rounds: every case is launched once per round, its best counts
    size_t countQueries = 4096;   // queries counted (the counters walk every window element) ...
    double countElements = 4e7;   // ... at most about this many window elements in all
};

// One configuration to time: its batch stays on the device so that all configurations can be
// timed round-robin (background load then hits them alike).
struct CostCase {
    CostRow row;
    GlintBench* bench = nullptr;
    std::unique_ptr<GlintBench::Uploaded> batch;
    double best = INFINITY;
};

// Calibrates the launch to about opt.targetSeconds, uploads it and counts the work per query.
CostCase prepareCost(GlintBench& bench, const HostElements& el, const std::string& kind, double sigma, double view,
                     double rot, bool fromD, float sigmaR, const CostOptions& opt, uint64_t seed, bool raster = false) {
    CostCase c;
    c.bench = &bench;
    CostRow& row = c.row;
    row.kind = kind;
    row.size = el.w;
    row.resolution = el.w;
    row.sigma = sigma;
    row.view = view;
    row.sDist = raster ? "Dr" : fromD ? "D" : "disk";
    glm::dvec3 cov = footprintCov(sigma, view, rot);
    size_t n = 64;
    double t = 0;
    bench.ndf(costQueries(el, n, cov, sigmaR, fromD, seed, raster), 64, 1, &t);  // also the warm-up
    n = size_t(std::clamp(double(n) * opt.targetSeconds / std::max(t, 1e-6), 64.0, double(1 << 21)));
    c.batch = bench.upload(costQueries(el, n, cov, sigmaR, fromD, seed + 1, raster));
    row.queries = n;
    NdfQuery probe;
    probe.s00 = float(cov.x);
    probe.s01 = float(cov.y);
    probe.s11 = float(cov.z);
    double window = kernelWindow(prepareD(probe));
    size_t nc = size_t(std::clamp(opt.countElements / window, 16.0, double(std::min(n, opt.countQueries))));
    std::vector<dev::uint4> counts = bench.count(costQueries(el, nc, cov, sigmaR, fromD, seed + 2, raster), 1e-4f);
    for (const dev::uint4& k : counts) {
        row.window += k.x;
        row.evaluated += k.y;
        row.lanes += k.z;
        row.contributing += k.w;
    }
    row.window /= double(counts.size());
    row.evaluated /= double(counts.size());
    row.lanes /= double(counts.size());
    row.contributing /= double(counts.size());
    return c;
}

// `rounds` rounds, each launching every case once; a case's time is its best launch.
void timeCases(std::vector<CostCase>& cases, int rounds) {
    for (int r = 0; r < rounds; ++r)
        for (CostCase& c : cases) c.best = std::min(c.best, c.bench->timeNdf(*c.batch));
    for (CostCase& c : cases) c.row.qps = double(c.row.queries) / c.best;
}

struct MemRow {
    std::string kind;
    int size = 0;
    double elementBytes = 0, pyramidBytes = 0, bytesPerTexel = 0;
};

void printCostTable(const char* title, const std::vector<CostRow>& rows) {
    std::printf("\n%s\n", title);
    std::printf("%-10s %6s %7s %6s %4s %9s %12s %10s %10s %10s %10s\n", "map", "size", "sigma", "view", "s~", "queries",
                "queries/s", "window/q", "evald/q", "lanes/q", "contrib/q");
    for (const CostRow& r : rows)
        std::printf("%-10s %6d %7.3g %6.3g %4s %9zu %12.4g %10.1f %10.1f %10.1f %10.2f\n", r.kind.c_str(), r.size,
                    r.sigma, r.view, r.sDist.c_str(), r.queries, r.qps, r.window, r.evaluated, r.lanes, r.contributing);
    std::fflush(stdout);
}

void writeCostCsv(const std::string& path, const std::vector<CostRow>& rows) {
    FILE* f = std::fopen(path.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + path);
    std::fprintf(f, "map,size,sigma_texels,view_deg,s_from,queries,queries_per_s,window_per_query,evaluated_per_query,"
                    "lanes_per_query,contributing_per_query\n");
    for (const CostRow& r : rows)
        std::fprintf(f, "%s,%d,%g,%g,%s,%zu,%.6g,%.6g,%.6g,%.6g,%.6g\n", r.kind.c_str(), r.size, r.sigma, r.view,
                     r.sDist.c_str(), r.queries, r.qps, r.window, r.evaluated, r.lanes, r.contributing);
    std::fclose(f);
}

void runCost(ocl::Context& ctx, const BenchGlintsArgs& args, const std::string& dir) {
    const bool quick = args.quick;
    const std::vector<int> sizes = quick ? std::vector<int>{512, 1024} : std::vector<int>{512, 1024, 2048, 4096};
    const std::vector<double> sigmas = quick ? std::vector<double>{0.5, 2, 8, 16} : std::vector<double>{0.5, 1, 2, 4, 8, 16};
    const std::vector<double> views = quick ? std::vector<double>{0, 80} : std::vector<double>{0, 45, 80, 89};
    const int sweepSize = 1024;
    const float sigmaR = 0.005f;
    const double sigmaFixed = 4.0;
    CostOptions opt;
    if (quick) {
        opt.targetSeconds = 0.04;
        opt.repeat = 2;
        opt.countQueries = 512;
        opt.countElements = 4e6;
    }
    std::printf("\n== cost: sigma_r %g; launches of about %.2f s, best of %d rounds over all cases of a map kind "
                "(queries/s are noisy on a busy machine: take final numbers on a quiet one)\n",
                double(sigmaR), opt.targetSeconds, opt.repeat);
    std::vector<CostRow> byRes, bySigma, byView;
    std::vector<MemRow> mem;
    for (glints::GeneratedMap kindId : {glints::GeneratedMap::Brushed, glints::GeneratedMap::Scratched}) {
        const std::string kind = glints::generatedMapName(kindId);
        // Every size of this kind stays loaded, so that all its cases are timed round-robin.
        std::vector<std::unique_ptr<glints::GlintArrays>> arrays;
        std::vector<std::unique_ptr<GlintBench>> benches;
        std::vector<CostCase> res, sig, vw;
        for (int size : sizes) {
            auto t0 = Clock::now();
            arrays.push_back(std::make_unique<glints::GlintArrays>());
            {
                SceneNormalMap m = sceneMap(glints::generateNormalmap(kindId, size, 1), kind);
                glints::appendGlintMap(*arrays.back(), m);
            }
            double genSeconds = since(t0);
            const glints::GlintArrays& a = *arrays.back();
            MemRow mr;
            mr.kind = kind;
            mr.size = size;
            mr.elementBytes = double(a.normals.size() * sizeof(dev::float2) + a.jacobians.size() * sizeof(dev::float4));
            mr.pyramidBytes = double(a.bounds.size() * sizeof(dev::float4));
            mr.bytesPerTexel = glints::bytesPerTexel(a);
            mem.push_back(mr);
            benches.push_back(std::make_unique<GlintBench>(ctx, a));
            GlintBench& bench = *benches.back();
            HostElements el(a, 0);
            std::printf("  %s %d^2: generated + elements + pyramid in %.1f s, %.1f MB on the device\n", kind.c_str(),
                        size, genSeconds, (mr.elementBytes + mr.pyramidBytes) / 1e6);
            std::fflush(stdout);
            uint64_t seed = 1000 + uint64_t(size);
            for (bool fromD : {true, false})
                res.push_back(prepareCost(bench, el, kind, sigmaFixed, 0, 0, fromD, sigmaR, opt, seed));
            res.push_back(prepareCost(bench, el, kind, sigmaFixed, 0, 0, true, sigmaR, opt, seed, true));
            if (size == sweepSize) {
                for (double sg : sigmas)
                    for (bool fromD : {true, false})
                        sig.push_back(prepareCost(bench, el, kind, sg, 0, 0, fromD, sigmaR, opt, seed + 7));
                for (double v : views) vw.push_back(prepareCost(bench, el, kind, sigmaFixed, v, 30, true, sigmaR, opt, seed + 11));
            }
        }
        std::vector<CostCase> all;
        for (std::vector<CostCase>* group : {&res, &sig, &vw})
            for (CostCase& c : *group) all.push_back(std::move(c));
        timeCases(all, opt.repeat);
        size_t k = 0;
        for (; k < res.size(); ++k) byRes.push_back(all[k].row);
        for (size_t e = k + sig.size(); k < e; ++k) bySigma.push_back(all[k].row);
        for (; k < all.size(); ++k) byView.push_back(all[k].row);
    }

    printCostTable("(a) query cost vs map resolution (footprint sigma 4 texels, isotropic)", byRes);
    for (std::string kind : {"brushed", "scratched"})
        for (std::string sd : {"D", "Dr", "disk"}) {
            double q512 = 0, qmax = 0;
            int smax = 0;
            for (const CostRow& r : byRes)
                if (r.kind == kind && r.sDist == sd) {
                    if (r.size == 512) q512 = r.qps;
                    if (r.size > smax) { smax = r.size; qmax = r.qps; }
                }
            if (q512 > 0 && qmax > 0)
                std::printf("  %s, s~%s: queries/s at 512^2 / at %d^2 = %.2fx (target <= 1.5x)\n", kind.c_str(),
                            sd.c_str(), smax, q512 / qmax);
        }
    printCostTable("(b) query cost vs footprint size (1024^2 maps, isotropic sigma^2 I)", bySigma);
    printCostTable("(b') elongated footprints (1024^2, sigma 4 across, sigma/cos(view) along 30 deg to U, s~D): "
                   "the window is the footprint's bounding box",
                   byView);
    std::printf("\n(c) device memory of the glint arrays (normals float2 + Jacobians float4 + min/max pyramid float4)\n");
    std::printf("%-10s %6s %12s %12s %12s\n", "map", "size", "elements MB", "pyramid MB", "bytes/texel");
    for (const MemRow& m : mem)
        std::printf("%-10s %6d %12.2f %12.2f %12.3f%s\n", m.kind.c_str(), m.size, m.elementBytes / 1e6,
                    m.pyramidBytes / 1e6, m.bytesPerTexel, m.bytesPerTexel <= 32 ? "" : "  (over the 32 target)");

    std::vector<CostRow> all = byRes;
    all.insert(all.end(), bySigma.begin(), bySigma.end());
    all.insert(all.end(), byView.begin(), byView.end());
    writeCostCsv(dir + "/glint_cost.csv", all);
    {
        FILE* f = std::fopen((dir + "/glint_memory.csv").c_str(), "w");
        if (!f) throw std::runtime_error("cannot write " + dir + "/glint_memory.csv");
        std::fprintf(f, "map,size,element_bytes,pyramid_bytes,bytes_per_texel\n");
        for (const MemRow& m : mem)
            std::fprintf(f, "%s,%d,%.0f,%.0f,%.4f\n", m.kind.c_str(), m.size, m.elementBytes, m.pyramidBytes, m.bytesPerTexel);
        std::fclose(f);
    }

    // Charts.
    auto seriesOf = [](const std::vector<CostRow>& rows, const std::string& kind, const std::string& sd,
                       double CostRow::*x, double CostRow::*y, const std::string& name, Rgb8 colour, bool dashed) {
        Series s;
        s.name = name;
        s.colour = colour;
        s.dashed = dashed;
        for (const CostRow& r : rows)
            if (r.kind == kind && r.sDist == sd) {
                s.x.push_back(r.*x);
                s.y.push_back(r.*y);
            }
        return s;
    };
    const std::vector<CostRow>& res = byRes;
    {
        Canvas cv(1800, 560);
        std::vector<Series> qs, es;
        int k = 0;
        for (std::string kind : {"brushed", "scratched"}) {
            for (std::string sd : {"D", "Dr", "disk"}) {
                std::string name = kind + ", s~" + (sd == "disk" ? "disk" : "P-NDF") + (sd == "Dr" ? ", raster order" : "");
                Rgb8 col = sd == "Dr" ? kPalette[k + 2] : kPalette[k];
                qs.push_back(seriesOf(res, kind, sd, &CostRow::resolution, &CostRow::qps, name, col, sd == "disk"));
                if (sd != "Dr")
                    es.push_back(seriesOf(res, kind, sd, &CostRow::resolution, &CostRow::evaluated, name, col, sd == "disk"));
            }
            ++k;
        }
        ChartSpec a;
        a.title = "(a) glint query cost vs map resolution (sigma_p 4 texels, sigma_r 0.005)";
        a.yLabel = "queries/s";
        a.xLabel = "map resolution (texels per side)";
        lineChart(cv, 0, 0, 900, 560, a, qs);
        ChartSpec b = a;
        b.title = "elements evaluated per query";
        b.yLabel = "elements";
        lineChart(cv, 900, 0, 900, 560, b, es);
        cv.save(dir + "/glint_cost_resolution.png");
    }
    {
        Canvas cv(1800, 560);
        std::vector<Series> qs, counts;
        int k = 0;
        for (std::string kind : {"brushed", "scratched"}) {
            for (std::string sd : {"D", "disk"})
                qs.push_back(seriesOf(bySigma, kind, sd, &CostRow::sigma, &CostRow::qps,
                                      kind + ", s~" + (sd == "D" ? "P-NDF" : "disk"), kPalette[k], sd != "D"));
            counts.push_back(seriesOf(bySigma, kind, "D", &CostRow::sigma, &CostRow::window, kind + ": window", kPalette[k], true));
            counts.push_back(seriesOf(bySigma, kind, "D", &CostRow::sigma, &CostRow::lanes, kind + ": float4 lanes",
                                      kPalette[k + 4], false));
            counts.push_back(seriesOf(bySigma, kind, "D", &CostRow::sigma, &CostRow::evaluated, kind + ": pass box test",
                                      kPalette[k], false));
            counts.push_back(seriesOf(bySigma, kind, "D", &CostRow::sigma, &CostRow::contributing,
                                      kind + ": term >= 1e-4 D", kPalette[k + 2], false));
            ++k;
        }
        ChartSpec a;
        a.title = "(b) glint query cost vs footprint (1024^2 maps, sigma_r 0.005)";
        a.yLabel = "queries/s";
        a.xLabel = "footprint sigma (texels)";
        lineChart(cv, 0, 0, 900, 560, a, qs);
        ChartSpec b = a;
        b.title = "elements per query (s ~ P-NDF)";
        b.yLabel = "elements";
        lineChart(cv, 900, 0, 900, 560, b, counts);
        cv.save(dir + "/glint_cost_footprint.png");
    }
    {
        Canvas cv(900, 520);
        std::vector<Series> ss(2);
        ss[0].name = "all arrays (brushed = scratched: same layout)";
        ss[0].colour = kPalette[0];
        ss[1].name = "elements only (normal float2 + Jacobian float4)";
        ss[1].colour = kPalette[2];
        ss[1].dashed = true;
        for (const MemRow& m : mem)
            if (m.kind == "brushed") {
                double texels = double(m.size) * double(m.size);
                ss[0].x.push_back(m.size);
                ss[0].y.push_back(m.bytesPerTexel);
                ss[1].x.push_back(m.size);
                ss[1].y.push_back(m.elementBytes / texels);
            }
        ChartSpec c;
        c.title = "(c) device bytes per texel of the glint arrays";
        c.yLabel = "bytes/texel";
        c.xLabel = "map resolution (texels per side)";
        c.logY = false;
        c.yMin = 0;
        c.yMax = 40;
        c.hlines = {{32.0, "target 32"}};
        lineChart(cv, 0, 0, 900, 520, c, ss);
        cv.save(dir + "/glint_memory.png");
    }
    std::printf("wrote %s/glint_cost.csv, glint_memory.csv, glint_cost_resolution.png, glint_cost_footprint.png, "
                "glint_memory.png\n",
                dir.c_str());
}

// =================================================================================================
// Stability
// =================================================================================================

struct ElementTermD {
    double value;   // a_i w_i N(s; m_i, C_i)
    double mx, my;  // m_i
    double c00, c01, c11;  // C_i
};

// Element (ix, iy) (unwrapped lattice indices) of query d at s.
ElementTermD elementTermD(const HostElements& el, const QueryD& d, int64_t ix, int64_t iy, double sx, double sy) {
    size_t i = el.index(ix, iy);
    const double nx = el.n[i].x, ny = el.n[i].y;
    const double j00 = el.j[i].x, j01 = el.j[i].y, j10 = el.j[i].z, j11 = el.j[i].w;
    const double dx = double(d.bx - ix) + d.fx - 0.5, dy = double(d.by - iy) + d.fy - 0.5;
    const double qs = d.si00 * dx * dx + 2 * d.si01 * dx * dy + d.si11 * dy * dy;
    const double kx = d.k00 * dx + d.k01 * dy, ky = d.k01 * dx + d.k11 * dy;
    ElementTermD t;
    t.mx = nx + j00 * kx + j01 * ky;
    t.my = ny + j10 * kx + j11 * ky;
    const double vx = sx - t.mx, vy = sy - t.my;
    const double p00 = j00 * d.L[0][0] + j01 * d.L[1][0], p01 = j00 * d.L[0][1] + j01 * d.L[1][1];
    const double p10 = j10 * d.L[0][0] + j11 * d.L[1][0], p11 = j10 * d.L[0][1] + j11 * d.L[1][1];
    const double sr2 = d.sr * d.sr;
    t.c00 = sr2 + p00 * p00 + p01 * p01;
    t.c01 = p00 * p10 + p01 * p11;
    t.c11 = sr2 + p10 * p10 + p11 * p11;
    const double dj = (j00 * j11 - j01 * j10) * d.detL;
    const double detC = sr2 * sr2 + sr2 * (p00 * p00 + p01 * p01 + p10 * p10 + p11 * p11) + dj * dj;
    const double rx = -vy, ry = vx;
    const double a = p00 * rx + p10 * ry, b = p01 * rx + p11 * ry;
    const double qn = (sr2 * (vx * vx + vy * vy) + a * a + b * b) / detC;
    t.value = d.wNorm * std::exp(-0.5 * qs) * std::exp(-0.5 * qn) / (2 * kPi * std::sqrt(detC));
    return t;
}

// D(s) in double over the reference's elliptical window, skipping elements that provably cannot
// reach s (box test at 10 spatial deviations and 10 sigma_r: terms below exp(-50) of their peak).
double closedFormD(const HostElements& el, const QueryD& d, double sx, double sy) {
    const double reach = 10.0 * double(GLINT_SIGMA_H), tol = 10.0 * d.sr;
    const double a = d.si00, b = d.si01, c = d.si11;
    // Rows: |dy| <= sqrt(kMahal2 S11), S11 = a / det(S^-1).
    const double ymax = std::sqrt(kMahal2 * a / (a * c - b * b));
    const int64_t lLo = int64_t(std::ceil(d.fy - 0.5 - ymax)), lHi = int64_t(std::floor(d.fy - 0.5 + ymax));
    double sum = 0;
    for (int64_t l = lLo; l <= lHi; ++l) {
        const double dy = d.fy - 0.5 - double(l);
        const double disc = b * b * dy * dy - a * (c * dy * dy - kMahal2);
        if (disc < 0) continue;
        const double xlo = (-b * dy - std::sqrt(disc)) / a, xhi = (-b * dy + std::sqrt(disc)) / a;
        const int64_t kLo = int64_t(std::ceil(d.fx - 0.5 - xhi)), kHi = int64_t(std::floor(d.fx - 0.5 - xlo));
        const int64_t iy = d.by + l;
        const size_t row = size_t(wrapIndex(iy, el.h)) * size_t(el.w);
        int x = wrapIndex(d.bx + kLo, el.w);  // the column of element kLo, stepped without a modulo
        for (int64_t k = kLo; k <= kHi; ++k, x = x + 1 == el.w ? 0 : x + 1) {
            const int64_t ix = d.bx + k;
            const size_t i = row + size_t(x);
            const dev::float4& j = el.j[i];
            if (std::fabs(sx - el.n[i].x) > reach * (std::fabs(j.x) + std::fabs(j.y)) + tol ||
                std::fabs(sy - el.n[i].y) > reach * (std::fabs(j.z) + std::fabs(j.w)) + tol)
                continue;
            sum += elementTermD(el, d, ix, iy, sx, sy).value;
        }
    }
    return sum;
}

struct StabPoint {
    size_t cell = 0;
    bool farCentre = false;  // u near 1e6 texels
    NdfQuery q;
    glm::vec2 s{0.0f};
    double ref = kNaN;       // double reference
    double cross = kNaN;     // the closed form in double where the quadrature reference was used too
    bool quad = false;       // ref from reference::pndfElements (else the closed form in double)
    float robust = 0, unpruned = 0, naive = 0, naiveAbs = 0;
    bool runUnpruned = false, runNaive = false;
};

struct StabCell {
    std::string map;
    std::string label;       // degenerate footprints: what it is
    double sigmaR = 0, sigma = 0, view = 0;
    double window = 0;       // kernel window (elements)
    std::string ref;         // "quad", "double", "mixed" or "skipped"
    int points = 0, used = 0;
    double peak = 0;
    double errRobust = kNaN, errUnpruned = kNaN, errNaive = kNaN, errNaiveAbs = kNaN, errFar = kNaN;
    int badRobust = 0, badNaive = 0, badNaiveAbs = 0, badUnpruned = 0;
};

struct StabOptions {
    double maxWindow = 1.2e8;     // kernel window (elements) above which a cell is skipped
    double fullWindow = 2e7;      // above: the robust kernel only, one point per centre
    double naiveLimit = 2e7;      // the naive kernels only up to this window
    double unprunedLimit = 2e6;   // the unpruned robust kernel (pruning check) only up to this window
    double quadLimit = 3e4;       // reference::pndfElements up to this many elements in its window, else the closed form
    double crossLimit = 3e4;      // where the quadrature is used, also the closed form up to this (cross-check)
    int elementsSmall = 3;        // elements per centre for windows up to 1e5 (else 1)
};

// A brushed map for the stability runs; shear45: its height field sheared, h'(c, r) = h(c, r + c),
// so the grooves run at 45 degrees to the axes (rank-1 Jacobians NOT aligned with U, V).
struct StabMap {
    std::string name;
    glints::GlintArrays arrays;
    reference::NormalMapD rmap;
};

std::unique_ptr<StabMap> makeStabMap(int size, bool shear45) {
    auto m = std::make_unique<StabMap>();
    m->name = shear45 ? "brushed-45" : "brushed";
    glints::Heightfield hf = glints::generateHeightfield(glints::GeneratedMap::Brushed, size, 1);
    if (shear45) {
        glints::Heightfield sh = hf;
        for (int r = 0; r < size; ++r)
            for (int c = 0; c < size; ++c) sh.h[size_t(r) * size + c] = hf.h[size_t((r + c) % size) * size + c];
        hf = std::move(sh);
    }
    SceneNormalMap sm = sceneMap(glints::normalmapFromHeights(hf), m->name);
    glints::appendGlintMap(m->arrays, sm);
    m->rmap = glints::referenceMap(sm);
    return m;
}

// Points of one cell: footprint centres near (137, 291) and near (1e6, 1e6); per centre `elements`
// elements under the footprint (the nearest, then random ones), per element s = its mean normal
// m_i and m_i + C_i^(1/2) (0.8, -0.6): where D is large.
void addCellPoints(std::vector<StabPoint>& points, StabCell& cell, size_t index, const NdfQuery& q,
                   const HostElements& el, const StabOptions& opt, std::mt19937_64& rng) {
    std::normal_distribution<double> N(0.0, 1.0);
    QueryD probe = prepareD(q);
    cell.window = kernelWindow(probe);
    if (cell.window > opt.maxWindow) {
        cell.ref = "skipped";
        return;
    }
    const int elements = cell.window <= 1e5 ? opt.elementsSmall : 1;
    const int offsets = cell.window <= opt.fullWindow ? 2 : 1;
    double l00 = std::sqrt(double(q.s00)), l10 = l00 > 0 ? double(q.s01) / l00 : 0.0;
    double l11 = std::sqrt(std::max(0.0, double(q.s11) - l10 * l10));
    if (!(l00 > 0)) l11 = std::sqrt(std::max(0.0, double(q.s11)));
    for (int centre = 0; centre < 2; ++centre) {
        NdfQuery qc = q;
        qc.base = centre == 0 ? glm::ivec2(137, 291) : glm::ivec2(1000037, 999983);
        qc.frac = centre == 0 ? glm::vec2(0.3711f, 0.8164f) : glm::vec2(0.6289f, 0.2070f);
        QueryD d = prepareD(qc);
        for (int e = 0; e < elements; ++e) {
            double z0 = e == 0 ? 0.0 : N(rng), z1 = e == 0 ? 0.0 : N(rng);
            double ux = double(qc.base.x) + qc.frac.x + l00 * z0;
            double uy = double(qc.base.y) + qc.frac.y + l10 * z0 + l11 * z1;
            ElementTermD t = elementTermD(el, d, int64_t(std::floor(ux)), int64_t(std::floor(uy)), 0, 0);
            double c0 = std::sqrt(t.c00), c1 = t.c01 / c0, c2 = std::sqrt(std::max(0.0, t.c11 - c1 * c1));
            for (int o = 0; o < offsets; ++o) {
                double w0 = o == 0 ? 0.0 : 0.8, w1 = o == 0 ? 0.0 : -0.6;
                StabPoint p;
                p.cell = index;
                p.farCentre = centre == 1;
                p.q = qc;
                p.s = {float(t.mx + c0 * w0), float(t.my + c1 * w0 + c2 * w1)};
                p.runUnpruned = cell.window <= opt.unprunedLimit;
                p.runNaive = cell.window <= opt.naiveLimit;
                p.quad = ellipseWindow(d) <= opt.quadLimit;
                points.push_back(p);
                ++cell.points;
            }
        }
    }
}

struct StabTimes {
    double robust = 0, unpruned = 0, naive = 0, reference = 0;
    double crossMax = 0;
    int crossN = 0;
    std::string crossWhere;  // the cell of crossMax
};

// The float kernels and the double references at every point, then each cell's max errors over
// its points with D_ref >= 1e-6 of the cell's peak.
void evaluateCells(GlintBench& bench, const StabMap& map, std::vector<StabPoint>& points, std::vector<StabCell>& cells,
                   const StabOptions& opt, int threads, StabTimes& times) {
    HostElements el(map.arrays, 0);
    // Kernels. Local size 1: the queries' costs differ by orders of magnitude.
    Batch all, unpruned, naive;
    std::vector<size_t> unprunedIdx, naiveIdx;
    for (size_t i = 0; i < points.size(); ++i) {
        all.add(points[i].q, points[i].s);
        if (points[i].runUnpruned) {
            NdfQuery qu = points[i].q;
            qu.prune = false;
            unpruned.add(qu, points[i].s);
            unprunedIdx.push_back(i);
        }
        if (points[i].runNaive) {
            naive.add(points[i].q, points[i].s);
            naiveIdx.push_back(i);
        }
    }
    auto tk = Clock::now();
    std::vector<float> dr = bench.ndf(all, 1);
    times.robust += since(tk);
    tk = Clock::now();
    std::vector<float> du = bench.ndf(unpruned, 1);
    times.unpruned += since(tk);
    tk = Clock::now();
    std::vector<float> dn = bench.naive(naive, false, 1);
    std::vector<float> dna = bench.naive(naive, true, 1);
    times.naive += since(tk);
    for (size_t i = 0; i < points.size(); ++i) points[i].robust = dr[i];
    for (size_t k = 0; k < unprunedIdx.size(); ++k) points[unprunedIdx[k]].unpruned = du[k];
    for (size_t k = 0; k < naiveIdx.size(); ++k) {
        points[naiveIdx[k]].naive = dn[k];
        points[naiveIdx[k]].naiveAbs = dna[k];
    }

    // References, most expensive first so the pool ends evenly.
    std::vector<size_t> order(points.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return cells[points[a].cell].window > cells[points[b].cell].window; });
    auto tr = Clock::now();
    parallelFor(order.size(), threads, [&](size_t k) {
        StabPoint& p = points[order[k]];
        QueryD d = prepareD(p.q);
        if (p.quad) {
            reference::FootprintD fp = glints::referenceFootprint(p.q);
            p.ref = reference::pndfElements(map.rmap, fp, p.s.x, p.s.y, p.q.sigmaR, double(GLINT_SIGMA_H));
            if (ellipseWindow(d) <= opt.crossLimit) p.cross = closedFormD(el, d, p.s.x, p.s.y);
        } else {
            p.ref = closedFormD(el, d, p.s.x, p.s.y);
        }
    });
    times.reference += since(tr);

    for (const StabPoint& p : points) {
        StabCell& c = cells[p.cell];
        if (std::isfinite(p.ref)) c.peak = std::max(c.peak, p.ref);
        if (std::isfinite(p.cross) && p.ref > 0) {
            double r = std::fabs(p.cross - p.ref) / p.ref;
            if (r > times.crossMax) {
                char where[160];
                std::snprintf(where, sizeof where, "%s view %g sigma %g sigma_r %g%s", c.label.empty() ? "grid" : c.label.c_str(),
                              c.view, c.sigma, c.sigmaR, p.farCentre ? " u~1e6" : "");
                times.crossWhere = where;
                times.crossMax = r;
            }
            ++times.crossN;
        }
        const std::string kind = p.quad ? "quad" : "double";
        c.ref = c.ref.empty() ? kind : c.ref == kind ? kind : "mixed";
    }
    auto relErr = [](double v, double ref) { return std::fabs(v - ref) / ref; };
    auto maxInto = [](double& slot, double v) { slot = std::isnan(slot) ? v : std::max(slot, v); };
    for (const StabPoint& p : points) {
        StabCell& c = cells[p.cell];
        c.badRobust += !std::isfinite(p.robust);
        if (p.runUnpruned) c.badUnpruned += !std::isfinite(p.unpruned);
        if (p.runNaive) {
            c.badNaive += !std::isfinite(p.naive);
            c.badNaiveAbs += !std::isfinite(p.naiveAbs);
        }
        if (!(p.ref > 0) || !(p.ref >= 1e-6 * c.peak)) continue;
        ++c.used;
        if (std::isfinite(p.robust)) {
            maxInto(c.errRobust, relErr(p.robust, p.ref));
            if (p.farCentre) maxInto(c.errFar, relErr(p.robust, p.ref));
        }
        if (p.runUnpruned && std::isfinite(p.unpruned)) maxInto(c.errUnpruned, relErr(p.unpruned, p.ref));
        if (p.runNaive && std::isfinite(p.naive)) maxInto(c.errNaive, relErr(p.naive, p.ref));
        if (p.runNaive && std::isfinite(p.naiveAbs)) maxInto(c.errNaiveAbs, relErr(p.naiveAbs, p.ref));
    }
}

const char* fmtErr(double v, char* buf) {
    if (std::isnan(v)) std::snprintf(buf, 16, "-");
    else std::snprintf(buf, 16, "%.2e", v);
    return buf;
}

void printStabCells(const std::vector<StabCell>& cells, const StabOptions& opt, bool labels) {
    if (labels)
        std::printf("%-10s %-26s %8s %10s %7s %4s %10s %10s %10s %10s %10s %8s %8s\n", "map", "footprint", "sigma_r", "window",
                    "ref", "pts", "robust", "u~1e6", "unpruned", "naive", "naive+abs", "NaN rob", "NaN nv");
    else
        std::printf("%-10s %6s %9s %8s %10s %7s %4s %10s %10s %10s %10s %10s %8s %8s\n", "map", "view", "sigma", "sigma_r",
                    "window", "ref", "pts", "robust", "u~1e6", "unpruned", "naive", "naive+abs", "NaN rob", "NaN nv");
    for (const StabCell& c : cells) {
        char b[5][16];
        if (labels) std::printf("%-10s %-26s %8g %10.3g %7s ", c.map.c_str(), c.label.c_str(), c.sigmaR, c.window, c.ref.c_str());
        else std::printf("%-10s %6g %9g %8g %10.3g %7s ", c.map.c_str(), c.view, c.sigma, c.sigmaR, c.window, c.ref.c_str());
        if (c.ref == "skipped") {
            std::printf("  (window above %.3g elements: not run)\n", opt.maxWindow);
            continue;
        }
        std::printf("%4d %10s %10s %10s %10s %10s %8d %8d\n", c.used, fmtErr(c.errRobust, b[0]), fmtErr(c.errFar, b[1]),
                    fmtErr(c.errUnpruned, b[2]), fmtErr(c.errNaive, b[3]), fmtErr(c.errNaiveAbs, b[4]),
                    c.badRobust + c.badUnpruned, c.badNaive + c.badNaiveAbs);
    }
    std::fflush(stdout);
}

void writeStabCsv(FILE* f, const StabCell& c) {
    std::fprintf(f, "%s,%s,%g,%g,%g,%.6g,%s,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%d,%d\n", c.map.c_str(), c.label.c_str(), c.view,
                 c.sigma, c.sigmaR, c.window, c.ref.c_str(), c.used, c.errRobust, c.errFar, c.errUnpruned, c.errNaive,
                 c.errNaiveAbs, c.badRobust + c.badUnpruned, c.badNaive, c.badNaiveAbs);
}

// Heatmaps of one map's grid: one row per view angle, columns robust | naive | naive with float
// positions; each sigma_r (rows) x footprint sigma (columns).
void drawStability(const std::string& path, const std::string& mapTitle, const std::vector<StabCell>& cells,
                   const std::vector<double>& sigmaRs, const std::vector<double>& sigmas, const std::vector<double>& views) {
    const int cw = 66, ch = 34, panelW = 96 + int(sigmas.size()) * cw + 30;
    const int panelH = 30 + int(sigmaRs.size()) * ch + 44 + 10;
    Canvas cv(3 * panelW + 20, 70 + int(views.size()) * panelH + 60);
    cv.text(10, 10, "(d) log10 max relative error of the float P-NDF vs double, " + mapTitle + "; grey: not run; black: NaN/Inf",
            kBlack, 2);
    cv.text(10, 34, "rows: sigma_r; columns: footprint sigma (texels), stretched 1/cos(view) at 30 deg to U", kGrey, 2);
    const char* variants[] = {"robust kernel", "naive C_i (exact offsets)", "naive C_i, float positions"};
    for (size_t a = 0; a < views.size(); ++a)
        for (int v = 0; v < 3; ++v) {
            HeatmapSpec hm;
            char title[96];
            std::snprintf(title, sizeof title, "view %g deg: %s", views[a], variants[v]);
            hm.title = title;
            hm.rowLabel = "sigma_r";
            hm.colLabel = "footprint sigma";
            for (double r : sigmaRs) {
                char b[16];
                std::snprintf(b, sizeof b, "%g", r);
                hm.rows.push_back(b);
            }
            for (double sg : sigmas) hm.cols.push_back(compactNumber(sg));
            for (double sr : sigmaRs)
                for (double sg : sigmas) {
                    const StabCell* cell = nullptr;
                    for (const StabCell& c : cells)
                        if (c.label.empty() && c.view == views[a] && c.sigma == sg && c.sigmaR == sr) cell = &c;
                    double err = !cell ? kNaN : v == 0 ? cell->errRobust : v == 1 ? cell->errNaive : cell->errNaiveAbs;
                    int bad = !cell ? 0 : v == 0 ? cell->badRobust + cell->badUnpruned : v == 1 ? cell->badNaive : cell->badNaiveAbs;
                    hm.value.push_back(std::isnan(err) ? kNaN : std::log10(std::max(err, 1e-9)));
                    hm.nonfinite.push_back(bad);
                }
            heatmap(cv, 10 + v * panelW, 64 + int(a) * panelH, cw, ch, hm);
        }
    int ky = cv.height() - 40, kx = 10;
    cv.text(kx, ky + 4, "log10 error:", kBlack, 2);
    kx += Canvas::textWidth("log10 error:", 2) + 12;
    for (int v = -8; v <= 1; ++v) {
        Rgb8 col = errorColour(v);
        cv.rect(kx, ky, kx + 56, ky + 24, col);
        double lum = 0.3 * col.r + 0.59 * col.g + 0.11 * col.b;
        cv.textCentred(kx + 28, ky + 5, std::to_string(v), lum < 110 ? kWhite : kBlack, 2);
        kx += 58;
    }
    cv.save(path);
}

void runStability(ocl::Context& ctx, const BenchGlintsArgs& args, const std::string& dir) {
    const bool quick = args.quick;
    const int threads = args.threads > 0 ? args.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    const std::vector<double> sigmaRs = {1e-5, 1e-4, 1e-3, 1e-2, 1e-1};
    const std::vector<double> sigmas = {0.01, 0.1, 1, 10, 100, 1000};
    const std::vector<double> views = {0, 45, 80, 89, 89.9};
    const double rot = 30.0;  // the footprint's long axis, degrees from +U
    StabOptions opt;
    if (quick) {
        opt.maxWindow = 3e6;
        opt.fullWindow = 3e6;
        opt.naiveLimit = 3e6;
        opt.unprunedLimit = 1e6;
        opt.quadLimit = 2e4;
        opt.crossLimit = 2e4;
        opt.elementsSmall = 1;
    }
    const int mapSize = 512;
    std::printf("\n== stability: generated brushed map %d^2 (seed 1), as is (grooves along U) and sheared to 45 deg; "
                "footprint long axis %g deg from U; centres near (137, 291) and near (1e6, 1e6) texels; %d host threads\n",
                mapSize, rot, threads);
    FILE* csv = std::fopen((dir + "/glint_stability.csv").c_str(), "w");
    if (!csv) throw std::runtime_error("cannot write " + dir + "/glint_stability.csv");
    std::fprintf(csv, "map,footprint,view_deg,sigma_texels,sigma_r,window_elements,reference,points,err_robust,"
                      "err_robust_u1e6,err_robust_unpruned,err_naive,err_naive_abs,nonfinite_robust,nonfinite_naive,"
                      "nonfinite_naive_abs\n");
    std::vector<StabCell> degenerateAll;
    int totalBadRobust = 0, totalBadNaive = 0;
    double worstRobust = 0, worstNaive = 0;
    for (bool shear : {false, true}) {
        std::unique_ptr<StabMap> map = makeStabMap(mapSize, shear);
        HostElements el(map->arrays, 0);
        GlintBench bench(ctx, map->arrays);
        std::mt19937_64 rng(42);
        std::vector<StabCell> cells;
        std::vector<StabPoint> points;
        for (double view : views)
            for (double sigma : sigmas)
                for (double sigmaR : sigmaRs) {
                    StabCell cell;
                    cell.map = map->name;
                    cell.sigmaR = sigmaR;
                    cell.sigma = sigma;
                    cell.view = view;
                    glm::dvec3 cov = footprintCov(sigma, view, rot);
                    NdfQuery q;
                    q.s00 = float(cov.x);
                    q.s01 = float(cov.y);
                    q.s11 = float(cov.z);
                    q.sigmaR = float(sigmaR);
                    addCellPoints(points, cell, cells.size(), q, el, opt, rng);
                    cells.push_back(cell);
                }
        // Degenerate footprints (the raw query takes any PSD covariance; the renderer never
        // makes these: it adds GLINT_FOOTPRINT_MIN_SIGMA^2 I).
        struct Degenerate { const char* label; float s00, s01, s11; };
        const float c30 = std::cos(float(kPi) / 6), s30 = std::sin(float(kPi) / 6);
        const Degenerate degenerate[] = {
            {"zero", 0, 0, 0},
            {"line along U (sigma 2)", 4, 0, 0},
            {"line along V (sigma 2)", 0, 0, 4},
            {"line at 30 deg (sigma 2)", 4 * c30 * c30, 4 * c30 * s30, 4 * s30 * s30},
            {"line at 30 deg (sigma 16)", 256 * c30 * c30, 256 * c30 * s30, 256 * s30 * s30},
        };
        const size_t gridCells = cells.size();
        for (const Degenerate& dg : degenerate)
            for (double sigmaR : {1e-3, 1e-5}) {
                StabCell cell;
                cell.map = map->name;
                cell.label = dg.label;
                cell.sigmaR = sigmaR;
                NdfQuery q;
                q.s00 = dg.s00;
                q.s01 = dg.s01;
                q.s11 = dg.s11;
                q.sigmaR = float(sigmaR);
                addCellPoints(points, cell, cells.size(), q, el, opt, rng);
                cells.push_back(cell);
            }
        StabTimes times;
        evaluateCells(bench, *map, points, cells, opt, threads, times);
        std::vector<StabCell> grid(cells.begin(), cells.begin() + long(gridCells));
        std::vector<StabCell> degen(cells.begin() + long(gridCells), cells.end());
        std::printf("\n%s: %zu points in %zu cells; kernels: robust %.2f s, robust unpruned %.2f s, naive (both) %.2f s; "
                    "references %.1f s; double closed form vs reference::pndfElements: max rel. difference %.3g over %d "
                    "points (at %s)\n",
                    map->name.c_str(), points.size(), cells.size(), times.robust, times.unpruned, times.naive,
                    times.reference, times.crossMax, times.crossN, times.crossWhere.c_str());
        std::printf("(d) %s: max relative error vs double (points with D_ref >= 1e-6 of the cell's peak); NaN/Inf counts; "
                    "ref: quad = reference::pndfElements, double = closed form in double\n",
                    map->name.c_str());
        printStabCells(grid, opt, false);
        for (const StabCell& c : cells) {
            writeStabCsv(csv, c);
            totalBadRobust += c.badRobust + c.badUnpruned;
            totalBadNaive += c.badNaive + c.badNaiveAbs;
            if (c.label.empty() && std::isfinite(c.errRobust)) worstRobust = std::max(worstRobust, c.errRobust);
            if (c.label.empty() && std::isfinite(c.errNaive)) worstNaive = std::max(worstNaive, c.errNaive);
        }
        degenerateAll.insert(degenerateAll.end(), degen.begin(), degen.end());
        const std::string png = dir + "/glint_stability_" + (shear ? "brushed45" : "brushed") + ".png";
        drawStability(png, map->name + " " + std::to_string(mapSize) + "^2", grid, sigmaRs, sigmas, views);
        std::printf("wrote %s\n", png.c_str());
    }
    std::fclose(csv);
    std::printf("\n(d') degenerate footprints (raw query only: the renderer adds %g^2 I)\n", double(GLINT_FOOTPRINT_MIN_SIGMA));
    printStabCells(degenerateAll, opt, true);
    std::printf("\ngrid: robust kernel worst relative error %.3g, naive (exact offsets) worst %.3g; NaN/Inf outputs: "
                "robust %d (must be 0), naive %d\n",
                worstRobust, worstNaive, totalBadRobust, totalBadNaive);
    std::printf("wrote %s/glint_stability.csv\n", dir.c_str());
}

}  // namespace

int runBenchGlints(const BenchGlintsArgs& args) {
    const bool cost = args.what == "cost" || args.what == "all";
    const bool stability = args.what == "stability" || args.what == "all";
    if (!cost && !stability) {
        std::fprintf(stderr, "kettle bench-glints: --what must be cost, stability or all (got \"%s\")\n", args.what.c_str());
        return 1;
    }
    std::filesystem::create_directories(args.outDir);
    ocl::DeviceInfo dev = ocl::selectDevice(args.device);
    ocl::Context ctx(dev);
    std::printf("bench-glints: device [%d] %s / %s%s; sigma_h %g texel, window %g sigmas, prune %g sigmas\n", dev.index,
                dev.platformName.c_str(), dev.deviceName.c_str(), args.quick ? "; --quick" : "", double(GLINT_SIGMA_H),
                double(GLINT_WINDOW_SIGMAS), double(GLINT_PRUNE_SIGMAS));
    auto t0 = Clock::now();
    if (cost) runCost(ctx, args, args.outDir);
    if (stability) runStability(ctx, args, args.outDir);
    std::printf("bench-glints: %.1f s in all (kernel builds %.1f s)\n", since(t0), ctx.buildSeconds());
    return 0;
}

}  // namespace kettle
