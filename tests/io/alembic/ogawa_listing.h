// SPDX-License-Identifier: GPL-3.0-or-later
// Test helper: a canonical listing of an Ogawa archive read with hairsr's OgawaArchiveReader,
// one sorted line per object, property, sample (POD bytes and key in hex, for every sample
// index through the first/last-changed mapping) and shared data block. Two archives with
// equal listings hold the same Alembic content (file offsets and the advisory object hashes
// are not listed).
#pragma once

#include <algorithm>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "io/alembic/ogawa_archive.h"

namespace hairsr::test {

inline std::string hexBytes(const uint8_t* b, size_t n) {
    std::string out;
    char buf[4];
    for (size_t i = 0; i < n; ++i) {
        std::snprintf(buf, sizeof buf, "%02x", b[i]);
        out += buf;
    }
    return out;
}

struct OgawaListingOptions {
    bool withArchiveMeta = false;  ///< list the archive metadata text too
    /// Lines containing any of these are left out (hairsr's documented additions).
    std::vector<std::string> skip;
};

inline std::vector<std::string> ogawaListing(const std::string& file,
                                             const OgawaListingOptions& opt = {}) {
    auto r = std::make_shared<const abc::ogawa::Reader>(file);
    abc::OgawaArchiveReader a(r);
    std::vector<std::string> lines;
    lines.push_back("version " + std::to_string(a.fileVersion()) + " library " +
                    std::to_string(a.libraryVersion()));
    if (opt.withArchiveMeta) lines.push_back("archive meta " + a.archiveMeta());
    for (size_t i = 0; i < a.timeSamplings().size(); ++i) {
        const auto& t = a.timeSamplings()[i];
        char buf[128];
        std::snprintf(buf, sizeof buf, "ts %zu max %u tpc %.17g times", i, t.maxSamples,
                      t.timePerCycle);
        std::string l = buf;
        for (double v : t.times) {
            std::snprintf(buf, sizeof buf, " %.17g", v);
            l += buf;
        }
        lines.push_back(l);
    }
    std::map<uint64_t, std::vector<std::string>> users;  // data block -> samples reading it
    std::function<void(const std::vector<abc::OgawaProperty>&)> props =
        [&](const std::vector<abc::OgawaProperty>& ps) {
            for (const auto& p : ps) {
                char buf[256];
                std::snprintf(buf, sizeof buf,
                              " kind=%d pod=%d extent=%d n=%u first=%u last=%u ts=%u homog=%d "
                              "scalarLike=%d",
                              p.kind, p.pod, p.extent, p.numSamples, p.firstChanged,
                              p.lastChanged, p.timeSampling, int(p.homogenous),
                              int(p.scalarLike));
                lines.push_back("P " + p.path + (p.kind == 0 ? std::string(" kind=0")
                                                             : std::string(buf)) +
                                " meta='" + p.meta + "'");
                if (p.kind == 0) {
                    props(a.properties(p));
                    continue;
                }
                for (uint32_t i = 0; i < p.numSamples; ++i) {
                    const std::string at = p.path + "[" + std::to_string(i) + "]";
                    std::vector<uint8_t> bytes;
                    const size_t podBytes = p.pod <= 11 ? abc::podBytes(abc::Pod(p.pod)) : 1;
                    if (p.kind == 1) {
                        bytes.resize(podBytes * size_t(p.extent));
                        a.readScalar(p, i, bytes.data());
                    } else {
                        const uint64_t n = a.arrayElements(p, i);
                        bytes.resize(size_t(n) * podBytes * size_t(p.extent));
                        a.readArray(p, i, bytes.data(), n);
                    }
                    const auto key = a.sampleKey(p, i);
                    lines.push_back("S " + at + " key=" + hexBytes(key.data(), 16) + " data=" +
                                    hexBytes(bytes.data(), bytes.size()));
                    const uint64_t ref = a.sampleRef(p, i);
                    if (ref != 0) {
                        auto& u = users[ref];
                        // one entry per distinct stored sample of the property
                        const std::string who =
                            p.path + "#" + std::to_string(p.storedIndex(i));
                        if (std::find(u.begin(), u.end(), who) == u.end()) u.push_back(who);
                    }
                }
            }
        };
    std::function<void(const abc::OgawaObject&, int)> walk = [&](const abc::OgawaObject& o,
                                                                 int depth) {
        if (depth > 32) return;
        lines.push_back("O " + o.path + " meta='" + o.meta + "'");
        props(a.properties(o));
        for (const auto& c : a.children(o)) walk(c, depth + 1);
    };
    walk(a.top(), 0);
    for (auto& [ref, who] : users) {
        if (who.size() < 2) continue;
        std::sort(who.begin(), who.end());
        std::string l = "D shared by";
        for (auto& w : who) l += " " + w;
        lines.push_back(l);
    }
    std::vector<std::string> out;
    for (auto& l : lines) {
        bool keep = true;
        for (auto& s : opt.skip) keep = keep && l.find(s) == std::string::npos;
        if (keep) out.push_back(std::move(l));
    }
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace hairsr::test
