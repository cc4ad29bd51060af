// SPDX-License-Identifier: GPL-3.0-or-later
#include "job/bake_options.h"

#include <cerrno>
#include <cstdlib>
#include <system_error>

#include <tbb/info.h>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"

namespace hairsr {

namespace fs = std::filesystem;

namespace {

/// One frame number at the start of `s` (an optional '-' then digits); advances `s`.
bool readFrame(const char*& s, long long& out) {
    const char* start = s;
    if (*s == '-') ++s;
    if (*s < '0' || *s > '9') return false;
    while (*s >= '0' && *s <= '9') ++s;
    errno = 0;
    char* end = nullptr;
    out = std::strtoll(start, &end, 10);
    return errno == 0 && end == s;
}

std::string quoted(const std::string& s) { return "\"" + (s.size() > 40 ? s.substr(0, 40) + "..." : s) + "\""; }

std::string rangeText(int a, int b) { return std::to_string(a) + "-" + std::to_string(b); }

bool sameFile(const fs::path& a, const fs::path& b) {
    if (a.empty() || b.empty()) return false;
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
    return fs::absolute(a, ec).lexically_normal() == fs::absolute(b, ec).lexically_normal();
}

}  // namespace

FrameRange parseFrameRange(const std::string& text, const std::string& option) {
    const std::string what = option + " " + quoted(text);
    const char* s = text.c_str();
    long long a = 0, b = 0;
    if (!readFrame(s, a)) throw UsageError(what + ": expected frames A-B or A (integers)");
    b = a;
    if (*s == '-') {
        ++s;
        if (!readFrame(s, b)) throw UsageError(what + ": expected frames A-B or A (integers)");
    }
    if (*s != '\0') throw UsageError(what + ": expected frames A-B or A (integers)");
    if (a < -kMaxFrameNumber || a > kMaxFrameNumber || b < -kMaxFrameNumber || b > kMaxFrameNumber)
        throw UsageError(what + ": frame numbers must lie within +-" + std::to_string(kMaxFrameNumber));
    if (a > b) throw UsageError(what + ": the first frame comes after the last");
    return FrameRange{int(a), int(b)};
}

std::vector<fs::path> shippedModelCandidates(const std::string& name) {
    std::vector<fs::path> c;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec && !exe.empty()) {
        c.push_back(exe.parent_path().parent_path().parent_path() / "models" / name);
        c.push_back(exe.parent_path().parent_path() / "models" / name);
    }
    c.push_back(fs::path(HAIRSR_SOURCE_DIR) / "models" / name);
    return c;
}

fs::path shippedModel(const std::string& name) {
    const std::vector<fs::path> c = shippedModelCandidates(name);
    for (const fs::path& p : c) {
        std::error_code ec;
        if (fs::is_regular_file(p, ec)) return p;
    }
    std::string where;
    for (const fs::path& p : c) where += (where.empty() ? "" : ", ") + p.string();
    throw ModelError("the shipped model " + name + " is not installed (looked in " + where +
                     "); pass --model or set \"upres\": {\"model\": ...}");
}

fs::path resolveModel(const fs::path& requested) {
    if (requested.empty() || requested == "default") return shippedModel();
    std::error_code ec;
    if (!fs::exists(requested, ec)) throw ModelError(requested.string() + ": no such model file");
    if (!fs::is_regular_file(requested, ec)) throw ModelError(requested.string() + ": not a regular file");
    return fs::absolute(requested, ec);
}

fs::path resolveModel(const fs::path& requested, const SceneDesc& scene) {
    return resolveModel(requested.empty() ? scene.upres.model : requested);
}

