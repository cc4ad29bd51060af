// SPDX-License-Identifier: GPL-3.0-or-later
// LibTorch leaf: training of the SR network (seed paper Eq. 3-4: the net learns the residual
// r = y - up(x) with loss 1/2 |r - f(x)|^2, here masked to the scalp chart and averaged), Adam
// with a schedule, random patches, validation, checkpoints and resume.
#include <torch/optim/adam.h>
#include <torch/serialize.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/learn/sr_dataset.h"
#include "core/sr/sr_net.h"
#include "core/learn/sr_train.h"

namespace hairsr {

namespace {

constexpr char kCheckpointMagic[8] = {'H', 'S', 'R', 'C', 'K', 'P', 'T', '1'};

/// One training sample as normalised tensors without the batch dimension.
struct Prepared {
    torch::Tensor lrN;     // [C x h x w]
    torch::Tensor statN;   // [S x H x W]
    torch::Tensor upN;     // [C x H x W]
    torch::Tensor target;  // [C x H x W] residual (hr - up(lr)) / scale
    torch::Tensor mask;    // [1 x H x W] chart mask without guide texels
};

Prepared prepare(const SrModel::Impl& m, const SrSample& s) {
    const int64_t C = s.channels, S = s.staticChannels, H = s.hrH(), W = s.hrW();
    auto blob = [](const std::vector<float>& v, std::vector<int64_t> shape) {
        return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat32).clone();
    };
    torch::Tensor lr = blob(s.lr, {1, C, s.h, s.w});
    torch::Tensor up = upsampleTensor(lr, s.factor);
    torch::Tensor hr = blob(s.hr, {1, C, H, W});
    torch::Tensor stat = S > 0 ? blob(s.stat, {1, S, H, W}) : torch::zeros({1, 0, H, W});
    SrModel::Impl::Inputs in = m.inputs(lr, up, stat);
    Prepared p;
    p.lrN = in.lrN[0];
    p.upN = in.upN[0];
    p.statN = in.statN[0];
    p.target = ((hr - up) / in.residualUnit)[0];
    torch::Tensor mask = s.mask.empty() ? torch::ones({1, H, W}) : blob(s.mask, {1, H, W});
    mask = (mask >= 0.5f).to(torch::kFloat32);
    if (!s.guideMask.empty()) mask = mask * (blob(s.guideMask, {1, H, W}) < 0.5f).to(torch::kFloat32);
    p.mask = mask;
    return p;
}

double learningRateAt(int step, const TrainOptions& o) {
    const double peak = o.learningRate;
    const int warm = o.warmupSteps >= 0 ? o.warmupSteps : o.steps / 20;
    if (step < warm) return peak * double(step + 1) / double(warm);
    const double t = double(step - warm) / double(std::max(1, o.steps - warm));
    if (o.schedule == "cosine") return peak * (0.01 + 0.99 * 0.5 * (1.0 + std::cos(M_PI * t)));
    if (o.schedule == "step") return t < 0.5 ? peak : t < 0.75 ? 0.1 * peak : 0.01 * peak;
    return peak;
}

/// The options and data that decide the result; a resume must see the same.
nlohmann::json fingerprint(const SrConfig& c, const TrainOptions& o, size_t nTrain, size_t nVal) {
    nlohmann::json j;
    j["steps"] = o.steps;
    j["batch"] = o.batch;
    j["patch"] = o.patch;
    j["learning_rate"] = o.learningRate;
    j["schedule"] = o.schedule;
    j["warmup_steps"] = o.warmupSteps;
    j["weight_decay"] = o.weightDecay;
    j["seed"] = o.seed;
    j["train_samples"] = nTrain;
    j["val_samples"] = nVal;
    j["features"] = c.features;
    j["blocks"] = c.blocks;
    j["tail_convs"] = c.tailConvs;
    j["factor"] = c.factor;
    j["channels"] = c.channels;
    j["static_channels"] = c.staticChannels;
    j["keep_best"] = o.keepBest;
    if (c.lengthUnits()) {  // absent when off, so that older checkpoints still resume
        j["unit_channel"] = c.unitChannel;
        j["length_channels"] = c.lengthChannels;
    }
    j["init"] = o.init.string();
    return j;
}

struct State {
    int step = 0;
    std::mt19937_64 rng;
    TrainReport report;
    /// Best validation so far (keepBest): step (-1 = none yet), RMS, and a copy of the weights.
    int bestStep = -1;
    double bestRms = 0;
    std::vector<torch::Tensor> best;
};

std::vector<torch::Tensor> copyWeights(SrNet& net) {
    std::vector<torch::Tensor> w;
    for (const auto& p : net->parameters()) w.push_back(p.detach().clone());
    return w;
}

void setWeights(SrNet& net, const std::vector<torch::Tensor>& w) {
    torch::NoGradGuard ng;
    std::vector<torch::Tensor> p = net->parameters();
    if (p.size() != w.size()) throw ModelError("SR training: weight copy of another network");
    for (size_t i = 0; i < p.size(); ++i) p[i].copy_(w[i]);
}

/// ModelError text for an initial model that does not fit `c`, "" when it fits.
std::string initDifferences(const SrConfig& init, const SrConfig& c) {
    std::string out = init.differences(c);
    auto add = [&](const char* field, int a, int b) {
        if (a == b) return;
        if (!out.empty()) out += "; ";
        out += std::string(field) + ": init model " + std::to_string(a) + ", config " + std::to_string(b);
    };
    add("features", init.features, c.features);
    add("blocks", init.blocks, c.blocks);
    add("tailConvs", init.tailConvs, c.tailConvs);
    return out;
}

void saveCheckpoint(const std::filesystem::path& file, const SrModel& model,
                    torch::optim::Adam& opt, const State& st, const nlohmann::json& fp) {
    nlohmann::json j;
    j["config"] = model.config().toJson();
    j["fingerprint"] = fp;
    j["step"] = st.step;
    std::ostringstream rng;
    rng << st.rng;
    j["rng"] = rng.str();
    j["train_loss"] = st.report.trainLoss;
    j["learning_rate"] = st.report.learningRate;
    j["val_steps"] = st.report.valSteps;
    j["val_rms"] = st.report.valRms;
    j["baseline_val_rms"] = st.report.baselineValRms;
    j["best_step"] = st.bestStep;
    j["best_rms"] = st.bestRms;
    std::string bytes = torchGuard(file.string() + ": writing the checkpoint", [&] {
        torch::serialize::OutputArchive root, net, optim;
        model.impl().net->save(net);
        opt.save(optim);
        root.write("net", net);
        root.write("optim", optim);
        for (size_t i = 0; i < st.best.size(); ++i) root.write("best" + std::to_string(i), st.best[i]);
        return archiveBytes(root);
    });
    writeContainer(file, kCheckpointMagic, j.dump(), bytes);
}

void loadCheckpoint(const std::filesystem::path& file, SrModel& model, torch::optim::Adam& opt,
                    State& st, const nlohmann::json& fp) {
    const std::string fs = file.string();
    std::string json, bytes;
    readContainer(file, kCheckpointMagic, "checkpoint", json, bytes);
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(json);
        const nlohmann::json& old = j.at("fingerprint");
        std::string diff;
        for (auto it = fp.begin(); it != fp.end(); ++it) {
            if (old.contains(it.key()) && old.at(it.key()) == it.value()) continue;
            if (!diff.empty()) diff += "; ";
            diff += it.key() + ": checkpoint " + (old.contains(it.key()) ? old.at(it.key()).dump() : "none") +
                    ", now " + it.value().dump();
        }
        if (!diff.empty())
            throw ModelError(fs + ": cannot resume, the training setup differs: " + diff);
        SrConfig saved = SrConfig::fromJson(j.at("config").get<std::string>(), fs);
        // The checkpoint's normalisation is the one its weights were trained with.
        model.impl().config = saved;
        SrModel::Impl fresh(saved);
        model.impl().mean = fresh.mean;
        model.impl().scale = fresh.scale;
        model.impl().staticMean = fresh.staticMean;
        model.impl().staticScale = fresh.staticScale;
        model.impl().lengthMask = fresh.lengthMask;
        st.step = j.at("step").get<int>();
        std::istringstream rng(j.at("rng").get<std::string>());
        rng >> st.rng;
        if (!rng) throw ModelError(fs + ": the checkpoint's random state is unreadable");
        st.report.trainLoss = j.at("train_loss").get<std::vector<double>>();
        st.report.learningRate = j.at("learning_rate").get<std::vector<double>>();
        st.report.valSteps = j.at("val_steps").get<std::vector<int>>();
        st.report.valRms = j.at("val_rms").get<std::vector<double>>();
        st.report.baselineValRms = j.at("baseline_val_rms").get<double>();
        st.bestStep = j.at("best_step").get<int>();
        st.bestRms = j.at("best_rms").get<double>();
    } catch (const nlohmann::json::exception& e) {
        throw ModelError(fs + ": malformed checkpoint: " + e.what());
    } catch (const FormatError& e) {
        throw ModelError(e.what());
    }
    if (st.step < 0 || st.step > j.at("fingerprint").at("steps").get<int>() ||
        st.report.trainLoss.size() != size_t(st.step))
        throw ModelError(fs + ": malformed checkpoint: step " + std::to_string(st.step) +
                         " does not match its loss history");
    torchGuard(fs + ": reading the checkpoint weights", [&] {
        torch::serialize::InputArchive root, net, optim;
        root.load_from(bytes.data(), bytes.size());
        root.read("net", net);
        root.read("optim", optim);
        model.impl().net->load(net);
        opt.load(optim);
        st.best.clear();
        if (st.bestStep >= 0)
            for (size_t i = 0; i < model.impl().net->parameters().size(); ++i) {
                torch::Tensor t;
                root.read("best" + std::to_string(i), t);
                st.best.push_back(t);
            }
        return 0;
    });
}

}  // namespace

