// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of the plot renderer: series drawn where their data are, log-axis rules, a single
// point, clipping to fixed ranges, malformed series and options, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/render/plot.h"
#include "render_test_util.h"

namespace hairsr {
namespace {

using test::countPixels;

constexpr Rgb kRed{255, 0, 0};

size_t countColour(const Image8& im, Rgb c) {
    return countPixels(im, [&](int, int, Rgb v) { return v == c; });
}

PlotSeries line(std::vector<double> x, std::vector<double> y, Rgb c = kRed) {
    PlotSeries s;
    s.name = "s";
    s.x = std::move(x);
    s.y = std::move(y);
    s.colour = c;
    return s;
}

TEST(Plot, SizeAndSeriesPixels) {
    PlotOptions o;
    o.title = "Training loss";
    o.xLabel = "epoch";
    o.yLabel = "loss";
    const Image8 none = renderPlot({}, o);
    EXPECT_EQ(none.width, 800);
    EXPECT_EQ(none.height, 500);
    EXPECT_EQ(none.channels, 3);
    EXPECT_EQ(countColour(none, kRed), 0u);
    // Axes, ticks and text are drawn in the foreground colour.
    EXPECT_GT(countColour(none, o.foreground), 500u);

    o.legend = false;
    PlotInfo info;
    const Image8 im = renderPlot({line({0, 1, 2}, {0, 1, 0})}, o, &info);
    EXPECT_GT(countColour(im, kRed), 200u);
    EXPECT_EQ(info.pointsDrawn, 3u);
    EXPECT_EQ(info.pointsSkipped, 0u);
    EXPECT_LE(info.xLo, 0);
    EXPECT_GE(info.xHi, 2);
    EXPECT_LT(info.xLo, -1e-6);  // a margin: no point sits on the frame
    // The peak at x = 1 is at the horizontal middle of the red pixels, near their top.
    int xMin = im.width, xMax = -1, yMin = im.height;
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x)
            if (test::pixel(im, x, y) == kRed) {
                xMin = std::min(xMin, x);
                xMax = std::max(xMax, x);
                yMin = std::min(yMin, y);
            }
    int peakX = -1;
    for (int x = 0; x < im.width && peakX < 0; ++x)
        if (test::pixel(im, x, yMin) == kRed) peakX = x;
    EXPECT_NEAR(peakX, 0.5 * (xMin + xMax), 3);
}

TEST(Plot, LogAxisSkipsNonPositiveAndNonFinite) {
    PlotOptions o;
    o.logY = true;
    Progress progress;
    PlotInfo info;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const Image8 im =
        renderPlot({line({1, 2, 3, 4, 5, 6}, {1, 0, -1, 10, nan, 100})}, o, &info, &progress);
    EXPECT_EQ(info.pointsDrawn, 3u);
    EXPECT_EQ(info.pointsSkipped, 3u);
    EXPECT_GT(info.yLo, 0);
    EXPECT_LE(info.yLo, 1);
    EXPECT_GE(info.yHi, 100);
    EXPECT_LT(info.yHi, 1000);
    EXPECT_GT(countColour(im, kRed), 0u);
    const auto w = progress.warnings();
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w.begin()->first.find("3 points skipped"), std::string::npos) << w.begin()->first;

    // Log x as well; every point unusable: axes still drawn, nothing from the series.
    o.logX = true;
    o.legend = false;
    const Image8 empty = renderPlot({line({-1, 0}, {1, 2})}, o, &info);
    EXPECT_EQ(info.pointsDrawn, 0u);
    EXPECT_EQ(info.pointsSkipped, 2u);
    EXPECT_EQ(countColour(empty, kRed), 0u);
    EXPECT_GT(info.xLo, 0);

    // Fixed bounds <= 0 on a log axis are refused.
    o.yMin = 0;
    EXPECT_THROW(renderPlot({}, o), ValueError);
}

TEST(Plot, LogAxisPlacesDecadesEvenly) {
    // Points at 1, 10, 100, 1000 on a log x axis are equally spaced.
    PlotOptions o;
    o.logX = true;
    o.legend = false;
    PlotSeries s = line({1, 10, 100, 1000}, {1, 1, 1, 1});
    s.lines = false;
    s.markers = true;
    const Image8 im = renderPlot({s}, o);
    std::vector<int> centres;
    int y0 = -1;
    for (int y = 0; y < im.height && y0 < 0; ++y)
        for (int x = 0; x < im.width; ++x)
            if (test::pixel(im, x, y) == kRed) { y0 = y; break; }
    ASSERT_GE(y0, 0);
    // Scan the row through the marker centres (a few pixels below the first red row).
    const int row = y0 + 3;
    bool in = false;
    int start = 0;
    for (int x = 0; x <= im.width; ++x) {
        const bool red = x < im.width && test::pixel(im, x, row) == kRed;
        if (red && !in) start = x;
        if (!red && in) centres.push_back((start + x - 1) / 2);
        in = red;
    }
    ASSERT_EQ(centres.size(), 4u);
    const int d1 = centres[1] - centres[0], d2 = centres[2] - centres[1], d3 = centres[3] - centres[2];
    EXPECT_GT(d1, 50);
    EXPECT_NEAR(d1, d2, 2);
    EXPECT_NEAR(d2, d3, 2);
}

