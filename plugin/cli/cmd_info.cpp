// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr info FILE`: what is in a strand file, a curve cache, a mesh or a scene.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "core/base/input_file.h"
#include "core/strand/stats.h"
#include "io/alembic/curve_cache.h"
#include "io/curves/curve_formats.h"
#include "io/mesh/mesh_import.h"
#include "io/scene/scene_file.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json boxJson(const Box3d& b) {
    if (b.empty()) return nullptr;
    return {{"min", {b.min.x, b.min.y, b.min.z}}, {"max", {b.max.x, b.max.y, b.max.z}}};
}

json strandJson(const StrandSet& s) {
    StrandStats st = computeStats(s);
    return {{"strands", st.strands},
            {"points", st.points},
            {"guides", st.guides},
            {"points_per_strand", {{"min", st.minPoints}, {"max", st.maxPoints}}},
            {"length", {{"min", st.minLength}, {"max", st.maxLength}, {"mean", st.meanLength}}},
            {"segment", {{"min", st.minSegment}, {"max", st.maxSegment}, {"mean", st.meanSegment}}},
            {"zero_length_segments", st.zeroLengthSegments},
            {"has_widths", !s.widths.empty()},
            {"has_root_uvs", !s.rootUVs.empty()},
            {"bounds", boxJson(st.bounds)}};
}

std::string pointsText(const json& j) {
    auto mn = j["points_per_strand"]["min"].get<uint32_t>(), mx = j["points_per_strand"]["max"].get<uint32_t>();
    return mn == mx ? std::to_string(mn) : std::to_string(mn) + "-" + std::to_string(mx);
}

void printStrands(const json& j) {
    std::printf("strands: %zu\n", j["strands"].get<size_t>());
    std::printf("points: %zu (%s per strand)\n", j["points"].get<size_t>(), pointsText(j).c_str());
    if (j["guides"].get<size_t>()) std::printf("guides: %zu\n", j["guides"].get<size_t>());
    std::printf("length: min %.6g, max %.6g, mean %.6g\n", j["length"]["min"].get<double>(),
                j["length"]["max"].get<double>(), j["length"]["mean"].get<double>());
    std::printf("segment: min %.6g, max %.6g, mean %.6g%s\n", j["segment"]["min"].get<double>(),
                j["segment"]["max"].get<double>(), j["segment"]["mean"].get<double>(),
                j["zero_length_segments"].get<size_t>() ? " (has zero-length segments)" : "");
    if (!j["bounds"].is_null())
        std::printf("bounds: (%.6g %.6g %.6g) .. (%.6g %.6g %.6g)\n", j["bounds"]["min"][0].get<double>(),
                    j["bounds"]["min"][1].get<double>(), j["bounds"]["min"][2].get<double>(),
                    j["bounds"]["max"][0].get<double>(), j["bounds"]["max"][1].get<double>(),
                    j["bounds"]["max"][2].get<double>());
    std::printf("widths: %s\n", j["has_widths"].get<bool>() ? "yes" : "no");
}

bool hasMagic(const fs::path& p, const char* magic, size_t n) {
    std::FILE* f = openInputFile(p);  // checked by runInfo: a regular, readable file
    std::string buf(n, '\0');
    const bool ok = std::fread(buf.data(), 1, n, f) == n && buf == std::string(magic, n);
    std::fclose(f);
    return ok;
}

json cacheInfo(const fs::path& path) {
    CurveCacheReader reader(path);
    const CurveCacheInfo& ci = reader.info();
    json attrs = json::array();
    for (const auto& a : ci.attributes)
        attrs.push_back({{"name", a.name},
                         {"scope", a.scope},
                         {"pod", a.pod},
                         {"extent", a.extent},
                         {"indexed", a.indexed}});
    json j{{"kind", "cache"},
           {"file", path.string()},
           {"format", cacheFormatName(ci.format)},
           {"alembic_version", ci.alembicVersion},
           {"curves", ci.curvesPath},
           {"frames", ci.frames},
           {"fps", ci.fps},
           {"first_frame", ci.firstFrame},
           {"start_time", ci.startTime},
           {"application", ci.application},
           {"metres_per_unit", ci.metresPerUnit > 0 ? json(ci.metresPerUnit) : json(nullptr)},
           {"width_scope", ci.widthScope},
           {"uv_scope", ci.uvScope},
           {"attributes", attrs},
           {"has_velocities", ci.hasVelocities}};
    if (ci.frames > 0) {
        StrandSet f = reader.frame(0);
        j["frame0"] = strandJson(f);
        Box3d all;
        for (int i = 0; i < ci.frames; ++i) all.extend(reader.bounds(i));
        j["bounds_all_frames"] = boxJson(all);
        const auto ids = reader.strandIds();
        const auto guides = reader.guideIds();
        j["strand_ids"] = ids.empty() ? json(nullptr)
                                      : json{{"min", *std::min_element(ids.begin(), ids.end())},
                                             {"max", *std::max_element(ids.begin(), ids.end())}};
        size_t guided = 0;
        for (int32_t gid : guides) guided += gid >= 0;
        j["guide_ids"] = guides.empty() ? json(nullptr) : json{{"curves_with_a_guide", guided}};
    }
    return j;
}

