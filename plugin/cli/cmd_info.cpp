// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr info FILE`: what is in a strand file, a curve cache, a mesh or a scene.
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
    json j{{"kind", "cache"},
           {"file", path.string()},
           {"curves", ci.curvesPath},
           {"frames", ci.frames},
           {"fps", ci.fps},
           {"first_frame", ci.firstFrame},
           {"start_time", ci.startTime},
           {"application", ci.application},
           {"has_velocities", ci.hasVelocities}};
    if (ci.frames > 0) {
        StrandSet f = reader.frame(0);
        j["frame0"] = strandJson(f);
        Box3d all;
        for (int i = 0; i < ci.frames; ++i) all.extend(reader.bounds(i));
        j["bounds_all_frames"] = boxJson(all);
    }
    return j;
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
    } else if (format == "auto" && (ext == ".abc" || hasMagic(path, "\x89HDF\r\n\x1a\n", 8))) {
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
            Box3f b = m.bounds();
            j = {{"kind", "mesh"},
                 {"file", path.string()},
                 {"vertices", m.vertexCount()},
                 {"triangles", m.triangleCount()},
                 {"objects", listMeshObjects(path)},
                 {"bounds", boxJson(Box3d{Vec3d(b.min), Vec3d(b.max)})}};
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
        std::printf("kind: Alembic (HDF5) curve cache, object %s\n", j["curves"].get<std::string>().c_str());
        std::printf("frames: %d at %g fps, first frame %d\n", j["frames"].get<int>(), j["fps"].get<double>(),
                    j["first_frame"].get<int>());
        if (j.contains("frame0")) printStrands(j["frame0"]);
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
    cmd->add_option("FILE", *file, "strand file (.hair .data .tfx .obj), cache (.abc), mesh, or scene (.json)")->required();
    cmd->add_flag("--json", *asJson, "print JSON on stdout");
    cmd->add_option("--format", *format, "curve format: auto, hair, data, tfx, obj, abc")->capture_default_str();
    cmd->add_option("--unit-scale", *scale, "multiply coordinates by this")->capture_default_str();
    cmd->callback([=, &g] { g.run = [=] { return runInfo(*file, *asJson, *format, *scale); }; });
}

}  // namespace hairsr::cli
