// SPDX-License-Identifier: GPL-3.0-or-later
// Plot renderer: axis ranges and "nice" ticks (1-2-5 steps, decades on log axes), layout from
// the measured text sizes, series clipped to the plot area, legend and labels.
#include "core/render/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/render/bitmap_font.h"

namespace hairsr {
namespace {

struct Tick {
    double pos;  // axis space (log10 of the value on a log axis)
    std::string label;
};

struct Axis {
    bool log = false;
    double lo = 0, hi = 1;  // axis space
    std::vector<Tick> major;
    std::vector<double> minor;
    double toAxis(double v) const { return log ? std::log10(v) : v; }
    double frac(double v) const { return (toAxis(v) - lo) / (hi - lo); }
};

bool usable(double v, bool log) { return std::isfinite(v) && (!log || v > 0); }

double niceStep(double raw) {
    if (!(raw > 0) || !std::isfinite(raw)) return 1;
    const double e = std::floor(std::log10(raw));
    const double base = std::pow(10.0, e), m = raw / base;
    const double nice = m <= 1 ? 1 : (m <= 2 ? 2 : (m <= 5 ? 5 : 10));
    return nice * base;
}

// Shortest reasonable text for v on an axis of tick spacing `step` and magnitude `mag`.
std::string formatValue(double v, double step, double mag) {
    if (std::abs(v) < step * 1e-6) v = 0;
    char buf[64];
    if (mag >= 1e6 || step < 1e-4) {
        const int digits = std::clamp(int(std::floor(std::log10(mag) + 1e-9) -
                                          std::floor(std::log10(step) + 1e-9)), 0, 8);
        std::snprintf(buf, sizeof buf, "%.*e", digits, v);
        // "1.5e+06" -> "1.5e6", "2.0e-05" -> "2.0e-5"
        std::string s(buf);
        const size_t e = s.find('e');
        if (e != std::string::npos) {
            std::string mant = s.substr(0, e), ex = s.substr(e + 1);
            const bool neg = !ex.empty() && ex[0] == '-';
            if (!ex.empty() && (ex[0] == '+' || ex[0] == '-')) ex.erase(0, 1);
            while (ex.size() > 1 && ex[0] == '0') ex.erase(0, 1);
            s = mant + "e" + (neg ? "-" : "") + ex;
        }
        return s;
    }
    const int decimals = std::clamp(int(-std::floor(std::log10(step) + 1e-9)), 0, 10);
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

std::string formatDecade(int e) {
    if (e >= 0 && e <= 5) return "1" + std::string(size_t(e), '0');
    if (e < 0 && e >= -4) return "0." + std::string(size_t(-e - 1), '0') + "1";
    return "1e" + std::to_string(e);
}

// Fills lo/hi (the data range [dmin, dmax] in axis space plus a margin, or the fixed bounds)
// and the ticks inside; `target` is about how many major ticks fit.
void buildAxis(Axis& a, bool haveData, double dmin, double dmax, double fixedMin, double fixedMax,
               int target) {
    const bool fixLo = !std::isnan(fixedMin), fixHi = !std::isnan(fixedMax);
    double lo = fixLo ? a.toAxis(fixedMin) : (haveData ? dmin : (a.log ? 0.0 : 0.0));
    double hi = fixHi ? a.toAxis(fixedMax) : (haveData ? dmax : (a.log ? 1.0 : 1.0));
    if (!(hi > lo)) {
        // One value (or a fixed bound beyond the data): open a range around it.
        const double d = a.log ? 1.0 : (lo != 0 ? std::abs(lo) * 0.1 : 1.0);
        if (fixLo && !fixHi) hi = lo + 2 * d;
        else if (fixHi && !fixLo) lo = hi - 2 * d;
        else { lo -= d; hi += d; }
    }
    target = std::max(target, 2);
    // Automatic bounds leave 4% of the span free so that no point sits on the frame.
    const double span = hi - lo;
    if (!fixLo) lo -= 0.04 * span;
    if (!fixHi) hi += 0.04 * span;
    a.lo = lo; a.hi = hi;
    if (!a.log) {
        const double step = niceStep((hi - lo) / target);
        const double mag = std::max(std::abs(lo), std::abs(hi));
        for (double k = std::ceil(lo / step - 1e-9); k <= std::floor(hi / step + 1e-9); k += 1) {
            const double v = k * step;
            a.major.push_back({v, formatValue(v, step, mag)});
        }
        return;
    }
    const int e0 = int(std::ceil(lo - 1e-9)), e1 = int(std::floor(hi + 1e-9));
    if (e1 - e0 + 1 >= 2) {
        const int stepE = std::max(1, int(std::ceil(double(e1 - e0) / target)));
        for (int e = e0; e <= e1; ++e)
            if ((e - e0) % stepE == 0) a.major.push_back({double(e), formatDecade(e)});
        if (stepE == 1 && e1 - e0 <= 8)
            for (int e = e0 - 1; e <= e1; ++e)
                for (int m = 2; m <= 9; ++m) {
                    const double p = e + std::log10(double(m));
                    if (p > lo && p < hi) a.minor.push_back(p);
                }
        return;
    }
    // Less than a decade (only with fixed bounds): ticks at nice values in data space.
    const double vlo = std::pow(10.0, lo), vhi = std::pow(10.0, hi);
    const double step = niceStep((vhi - vlo) / target);
    for (double k = std::ceil(vlo / step - 1e-9); k * step <= vhi * (1 + 1e-9); k += 1) {
        const double v = k * step;
        if (v > 0) a.major.push_back({std::log10(v), formatValue(v, step, vhi)});
    }
}

void drawMarker(Canvas& c, int shape, double x, double y, double r, Rgb colour) {
    switch (shape % 4) {
        case 0: c.disc(x, y, r, colour); break;
        case 1: {
            const int x0 = int(std::lround(x - r)), y0 = int(std::lround(y - r));
            const int s = std::max(2, int(std::lround(2 * r)));
            c.fillRect(x0, y0, x0 + s, y0 + s, colour);
            break;
        }
        case 2: c.diamond(x, y, r * 1.3, colour); break;
        default:
            c.line(x - r, y - r, x + r, y + r, colour, 1.f, 2.0);
            c.line(x - r, y + r, x + r, y - r, colour, 1.f, 2.0);
            break;
    }
}

}  // namespace

Rgb plotPaletteColour(size_t index) {
    static const Rgb kPalette[] = {{0, 92, 200},  {214, 48, 38},  {36, 150, 64},  {238, 138, 0},
                                   {128, 62, 172}, {0, 160, 172}, {148, 98, 52}, {204, 60, 140}};
    return kPalette[index % (sizeof kPalette / sizeof kPalette[0])];
}

void PlotOptions::validate() const {
    auto fail = [](const std::string& m) { throw ValueError("plot options: " + m); };
    if (width < 160 || width > 16384) fail("width " + std::to_string(width) + " px is outside [160, 16384]");
    if (height < 120 || height > 16384) fail("height " + std::to_string(height) + " px is outside [120, 16384]");
    if (textScale < 1 || textScale > 8) fail("textScale " + std::to_string(textScale) + " is outside [1, 8]");
    auto bound = [&](double v, const char* name, bool log) {
        if (std::isnan(v)) return;
        if (!std::isfinite(v)) fail(std::string(name) + " is infinite (use NaN for automatic)");
        if (log && !(v > 0))
            fail(std::string(name) + " " + std::to_string(v) + " is <= 0 on a log axis");
    };
    bound(xMin, "xMin", logX); bound(xMax, "xMax", logX);
    bound(yMin, "yMin", logY); bound(yMax, "yMax", logY);
    if (!std::isnan(xMin) && !std::isnan(xMax) && !(xMin < xMax)) fail("xMin must be < xMax");
    if (!std::isnan(yMin) && !std::isnan(yMax) && !(yMin < yMax)) fail("yMin must be < yMax");
}

Image8 renderPlot(const std::vector<PlotSeries>& series, const PlotOptions& o, PlotInfo* info,
                  Progress* progress) {
    o.validate();
    auto seriesName = [&](size_t i) {
        return "plot: series " + std::to_string(i) +
               (series[i].name.empty() ? "" : " '" + series[i].name + "'");
    };
    PlotInfo stats;
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
    std::vector<std::vector<uint8_t>> drawn(series.size());
    for (size_t i = 0; i < series.size(); ++i) {
        const PlotSeries& s = series[i];
        if (s.x.size() != s.y.size())
            throw ValueError(seriesName(i) + ": " + std::to_string(s.x.size()) + " x values but " +
                             std::to_string(s.y.size()) + " y values");
        if (!s.labels.empty() && s.labels.size() != s.x.size())
            throw ValueError(seriesName(i) + ": " + std::to_string(s.labels.size()) +
                             " labels for " + std::to_string(s.x.size()) + " points (use 0 or one per point)");
        if (!(s.lineWidth > 0 && s.lineWidth <= 64))
            throw ValueError(seriesName(i) + ": lineWidth " + std::to_string(s.lineWidth) +
                             " px is outside (0, 64]");
        drawn[i].resize(s.x.size());
        size_t skipped = 0;
        for (size_t k = 0; k < s.x.size(); ++k) {
            const bool ok = usable(s.x[k], o.logX) && usable(s.y[k], o.logY);
            drawn[i][k] = ok;
            if (!ok) { ++skipped; continue; }
            const double ax = o.logX ? std::log10(s.x[k]) : s.x[k];
            const double ay = o.logY ? std::log10(s.y[k]) : s.y[k];
            xmin = std::min(xmin, ax); xmax = std::max(xmax, ax);
            ymin = std::min(ymin, ay); ymax = std::max(ymax, ay);
            ++stats.pointsDrawn;
        }
        stats.pointsSkipped += skipped;
        if (skipped && progress)
            progress->warn(seriesName(i) + ": " + std::to_string(skipped) +
                           " points skipped (not finite, or <= 0 on a log axis)");
    }
    const bool haveData = stats.pointsDrawn > 0;

    // Layout, outside in: title on top, tick labels and x label below, y label and tick labels
    // on the left.
    const int ts = o.textScale;
    const int th = kGlyphHeight * ts;   // text box height (with descenders)
    const int asc = kGlyphAscent * ts;  // height of digits, for centring
    const int pad = 6 * ts + 4;
    const int tickLen = 4 * ts;
    const int top = pad + (o.title.empty() ? 0 : 2 * th + pad);
    const int bottom = pad + tickLen + 3 * ts + th + (o.xLabel.empty() ? 0 : pad + th);
    const int right = pad + 3 * kGlyphAdvance * ts;
    const int plotH = o.height - top - bottom;
    if (plotH < 40)
        throw ValueError("plot: height " + std::to_string(o.height) +
                         " px leaves no room for the plot area at textScale " + std::to_string(ts));
    Axis ay;
    ay.log = o.logY;
    buildAxis(ay, haveData, ymin, ymax, o.yMin, o.yMax, plotH / (th * 5));
    int tickW = 0;
    for (const Tick& t : ay.major) tickW = std::max(tickW, textWidth(t.label, ts));
    const int left = pad + (o.yLabel.empty() ? 0 : th + pad) + tickW + tickLen + 3 * ts;
    const int plotW = o.width - left - right;
    if (plotW < 40)
        throw ValueError("plot: width " + std::to_string(o.width) +
                         " px leaves no room for the plot area at textScale " + std::to_string(ts));
    Axis ax;
    ax.log = o.logX;
    buildAxis(ax, haveData, xmin, xmax, o.xMin, o.xMax, plotW / (textWidth("0.000", ts) + 40));
    stats.xLo = ax.log ? std::pow(10.0, ax.lo) : ax.lo;
    stats.xHi = ax.log ? std::pow(10.0, ax.hi) : ax.hi;
    stats.yLo = ay.log ? std::pow(10.0, ay.lo) : ay.lo;
    stats.yHi = ay.log ? std::pow(10.0, ay.hi) : ay.hi;

    const int X0 = left, X1 = left + plotW, Y0 = top, Y1 = top + plotH;
    auto toPx = [&](double axisPos) { return X0 + (axisPos - ax.lo) / (ax.hi - ax.lo) * plotW; };
    auto toPy = [&](double axisPos) { return Y1 - (axisPos - ay.lo) / (ay.hi - ay.lo) * plotH; };

    Image8 image(o.width, o.height, 3);
    Canvas c(image);
    c.fill(o.background);

    // Grid.
    if (o.grid) {
        const Rgb minorGrid = mixRgb(o.gridColour, o.background, 0.55f);
        for (double m : ax.minor) c.fillRect(int(toPx(m)), Y0, int(toPx(m)) + 1, Y1, minorGrid);
        for (double m : ay.minor) c.fillRect(X0, int(toPy(m)), X1, int(toPy(m)) + 1, minorGrid);
        for (const Tick& t : ax.major) c.fillRect(int(toPx(t.pos)), Y0, int(toPx(t.pos)) + 1, Y1, o.gridColour);
        for (const Tick& t : ay.major) c.fillRect(X0, int(toPy(t.pos)), X1, int(toPy(t.pos)) + 1, o.gridColour);
    }

    // Series, clipped to the plot area.
    const double markerR = 2.5 + ts;
    c.setClip(X0, Y0, X1, Y1);
    for (size_t i = 0; i < series.size(); ++i) {
        const PlotSeries& s = series[i];
        const Rgb col = s.colour ? *s.colour : plotPaletteColour(i);
        std::vector<double> px(s.x.size()), py(s.x.size());
        for (size_t k = 0; k < s.x.size(); ++k)
            if (drawn[i][k]) { px[k] = toPx(ax.toAxis(s.x[k])); py[k] = toPy(ay.toAxis(s.y[k])); }
        if (s.lines)
            for (size_t k = 0; k + 1 < s.x.size(); ++k)
                if (drawn[i][k] && drawn[i][k + 1])
                    c.line(px[k], py[k], px[k + 1], py[k + 1], col, 1.f, s.lineWidth);
        // A lone point of a line-only series would be invisible: give it a dot.
        for (size_t k = 0; k < s.x.size(); ++k) {
            if (!drawn[i][k]) continue;
            const bool alone = (k == 0 || !drawn[i][k - 1]) && (k + 1 >= s.x.size() || !drawn[i][k + 1]);
            if (s.markers) drawMarker(c, int(i), px[k], py[k], markerR, col);
            else if (s.lines && alone) c.disc(px[k], py[k], std::max(1.5, s.lineWidth), col);
        }
    }
    // Point labels may run past the plot area but not past the picture.
    c.resetClip();
    for (size_t i = 0; i < series.size(); ++i) {
        const PlotSeries& s = series[i];
        for (size_t k = 0; k < s.labels.size(); ++k) {
            if (!drawn[i][k] || s.labels[k].empty()) continue;
            const double x = toPx(ax.toAxis(s.x[k])), y = toPy(ay.toAxis(s.y[k]));
            if (x < X0 - 1 || x > X1 + 1 || y < Y0 - 1 || y > Y1 + 1) continue;
            int tx = int(std::lround(x + markerR + 3));
            const int w = textWidth(s.labels[k], ts);
            if (tx + w > o.width - 2) tx = int(std::lround(x - markerR - 3)) - w;  // flip left
            drawText(c, tx, int(std::lround(y - markerR)) - asc, s.labels[k], o.foreground, ts);
        }
    }

    // Frame, ticks, tick labels.
    c.strokeRect(X0 - 1, Y0 - 1, X1 + 1, Y1 + 1, o.foreground);
    for (double m : ax.minor) c.fillRect(int(toPx(m)), Y1, int(toPx(m)) + 1, Y1 + tickLen / 2, o.foreground);
    for (double m : ay.minor) c.fillRect(X0 - tickLen / 2, int(toPy(m)), X0, int(toPy(m)) + 1, o.foreground);
    for (const Tick& t : ax.major) {
        const int x = int(toPx(t.pos));
        c.fillRect(x, Y1, x + 1, Y1 + tickLen, o.foreground);
        drawText(c, x - textWidth(t.label, ts) / 2, Y1 + tickLen + 3 * ts, t.label, o.foreground, ts);
    }
    for (const Tick& t : ay.major) {
        const int y = int(toPy(t.pos));
        c.fillRect(X0 - tickLen, y, X0, y + 1, o.foreground);
        drawText(c, X0 - tickLen - 3 * ts - textWidth(t.label, ts), y - asc / 2, t.label, o.foreground, ts);
    }

    // Title and axis labels.
    if (!o.title.empty())
        drawText(c, (X0 + X1) / 2 - textWidth(o.title, 2 * ts) / 2, pad, o.title, o.foreground, 2 * ts);
    if (!o.xLabel.empty())
        drawText(c, (X0 + X1) / 2 - textWidth(o.xLabel, ts) / 2, o.height - pad - th, o.xLabel,
                 o.foreground, ts);
    if (!o.yLabel.empty())
        drawTextVertical(c, pad, (Y0 + Y1) / 2 - textWidth(o.yLabel, ts) / 2, o.yLabel,
                         o.foreground, ts);

    // Legend, top right inside the plot area.
    if (o.legend) {
        int nameW = 0, rows = 0;
        for (const PlotSeries& s : series)
            if (!s.name.empty()) { nameW = std::max(nameW, textWidth(s.name, ts)); ++rows; }
        if (rows > 0) {
            const int rowH = th + 5 * ts;
            const int sample = 8 * kGlyphAdvance * ts / 2;
            const int bw = 4 * ts + sample + 4 * ts + nameW + 5 * ts;
            const int bh = rows * rowH + 4 * ts;
            const int bx = X1 - 6 * ts - bw, by = Y0 + 6 * ts;
            c.fillRect(bx, by, bx + bw, by + bh, o.background, 0.9f);
            c.strokeRect(bx, by, bx + bw, by + bh, mixRgb(o.foreground, o.background, 0.6f));
            int row = 0;
            for (size_t i = 0; i < series.size(); ++i) {
                const PlotSeries& s = series[i];
                if (s.name.empty()) continue;
                const Rgb col = s.colour ? *s.colour : plotPaletteColour(i);
                const double cy = by + 2 * ts + row * rowH + rowH * 0.5;
                const double sx0 = bx + 4 * ts, sx1 = sx0 + sample;
                if (s.lines) c.line(sx0, cy, sx1, cy, col, 1.f, s.lineWidth);
                if (s.markers || !s.lines) drawMarker(c, int(i), 0.5 * (sx0 + sx1), cy, markerR, col);
                drawText(c, int(sx1) + 4 * ts, int(cy) - asc / 2, s.name, o.foreground, ts);
                ++row;
            }
        }
    }
    if (info) *info = stats;
    return image;
}

}  // namespace hairsr
