// SPDX-License-Identifier: GPL-3.0-or-later
// A small plot renderer for pictures hairsr makes about itself: training loss curves and the
// benchmark's speed/accuracy plot. Line and scatter series, linear or log10 axes with ticks
// and numeric labels, a legend, a title, axis labels and per-point text labels, drawn with the
// built-in bitmap font. Deterministic: the same input gives the same bytes.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/render/canvas.h"
#include "core/base/image.h"

namespace hairsr {

class Progress;

struct PlotSeries {
    std::string name;                 ///< legend entry; "" = not in the legend
    std::vector<double> x, y;         ///< [points] data coordinates, same length
    std::vector<std::string> labels;  ///< [points] text next to each point, or empty
    bool lines = true;                ///< join consecutive drawn points
    bool markers = false;             ///< a marker at every drawn point
    std::optional<Rgb> colour;        ///< empty = the palette colour of the series index
    double lineWidth = 2.0;           ///< pixels
};

struct PlotOptions {
    int width = 800, height = 500;    ///< pixels; width in [160, 16384], height in [120, 16384]
    std::string title, xLabel, yLabel;
    bool logX = false, logY = false;  ///< log10 axes
    /// Fixed axis ranges in data units; NaN = from the data (rounded out to ticks/decades).
    /// On a log axis a fixed bound must be > 0.
    double xMin = std::numeric_limits<double>::quiet_NaN();
    double xMax = std::numeric_limits<double>::quiet_NaN();
    double yMin = std::numeric_limits<double>::quiet_NaN();
    double yMax = std::numeric_limits<double>::quiet_NaN();
    bool legend = true, grid = true;
    int textScale = 1;                ///< font pixel size of ticks, labels, legend; title is 2x
    Rgb background{255, 255, 255};
    Rgb foreground{20, 20, 20};
    Rgb gridColour{222, 222, 222};

    /// Throws ValueError naming the field and its range.
    void validate() const;
};

/// What renderPlot did.
struct PlotInfo {
    size_t pointsDrawn = 0;
    /// Points not drawn: a non-finite coordinate, or a coordinate <= 0 on a log axis. A line
    /// breaks at a skipped point rather than jumping over it.
    size_t pointsSkipped = 0;
    double xLo = 0, xHi = 0, yLo = 0, yHi = 0;  ///< axis ranges used, data units
};

/// The palette colour of series `index` (cycles).
Rgb plotPaletteColour(size_t index);

/// Renders an RGB plot [height x width x 3]. Skipped points (see PlotInfo) are counted and,
/// when `progress` is given, reported once per series as a warning. With no drawable point the
/// axes span about [0, 1] (linear) or [1, 10] (log). Automatic ranges are the data range plus
/// 4% on each side (in log10 on a log axis); a single point (or equal values) gets a range
/// around it. Throws ValueError for bad options, a series whose x and y lengths differ, or
/// whose labels are neither empty nor one per point (naming the series index and name).
Image8 renderPlot(const std::vector<PlotSeries>& series, const PlotOptions& options = {},
                  PlotInfo* info = nullptr, Progress* progress = nullptr);

}  // namespace hairsr
