// SPDX-License-Identifier: GPL-3.0-or-later
// The position-error metric of hairsr: per sample |x - x_gt| in scene units, its mean, p95 and
// max, and the same relative to the sample's strand rest length. One implementation, used by
// the SR evaluation (core/learn/evaluate.h: held-out motions, guides skipped, the rest frame
// skipped) and by `hairsr bench` / `hairsr compare` (bench/suite: every sample of every frame
// of two caches). Memory is bounded: the p95 comes from a log histogram (within 1.2%).
#pragma once

#include <cstdint>
#include <vector>

#include "core/base/vec.h"

namespace hairsr {

/// Percentile `q` in [0, 1] of values recorded with add(): a histogram with 100 log bins per
/// decade over [1e-9, 1e3]; values below go to a zero bin. Bounded memory for 10^9 samples.
class LogHistogram {
public:
    LogHistogram();
    void add(double v);
    void merge(const LogHistogram& o);
    uint64_t count() const { return mCount; }
    double percentile(double q) const;

private:
    std::vector<uint64_t> mBins;  ///< [0] zero (below 1e-9), then log bins, last = overflow
    uint64_t mCount = 0;
};

struct PositionError {
    double mean = 0, p95 = 0, max = 0;       ///< scene units
    double meanPercent = 0, p95Percent = 0;  ///< % of the strand's rest length
    int64_t samples = 0;                     ///< samples counted
};

/// Collects per-sample errors of many frames.
class PositionErrorAccumulator {
public:
    /// `restLengths` [strands] total rest length, scene units; `skip` [strands] 1 = not counted
    /// (for example guides), may be empty; `offsets` [strands + 1] first point of each strand.
    PositionErrorAccumulator(std::vector<double> restLengths, std::vector<uint8_t> skip, std::vector<uint32_t> offsets);
    /// Strands of `samples` points each.
    PositionErrorAccumulator(std::vector<double> restLengths, std::vector<uint8_t> skip, uint32_t samples);

    /// Adds one frame: `pred`, `gt` [points]. Throws ValueError on a size mismatch.
    void add(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt);
    /// Adds strand `s` of one frame (for callers that split a frame over threads, then merge()).
    void addStrand(size_t s, const Vec3f* pred, const Vec3f* gt);
    /// Adds another accumulator's samples (the same strands).
    void merge(const PositionErrorAccumulator& o);

    size_t strands() const { return mLengths.size(); }
    size_t points() const { return mOffsets.empty() ? 0 : mOffsets.back(); }
    const std::vector<uint32_t>& offsets() const { return mOffsets; }
    PositionError result() const;

private:
    std::vector<double> mLengths;
    std::vector<uint8_t> mSkip;
    std::vector<uint32_t> mOffsets;
    double mSum = 0, mSumPercent = 0, mMax = 0;
    int64_t mCount = 0;
    LogHistogram mHist, mHistPercent;
};

}  // namespace hairsr
