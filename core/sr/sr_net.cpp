// SPDX-License-Identifier: GPL-3.0-or-later
// LibTorch leaf: the SR network (seed paper, docs/model.md, plus static HR channels), model
// files, batched inference without autograd, and evaluation.
#include "core/sr/sr_net.h"

#include <torch/serialize.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/base/atomic_file.h"
#include "core/base/input_file.h"
#include "core/sr/sr_strand_features.h"

namespace hairsr {

namespace {

constexpr char kModelMagic[8] = {'H', 'S', 'R', 'M', 'O', 'D', 'L', '1'};

torch::nn::Conv2d conv3(int in, int out) {
    return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).padding(1));
}

torch::Tensor channelTensor(const std::vector<float>& v, int n, float fill) {
    std::vector<float> x = v.empty() ? std::vector<float>(size_t(n), fill) : v;
    return torch::from_blob(x.data(), {1, n, 1, 1}, torch::kFloat32).clone();
}

std::string shapeText(const std::vector<int64_t>& v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? " x " : "") + std::to_string(v[i]);
    return s + "]";
}

}  // namespace

SrNetImpl::SrNetImpl(const SrConfig& c) {
    const int F = c.features;
    mHead = register_module("head", conv3(c.channels, F));
    for (int b = 0; b < c.blocks; ++b) {
        mBlockA.push_back(register_module("block" + std::to_string(b) + "a", conv3(F, F)));
        mBlockB.push_back(register_module("block" + std::to_string(b) + "b", conv3(F, F)));
    }
    for (int s = 0; s < (c.factor == 4 ? 2 : 1); ++s)
        mUp.push_back(register_module("up" + std::to_string(s), conv3(F, 4 * F)));
    const int tailIn = F + c.staticChannels + c.channels;
    for (int t = 0; t < c.tailConvs; ++t) {
        const int in = t == 0 ? tailIn : F;
        const int out = t + 1 == c.tailConvs ? c.channels : F;
        mTail.push_back(register_module("tail" + std::to_string(t), conv3(in, out)));
    }
    if (c.zeroInitLast) {
        torch::NoGradGuard ng;
        mTail.back()->weight.zero_();
        mTail.back()->bias.zero_();
    }
}

torch::Tensor SrNetImpl::forward(const torch::Tensor& lrN, const torch::Tensor& statN,
                                 const torch::Tensor& upN) {
    torch::Tensor head = mHead->forward(lrN);
    torch::Tensor x = head;
    for (size_t b = 0; b < mBlockA.size(); ++b)
        x = x + mBlockB[b]->forward(torch::relu(mBlockA[b]->forward(x)));
    x = x + head;
    for (auto& u : mUp) x = torch::pixel_shuffle(u->forward(x), 2);
    x = torch::cat({x, statN, upN}, 1);
    for (size_t t = 0; t < mTail.size(); ++t) {
        x = mTail[t]->forward(x);
        if (t + 1 < mTail.size()) x = torch::relu(x);
    }
    return x;
}

SrStrandNetImpl::SrStrandNetImpl(const SrConfig& c) : mTemporal(c.temporal) {
    const int H = c.hidden;
    mL1 = register_module("l1", torch::nn::Linear(c.pairChannels + c.strandChannels, H));
    mL2 = register_module("l2", torch::nn::Linear(H, H));
    mL3 = register_module("l3", torch::nn::Linear(3 * H, H));
    mL4 = register_module("l4", torch::nn::Linear(H, 2));
    if (c.zeroInitLast) {
        torch::NoGradGuard ng;
        mL4->weight.zero_();
        mL4->bias.zero_();
    }
}

torch::Tensor SrStrandNetImpl::forward(const torch::Tensor& pairN, const torch::Tensor& strandN,
                                       const torch::Tensor& idw) {
    const int64_t B = pairN.size(0), K = pairN.size(1);
    torch::Tensor x = torch::cat({pairN, strandN.unsqueeze(1).expand({B, K, strandN.size(1)})}, 2);
    torch::Tensor h = torch::relu(mL2->forward(torch::relu(mL1->forward(x))));
    torch::Tensor mean = h.mean(1, true).expand_as(h);
    torch::Tensor mx = std::get<0>(h.max(1, true)).expand_as(h);
    torch::Tensor out = mL4->forward(torch::relu(mL3->forward(torch::cat({h, mean, mx}, 2))));
    torch::Tensor da = out.select(2, 0);
    torch::Tensor a = idw + da - da.mean(1, true);
    torch::Tensor b = mTemporal ? out.select(2, 1) : torch::zeros_like(a);
    return torch::stack({a, b}, 2);
}

