// SPDX-License-Identifier: GPL-3.0-or-later
// SrConfig (validation, presets, JSON form), SrSample validation and the bilinear reference
// upsampler. No LibTorch here.
#include "core/sr/sr_model.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/base/error.h"

namespace hairsr {

namespace {

void requireRange(const char* field, int v, int lo, int hi) {
    if (v < lo || v > hi)
        throw ValueError("SrConfig." + std::string(field) + " = " + std::to_string(v) +
                         " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

void checkNorm(const char* field, const std::vector<float>& v, int n, bool positive) {
    if (v.empty()) return;
    if (int(v.size()) != n)
        throw ValueError("SrConfig." + std::string(field) + " has " + std::to_string(v.size()) +
                         " values, expected " + std::to_string(n) + " (one per channel)");
    for (size_t i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i]) || (positive && !(v[i] > 0)))
            throw ValueError("SrConfig." + std::string(field) + "[" + std::to_string(i) +
                             "] = " + std::to_string(v[i]) +
                             (positive ? " must be finite and > 0" : " must be finite"));
}

}  // namespace

void SrConfig::validate() const {
    if (version != kSrConfigVersion)
        throw ValueError("SrConfig.version = " + std::to_string(version) + ", this build reads " +
                         std::to_string(kSrConfigVersion));
    if (decoder != "image" && decoder != "strand")
        throw ValueError("SrConfig.decoder = \"" + decoder + "\", must be \"image\" or \"strand\"");
    if (strandDecoder()) {
        requireRange("neighbours", neighbours, 1, 32);
        requireRange("hidden", hidden, 1, 4096);
        requireRange("pairChannels", pairChannels, 1, 4096);
        requireRange("strandChannels", strandChannels, 1, 4096);
        if (pairMean.empty() != pairScale.empty() || strandMean.empty() != strandScale.empty())
            throw ValueError("SrConfig: pair/strand mean and scale must both be set or both empty");
        checkNorm("pairMean", pairMean, pairChannels, false);
        checkNorm("pairScale", pairScale, pairChannels, true);
        checkNorm("strandMean", strandMean, strandChannels, false);
        checkNorm("strandScale", strandScale, strandChannels, true);
        if (!field.empty() && field != "displacement")
            throw ValueError("SrConfig.field = \"" + field + "\": the strand decoder mixes displacements");
        return;
    }
    requireRange("channels", channels, 1, 4096);
    requireRange("staticChannels", staticChannels, 0, 4096);
    if (factor != 2 && factor != 4)
        throw ValueError("SrConfig.factor = " + std::to_string(factor) + ", must be 2 or 4");
    requireRange("features", features, 1, 1024);
    requireRange("blocks", blocks, 0, 256);
    requireRange("tailConvs", tailConvs, 1, 64);
    requireRange("lrWidth", lrWidth, 0, 1 << 15);
    requireRange("lrHeight", lrHeight, 0, 1 << 15);
    if ((lrWidth == 0) != (lrHeight == 0))
        throw ValueError("SrConfig.lrWidth and lrHeight must both be 0 (any grid) or both set, got " +
                         std::to_string(lrWidth) + " x " + std::to_string(lrHeight));
    if (!field.empty() && field != "rotation" && field != "displacement")
        throw ValueError("SrConfig.field = \"" + field + "\", must be \"rotation\", \"displacement\" or empty");
    if (mean.empty() != scale.empty())
        throw ValueError("SrConfig.mean and scale must both be set or both empty");
    if (staticMean.empty() != staticScale.empty())
        throw ValueError("SrConfig.staticMean and staticScale must both be set or both empty");
    checkNorm("mean", mean, channels, false);
    checkNorm("scale", scale, channels, true);
    checkNorm("staticMean", staticMean, staticChannels, false);
    checkNorm("staticScale", staticScale, staticChannels, true);
    if (unitChannel < -1 || unitChannel >= staticChannels)
        throw ValueError("SrConfig.unitChannel = " + std::to_string(unitChannel) + " must be -1 (off) or a static channel in [0, " +
                         std::to_string(staticChannels - 1) + "]");
    if (!lengthChannels.empty() && unitChannel < 0)
        throw ValueError("SrConfig.lengthChannels are set but unitChannel is -1: length units need a unit channel");
    std::vector<bool> seen(size_t(std::max(staticChannels, 0)), false);
    for (int c : lengthChannels) {
        if (c < 0 || c >= staticChannels || c == unitChannel || seen[size_t(c)])
            throw ValueError("SrConfig.lengthChannels holds " + std::to_string(c) +
                             ": each must be a static channel in [0, " + std::to_string(staticChannels - 1) +
                             "], listed once, other than unitChannel " + std::to_string(unitChannel));
        seen[size_t(c)] = true;
    }
}

void srUnitMaps(const SrConfig& config, const SrSample& s, std::vector<float>& hrUnit,
                std::vector<float>& lrUnit) {
    hrUnit.clear();
    lrUnit.clear();
    if (!config.lengthUnits()) return;
    if (config.unitChannel >= s.staticChannels)
        throw ValueError("SR length units: unit channel " + std::to_string(config.unitChannel) + " but the sample has " +
                         std::to_string(s.staticChannels) + " static channels");
    const int H = s.hrH(), W = s.hrW(), f = s.factor;
    const size_t hw = size_t(H) * W;
    hrUnit.assign(s.stat.begin() + ptrdiff_t(config.unitChannel * hw),
                  s.stat.begin() + ptrdiff_t((config.unitChannel + 1) * hw));
    for (float& v : hrUnit) v = std::max(v, kSrMinUnitLength);
    lrUnit.assign(size_t(s.h) * s.w, 0.0f);
    for (int i = 0; i < H; ++i)
        for (int j = 0; j < W; ++j) lrUnit[size_t(i / f) * s.w + j / f] += hrUnit[size_t(i) * W + j];
    for (float& v : lrUnit) v /= float(f * f);
}

SrConfig SrConfig::strandPreset(const std::string& size) {
    SrConfig c;
    c.decoder = "strand";
    c.name = "strand " + size;
    c.field = "displacement";
    if (size == "small") c.hidden = 32;
    else if (size == "default") c.hidden = 64;
    else if (size == "large") c.hidden = 128;
    else throw ValueError("model size '" + size + "' is unknown (small, default, large)");
    return c;
}

SrConfig SrConfig::preset(const std::string& size) {
    SrConfig c;
    c.name = size;
    if (size == "small") {
        c.features = 16;
        c.blocks = 4;
        c.tailConvs = 2;
    } else if (size == "default") {
        c.features = 48;
        c.blocks = 10;
        c.tailConvs = 4;
    } else if (size == "large") {
        c.features = 96;
        c.blocks = 16;
        c.tailConvs = 4;
    } else {
        throw ValueError("model size '" + size + "' is unknown (small, default, large)");
    }
    return c;
}

std::string SrConfig::differences(const SrConfig& data) const {
    std::string out;
    auto add = [&](const char* field, int model, int d) {
        if (model == d) return;
        if (!out.empty()) out += "; ";
        out += std::string(field) + ": model " + std::to_string(model) + ", data " +
               std::to_string(d);
    };
    add("version", version, data.version);
    if (decoder != data.decoder) {
        if (!out.empty()) out += "; ";
        out += "decoder: model " + decoder + ", data " + data.decoder;
        return out;
    }
    if (strandDecoder()) {
        add("neighbours", neighbours, data.neighbours);
        add("pairChannels", pairChannels, data.pairChannels);
        add("strandChannels", strandChannels, data.strandChannels);
        return out;
    }
    add("channels", channels, data.channels);
    add("staticChannels", staticChannels, data.staticChannels);
    add("factor", factor, data.factor);
    if (!field.empty() && !data.field.empty() && field != data.field) {
        if (!out.empty()) out += "; ";
        out += "field: model " + field + ", data " + data.field;
    }
    if (lrWidth != 0 && data.lrWidth != 0) {
        add("lrWidth", lrWidth, data.lrWidth);
        add("lrHeight", lrHeight, data.lrHeight);
    }
    return out;
}

std::string SrConfig::toJson() const {
    nlohmann::json j;
    j["format"] = "hairsr-sr-model";
    j["version"] = version;
    j["channels"] = channels;
    j["static_channels"] = staticChannels;
    j["factor"] = factor;
    j["features"] = features;
    j["blocks"] = blocks;
    j["tail_convs"] = tailConvs;
    j["lr_width"] = lrWidth;
    j["lr_height"] = lrHeight;
    j["field"] = field;
    j["name"] = name;
    j["mean"] = mean;
    j["scale"] = scale;
    j["static_mean"] = staticMean;
    j["static_scale"] = staticScale;
    j["zero_init_last"] = zeroInitLast;
    j["unit_channel"] = unitChannel;
    j["length_channels"] = lengthChannels;
    j["trained_steps"] = trainedSteps;
    j["weights_step"] = weightsStep;
    j["decoder"] = decoder;
    j["recipe"] = recipe;
    if (strandDecoder()) {
        j["neighbours"] = neighbours;
        j["hidden"] = hidden;
        j["temporal"] = temporal;
        j["pair_channels"] = pairChannels;
        j["strand_channels"] = strandChannels;
        j["pair_mean"] = pairMean;
        j["pair_scale"] = pairScale;
        j["strand_mean"] = strandMean;
        j["strand_scale"] = strandScale;
    }
    return j.dump();
}

SrConfig SrConfig::fromJson(const std::string& text, const std::string& where) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const std::exception& e) {
        throw FormatError(where + ": model config is not valid JSON: " + e.what());
    }
    if (!j.is_object() || j.value("format", std::string()) != "hairsr-sr-model")
        throw FormatError(where + ": not a hairsr SR model config (\"format\" is missing)");
    SrConfig c;
    try {
        c.version = j.at("version").get<int>();
        if (c.version != kSrConfigVersion)
            throw FormatError(where + ": model config version " + std::to_string(c.version) +
                              ", this build reads version " + std::to_string(kSrConfigVersion));
        c.channels = j.at("channels").get<int>();
        c.staticChannels = j.at("static_channels").get<int>();
        c.factor = j.at("factor").get<int>();
        c.features = j.at("features").get<int>();
        c.blocks = j.at("blocks").get<int>();
        c.tailConvs = j.at("tail_convs").get<int>();
        c.lrWidth = j.at("lr_width").get<int>();
        c.lrHeight = j.at("lr_height").get<int>();
        c.name = j.at("name").get<std::string>();
        c.mean = j.at("mean").get<std::vector<float>>();
        c.scale = j.at("scale").get<std::vector<float>>();
        c.staticMean = j.at("static_mean").get<std::vector<float>>();
        c.staticScale = j.at("static_scale").get<std::vector<float>>();
        c.zeroInitLast = j.at("zero_init_last").get<bool>();
        // Provenance, absent from files written before it existed.
        c.trainedSteps = j.value("trained_steps", 0);
        c.field = j.value("field", std::string("displacement"));
        c.weightsStep = j.value("weights_step", 0);
        c.unitChannel = j.value("unit_channel", -1);
        c.lengthChannels = j.value("length_channels", std::vector<int>());
        c.decoder = j.value("decoder", std::string("image"));
        c.recipe = j.value("recipe", std::string());
        if (c.decoder == "strand") {
            c.neighbours = j.at("neighbours").get<int>();
            c.hidden = j.at("hidden").get<int>();
            c.temporal = j.at("temporal").get<bool>();
            c.pairChannels = j.at("pair_channels").get<int>();
            c.strandChannels = j.at("strand_channels").get<int>();
            c.pairMean = j.at("pair_mean").get<std::vector<float>>();
            c.pairScale = j.at("pair_scale").get<std::vector<float>>();
            c.strandMean = j.at("strand_mean").get<std::vector<float>>();
            c.strandScale = j.at("strand_scale").get<std::vector<float>>();
        }
    } catch (const nlohmann::json::exception& e) {
        throw FormatError(where + ": model config: " + e.what());
    }
    try {
        c.validate();
    } catch (const ValueError& e) {
        throw FormatError(where + ": " + e.what());
    }
    return c;
}

