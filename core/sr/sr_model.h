// SPDX-License-Identifier: GPL-3.0-or-later
// The strand super-resolution network: configuration, one training/inference sample, and the
// trained model used at inference. The architecture follows the seed paper (docs/model.md):
// a first convolution, residual blocks of two convolutions, x2 upscaling (x4 as two x2
// stages), then a few convolutions; it predicts the residual r = y - up(x) over the bilinearly
// upscaled input (paper Eq. 3-4). Beyond the paper, the tail also sees static per-texel HR
// channels (docs/model.md, what the network sees), and texels where the exact guide is
// known take the guide value. LibTorch lives only in the .cpp files of this module.
//
// Image layout everywhere: channel-major float32, [channels x rows x cols], row-major, texel
// (row i, col j) centred at v = (i + 0.5) / rows, u = (j + 0.5) / cols of the chart. An HR image
// is `factor` times the LR one in both directions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace hairsr {

class Progress;
struct SrStrandFeatures;

/// Version of the model file / config layout this build reads and writes.
constexpr int kSrConfigVersion = 1;

/// Everything inference must know about a model: architecture, data shapes, normalisation.
/// Stored in the model file and checked before use.
struct SrConfig {
    int version = kSrConfigVersion;
    /// C: deformation channels of the LR input and the HR output (3 x samples per strand).
    int channels = 0;
    /// S: static HR channels (rest-shape difference, rest length, u, v, mask, is-guide, ...).
    int staticChannels = 0;
    /// HR size / LR size: 2 or 4 (x4 is two x2 stages).
    int factor = 2;
    /// Width of the network (feature channels of every hidden convolution).
    int features = 48;
    /// Residual blocks (two 3x3 convolutions each) at LR.
    int blocks = 10;
    /// Convolutions after upscaling (the last one outputs the C-channel residual); >= 1.
    int tailConvs = 4;
    /// LR grid the model was trained for, texels; 0 = any size is accepted.
    int lrWidth = 0, lrHeight = 0;
    /// What the deformation channels hold: "rotation" or "displacement" (the geometry-image
    /// field modes, docs/model.md); "" = not fixed yet (training takes the data set's). Model
    /// files without it are "displacement" (written before rotation mode existed).
    std::string field;
    /// Free text: preset name, data set, what the channels mean.
    std::string name;
    /// Deformation normalisation, [C] each, in data units (metres): x_n = (x - mean) / scale.
    /// Empty before training (train() computes them from the training set).
    std::vector<float> mean, scale;
    /// Static-channel normalisation, [S] each.
    std::vector<float> staticMean, staticScale;
    /// Length units (off when unitChannel < 0; files written before they existed have them off).
    /// The static channel `unitChannel` holds a per-HR-texel length L (for hair: the strand's
    /// rest length); the network then sees every length divided by the local L: the static
    /// channels listed in `lengthChannels`, and in displacement mode the deformation channels
    /// (LR ones by the LR texel's L, the mean over its factor x factor HR texels), and it
    /// predicts the residual in units of L. Grooms of different lengths then look alike to it.
    /// L is clamped below at kSrMinUnitLength. The normalisation is of the divided values.
    int unitChannel = -1;
    std::vector<int> lengthChannels;
    /// Initialise the last convolution to zero, so an untrained model outputs exactly the
    /// bilinearly upscaled input (the residual formulation starts at the baseline).
    bool zeroInitLast = true;
    /// Provenance, written by trainSrModel (0 = unknown, e.g. an untrained model): the steps the
    /// training ran, and the step whose weights the file holds (smaller when the trainer kept
    /// the best-validated weights, TrainOptions::keepBest; 0 with an initial model = its
    /// weights were kept unchanged).
    int trainedSteps = 0, weightsStep = 0;
    /// How the model's output reaches the dense strands: "image" (the seed paper's network: an
    /// HR field image every dense strand samples at its root; the fields above) or "strand"
    /// (the per-strand decoder of core/sr/sr_strand_features.h: per dense strand, weights of its
    /// nearest guides' motion from rest-pose descriptors; the fields below). Files without it are
    /// "image".
    std::string decoder = "image";
    /// Strand decoder: neighbour guides per dense strand (K), hidden width of its network, and
    /// whether it uses the previous frame's guides (the b weights; off = a weights only).
    int neighbours = 8, hidden = 64;
    bool temporal = true;
    /// Strand decoder: descriptor channels the model was trained with (kSrPairChannels,
    /// kSrStrandChannels) and their normalisation ([pair channels], [strand channels]; empty =
    /// identity).
    int pairChannels = 0, strandChannels = 0;
    std::vector<float> pairMean, pairScale, strandMean, strandScale;
    /// Free text: how the model was made (the command, the data set's parameters); written by
    /// the trainers, shown by `hairsr info MODEL`.
    std::string recipe;
    /// True for the per-strand decoder.
    bool strandDecoder() const { return decoder == "strand"; }
    /// The strand decoder's preset: "small" (hidden 32), "default" (64), "large" (128).
    static SrConfig strandPreset(const std::string& size);

    /// Throws ValueError naming the field when the config is unusable.
    void validate() const;
    /// True when the network works in length units (unitChannel >= 0).
    bool lengthUnits() const { return unitChannel >= 0; }
    /// True when the deformation channels are divided by L too (length units, not rotation).
    bool deformationInLengthUnits() const { return lengthUnits() && field != "rotation"; }
    /// A named size: "small" (16 features, 4 blocks, 2 tail convs), "default" (the paper's
    /// depth: 48 features, 10 blocks, 4 tail convs), "large" (96 features, 16 blocks, 4 tail
    /// convs). Shapes and normalisation are left to fill in. Throws ValueError on other names.
    static SrConfig preset(const std::string& size);
    /// Empty when `data` fits this model; otherwise a "; "-separated list of what differs,
    /// naming field, model value and data value. Compares version, channels, staticChannels,
    /// factor and (where both fix them) field and lrWidth/lrHeight.
    std::string differences(const SrConfig& data) const;
    /// JSON text of the whole config (the form stored in model files).
    std::string toJson() const;
    /// Parses toJson() output; `where` names the source in errors. Throws FormatError.
    static SrConfig fromJson(const std::string& text, const std::string& where);
};