torch::Tensor upsampleTensor(const torch::Tensor& x, int factor) {
    namespace F = torch::nn::functional;
    return F::interpolate(x, F::InterpolateFuncOptions()
                                 .size(std::vector<int64_t>{x.size(2) * factor, x.size(3) * factor})
                                 .mode(torch::kBilinear)
                                 .align_corners(false));
}

torch::nn::Module& SrModel::Impl::module() const {
    if (strandNet) return *strandNet;
    return *net;
}

SrModel::Impl::Impl(const SrConfig& c) : config(c) {
    if (c.strandDecoder()) {
        strandNet = SrStrandNet(c);
        auto row = [](const std::vector<float>& v, int n, float fill, std::vector<int64_t> shape) {
            std::vector<float> x = v.empty() ? std::vector<float>(size_t(n), fill) : v;
            return torch::from_blob(x.data(), shape, torch::kFloat32).clone();
        };
        pairMean = row(c.pairMean, c.pairChannels, 0.0f, {1, 1, c.pairChannels});
        pairScale = row(c.pairScale, c.pairChannels, 1.0f, {1, 1, c.pairChannels});
        strandMean = row(c.strandMean, c.strandChannels, 0.0f, {1, c.strandChannels});
        strandScale = row(c.strandScale, c.strandChannels, 1.0f, {1, c.strandChannels});
        return;
    }
    net = SrNet(c);
    mean = channelTensor(c.mean, c.channels, 0.0f);
    scale = channelTensor(c.scale, c.channels, 1.0f);
    staticMean = channelTensor(c.staticMean, c.staticChannels, 0.0f);
    staticScale = channelTensor(c.staticScale, c.staticChannels, 1.0f);
    std::vector<float> isLength(size_t(c.staticChannels), 0.0f);
    for (int k : c.lengthChannels) isLength[size_t(k)] = 1.0f;
    lengthMask = channelTensor(isLength, c.staticChannels, 0.0f);
}

SrModel::Impl::Inputs SrModel::Impl::inputs(const torch::Tensor& lr, const torch::Tensor& up,
                                            const torch::Tensor& stat) const {
    Inputs in;
    torch::Tensor lrU = lr, upU = up, statU = stat;
    in.residualUnit = scale;
    if (config.lengthUnits()) {
        // The same maps as srUnitMaps(), which the normalisation was computed with.
        torch::Tensor hrUnit = stat.narrow(1, config.unitChannel, 1).clamp_min(kSrMinUnitLength);
        if (!config.lengthChannels.empty()) statU = stat / (1.0f + lengthMask * (hrUnit - 1.0f));
        if (config.deformationInLengthUnits()) {
            torch::Tensor lrUnit = torch::avg_pool2d(hrUnit, {config.factor, config.factor});
            lrU = lr / lrUnit;
            upU = up / hrUnit;
            in.residualUnit = scale * hrUnit;
        }
    }
    in.lrN = (lrU - mean) / scale;
    in.upN = (upU - mean) / scale;
    in.statN = (statU - staticMean) / staticScale;
    return in;
}

torch::Tensor SrModel::Impl::forwardRaw(const torch::Tensor& lr, const torch::Tensor& stat) const {
    torch::Tensor up = upsampleTensor(lr, config.factor);
    Inputs in = inputs(lr, up, stat);
    return up + net->forward(in.lrN, in.statN, in.upN) * in.residualUnit;
}

ThreadsScope::ThreadsScope(int n) {
    if (n > 0) {
        mPrev = at::get_num_threads();
        if (mPrev != n) {
            at::set_num_threads(n);
            mSet = true;
        }
    }
}

