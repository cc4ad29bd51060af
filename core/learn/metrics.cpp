// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/learn/metrics.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/base/error.h"

namespace hairsr {

namespace {
constexpr double kHistLo = -9, kHistHi = 3;  // log10 range
constexpr int kPerDecade = 100;
constexpr int kLogBins = int((kHistHi - kHistLo) * kPerDecade);
}  // namespace

LogHistogram::LogHistogram() : mBins(size_t(kLogBins) + 2, 0) {}

void LogHistogram::add(double v) {
    ++mCount;
    if (!(v >= 1e-9)) {  // zero, tiny and NaN values
        ++mBins[0];
        return;
    }
    const int b = int(std::floor((std::log10(v) - kHistLo) * kPerDecade));
    ++mBins[size_t(std::clamp(b, 0, kLogBins) + 1)];
}

void LogHistogram::merge(const LogHistogram& o) {
    for (size_t i = 0; i < mBins.size(); ++i) mBins[i] += o.mBins[i];
    mCount += o.mCount;
}

double LogHistogram::percentile(double q) const {
    if (mCount == 0) return 0;
    const double target = std::clamp(q, 0.0, 1.0) * double(mCount);
    uint64_t cum = 0;
    for (size_t i = 0; i < mBins.size(); ++i) {
        cum += mBins[i];
        if (double(cum) >= target && mBins[i] > 0) {
            if (i == 0) return 0;
            if (i == mBins.size() - 1) return std::pow(10.0, kHistHi);
            // Geometric centre of the bin.
            return std::pow(10.0, kHistLo + (double(i - 1) + 0.5) / kPerDecade);
        }
    }
    return std::pow(10.0, kHistHi);
}

PositionErrorAccumulator::PositionErrorAccumulator(std::vector<double> restLengths, std::vector<uint8_t> skip,
                                                   std::vector<uint32_t> offsets)
    : mLengths(std::move(restLengths)), mSkip(std::move(skip)), mOffsets(std::move(offsets)) {
    if (mOffsets.size() != mLengths.size() + 1)
        throw ValueError("position error: " + std::to_string(mOffsets.size()) + " offsets for " +
                         std::to_string(mLengths.size()) + " strands");
    if (!mSkip.empty() && mSkip.size() != mLengths.size())
        throw ValueError("position error: " + std::to_string(mSkip.size()) + " skip flags for " +
                         std::to_string(mLengths.size()) + " strands");
}

namespace {
std::vector<uint32_t> uniform(size_t strands, uint32_t samples) {
    if (samples < 1) throw ValueError("position error: samples must be >= 1");
    std::vector<uint32_t> o(strands + 1);
    for (size_t s = 0; s <= strands; ++s) o[s] = uint32_t(s * samples);
    return o;
}
}  // namespace

PositionErrorAccumulator::PositionErrorAccumulator(std::vector<double> restLengths, std::vector<uint8_t> skip,
                                                   uint32_t samples)
    : PositionErrorAccumulator(restLengths, std::move(skip), uniform(restLengths.size(), samples)) {}

void PositionErrorAccumulator::addStrand(size_t s, const Vec3f* pred, const Vec3f* gt) {
    if (!mSkip.empty() && mSkip[s]) return;
    const double L = std::max(mLengths[s], 1e-12);
    for (uint32_t i = mOffsets[s]; i < mOffsets[s + 1]; ++i) {
        const double e = distance(Vec3d(pred[i]), Vec3d(gt[i]));
        const double pct = 100.0 * e / L;
        mSum += e;
        mSumPercent += pct;
        mMax = std::max(mMax, e);
        mHist.add(e);
        mHistPercent.add(pct);
        ++mCount;
    }
}

void PositionErrorAccumulator::add(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt) {
    const size_t n = points();
    if (pred.size() != n || gt.size() != n)
        throw ValueError("position error: " + std::to_string(pred.size()) + " predicted and " + std::to_string(gt.size()) +
                         " reference positions for " + std::to_string(mLengths.size()) + " strands of " +
                         std::to_string(n) + " points");
    for (size_t s = 0; s < mLengths.size(); ++s) addStrand(s, pred.data(), gt.data());
}

void PositionErrorAccumulator::merge(const PositionErrorAccumulator& o) {
    mSum += o.mSum;
    mSumPercent += o.mSumPercent;
    mMax = std::max(mMax, o.mMax);
    mCount += o.mCount;
    mHist.merge(o.mHist);
    mHistPercent.merge(o.mHistPercent);
}

PositionError PositionErrorAccumulator::result() const {
    PositionError r;
    r.samples = mCount;
    if (mCount == 0) return r;
    r.mean = mSum / double(mCount);
    r.meanPercent = mSumPercent / double(mCount);
    r.max = mMax;
    r.p95 = std::min(mHist.percentile(0.95), mMax);
    r.p95Percent = mHistPercent.percentile(0.95);
    return r;
}

}  // namespace hairsr
