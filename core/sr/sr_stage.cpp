// SPDX-License-Identifier: GPL-3.0-or-later
// The SR stage of the pipeline (see sr_stage.h).
#include "core/sr/sr_stage.h"

#include <algorithm>
#include <mutex>

#include "core/base/error.h"
#include "core/gi/guide_field.h"
#include "core/sr/sr_strand_features.h"
#include "core/sr/sr_strand_weights.h"

namespace hairsr {

namespace {

/// Resamples deformation channels [3 x from] -> [3 x to] per texel, linearly along the strand's
/// sample index (samples are at equal arc length, so this is linear in arc length). `data` is
/// [3 * from x texels], channel 3 j + axis for sample j.
std::vector<float> resampleAlongStrand(const std::vector<float>& data, int from, int to, size_t texels) {
    if (from == to) return data;
    std::vector<float> out(size_t(3 * to) * texels);
    for (int j = 0; j < to; ++j) {
        const double t = to > 1 ? double(j) * (from - 1) / double(to - 1) : 0.0;
        const int a = std::min(int(t), from - 1), b = std::min(a + 1, from - 1);
        const float w = float(t - a);
        for (int k = 0; k < 3; ++k) {
            const float* ca = &data[size_t(3 * a + k) * texels];
            const float* cb = &data[size_t(3 * b + k) * texels];
            float* o = &out[size_t(3 * j + k) * texels];
            for (size_t i = 0; i < texels; ++i) o[i] = ca[i] + (cb[i] - ca[i]) * w;
        }
    }
    return out;
}

}  // namespace

GeometryImage SuperResolve::image(const GeometryImage& lr, const Upres& upres, const SrGuideFrame* guides) const {
    if (!mFunction)
        throw ModelError(mStrands ? "SR stage: the model is a per-strand decoder: it makes dense strands, not an HR "
                                    "field image"
                                  : "SR stage: empty");
    return mFunction(lr, upres, guides);
}

std::vector<Vec3f> SuperResolve::strands(const GeometryImage& lr, const Upres& upres, const SrGuideFrame& guides) const {
    if (mStrands) return mStrands(upres, guides);
    if (!guides.positions) throw ValueError("SR stage: the frame's guide positions are missing");
    return upres.fromField(image(lr, upres, &guides), *guides.positions, guides.head);
}

SrStageOptions srStageOptions(const SceneDesc& scene, int threads) {
    SrStageOptions o;
    o.threads = threads;
    o.metresPerUnit = scene.metresPerUnit;
    o.gravity = scene.sim.gravity;
    return o;
}

namespace {

SuperResolve makeStrandStage(std::shared_ptr<SrModel> model, const Upres& up, const SrStageOptions& o) {
    struct State {
        std::shared_ptr<SrModel> model;
        std::unique_ptr<SrStrandWeightNet> net;  ///< the model's weight network in plain float32
        SrStrandFeatureOptions featureOptions;
        const Upres* up = nullptr;
        SrStrandFeatures features;
        std::vector<float> weights;
        std::mutex mutex;
        void build(const Upres& u) {
            features = srStrandFeatures(u.guides(), u.dense(), featureOptions);
            weights = net->weights(features);
            // Per frame the mix needs the neighbours alone: the descriptors (at 1M strands and
            // K = 8 the pair channels are 640 MB) are dropped once the weights are made.
            std::vector<float>().swap(features.pair);
            std::vector<float>().swap(features.strand);
            std::vector<float>().swap(features.idw);
            up = &u;
        }
    };
    auto st = std::make_shared<State>();
    st->model = std::move(model);
    st->net = std::make_unique<SrStrandWeightNet>(*st->model);
    st->featureOptions.neighbours = st->model->config().neighbours;
    st->featureOptions.metresPerUnit = o.metresPerUnit;
    // Gravity off: "down" is the head's -y, the convention of the procedural family.
    st->featureOptions.down = length(o.gravity) > 0 ? o.gravity : Vec3d(0, -1, 0);
    if (o.threads > 0) st->model->setThreads(o.threads);
    st->build(up);
    return SuperResolve::strands([st](const Upres& u, const SrGuideFrame& g) {
        if (!g.positions) throw ValueError("SR stage: the frame's guide positions are missing");
        std::vector<Vec3f> cur, prev;
        {
            std::lock_guard<std::mutex> lock(st->mutex);
            if (&u != st->up) st->build(u);
        }
        cur = headSpaceOffsets(u.guides(), *g.positions, g.head);
        prev = g.previous && st->model->config().temporal ? headSpaceOffsets(u.guides(), *g.previous, g.previousHead) : cur;
        std::vector<Vec3f> out = mixStrands(u.dense(), st->features, st->weights, cur, prev, g.head,
                                            g.buffer ? std::move(*g.buffer) : std::vector<Vec3f>());
        u.snapGuides(out, *g.positions);
        return out;
    });
}

}  // namespace

SuperResolve makeSrStage(std::shared_ptr<SrModel> model, const Upres& up, const SrStageOptions& o) {
    if (!model) throw ModelError("SR stage: no model");
    if (model->config().strandDecoder()) return makeStrandStage(std::move(model), up, o);
    return makeSrStage(std::move(model), up, o.threads, o.guideValues);
}

SuperResolve makeSrStage(std::shared_ptr<SrModel> model, const Upres& up, int threads, GuideValues guideValues) {
    if (!model) throw ModelError("SR stage: no model");
    if (model->config().strandDecoder()) {
        SrStageOptions o;
        o.threads = threads;
        return makeStrandStage(std::move(model), up, o);
    }
    // A model trained at one number of strand samples serves strands of another: its deformation
    // channels are resampled along the strand on the way in and out (the static channels do not
    // depend on the sample count). Everything else (grids, factor, static channels) must match.
    struct State {
        std::shared_ptr<SrModel> model;
        const Upres* up = nullptr;
        SrStaticFeatures features;
        int modelSamples = 0;
        std::mutex mutex;
    };
    auto st = std::make_shared<State>();
    st->model = std::move(model);
    st->modelSamples = st->model->config().channels / 3;
    auto check = [st](const SrStaticFeatures& f) {
        SrConfig want = srShapeConfig(f);
        if (st->modelSamples >= 2 && st->model->config().channels % 3 == 0) want.channels = st->model->config().channels;
        const std::string diff = st->model->config().differences(want);
        if (!diff.empty())
            throw ModelError("SR stage: the model (" + st->model->config().name + ") does not fit the scene's grids: " + diff);
    };
    // The model's feature set (a model of an unknown channel count gets the current one, and
    // the check below names the mismatch).
    const int S = st->model->config().staticChannels;
    const int featureSet = S == kSrStaticChannelsV1 ? kSrStaticChannelsV1 : kSrStaticChannels;
    st->up = &up;
    st->features = srStaticFeatures(up, featureSet);
    check(st->features);
    if (threads > 0) st->model->setThreads(threads);
    st->model->setBatchSize(1);
    return SuperResolve([st, check, guideValues, featureSet](const GeometryImage& lr, const Upres& u,
                                                            const SrGuideFrame* guides) {
        std::lock_guard<std::mutex> lock(st->mutex);
        if (&u != st->up) {
            SrStaticFeatures f = srStaticFeatures(u, featureSet);
            check(f);
            st->features = std::move(f);
            st->up = &u;
        }
        const bool exact = guideValues != GuideValues::Off && guides && guides->positions;
        const int dataSamples = int(lr.channels / 3);
        if (dataSamples == st->modelSamples && (!exact || guideValues == GuideValues::Texel)) {
            SrSample s = srSample(st->features, lr);
            if (exact) setGuideTexels(u, st->features, *guides->positions, guides->head, s);
            return hrFieldImage(u, st->model->predict(s));
        }
        GeometryImage lrModel = lr;
        lrModel.data = resampleAlongStrand(lr.data, dataSamples, st->modelSamples, size_t(lr.width) * lr.height);
        lrModel.channels = 3 * st->modelSamples;
        lrModel.samples = uint32_t(st->modelSamples);
        SrStaticFeatures f = st->features;
        f.channels = lrModel.channels;
        SrSample s = srSample(f, lrModel);
        std::vector<float> hr = st->model->predict(s);
        const size_t hrTexels = size_t(u.options().hr.width) * u.options().hr.height;
        hr = resampleAlongStrand(hr, st->modelSamples, dataSamples, hrTexels);
        // The guides' exact values at the scene's own sample count (resampling them through the
        // model's count and back would blur them).
        if (exact) {
            checkFramePositions(*guides->positions, u.guides().count(), u.guides().samples, "SR stage guide positions");
            const std::vector<float> d = encodeField(u.options().fieldMode, u.guides(), *guides->positions, guides->head);
            if (guideValues == GuideValues::AtRoot) writeGuideRoots(st->features, d, lr.channels, hr);
            else writeGuideTexels(st->features, d, lr.channels, hr, nullptr);
        }
        return hrFieldImage(u, std::move(hr));
    });
}

}  // namespace hairsr
