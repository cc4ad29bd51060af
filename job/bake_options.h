// SPDX-License-Identifier: GPL-3.0-or-later
// What a bake is asked to do, as types: the method, the model, the frames, the threads and where
// the guides come from (docs/cli.md). Every front end (hairsr-bake, hairsr upres, hairsr scene
// check, the Blender add-on and farm chunks through hairsr-bake) fills a BakeOptions, then
// planBake() resolves it against the scene once, before any set-up, so a typo fails at once.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/scene/scene.h"

namespace hairsr {

/// An inclusive range of scene frames.
struct FrameRange {
    int first = 1, last = 1;
    int count() const { return last - first + 1; }
    bool contains(int f) const { return f >= first && f <= last; }
};

/// Parses "A-B" (inclusive) or "A", each an integer within +-kMaxFrameNumber (negative frames as
/// "-5--2" or "-5"), A <= B. UsageError naming `option` otherwise ("--frames 5-3: the first
/// frame comes after the last").
FrameRange parseFrameRange(const std::string& text, const std::string& option = "--frames");

/// Where a bake's guide positions come from.
enum class GuideSource {
    Simulate,  ///< simulate the guides (the scene's sim settings)
    Cache      ///< read them from an animated guide cache (a DCC's simulation, or hairsr sim --guides)
};

struct BakeOptions {
    std::optional<Method> method;        ///< empty: the scene's upres.method
    /// The SR model file; empty or "default": the scene's upres.model, else the shipped default.
    std::filesystem::path model;
    std::optional<FrameRange> frames;    ///< empty: the scene's frames (the guide cache's, see below)
    /// Without `frames`, bake the frames the guide cache holds (hairsr upres) instead of the
    /// scene's whole range.
    bool framesFromGuideCache = false;
    int threads = 0;                     ///< 0: the scene's sim.threads, else every core
    /// A guide cache overriding the scene's guides.cache (hairsr-bake --guides, farm chunks).
    std::filesystem::path guideCache;
    /// Write the simulated guides themselves instead of dense hair (hairsr sim --guides: the
    /// guide cache a farm's chunks share). Needs simulated guides.
    bool guidesOnly = false;
    /// The set-up cache file (hairsr-bake --setup-cache, job/setup_cache.h): mesh level sets
    /// are read from it when it matches the scene, else built and written to it. Empty: none.
    std::filesystem::path setupCache;
};

/// The options resolved against one scene: nothing left to default.
struct BakePlan {
    Method method = Method::Sr;
    std::filesystem::path model;         ///< the SR model file (Method::Sr only), absolute
    FrameRange frames;                   ///< within the scene's range (and the guide cache's)
    int threads = 1;                     ///< worker threads (TBB and LibTorch), >= 1
    GuideSource guides = GuideSource::Simulate;  ///< Simulate for Method::Sim
    std::filesystem::path guideCache;    ///< GuideSource::Cache: the file
    bool guidesOnly = false;             ///< BakeOptions::guidesOnly
    std::filesystem::path setupCache;    ///< BakeOptions::setupCache, absolute (empty: none)
};

/// Resolves `options` against `scene`: the method, the model file (found, not yet loaded), the
/// frames (checked against the scene's range and, for a guide cache, against the frames it
/// holds: the cache's header is read), the thread count. UsageError for an option that
/// contradicts the scene, ModelError when the SR model cannot be found, IoError/FormatError for
/// an unreadable guide cache.
BakePlan planBake(const SceneDesc& scene, const BakeOptions& options);

/// Where the shipped default model is looked for, in order: `models/default.hsrm` two and one
/// folders above the running executable (build/bin/hairsr-bake -> models/, an installed
/// bin/ -> share-less prefix/models/), then the source tree this build was configured from.
std::vector<std::filesystem::path> shippedModelCandidates(const std::string& name = "default.hsrm");
/// The first candidate that exists; ModelError listing every candidate when none does.
std::filesystem::path shippedModel(const std::string& name = "default.hsrm");
/// `requested` as a file, "default" (or empty) as the shipped default model. ModelError when the
/// file does not exist or is not a regular file.
std::filesystem::path resolveModel(const std::filesystem::path& requested);
/// The model a run on `scene` uses: `requested` (an option), else the scene's upres.model, else
/// the shipped default; resolved as above.
std::filesystem::path resolveModel(const std::filesystem::path& requested, const SceneDesc& scene);

/// Checks an output cache path before any work: `.abc` extension, an existing folder, not a
/// folder itself, and not one of the scene's inputs (groom, scalp, colliders, guide cache,
/// model, the scene file, the set-up cache). UsageError naming the path otherwise.
void checkOutputPath(const SceneDesc& scene, const std::filesystem::path& output, const BakePlan* plan = nullptr);

}  // namespace hairsr