std::string unitsText(const json& v) {
    if (v.is_null()) return "not recorded";
    const double m = v.get<double>();
    const char* name = m == 1 ? " (metres)" : m == 0.01 ? " (centimetres)" : m == 0.001 ? " (millimetres)" : "";
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.9g metres per unit%s", m, name);
    return buf;
}

/// What the mesh's size suggests about its units, for a person matching it to a scene: a head
/// is about 0.25 m across and a whole figure about 1.8 m.
std::string meshUnitHint(const Box3f& b) {
    const Vec3f e = b.empty() ? Vec3f() : b.size();
    const double extent = std::max({double(e.x), double(e.y), double(e.z)});
    const char* likely = extent >= 0.1 && extent <= 3      ? "metres"
                         : extent >= 10 && extent <= 100   ? "centimetres"
                         : extent > 100 && extent <= 300   ? "centimetres (a body) or millimetres (a head)"
                         : extent > 300 && extent <= 3000  ? "millimetres"
                                                           : nullptr;
    char buf[200];
    if (!likely) {
        std::snprintf(buf, sizeof buf, "largest extent %g units: not the size of a head or a body in m, cm or mm",
                      extent);
    } else {
        std::snprintf(buf, sizeof buf,
                      "largest extent %g units: a head or a body in %s (set the scene's metres_per_unit or the "
                      "mesh's unit_scale to match)",
                      extent, likely);
    }
    return buf;
}

bool isAlembicByMagic(const fs::path& p) {
    return hasMagic(p, "\x89HDF\r\n\x1a\n", 8) || hasMagic(p, "Ogawa", 5);
}