ThreadsScope::~ThreadsScope() {
    if (mSet) at::set_num_threads(mPrev);
}

struct TorchWarningScope::Sink : public c10::WarningHandler {
    Progress* progress = nullptr;
    void process(const c10::SourceLocation&, const std::string& msg, const bool) override {
        if (progress) progress->warn("LibTorch: " + msg);
    }
};

TorchWarningScope::TorchWarningScope(Progress* progress) : mSink(new Sink) {
    mSink->progress = progress;
    mPrev = c10::Warning::get_warning_handler();
    c10::Warning::set_warning_handler(mSink);
}

TorchWarningScope::~TorchWarningScope() {
    c10::Warning::set_warning_handler(static_cast<c10::WarningHandler*>(mPrev));
    delete mSink;
}

void writeContainer(const std::filesystem::path& file, const char magic[8], const std::string& json,
                    const std::string& archive) {
    AtomicFile out(file);
    {
        std::ofstream f(out.tempPath(), std::ios::binary);
        if (!f) throw IoError(file.string() + ": cannot open for writing");
        uint64_t n = json.size(), m = archive.size();
        f.write(magic, 8);
        f.write(reinterpret_cast<const char*>(&n), 8);
        f.write(json.data(), std::streamsize(n));
        f.write(reinterpret_cast<const char*>(&m), 8);
        f.write(archive.data(), std::streamsize(m));
        f.flush();
        if (!f) throw IoError(file.string() + ": write failed");
    }
    out.commit();
}

void readContainer(const std::filesystem::path& file, const char magic[8], const char* kind,
                   std::string& json, std::string& archive) {
    const std::string fs = file.string();
    checkInputFile(file, kind);  // a regular, readable file: a FIFO would block the read
    std::ifstream f(file, std::ios::binary);
    if (!f) throw IoError(fs + ": cannot open " + kind);
    std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (f.bad()) throw IoError(fs + ": read failed");
    if (all.size() < 16 || std::memcmp(all.data(), magic, 8) != 0)
        throw ModelError(fs + ": not a hairsr " + kind + " (bad magic at offset 0)");
    uint64_t n = 0, m = 0;
    std::memcpy(&n, all.data() + 8, 8);
    if (n > all.size() - 16)
        throw ModelError(fs + ": truncated " + kind + ": config of " + std::to_string(n) +
                         " bytes at offset 16 runs past the end (" + std::to_string(all.size()) + " bytes)");
    json.assign(all, 16, n);
    const size_t at = 16 + n;
    if (all.size() - at < 8) throw ModelError(fs + ": truncated " + kind + " at offset " + std::to_string(at));
    std::memcpy(&m, all.data() + at, 8);
    if (m != all.size() - at - 8)
        throw ModelError(fs + ": truncated " + kind + ": weights of " + std::to_string(m) +
                         " bytes at offset " + std::to_string(at + 8) + ", file has " +
                         std::to_string(all.size() - at - 8));
    archive.assign(all, at + 8, m);
}

std::string archiveBytes(torch::serialize::OutputArchive& archive) {
    std::ostringstream os;
    archive.save_to(os);
    return os.str();
}

void stackInputs(const std::vector<const SrSample*>& s, torch::Tensor& lr, torch::Tensor& stat) {
    const SrSample& f = *s[0];
    const int64_t B = int64_t(s.size()), C = f.channels, S = f.staticChannels, H = f.hrH(), W = f.hrW();
    lr = torch::empty({B, C, f.h, f.w}, torch::kFloat32);
    stat = torch::empty({B, S, H, W}, torch::kFloat32);
    for (int64_t b = 0; b < B; ++b) {
        std::memcpy(lr[b].data_ptr<float>(), s[b]->lr.data(), s[b]->lr.size() * sizeof(float));
        if (S > 0)
            std::memcpy(stat[b].data_ptr<float>(), s[b]->stat.data(), s[b]->stat.size() * sizeof(float));
    }
}

// ----------------------------------------------------------------------------- SrModel

SrModel::SrModel(std::unique_ptr<Impl> impl) : mImpl(std::move(impl)) {}
SrModel::SrModel(SrModel&&) noexcept = default;
SrModel& SrModel::operator=(SrModel&&) noexcept = default;
SrModel::~SrModel() = default;

