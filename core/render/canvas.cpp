// SPDX-License-Identifier: GPL-3.0-or-later
// Canvas primitives: Wu hairlines (Wu 1991), distance-coverage wide lines, discs, clipping.
#include "core/render/canvas.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/base/error.h"

namespace hairsr {

Rgb mixRgb(Rgb a, Rgb b, float t) {
    t = std::clamp(t, 0.f, 1.f);
    auto m = [t](uint8_t u, uint8_t v) { return uint8_t(float(u) + (float(v) - float(u)) * t + 0.5f); };
    return {m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

Rgb hsvToRgb(double hue, double s, double v) {
    hue = hue - std::floor(hue);
    s = std::clamp(s, 0.0, 1.0);
    v = std::clamp(v, 0.0, 1.0);
    const double h6 = hue * 6.0;
    const int sector = std::min(int(h6), 5);
    const double f = h6 - sector;
    const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    double r = v, g = t, b = p;
    switch (sector) {
        case 0: r = v; g = t; b = p; break;
        case 1: r = q; g = v; b = p; break;
        case 2: r = p; g = v; b = t; break;
        case 3: r = p; g = q; b = v; break;
        case 4: r = t; g = p; b = v; break;
        default: r = v; g = p; b = q; break;
    }
    auto c = [](double x) { return uint8_t(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
    return {c(r), c(g), c(b)};
}

Canvas::Canvas(Image8& image) : mImage(image) {
    if (image.channels != 3 && image.channels != 4)
        throw ValueError("Canvas: image has " + std::to_string(image.channels) +
                         " channels, expected 3 (RGB) or 4 (RGBA)");
    if (image.width < 0 || image.height < 0 ||
        image.pixels.size() != size_t(image.width) * size_t(image.height) * size_t(image.channels))
        throw ValueError("Canvas: image of " + std::to_string(image.width) + "x" +
                         std::to_string(image.height) + " pixels has " +
                         std::to_string(image.pixels.size()) + " bytes");
    resetClip();
}

void Canvas::setClip(int x0, int y0, int x1, int y1) {
    mX0 = std::clamp(x0, 0, mImage.width);
    mX1 = std::clamp(x1, mX0, mImage.width);
    mY0 = std::clamp(y0, 0, mImage.height);
    mY1 = std::clamp(y1, mY0, mImage.height);
}

void Canvas::fill(Rgb c) { fillRect(mX0, mY0, mX1, mY1, c, 1.f); }

void Canvas::fillRect(int x0, int y0, int x1, int y1, Rgb c, float alpha) {
    x0 = std::max(x0, mX0); y0 = std::max(y0, mY0);
    x1 = std::min(x1, mX1); y1 = std::min(y1, mY1);
    if (!(alpha > 0)) return;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) blendUnchecked(x, y, c, alpha);
}

void Canvas::strokeRect(int x0, int y0, int x1, int y1, Rgb c, float alpha) {
    if (x1 <= x0 || y1 <= y0) return;
    fillRect(x0, y0, x1, y0 + 1, c, alpha);
    fillRect(x0, y1 - 1, x1, y1, c, alpha);
    fillRect(x0, y0 + 1, x0 + 1, y1 - 1, c, alpha);
    fillRect(x1 - 1, y0 + 1, x1, y1 - 1, c, alpha);
}

bool Canvas::clipSegment(double& x0, double& y0, double& x1, double& y1, double pad) const {
    const double xmin = mX0 - pad, xmax = mX1 + pad, ymin = mY0 - pad, ymax = mY1 + pad;
    const double dx = x1 - x0, dy = y1 - y0;
    double t0 = 0, t1 = 1;
    auto edge = [&](double p, double q) {
        if (p == 0) return q >= 0;
        const double r = q / p;
        if (p < 0) {
            if (r > t1) return false;
            if (r > t0) t0 = r;
        } else {
            if (r < t0) return false;
            if (r < t1) t1 = r;
        }
        return true;
    };
    if (!edge(-dx, x0 - xmin) || !edge(dx, xmax - x0) || !edge(-dy, y0 - ymin) ||
        !edge(dy, ymax - y0))
        return false;
    const double ax = x0, ay = y0;
    x0 = ax + t0 * dx; y0 = ay + t0 * dy;
    x1 = ax + t1 * dx; y1 = ay + t1 * dy;
    return true;
}

void Canvas::line(double x0, double y0, double x1, double y1, Rgb c, float alpha, double width) {
    if (!(std::isfinite(x0) && std::isfinite(y0) && std::isfinite(x1) && std::isfinite(y1))) return;
    if (!(alpha > 0) || !(width > 0)) return;
    if (!clipSegment(x0, y0, x1, y1, width + 2)) return;
    if (width > 1.5) {
        // Coverage from the distance of each pixel centre to the segment.
        const double hw = 0.5 * width;
        const int bx0 = int(std::floor(std::min(x0, x1) - hw - 1)), bx1 = int(std::ceil(std::max(x0, x1) + hw + 1));
        const int by0 = int(std::floor(std::min(y0, y1) - hw - 1)), by1 = int(std::ceil(std::max(y0, y1) + hw + 1));
        const double dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
        for (int y = std::max(by0, mY0); y < std::min(by1, mY1); ++y)
            for (int x = std::max(bx0, mX0); x < std::min(bx1, mX1); ++x) {
                const double px = x + 0.5 - x0, py = y + 0.5 - y0;
                const double t = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
                const double ex = px - t * dx, ey = py - t * dy;
                const double cov = std::clamp(hw + 0.5 - std::sqrt(ex * ex + ey * ey), 0.0, 1.0);
                if (cov > 0) blendUnchecked(x, y, c, float(cov) * alpha);
            }
        return;
    }
    // Wu hairline: step along the major axis, split each step's intensity between the two
    // pixels straddling the ideal line. Coordinates move to pixel-centre space first.
    x0 -= 0.5; y0 -= 0.5; x1 -= 0.5; y1 -= 0.5;
    const bool steep = std::abs(y1 - y0) > std::abs(x1 - x0);
    if (steep) { std::swap(x0, y0); std::swap(x1, y1); }
    if (x0 > x1) { std::swap(x0, x1); std::swap(y0, y1); }
    const double dx = x1 - x0;
    const double grad = dx > 1e-12 ? (y1 - y0) / dx : 0.0;
    auto plot = [&](int a, int b, double w) {
        if (steep) blend(b, a, c, float(w) * alpha);
        else blend(a, b, c, float(w) * alpha);
    };
    const int xs = int(std::lround(x0)), xe = int(std::lround(x1));
    if (xs == xe) {
        // Shorter than a pixel: one dab weighted by its length.
        const double yc = 0.5 * (y0 + y1);
        const int yi = int(std::floor(yc));
        const double f = yc - yi, w = std::max(dx, 0.35);
        plot(xs, yi, (1 - f) * w);
        plot(xs, yi + 1, f * w);
        return;
    }
    for (int x = xs; x <= xe; ++x) {
        // End pixels are weighted by how much of them the segment covers.
        double w = 1.0;
        if (x == xs) w = 0.5 + (xs - x0);
        else if (x == xe) w = 0.5 - (xe - x1);
        w = std::clamp(w, 0.0, 1.0);
        const double y = y0 + grad * (x - x0);
        const int yi = int(std::floor(y));
        const double f = y - yi;
        plot(x, yi, (1 - f) * w);
        plot(x, yi + 1, f * w);
    }
}

void Canvas::disc(double cx, double cy, double radius, Rgb c, float alpha) {
    if (!(std::isfinite(cx) && std::isfinite(cy)) || !(radius > 0)) return;
    const int x0 = int(std::floor(cx - radius - 1)), x1 = int(std::ceil(cx + radius + 1));
    const int y0 = int(std::floor(cy - radius - 1)), y1 = int(std::ceil(cy + radius + 1));
    for (int y = std::max(y0, mY0); y < std::min(y1, mY1); ++y)
        for (int x = std::max(x0, mX0); x < std::min(x1, mX1); ++x) {
            const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
            const double cov = std::clamp(radius + 0.5 - d, 0.0, 1.0);
            if (cov > 0) blendUnchecked(x, y, c, float(cov) * alpha);
        }
}

void Canvas::diamond(double cx, double cy, double radius, Rgb c, float alpha) {
    if (!(std::isfinite(cx) && std::isfinite(cy)) || !(radius > 0)) return;
    const int x0 = int(std::floor(cx - radius - 1)), x1 = int(std::ceil(cx + radius + 1));
    const int y0 = int(std::floor(cy - radius - 1)), y1 = int(std::ceil(cy + radius + 1));
    for (int y = std::max(y0, mY0); y < std::min(y1, mY1); ++y)
        for (int x = std::max(x0, mX0); x < std::min(x1, mX1); ++x) {
            const double d = (std::abs(x + 0.5 - cx) + std::abs(y + 0.5 - cy)) * 0.70710678;
            const double cov = std::clamp(radius * 0.70710678 + 0.5 - d, 0.0, 1.0);
            if (cov > 0) blendUnchecked(x, y, c, float(cov) * alpha);
        }
}

}  // namespace hairsr