void TrainOptions::validate(int factor) const {
    auto bad = [](const std::string& m) { throw ValueError("TrainOptions." + m); };
    if (steps < 1) bad("steps = " + std::to_string(steps) + " must be >= 1");
    if (batch < 1) bad("batch = " + std::to_string(batch) + " must be >= 1");
    if (patch < 0 || (patch > 0 && patch % factor != 0))
        bad("patch = " + std::to_string(patch) + " texels must be 0 (whole image) or a positive multiple of the factor " +
            std::to_string(factor));
    if (!(learningRate > 0) || !std::isfinite(learningRate))
        bad("learningRate = " + std::to_string(learningRate) + " must be finite and > 0");
    if (schedule != "constant" && schedule != "cosine" && schedule != "step")
        bad("schedule = '" + schedule + "' is unknown (constant, cosine, step)");
    if (warmupSteps < -1 || warmupSteps >= steps)
        bad("warmupSteps = " + std::to_string(warmupSteps) + " must be -1 (automatic) or in [0, steps)");
    if (!(weightDecay >= 0) || !std::isfinite(weightDecay))
        bad("weightDecay = " + std::to_string(weightDecay) + " must be finite and >= 0");
    if (threads < 0) bad("threads = " + std::to_string(threads) + " must be >= 0");
    if (validateEvery < 0) bad("validateEvery = " + std::to_string(validateEvery) + " must be >= 0");
    if (checkpointEvery < 1) bad("checkpointEvery = " + std::to_string(checkpointEvery) + " must be >= 1");
    if (resume && checkpointDir.empty()) bad("resume needs checkpointDir");
}