SrModel SrModel::create(const SrConfig& config, uint64_t seed) {
    config.validate();
    TorchWarningScope quiet(nullptr);
    return torchGuard("creating the SR network", [&] {
        torch::manual_seed(seed);
        return SrModel(std::make_unique<Impl>(config));
    });
}

SrModel SrModel::load(const std::filesystem::path& file) {
    const std::string fs = file.string();
    std::string json, archive;
    readContainer(file, kModelMagic, "SR model file", json, archive);
    SrConfig config;
    try {
        config = SrConfig::fromJson(json, fs);
    } catch (const FormatError& e) {
        throw ModelError(e.what());
    }
    TorchWarningScope quiet(nullptr);
    return torchGuard(fs + ": reading the SR network weights", [&] {
        auto impl = std::make_unique<Impl>(config);
        std::vector<std::pair<std::string, std::vector<int64_t>>> shapes;
        for (const auto& p : impl->module().named_parameters())
            shapes.emplace_back(p.key(), p.value().sizes().vec());
        torch::serialize::InputArchive in;
        in.load_from(archive.data(), archive.size());
        impl->module().load(in);
        // LibTorch replaces a parameter of another shape silently: check against the config.
        size_t i = 0;
        for (const auto& p : impl->module().named_parameters()) {
            if (i >= shapes.size() || p.value().sizes().vec() != shapes[i].second)
                throw ModelError(fs + ": the weights do not match the config: " + p.key() + " has " +
                                 shapeText(p.value().sizes().vec()) + ", the config needs " +
                                 (i < shapes.size() ? shapeText(shapes[i].second) : "nothing"));
            ++i;
        }
        return SrModel(std::move(impl));
    });
}

SrModel SrModel::load(const std::filesystem::path& file, const SrConfig& expected) {
    SrModel m = load(file);
    std::string diff = m.config().differences(expected);
    if (!diff.empty())
        throw ModelError(file.string() + ": the model does not fit the data: " + diff);
    return m;
}

void SrModel::save(const std::filesystem::path& file) const {
    TorchWarningScope quiet(nullptr);
    std::string bytes = torchGuard(file.string() + ": serialising the SR network", [&] {
        torch::serialize::OutputArchive out;
        mImpl->module().save(out);
        return archiveBytes(out);
    });
    writeContainer(file, kModelMagic, mImpl->config.toJson(), bytes);
}

const SrConfig& SrModel::config() const { return mImpl->config; }

void SrModel::check(const SrSample& s, const std::string& where) const {
    if (config().strandDecoder())
        throw ModelError(where + ": the model is a per-strand decoder (" + config().name + "): it makes strands, not HR images");
    s.validate(where, false);
    SrConfig d;
    d.channels = s.channels;
    d.staticChannels = s.staticChannels;
    d.factor = s.factor;
    d.lrWidth = s.w;
    d.lrHeight = s.h;
    std::string diff = config().differences(d);
    if (!diff.empty()) throw ModelError(where + ": the sample does not fit the model: " + diff);
}

void SrModel::setThreads(int threads) {
    if (threads < 0) throw ValueError("SR model threads = " + std::to_string(threads) + " must be >= 0");
    mThreads = threads;
}

void SrModel::setBatchSize(int batch) {
    if (batch < 1) throw ValueError("SR model batch size = " + std::to_string(batch) + " must be >= 1");
    mBatch = batch;
}