TEST(Plot, SinglePointAndEqualValues) {
    PlotOptions o;
    PlotInfo info;
    PlotSeries s = line({3}, {7});
    s.markers = true;
    const Image8 im = renderPlot({s}, o, &info);
    EXPECT_EQ(info.pointsDrawn, 1u);
    EXPECT_LT(info.xLo, 3);
    EXPECT_GT(info.xHi, 3);
    EXPECT_LT(info.yLo, 7);
    EXPECT_GT(info.yHi, 7);
    EXPECT_GT(countColour(im, kRed), 10u);
    // A line-only single point still shows (a dot), and all-equal values get a range.
    s.markers = false;
    EXPECT_GT(countColour(renderPlot({s}, o), kRed), 3u);
    o.logY = true;
    renderPlot({line({0, 1, 2}, {5, 5, 5})}, o, &info);
    EXPECT_LT(info.yLo, 5);
    EXPECT_GT(info.yHi, 5);
}

TEST(Plot, FixedRangesClipTheSeries) {
    PlotOptions o;
    o.legend = false;
    o.xMin = 0;
    o.xMax = 1;
    PlotSeries far = line({5}, {0});
    far.markers = true;
    PlotInfo info;
    EXPECT_EQ(countColour(renderPlot({far}, o, &info), kRed), 0u);
    EXPECT_DOUBLE_EQ(info.xLo, 0);
    EXPECT_DOUBLE_EQ(info.xHi, 1);
    // A line that leaves the range is cut at the frame, not drawn into the margins.
    const Image8 im = renderPlot({line({0, 100}, {0, 1})}, o, &info);
    EXPECT_GT(countColour(im, kRed), 0u);
    EXPECT_EQ(countPixels(im, [&](int x, int, Rgb c) { return c == kRed && x > im.width - 20; }), 0u);
}

TEST(Plot, LabelsAndLegendAddInk) {
    PlotOptions o;
    o.legend = false;
    PlotSeries s = line({1, 2}, {1, 2});
    s.markers = true;
    const Image8 bare = renderPlot({s}, o);
    s.labels = {"k=4", "k=8"};
    const Image8 labelled = renderPlot({s}, o);
    EXPECT_GT(countColour(labelled, o.foreground), countColour(bare, o.foreground) + 20);
    o.legend = true;
    const Image8 legend = renderPlot({s}, o);
    EXPECT_GT(countColour(legend, kRed), countColour(labelled, kRed));
}

TEST(Plot, MalformedSeriesAndOptions) {
    PlotSeries s = line({1, 2, 3}, {1, 2});
    s.name = "train";
    try {
        renderPlot({s}, {});
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("series 0 'train'"), std::string::npos) << e.what();
    }
    s.y.push_back(3);
    s.labels = {"a"};
    EXPECT_THROW(renderPlot({s}, {}), ValueError);
    s.labels.clear();
    s.lineWidth = 0;
    EXPECT_THROW(renderPlot({s}, {}), ValueError);

    auto bad = [](auto edit) {
        PlotOptions o;
        edit(o);
        EXPECT_THROW(renderPlot({}, o), ValueError);
    };
    bad([](PlotOptions& o) { o.width = 10; });
    bad([](PlotOptions& o) { o.height = 0; });
    bad([](PlotOptions& o) { o.textScale = 0; });
    bad([](PlotOptions& o) { o.xMin = 2; o.xMax = 1; });
    bad([](PlotOptions& o) { o.yMax = std::numeric_limits<double>::infinity(); });
    bad([](PlotOptions& o) { o.logX = true; o.xMax = -3; });
    bad([](PlotOptions& o) { o.width = 160; o.textScale = 8; o.yLabel = "y"; });  // no room left
}

TEST(Plot, DeterministicBytes) {
    PlotSeries a = line({1, 2, 3, 4}, {0.5, 0.25, 0.125, 0.1});
    a.colour.reset();
    a.labels = {"a", "b", "c", "d"};
    PlotSeries b = a;
    b.name = "validation";
    b.markers = true;
    b.y = {0.6, 0.3, 0.2, 0.15};
    PlotOptions o;
    o.logY = true;
    o.title = "t";
    const Image8 x = renderPlot({a, b}, o), y = renderPlot({a, b}, o);
    EXPECT_EQ(x.pixels, y.pixels);
    // Palette colours differ between series.
    EXPECT_NE(plotPaletteColour(0), plotPaletteColour(1));
    EXPECT_GT(countColour(x, plotPaletteColour(0)), 0u);
    EXPECT_GT(countColour(x, plotPaletteColour(1)), 0u);
}

}  // namespace
}  // namespace hairsr