TrainReport trainSrModel(const SrConfig& configIn, const SrDataset& train, const SrDataset* val,
                         const TrainOptions& o, const std::filesystem::path& modelOut,
                         Progress* progress) {
    const auto t0 = std::chrono::steady_clock::now();
    if (train.empty()) throw ValueError("SR training: the training set is empty");
    SrConfig config = configIn;
    // Shapes from the data where unset, else they must agree.
    const SrConfig shape = train.shapeConfig();
    if (config.channels == 0) config.channels = shape.channels;
    if (config.staticChannels == 0) config.staticChannels = shape.staticChannels;
    if (config.field.empty()) config.field = shape.field;
    if (config.lrWidth == 0 && config.lrHeight == 0) {
        config.lrWidth = shape.lrWidth;
        config.lrHeight = shape.lrHeight;
    }
    std::string diff = config.differences(shape);
    if (!diff.empty()) throw ModelError("SR training: the config does not fit the training set: " + diff);
    if (val && !val->empty()) {
        diff = config.differences(val->shapeConfig());
        if (!diff.empty()) throw ModelError("SR training: the validation set does not fit the config: " + diff);
    }
    // Initial weights: the model must be the same network on the same data shapes; its
    // normalisation is the one its weights expect.
    std::unique_ptr<SrModel> init;
    if (!o.init.empty()) {
        init = std::make_unique<SrModel>(SrModel::load(o.init));
        diff = initDifferences(init->config(), config);
        if (!diff.empty())
            throw ModelError("SR training: the initial model " + o.init.string() +
                             " does not fit the config and data: " + diff);
        config.mean = init->config().mean;
        config.scale = init->config().scale;
        config.staticMean = init->config().staticMean;
        config.staticScale = init->config().staticScale;
        // The units are part of what the weights mean, like the normalisation.
        config.unitChannel = init->config().unitChannel;
        config.lengthChannels = init->config().lengthChannels;
    }
    if (config.mean.empty() || config.staticMean.empty()) {
        SrConfig n = config;
        train.computeNormalisation(n);
        if (config.mean.empty()) {
            config.mean = n.mean;
            config.scale = n.scale;
        }
        if (config.staticMean.empty()) {
            config.staticMean = n.staticMean;
            config.staticScale = n.staticScale;
        }
    }
    config.validate();
    o.validate(config.factor);
    const int H = train.h() * config.factor, W = train.w() * config.factor;
    if (o.patch > H || o.patch > W)
        throw ValueError("TrainOptions.patch = " + std::to_string(o.patch) + " texels exceeds the HR image " +
                         std::to_string(H) + " x " + std::to_string(W));

    ThreadsScope threads(o.threads);
    TorchWarningScope warnings(progress);
    const bool haveVal = val && !val->empty();
    const nlohmann::json fp = fingerprint(config, o, train.size(), haveVal ? val->size() : 0);
    const std::filesystem::path ckpt = o.checkpointDir.empty() ? std::filesystem::path()
                                                               : o.checkpointDir / "checkpoint.hsrc";
    if (!ckpt.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(o.checkpointDir, ec);
        if (ec) throw IoError(o.checkpointDir.string() + ": cannot create the checkpoint folder: " + ec.message());
    }

    return torchGuard("SR training", [&] {
        SrModel model = SrModel::create(config, o.seed);
        model.setBatchSize(o.batch);
        SrNet net = model.impl().net;
        if (init) {
            setWeights(net, copyWeights(init->impl().net));
            init.reset();
        }
        torch::optim::Adam opt(net->parameters(),
                               torch::optim::AdamOptions(o.learningRate).weight_decay(o.weightDecay));
        State st;
        st.rng.seed(o.seed * 0x9E3779B97F4A7C15ull + 0x5EEDull);
        if (o.resume && std::filesystem::exists(ckpt)) loadCheckpoint(ckpt, model, opt, st, fp);
        st.report.startStep = st.step;

        std::vector<Prepared> data;
        data.reserve(train.size());
        for (const SrSample& s : train.samples()) data.push_back(prepare(model.impl(), s));
        if (haveVal && st.report.valSteps.empty())
            st.report.baselineValRms = evaluateSrModel(model, *val).baselineRms;

        const int lp = o.patch / config.factor;  // LR patch edge, 0 = whole image
        auto validate = [&](int step) {
            if (!haveVal) return;
            SrError e = evaluateSrModel(model, *val, nullptr);
            st.report.valSteps.push_back(step);
            st.report.valRms.push_back(e.rms);
            if (o.keepBest && (st.bestStep < 0 || e.rms < st.bestRms)) {
                st.bestStep = step;
                st.bestRms = e.rms;
                st.best = copyWeights(net);
            }
            if (o.onLog) o.onLog(step, st.report.trainLoss.empty() ? 0.0 : st.report.trainLoss.back(), e.rms);
        };
        if (!o.init.empty() && st.report.valSteps.empty()) validate(0);
        for (; st.step < o.steps; ++st.step) {
            try {
                checkCancelled(progress);
            } catch (const Cancelled&) {
                if (!ckpt.empty()) saveCheckpoint(ckpt, model, opt, st, fp);
                throw;
            }
            const double lr = learningRateAt(st.step, o);
            for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
            std::vector<torch::Tensor> bl, bs, bu, bt, bm;
            for (int b = 0; b < o.batch; ++b) {
                const Prepared& p = data[st.rng() % data.size()];
                if (lp == 0) {
                    bl.push_back(p.lrN);
                    bs.push_back(p.statN);
                    bu.push_back(p.upN);
                    bt.push_back(p.target);
                    bm.push_back(p.mask);
                    continue;
                }
                const int64_t oy = int64_t(st.rng() % uint64_t(train.h() - lp + 1));
                const int64_t ox = int64_t(st.rng() % uint64_t(train.w() - lp + 1));
                const int64_t f = config.factor;
                auto hrCrop = [&](const torch::Tensor& t) {
                    return t.narrow(1, oy * f, o.patch).narrow(2, ox * f, o.patch);
                };
                bl.push_back(p.lrN.narrow(1, oy, lp).narrow(2, ox, lp));
                bs.push_back(hrCrop(p.statN));
                bu.push_back(hrCrop(p.upN));
                bt.push_back(hrCrop(p.target));
                bm.push_back(hrCrop(p.mask));
            }
            torch::Tensor mask = torch::stack(bm);
            torch::Tensor res = net->forward(torch::stack(bl), torch::stack(bs), torch::stack(bu));
            torch::Tensor d = (res - torch::stack(bt)) * mask;
            torch::Tensor loss = 0.5 * d.pow(2).sum() / (mask.sum().clamp_min(1.0) * double(config.channels));
            opt.zero_grad();
            loss.backward();
            opt.step();
            const double lv = loss.item<double>();
            if (!std::isfinite(lv))
                throw ValueError("SR training: the loss became " + std::to_string(lv) + " at step " +
                                 std::to_string(st.step + 1) + " (learning rate " + std::to_string(lr) +
                                 "): lower TrainOptions.learningRate");
            st.report.trainLoss.push_back(lv);
            st.report.learningRate.push_back(lr);
            if (o.onLog) o.onLog(st.step + 1, lv, std::nan(""));
            const int done = st.step + 1;
            reportProgress(progress, "train", done, o.steps);
            if (done == o.steps || (o.validateEvery > 0 && done % o.validateEvery == 0)) validate(done);
            if (!ckpt.empty() && (done == o.steps || done % o.checkpointEvery == 0)) {
                State copy;
                copy.step = done;
                copy.rng = st.rng;
                copy.report = st.report;
                copy.bestStep = st.bestStep;
                copy.bestRms = st.bestRms;
                copy.best = st.best;
                saveCheckpoint(ckpt, model, opt, copy, fp);
            }
        }
        st.report.keptStep = st.step;
        if (!st.report.valRms.empty()) st.report.keptValRms = st.report.valRms.back();
        if (o.keepBest && st.bestStep >= 0 && st.bestStep != st.step) {
            setWeights(net, st.best);
            st.report.keptStep = st.bestStep;
            st.report.keptValRms = st.bestRms;
        }
        model.impl().config.trainedSteps = st.step;
        model.impl().config.weightsStep = st.report.keptStep;
        if (!modelOut.empty()) model.save(modelOut);
        st.report.steps = st.step;
        st.report.config = model.config();
        st.report.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return st.report;
    });
}

}  // namespace hairsr