/// One sample: the LR guide deformation image and what the HR one needs.
struct SrSample {
    int h = 0, w = 0;      ///< LR rows and columns, texels
    int factor = 2;        ///< HR = factor x LR in both directions
    int channels = 0;      ///< C
    int staticChannels = 0;  ///< S
    std::vector<float> lr;    ///< [C x h x w] deformation, data units
    std::vector<float> stat;  ///< [S x H x W] static channels
    std::vector<float> hr;    ///< [C x H x W] target (empty at inference)
    std::vector<float> mask;  ///< [H x W], 1 inside the scalp chart, 0 outside (empty = all 1)
    /// [H x W], 1 where the exact guide value is known (empty = none); then guideValues is
    /// [C x H x W] and only its values under the guide mask are read.
    std::vector<float> guideMask, guideValues;

    int hrH() const { return h * factor; }
    int hrW() const { return w * factor; }
    /// Throws ValueError when sizes do not match the dimensions or values are not finite;
    /// `where` prefixes the message (for example "dataset x.h5 sample 12"). `needTarget`
    /// requires hr.
    void validate(const std::string& where, bool needTarget) const;
};

/// Bilinear upscaling by `factor` with texel-centre alignment and clamped borders
/// (PyTorch's align_corners = false). `src` is [C x h x w]; returns [C x fh x fw].
std::vector<float> upsampleBilinear(const std::vector<float>& src, int channels, int h, int w,
                                    int factor);

/// Smallest length unit L (data units: 1 mm when data are in metres); see SrConfig::unitChannel.
constexpr float kSrMinUnitLength = 1e-3f;

/// The length-unit maps of `sample` under `config` (SrConfig::unitChannel): `hrUnit` [H x W],
/// the clamped unit channel, and `lrUnit` [h x w], its mean over each LR texel's factor x factor
/// HR texels. Both empty when the config has no length units. Throws ValueError when the
/// sample has fewer static channels than the config names.
void srUnitMaps(const SrConfig& config, const SrSample& sample, std::vector<float>& hrUnit,
                std::vector<float>& lrUnit);

/// A trained (or freshly initialised) network, ready for inference.
class SrModel {
public:
    /// A new network with weights drawn from `seed` (LibTorch's default initialisation;
    /// the last layer zero when config.zeroInitLast). Empty normalisation means identity.
    /// Seeds LibTorch's global generator (torch::manual_seed). Throws ValueError for a bad
    /// config.
    static SrModel create(const SrConfig& config, uint64_t seed = 1);
    /// Reads a model file written by save() or train(). Throws IoError (cannot read),
    /// ModelError (not a model file, unsupported version, inconsistent weights).
    static SrModel load(const std::filesystem::path& file);
    /// load() plus a check that the model fits data shaped like `expected`; a mismatch is a
    /// ModelError naming the file and every field that differs.
    static SrModel load(const std::filesystem::path& file, const SrConfig& expected);

    SrModel(SrModel&&) noexcept;
    SrModel& operator=(SrModel&&) noexcept;
    ~SrModel();

    /// Writes config + weights as one file, atomically. Throws IoError.
    void save(const std::filesystem::path& file) const;

    const SrConfig& config() const;
    /// Throws ModelError when `sample` does not fit this model (channels, static channels,
    /// factor, LR grid size), naming what differs; `where` prefixes the message.
    void check(const SrSample& sample, const std::string& where) const;

    /// Intra-op threads used by predict()/evaluate(); 0 = LibTorch's current setting. The
    /// setting is process-wide in LibTorch: it is applied for the call and restored after.
    void setThreads(int threads);
    int threads() const { return mThreads; }
    /// Samples run through the network at once (>= 1).
    void setBatchSize(int batch);
    int batchSize() const { return mBatch; }

    /// HR deformation [C x H x W] for every sample, data units: up(lr) + the predicted
    /// residual, with guide texels set to their exact values. No autograd. Samples are
    /// checked first (ModelError for a sample that does not fit, ValueError for one whose
    /// arrays do not match its dimensions). `hrOut` is resized to batch.size(). LibTorch
    /// warnings raised on the calling thread go to `progress->warn()`. Reports
    /// progress->report("upres", frames done, frames) per batch and honours cancel.
    void predict(const std::vector<const SrSample*>& batch,
                 std::vector<std::vector<float>>& hrOut, Progress* progress = nullptr) const;
    std::vector<float> predict(const SrSample& sample) const;

    /// Strand decoder only: the per-strand weights [N x K x 2] (a_sk, b_sk) of `features`
    /// (core/sr/sr_strand_features.h), without autograd. ModelError for an image model or
    /// features of another layout (K, channel counts), naming what differs.
    std::vector<float> strandWeights(const SrStrandFeatures& features) const;

    /// Number of trainable scalars.
    int64_t parameterCount() const;
    /// All weights flattened in a fixed order (for comparisons in tests and tools).
    std::vector<float> parameters() const;

    struct Impl;  ///< LibTorch state (defined in the .cpp leaf)
    explicit SrModel(std::unique_ptr<Impl> impl);
    Impl& impl() const { return *mImpl; }

private:
    std::unique_ptr<Impl> mImpl;
    int mThreads = 0;
    int mBatch = 4;
};

}  // namespace hairsr