int runInfo(const std::string& file, bool asJson, const std::string& format, double unitScale) {
    const fs::path path(file);
    // A FIFO would block, a symlink loop or a missing permission would give no file name:
    // every reader checks this too, but info peeks at the file before choosing one.
    checkInputFile(path);
    const std::string ext = path.extension().string();
    json j;
    if (ext == ".json") {
        SceneDesc s = loadScene(path);
        j = {{"kind", "scene"},
             {"file", path.string()},
             {"groom", s.groom.path.string()},
             {"scalp", s.scalp.path.string()},
             {"colliders", s.colliders.size()},
             {"frames", {s.frameStart, s.frameEnd}},
             {"fps", s.fps},
             {"metres_per_unit", s.metresPerUnit},
             {"missing_files", missingSceneFiles(s)}};
    } else if ((format == "auto" && (ext == ".abc" || isAlembicByMagic(path))) ||
               (format != "auto" && parseCurveFormat(format) == CurveFormat::AlembicCache)) {
        if (unitScale != 1.0)
            throw ValueError("--unit-scale applies to strand files; a cache records its own units");
        j = cacheInfo(path);
    } else {
        CurveFormat f = format == "auto" ? CurveFormat::Auto : parseCurveFormat(format);
        bool isMesh = false;
        if (f == CurveFormat::Auto) {
            static const char* meshExt[] = {".ply", ".fbx", ".gltf", ".glb", ".stl", ".dae", ".3ds", ".off"};
            for (const char* e : meshExt) isMesh = isMesh || ext == e;
            if (ext == ".obj") {
                try {
                    isMesh = readPolylines(path).strandCount() == 0;
                } catch (const Error&) {
                    isMesh = true;  // no polylines: a mesh (readMesh reports what is wrong)
                }
            }
        }
        if (isMesh) {
            TriMesh m = readMesh(path);
            if (unitScale != 1.0)
                for (Vec3f& v : m.vertices) v = Vec3f(Vec3d(v) * unitScale);
            Box3f b = m.bounds();
            j = {{"kind", "mesh"},
                 {"file", path.string()},
                 {"vertices", m.vertexCount()},
                 {"triangles", m.triangleCount()},
                 {"objects", listMeshObjects(path)},
                 {"bounds", boxJson(Box3d{Vec3d(b.min), Vec3d(b.max)})},
                 {"unit_hint", meshUnitHint(b)}};
        } else {
            if (f == CurveFormat::Auto) f = detectCurveFormat(path);
            StrandSet s = readCurves(path, f, unitScale);
            j = strandJson(s);
            j["kind"] = "curves";
            j["format"] = curveFormatName(f);
            j["file"] = path.string();
        }
    }
    if (asJson) {
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    const std::string kind = j["kind"];
    std::printf("file: %s\n", file.c_str());
    if (kind == "cache") {
        const std::string back = j["format"] == "ogawa" ? "Ogawa" : "HDF5";
        std::printf("kind: Alembic (%s) curve cache, object %s\n", back.c_str(),
                    j["curves"].get<std::string>().c_str());
        if (!j["alembic_version"].get<std::string>().empty())
            std::printf("written by: %s (%s)\n", j["application"].get<std::string>().c_str(),
                        j["alembic_version"].get<std::string>().c_str());
        std::printf("frames: %d at %g fps, first frame %d\n", j["frames"].get<int>(), j["fps"].get<double>(),
                    j["first_frame"].get<int>());
        std::printf("units: %s\n", unitsText(j["metres_per_unit"]).c_str());
        if (j.contains("frame0")) printStrands(j["frame0"]);
        const std::string ws = j["width_scope"], uvs = j["uv_scope"];
        if (!ws.empty()) std::printf("width scope: %s\n", ws.c_str());
        std::printf("uv: %s\n", uvs.empty() ? "none" : uvs == "uni" ? "one per curve (uni)" : ("scope " + uvs).c_str());
        if (j.contains("strand_ids") && !j["strand_ids"].is_null())
            std::printf("strand ids: %d..%d\n", j["strand_ids"]["min"].get<int>(), j["strand_ids"]["max"].get<int>());
        if (j.contains("guide_ids") && !j["guide_ids"].is_null())
            std::printf("guide ids: %zu curves have a guide\n",
                        j["guide_ids"]["curves_with_a_guide"].get<size_t>());
        std::string attrs;
        for (const auto& a : j["attributes"]) {
            attrs += (attrs.empty() ? "" : ", ") + a["name"].get<std::string>() + " (" +
                     a["scope"].get<std::string>() + " " + a["pod"].get<std::string>();
            if (a["extent"].get<int>() != 1) attrs += " x " + std::to_string(a["extent"].get<int>());
            attrs += a["indexed"].get<bool>() ? ", indexed)" : ")";
        }
        std::printf("attributes: %s\n", attrs.empty() ? "none" : attrs.c_str());
        std::printf("velocities: %s\n", j["has_velocities"].get<bool>() ? "yes" : "no");
    } else if (kind == "curves") {
        std::printf("kind: curves (%s)\n", j["format"].get<std::string>().c_str());
        printStrands(j);
    } else if (kind == "mesh") {
        std::printf("kind: mesh\nvertices: %zu\ntriangles: %zu\n", j["vertices"].get<size_t>(),
                    j["triangles"].get<size_t>());
        std::string names;
        for (const auto& n : j["objects"]) names += (names.empty() ? "" : ", ") + n.get<std::string>();
        std::printf("objects: %s\n", names.c_str());
        if (j["bounds"].is_null()) return 0;
        const auto& lo = j["bounds"]["min"];
        const auto& hi = j["bounds"]["max"];
        std::printf("bounds: [%g, %g, %g] .. [%g, %g, %g]\n", lo[0].get<double>(), lo[1].get<double>(),
                    lo[2].get<double>(), hi[0].get<double>(), hi[1].get<double>(), hi[2].get<double>());
        std::printf("size: %g x %g x %g units\nunits: %s\n", hi[0].get<double>() - lo[0].get<double>(),
                    hi[1].get<double>() - lo[1].get<double>(), hi[2].get<double>() - lo[2].get<double>(),
                    j["unit_hint"].get<std::string>().c_str());
    } else {
        std::printf("kind: scene\ngroom: %s\nframes: %d-%d at %g fps\ncolliders: %zu\n",
                    j["groom"].get<std::string>().c_str(), j["frames"][0].get<int>(), j["frames"][1].get<int>(),
                    j["fps"].get<double>(), j["colliders"].get<size_t>());
        for (const auto& m : j["missing_files"]) std::printf("missing: %s\n", m.get<std::string>().c_str());
    }
    return 0;
}

}  // namespace

void registerInfo(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("info", "Describe a strand file, curve cache, mesh or scene");
    auto file = std::make_shared<std::string>();
    auto asJson = std::make_shared<bool>(false);
    auto format = std::make_shared<std::string>("auto");
    auto scale = std::make_shared<double>(1.0);
    cmd->add_option("FILE", *file, "strand file (.hair .data .tfx .obj), cache (.abc, HDF5 or Ogawa), mesh, or scene (.json)")->required();
    cmd->add_flag("--json", *asJson, "print JSON on stdout");
    cmd->add_option("--format", *format, "curve format: auto, hair, data, tfx, obj, abc")->capture_default_str();
    cmd->add_option("--unit-scale", *scale, "multiply coordinates by this")->capture_default_str();
    cmd->callback([=, &g] { g.run = [=] { return runInfo(*file, *asJson, *format, *scale); }; });
}

}  // namespace hairsr::cli