BakePlan planBake(const SceneDesc& scene, const BakeOptions& o) {
    BakePlan p;
    p.method = o.method.value_or(scene.upres.method);
    if (p.method == Method::Sr && !o.guidesOnly) p.model = resolveModel(o.model, scene);
    p.threads = o.threads > 0 ? o.threads : scene.sim.threads > 0 ? scene.sim.threads : tbb::info::default_concurrency();
    if (p.threads < 1) p.threads = 1;
    const fs::path cache = o.guideCache.empty() ? scene.guideCache : o.guideCache;
    p.guidesOnly = o.guidesOnly;
    if (o.guidesOnly) {
        // The guides are simulated whatever the scene's guide cache says: that is what is asked.
        if (!o.guideCache.empty())
            throw UsageError("--guides " + o.guideCache.string() + ": a guide simulation reads no guide cache");
        p.method = Method::Field;
        p.model.clear();
    } else if (p.method == Method::Sim) {
        if (!o.guideCache.empty())
            throw UsageError("--guides " + o.guideCache.string() + ": method sim simulates every strand and reads no guides");
    } else if (!cache.empty()) {
        p.guides = GuideSource::Cache;
        p.guideCache = cache;
    }
    if (!o.setupCache.empty()) {
        std::error_code ec;
        if (fs::is_directory(o.setupCache, ec))
            throw UsageError("--setup-cache " + o.setupCache.string() + ": is a folder; name a file (.vdb)");
        const fs::path parent = o.setupCache.parent_path().empty() ? fs::path(".") : o.setupCache.parent_path();
        if (!fs::is_directory(parent, ec))
            throw UsageError("--setup-cache " + o.setupCache.string() + ": its folder does not exist");
        p.setupCache = fs::absolute(o.setupCache).lexically_normal();
    }
    const FrameRange sceneRange{scene.frameStart, scene.frameEnd};
    const std::string where = scene.file.empty() ? std::string("the scene") : scene.file.string();
    if (p.guides == GuideSource::Cache) {
        const CurveCacheReader reader(p.guideCache);
        const CurveCacheInfo& info = reader.info();
        if (info.frames < 1) throw FormatError(p.guideCache.string() + ": the guide cache has no frames");
        const FrameRange cacheRange{info.firstFrame, info.firstFrame + info.frames - 1};
        if (o.frames) p.frames = *o.frames;
        else p.frames = o.framesFromGuideCache ? cacheRange : sceneRange;
        if (!o.framesFromGuideCache && !(sceneRange.contains(p.frames.first) && sceneRange.contains(p.frames.last)))
            throw UsageError("--frames " + rangeText(p.frames.first, p.frames.last) + " lie outside the frames of " + where +
                             " (" + rangeText(sceneRange.first, sceneRange.last) + ")");
        if (!(cacheRange.contains(p.frames.first) && cacheRange.contains(p.frames.last)))
            throw UsageError("frames " + rangeText(p.frames.first, p.frames.last) + " are not all in the guide cache " +
                             p.guideCache.string() + " (frames " + rangeText(cacheRange.first, cacheRange.last) + ")");
    } else {
        p.frames = o.frames.value_or(sceneRange);
        if (!(sceneRange.contains(p.frames.first) && sceneRange.contains(p.frames.last)))
            throw UsageError("--frames " + rangeText(p.frames.first, p.frames.last) + " lie outside the frames of " + where +
                             " (" + rangeText(sceneRange.first, sceneRange.last) + ")");
    }
    return p;
}

void checkOutputPath(const SceneDesc& scene, const fs::path& out, const BakePlan* plan) {
    const std::string where = scene.file.empty() ? std::string("the scene") : scene.file.string();
    if (out.empty()) throw UsageError(where + ": no output: give -o or set \"output\" in the scene");
    std::error_code ec;
    if (fs::is_directory(out, ec)) throw UsageError(out.string() + ": the output is a folder; name a cache file (.abc)");
    if (out.extension() != ".abc") throw UsageError(out.string() + ": the output must be an Alembic cache (.abc)");
    const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
    if (!fs::is_directory(parent, ec)) throw UsageError(out.string() + ": the output folder does not exist");
    std::vector<std::pair<std::string, fs::path>> inputs{
        {"the scene file", scene.file}, {"groom.file", scene.groom.path}, {"scalp.mesh", scene.scalp.path},
        {"guides.cache", scene.guideCache}, {"upres.model", scene.upres.model}};
    for (size_t i = 0; i < scene.colliders.size(); ++i)
        inputs.emplace_back("colliders[" + std::to_string(i) + "].mesh", scene.colliders[i].mesh.path);
    if (plan) {
        inputs.emplace_back("the guide cache", plan->guideCache);
        inputs.emplace_back("the model", plan->model);
        inputs.emplace_back("the set-up cache", plan->setupCache);
    }
    for (const auto& [key, path] : inputs)
        if (sameFile(out, path))
            throw UsageError(out.string() + ": the output is " + key + " of " + where + "; baking would overwrite an input");
}

}  // namespace hairsr