void SrModel::predict(const std::vector<const SrSample*>& batch,
                      std::vector<std::vector<float>>& hrOut, Progress* progress) const {
    for (size_t i = 0; i < batch.size(); ++i) {
        if (!batch[i]) throw ValueError("SR predict: sample " + std::to_string(i) + " is null");
        check(*batch[i], "SR predict: sample " + std::to_string(i));
    }
    hrOut.resize(batch.size());
    ThreadsScope threads(mThreads);
    TorchWarningScope quiet(progress);
    c10::InferenceMode inference;
    for (size_t first = 0; first < batch.size(); first += size_t(mBatch)) {
        checkCancelled(progress);
        const size_t end = std::min(batch.size(), first + size_t(mBatch));
        std::vector<const SrSample*> part(batch.begin() + first, batch.begin() + end);
        torch::Tensor out = torchGuard("SR predict", [&] {
            torch::Tensor lr, stat;
            stackInputs(part, lr, stat);
            return mImpl->forwardRaw(lr, stat).contiguous();
        });
        const size_t n = size_t(out.numel()) / part.size();
        const float* p = out.data_ptr<float>();
        for (size_t b = 0; b < part.size(); ++b) {
            std::vector<float>& o = hrOut[first + b];
            o.assign(p + b * n, p + (b + 1) * n);
            const SrSample& s = *part[b];
            if (!s.guideMask.empty()) {
                const size_t hw = s.guideMask.size();
                for (size_t k = 0; k < hw; ++k)
                    if (s.guideMask[k] >= 0.5f)
                        for (int c = 0; c < s.channels; ++c) o[c * hw + k] = s.guideValues[c * hw + k];
            }
        }
        reportProgress(progress, "upres", int64_t(end), int64_t(batch.size()));
    }
}

std::vector<float> SrModel::predict(const SrSample& sample) const {
    std::vector<std::vector<float>> out;
    predict({&sample}, out);
    return std::move(out[0]);
}

std::vector<float> SrModel::strandWeights(const SrStrandFeatures& f) const {
    const SrConfig& c = config();
    if (!c.strandDecoder()) throw ModelError("SR strand weights: the model (" + c.name + ") is an image network");
    if (f.neighbours != c.neighbours && !(f.neighbours < c.neighbours && size_t(f.neighbours) == f.guides))
        throw ModelError("SR strand weights: the features have " + std::to_string(f.neighbours) +
                         " neighbours, the model (" + c.name + ") " + std::to_string(c.neighbours));
    if (c.pairChannels != kSrPairChannels || c.strandChannels != kSrStrandChannels)
        throw ModelError("SR strand weights: the model (" + c.name + ") was trained on " + std::to_string(c.pairChannels) +
                         " pair and " + std::to_string(c.strandChannels) + " strand channels, this build makes " +
                         std::to_string(kSrPairChannels) + " and " + std::to_string(kSrStrandChannels));
    const int64_t N = int64_t(f.strands), K = f.neighbours;
    std::vector<float> out(size_t(N * K * 2));
    if (N == 0) return out;
    ThreadsScope threads(mThreads);
    TorchWarningScope quiet(nullptr);
    c10::InferenceMode inference;
    torchGuard("SR strand weights", [&] {
        const int64_t chunk = 8192;
        for (int64_t first = 0; first < N; first += chunk) {
            const int64_t n = std::min(chunk, N - first);
            torch::Tensor pair = torch::from_blob(const_cast<float*>(f.pair.data()) + first * K * kSrPairChannels,
                                                  {n, K, kSrPairChannels}, torch::kFloat32);
            torch::Tensor strand = torch::from_blob(const_cast<float*>(f.strand.data()) + first * kSrStrandChannels,
                                                    {n, kSrStrandChannels}, torch::kFloat32);
            torch::Tensor idw = torch::from_blob(const_cast<float*>(f.idw.data()) + first * K, {n, K}, torch::kFloat32);
            torch::Tensor w = mImpl->strandNet->forward((pair - mImpl->pairMean) / mImpl->pairScale,
                                                        (strand - mImpl->strandMean) / mImpl->strandScale, idw)
                                  .contiguous();
            std::memcpy(out.data() + size_t(first * K * 2), w.data_ptr<float>(), size_t(n * K * 2) * sizeof(float));
        }
        return 0;
    });
    return out;
}

int64_t SrModel::parameterCount() const {
    int64_t n = 0;
    for (const auto& p : mImpl->module().parameters()) n += p.numel();
    return n;
}

std::vector<float> SrModel::parameters() const {
    std::vector<float> out;
    for (const auto& p : mImpl->module().parameters()) {
        torch::Tensor c = p.detach().contiguous();
        out.insert(out.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    }
    return out;
}

}  // namespace hairsr
