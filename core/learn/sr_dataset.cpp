// SPDX-License-Identifier: GPL-3.0-or-later
// SrDataset in memory (validation, shape, normalisation statistics) and the CSV loss log.
// The HDF5 reader/writer is in sr_dataset_h5.cpp.
#include "core/learn/sr_dataset.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/learn/sr_train.h"

namespace hairsr {

void SrDataset::append(SrSample s) {
    const std::string where = "SR dataset sample " + std::to_string(mSamples.size());
    s.validate(where, true);
    if (!mSamples.empty()) {
        const SrSample& f = mSamples[0];
        if (s.h != f.h || s.w != f.w || s.factor != f.factor || s.channels != f.channels ||
            s.staticChannels != f.staticChannels) {
            std::ostringstream m;
            m << where << ": shape h=" << s.h << " w=" << s.w << " factor=" << s.factor
              << " channels=" << s.channels << " static=" << s.staticChannels
              << " differs from sample 0 (h=" << f.h << " w=" << f.w << " factor=" << f.factor
              << " channels=" << f.channels << " static=" << f.staticChannels << ")";
            throw ValueError(m.str());
        }
    }
    if (s.mask.empty()) s.mask.assign(size_t(s.hrH()) * s.hrW(), 1.0f);
    mSamples.push_back(std::move(s));
}

void SrDataset::setField(const std::string& field) {
    if (field != "rotation" && field != "displacement")
        throw ValueError("SR dataset: field \"" + field + "\" must be \"rotation\" or \"displacement\"");
    if (!mSamples.empty() && field != mField)
        throw ValueError("SR dataset: samples of field " + field + " added to a data set of field " + mField);
    mField = field;
}

SrConfig SrDataset::shapeConfig() const {
    SrConfig c;
    c.channels = channels();
    c.staticChannels = staticChannels();
    c.factor = empty() ? 2 : factor();
    c.lrWidth = w();
    c.lrHeight = h();
    c.field = mField;
    return c;
}

void SrDataset::computeNormalisation(SrConfig& config) const {
    if (empty()) throw ValueError("SR dataset is empty: no data to compute the normalisation from");
    const int C = channels(), S = staticChannels();
    const size_t lrN = size_t(h()) * w(), hrN = size_t(h()) * w() * factor() * factor();
    std::vector<double> sum(C, 0), sum2(C, 0), cnt(C, 0);
    std::vector<double> ssum(S, 0), ssum2(S, 0);
    // In length units (SrConfig::unitChannel) the network sees lengths divided by the local
    // unit, so the normalisation is of those values.
    const bool units = config.deformationInLengthUnits();
    std::vector<bool> isLength(size_t(S), false);
    for (int c : config.lengthChannels)
        if (c >= 0 && c < S) isLength[size_t(c)] = true;
    std::vector<float> hrUnit, lrUnit;
    for (const SrSample& s : mSamples) {
        srUnitMaps(config, s, hrUnit, lrUnit);
        for (int c = 0; c < C; ++c) {
            for (size_t k = 0; k < lrN; ++k) {
                double v = s.lr[c * lrN + k];
                if (units) v /= lrUnit[k];
                sum[c] += v;
                sum2[c] += v * v;
            }
            cnt[c] += double(lrN);
            for (size_t k = 0; k < hrN; ++k) {
                if (s.mask[k] < 0.5f) continue;
                double v = s.hr[c * hrN + k];
                if (units) v /= hrUnit[k];
                sum[c] += v;
                sum2[c] += v * v;
                cnt[c] += 1;
            }
        }
        for (int c = 0; c < S; ++c)
            for (size_t k = 0; k < hrN; ++k) {
                double v = s.stat[c * hrN + k];
                if (isLength[size_t(c)]) v /= hrUnit[k];
                ssum[c] += v;
                ssum2[c] += v * v;
            }
    }
    auto finish = [](double s, double s2, double n, float& mean, float& scale) {
        double m = s / n;
        double var = std::max(0.0, s2 / n - m * m);
        double sd = std::sqrt(var);
        mean = float(m);
        scale = sd > 1e-8 * std::max(1.0, std::abs(m)) ? float(sd) : 1.0f;
    };
    config.mean.assign(C, 0);
    config.scale.assign(C, 1);
    config.staticMean.assign(S, 0);
    config.staticScale.assign(S, 1);
    for (int c = 0; c < C; ++c) finish(sum[c], sum2[c], cnt[c], config.mean[c], config.scale[c]);
    const double n = double(hrN) * double(mSamples.size());
    for (int c = 0; c < S; ++c)
        finish(ssum[c], ssum2[c], n, config.staticMean[c], config.staticScale[c]);
}

void writeLossCsv(const std::filesystem::path& file, const TrainReport& r) {
    AtomicFile out(file);
    {
        std::ofstream f(out.tempPath());
        if (!f) throw IoError(file.string() + ": cannot open for writing");
        f << "step,train_loss,learning_rate,val_rms,kept\n" << std::setprecision(9);
        auto kept = [&](int step) { return r.keptStep == step && !r.trainLoss.empty() ? "1" : ""; };
        if (!r.valSteps.empty() && r.valSteps.front() == 0 && !r.valRms.empty())
            f << "0,,," << r.valRms.front() << ',' << kept(0) << '\n';
        size_t v = 0;
        for (size_t i = 0; i < r.trainLoss.size(); ++i) {
            int step = int(i) + 1;
            f << step << ',' << r.trainLoss[i] << ','
              << (i < r.learningRate.size() ? r.learningRate[i] : 0.0) << ',';
            while (v < r.valSteps.size() && r.valSteps[v] < step) ++v;
            if (v < r.valSteps.size() && r.valSteps[v] == step) f << r.valRms[v];
            f << ',' << kept(step) << '\n';
        }
        f.flush();
        if (!f) throw IoError(file.string() + ": write failed");
    }
    out.commit();
}

SrError evaluateSrModel(const SrModel& model, const SrDataset& data, Progress* progress) {
    SrError e;
    double err = 0, base = 0, count = 0;
    const size_t chunk = size_t(std::max(model.batchSize(), 1));
    for (size_t first = 0; first < data.size(); first += chunk) {
        std::vector<const SrSample*> part;
        for (size_t i = first; i < std::min(data.size(), first + chunk); ++i) part.push_back(&data.get(i));
        std::vector<std::vector<float>> pred;
        model.predict(part, pred, nullptr);
        checkCancelled(progress);
        for (size_t b = 0; b < part.size(); ++b) {
            const SrSample& s = *part[b];
            std::vector<float> up = upsampleBilinear(s.lr, s.channels, s.h, s.w, s.factor);
            const size_t hw = size_t(s.hrH()) * s.hrW();
            for (size_t k = 0; k < hw; ++k) {
                if (!s.mask.empty() && s.mask[k] < 0.5f) continue;
                const bool guide = !s.guideMask.empty() && s.guideMask[k] >= 0.5f;
                for (int c = 0; c < s.channels; ++c) {
                    const size_t i = c * hw + k;
                    const double d = double(pred[b][i]) - s.hr[i];
                    const double u = double(guide ? s.guideValues[i] : up[i]) - s.hr[i];
                    err += d * d;
                    base += u * u;
                }
                count += s.channels;
                ++e.texels;
            }
        }
    }
    if (count > 0) {
        e.rms = std::sqrt(err / count);
        e.baselineRms = std::sqrt(base / count);
    }
    return e;
}

}  // namespace hairsr