void SrSample::validate(const std::string& where, bool needTarget) const {
    auto fail = [&](const std::string& m) { throw ValueError(where + ": " + m); };
    if (h < 1 || w < 1) fail("LR size " + std::to_string(h) + " x " + std::to_string(w) + " texels is empty");
    if (factor != 2 && factor != 4) fail("factor " + std::to_string(factor) + " must be 2 or 4");
    if (channels < 1) fail("channels = " + std::to_string(channels) + " must be >= 1");
    if (staticChannels < 0) fail("staticChannels = " + std::to_string(staticChannels) + " must be >= 0");
    const size_t lrN = size_t(h) * w, hrN = size_t(hrH()) * hrW();
    auto sizeIs = [&](const char* name, const std::vector<float>& v, size_t n, bool optional) {
        if (optional && v.empty()) return;
        if (v.size() != n)
            fail(std::string(name) + " has " + std::to_string(v.size()) + " floats, expected " +
                 std::to_string(n));
        for (size_t i = 0; i < v.size(); ++i)
            if (!std::isfinite(v[i]))
                fail(std::string(name) + "[" + std::to_string(i) + "] is not finite");
    };
    sizeIs("lr [C x h x w]", lr, channels * lrN, false);
    sizeIs("stat [S x H x W]", stat, staticChannels * hrN, false);
    if (needTarget && hr.empty()) fail("hr target is missing");
    sizeIs("hr [C x H x W]", hr, channels * hrN, true);
    sizeIs("mask [H x W]", mask, hrN, true);
    sizeIs("guideMask [H x W]", guideMask, hrN, true);
    if (!guideMask.empty()) sizeIs("guideValues [C x H x W]", guideValues, channels * hrN, false);
    else if (!guideValues.empty()) fail("guideValues given without guideMask");
}

