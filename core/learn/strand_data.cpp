// SPDX-License-Identifier: GPL-3.0-or-later
// Per-strand decoder data (see strand_data.h): checks, subsets and the shard folder.
#include "core/learn/strand_data.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/base/error.h"

namespace hairsr {

void StrandScene::validate(const std::string& where) const {
    const size_t P = dense.samples, G = guides.count(), N = dense.count(), T = size_t(std::max(frames, 0));
    auto fail = [&](const std::string& m) { throw ValueError(where + ": strand scene: " + m); };
    if (P < 2 || guides.samples != P) fail("guides and dense strands need the same samples (>= 2)");
    if (G == 0 || N == 0 || T == 0) fail("no guides, dense strands or frames");
    for (const BoundStrands* b : {&guides, &dense})
        if (b->rest.size() != b->count() * P || b->restLengths.size() != b->count() * P || b->frames.size() != b->count() ||
            b->uvs.size() != b->count())
            fail("the rest arrays do not match the strand counts");
    if (isGuide.size() != N) fail("is_guide has " + std::to_string(isGuide.size()) + " entries for " + std::to_string(N) + " strands");
    if (guideOffsets.size() != T * G * P * 3) fail("guide offsets are not frames x guides x samples x 3");
    if (denseOffsets.size() != T * N * P * 3) fail("dense offsets are not frames x strands x samples x 3");
    if (!(metresPerUnit > 0) || !std::isfinite(metresPerUnit)) fail("metres per unit must be > 0");
    for (float v : guideOffsets)
        if (!std::isfinite(v)) fail("a guide offset is not finite");
    for (float v : denseOffsets)
        if (!std::isfinite(v)) fail("a dense offset is not finite");
}

StrandScene StrandScene::subset(const std::vector<size_t>& keep) const {
    StrandScene s;
    s.spec = spec;
    s.metresPerUnit = metresPerUnit;
    s.down = down;
    s.frames = frames;
    s.guides = guides;
    s.guideOffsets = guideOffsets;
    const size_t P = dense.samples, N = dense.count();
    s.dense.samples = dense.samples;
    for (size_t k : keep) {
        if (k >= N) throw ValueError("strand scene subset: strand " + std::to_string(k) + " of " + std::to_string(N));
        s.dense.rest.insert(s.dense.rest.end(), dense.rest.begin() + ptrdiff_t(k * P), dense.rest.begin() + ptrdiff_t((k + 1) * P));
        s.dense.restLengths.insert(s.dense.restLengths.end(), dense.restLengths.begin() + ptrdiff_t(k * P),
                                   dense.restLengths.begin() + ptrdiff_t((k + 1) * P));
        s.dense.uvs.push_back(dense.uvs[k]);
        s.dense.frames.push_back(dense.frames[k]);
        s.dense.roots.push_back(dense.roots[k]);
        s.isGuide.push_back(isGuide[k]);
    }
    s.denseOffsets.reserve(size_t(frames) * keep.size() * P * 3);
    for (int t = 0; t < frames; ++t)
        for (size_t k : keep) {
            const size_t at = (size_t(t) * N + k) * P * 3;
            s.denseOffsets.insert(s.denseOffsets.end(), denseOffsets.begin() + ptrdiff_t(at),
                                  denseOffsets.begin() + ptrdiff_t(at + P * 3));
        }
    return s;
}

std::string strandShardName(int index) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "shard-%05d.h5", index);
    return buf;
}

std::vector<std::filesystem::path> strandShards(const std::filesystem::path& folder) {
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec)) throw IoError(folder.string() + ": not a folder of strand shards");
    std::vector<std::filesystem::path> out;
    for (const auto& e : std::filesystem::directory_iterator(folder, ec)) {
        const std::string n = e.path().filename().string();
        if (e.is_regular_file() && n.rfind("shard-", 0) == 0 && n.size() > 9 && n.compare(n.size() - 3, 3, ".h5") == 0 &&
            n.find(".img.") == std::string::npos)  // the image samples beside a shard
            out.push_back(e.path());
    }
    if (ec) throw IoError(folder.string() + ": cannot list: " + ec.message());
    std::sort(out.begin(), out.end());
    if (out.empty()) throw ValueError(folder.string() + ": no shard-*.h5 files");
    return out;
}

}  // namespace hairsr