std::vector<float> upsampleBilinear(const std::vector<float>& src, int channels, int h, int w,
                                    int factor) {
    if (channels < 1 || h < 1 || w < 1 || factor < 1 || src.size() != size_t(channels) * h * w)
        throw ValueError("upsampleBilinear: " + std::to_string(src.size()) +
                         " floats do not make [" + std::to_string(channels) + " x " +
                         std::to_string(h) + " x " + std::to_string(w) + "]");
    const int H = h * factor, W = w * factor;
    // Source coordinate of a destination texel centre, clamped at 0 like PyTorch.
    auto axis = [&](int n, int N, std::vector<int>& i0, std::vector<int>& i1, std::vector<float>& t) {
        i0.resize(N);
        i1.resize(N);
        t.resize(N);
        for (int k = 0; k < N; ++k) {
            float s = std::max(0.0f, (k + 0.5f) / float(factor) - 0.5f);
            int a = std::min(int(s), n - 1);
            i0[k] = a;
            i1[k] = std::min(a + 1, n - 1);
            t[k] = s - float(a);
        }
    };
    std::vector<int> y0, y1, x0, x1;
    std::vector<float> ty, tx;
    axis(h, H, y0, y1, ty);
    axis(w, W, x0, x1, tx);
    std::vector<float> out(size_t(channels) * H * W);
    for (int c = 0; c < channels; ++c) {
        const float* s = src.data() + size_t(c) * h * w;
        float* d = out.data() + size_t(c) * H * W;
        for (int i = 0; i < H; ++i) {
            const float* r0 = s + size_t(y0[i]) * w;
            const float* r1 = s + size_t(y1[i]) * w;
            for (int j = 0; j < W; ++j) {
                float a = r0[x0[j]] + tx[j] * (r0[x1[j]] - r0[x0[j]]);
                float b = r1[x0[j]] + tx[j] * (r1[x1[j]] - r1[x0[j]]);
                d[size_t(i) * W + j] = a + ty[i] * (b - a);
            }
        }
    }
    return out;
}

}  // namespace hairsr
