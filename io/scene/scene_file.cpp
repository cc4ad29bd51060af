// SPDX-License-Identifier: GPL-3.0-or-later
// nlohmann-json leaf for scene files.
#include "io/scene/scene_file.h"

#include <climits>
#include <cmath>
#include <optional>
#include <cstdio>
#include <memory>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/base/input_file.h"

namespace hairsr {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
/// Scene files are small (a few kB); a larger one is refused before it is read or parsed, so
/// that a hostile or mistaken file (a 100 MB string, a cache renamed .json) costs no memory.
constexpr uint64_t kMaxSceneBytes = 16u << 20;
/// JSON nesting deeper than any scene needs is refused while parsing.
constexpr int kMaxSceneDepth = 64;

/// A value quoted in an error message: at most a short prefix of it.
std::string quoteValue(const std::string& value) { return "\"" + shortForMessage(value, 60) + "\""; }

const char* typeName(const json& j) {
    switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return "an integer";
    case json::value_t::number_float: return "a number";
    default: return "something else";
    }
}

/// Walks one JSON object, remembering which keys were read, so that unknown keys can be
/// reported with their full path.
class ObjectReader {
public:
    ObjectReader(const json& j, std::string path, const fs::path& file)
        : mJson(j), mPath(std::move(path)), mFile(file) {
        if (!j.is_object()) fail(mPath.empty() ? "the file" : mPath, std::string("expected an object, got ") + typeName(j));
    }

    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        // Keys come from the file too: a 100 MB unknown key must not become a 100 MB message.
        throw SceneError(mFile.string() + ": " + shortForMessage(key, 200) + ": " +
                         shortForMessage(what, 400));
    }
    std::string keyPath(const std::string& key) const { return mPath.empty() ? key : mPath + "." + key; }
    bool has(const std::string& key) const { return mJson.contains(key); }

    const json* get(const std::string& key) {
        mUsed.insert(key);
        auto it = mJson.find(key);
        return it == mJson.end() ? nullptr : &*it;
    }
    const json& require(const std::string& key) {
        const json* j = get(key);
        if (!j) fail(keyPath(key), "missing (required)");
        return *j;
    }

    double number(const std::string& key, double def, bool required = false) {
        const json* j = required ? &require(key) : get(key);
        if (!j) return def;
        if (!j->is_number()) fail(keyPath(key), std::string("expected a number, got ") + typeName(*j));
        double v = j->get<double>();
        if (!std::isfinite(v)) fail(keyPath(key), "must be finite");
        return v;
    }
    int integer(const std::string& key, int def, bool required = false) {
        const json* j = required ? &require(key) : get(key);
        if (!j) return def;
        if (!j->is_number_integer()) fail(keyPath(key), std::string("expected an integer, got ") + typeName(*j));
        // get<int>() would wrap a larger value silently (2^32 + 1 -> 1).
        const bool tooLarge = j->is_number_unsigned() ? j->get<uint64_t>() > uint64_t(INT_MAX)
                                                      : j->get<int64_t>() > INT_MAX;
        if (tooLarge || (!j->is_number_unsigned() && j->get<int64_t>() < INT_MIN))
            fail(keyPath(key), "integer out of range (must fit in 32 bits: " +
                                   std::to_string(INT_MIN) + " to " + std::to_string(INT_MAX) + ")");
        return j->get<int>();
    }
    bool boolean(const std::string& key, bool def) {
        const json* j = get(key);
        if (!j) return def;
        if (!j->is_boolean()) fail(keyPath(key), std::string("expected true or false, got ") + typeName(*j));
        return j->get<bool>();
    }
    std::string string(const std::string& key, const std::string& def, bool required = false) {
        const json* j = required ? &require(key) : get(key);
        if (!j) return def;
        if (!j->is_string()) fail(keyPath(key), std::string("expected a string, got ") + typeName(*j));
        return j->get<std::string>();
    }
    std::vector<double> numbers(const std::string& key, size_t n, bool required = false) {
        const json* j = required ? &require(key) : get(key);
        if (!j) return {};
        if (!j->is_array() || j->size() != n)
            fail(keyPath(key), "expected an array of " + std::to_string(n) + " numbers");
        std::vector<double> v;
        for (size_t i = 0; i < n; ++i) {
            if (!(*j)[i].is_number()) fail(keyPath(key) + "[" + std::to_string(i) + "]", std::string("expected a number, got ") + typeName((*j)[i]));
            v.push_back((*j)[i].get<double>());
            if (!std::isfinite(v.back())) fail(keyPath(key) + "[" + std::to_string(i) + "]", "must be finite");
        }
        return v;
    }
    /// A string naming one of `table`'s values.
    template <class E, size_t N>
    E choice(const std::string& key, const EnumName<E> (&table)[N], E def, bool required = false) {
        const json* j = required ? &require(key) : get(key);
        if (!j) return def;
        if (!j->is_string()) fail(keyPath(key), std::string("expected a string, got ") + typeName(*j));
        const std::string s = j->get<std::string>();
        if (std::optional<E> v = findEnum(table, s)) return *v;
        fail(keyPath(key), "must be " + enumNameList(table) + ", got " + quoteValue(s));
    }
    Vec3d vec3(const std::string& key, Vec3d def, bool required = false) {
        auto v = numbers(key, 3, required);
        return v.empty() ? def : Vec3d{v[0], v[1], v[2]};
    }
    fs::path filePath(const std::string& key, bool required) {
        std::string s = string(key, "", required);
        if (s.empty()) {
            if (required) fail(keyPath(key), "must not be empty");
            return {};
        }
        fs::path p(s);
        if (p.is_relative()) p = mFile.parent_path() / p;
        return p.lexically_normal();
    }

    /// Throws for the first key that was never read.
    void finish() const {
        for (auto it = mJson.begin(); it != mJson.end(); ++it)
            if (!mUsed.count(it.key())) fail(keyPath(it.key()), "unknown key");
    }
    const std::string& path() const { return mPath; }

private:
    const json& mJson;
    std::string mPath;
    const fs::path& mFile;
    std::set<std::string> mUsed;
};

MeshSource readMeshSource(ObjectReader& r, const std::string& fileKey, bool required) {
    MeshSource m;
    m.path = r.filePath(fileKey, required);
    m.object = r.string("object", "");
    m.unitScale = r.number("unit_scale", 1.0);
    if (!(m.unitScale > 0 && std::isfinite(m.unitScale)))
        r.fail(r.keyPath("unit_scale"), "must be a positive number (file units -> scene units)");
    return m;
}

RigidMotion readMotion(const json& j, const std::string& path, const fs::path& file) {
    ObjectReader r(j, path, file);
    Vec3d pivot = r.vec3("pivot", {});
    std::vector<RigidKey> keys;
    const json& jk = r.require("keys");
    if (!jk.is_array()) r.fail(r.keyPath("keys"), std::string("expected an array, got ") + typeName(jk));
    for (size_t i = 0; i < jk.size(); ++i) {
        ObjectReader k(jk[i], r.keyPath("keys") + "[" + std::to_string(i) + "]", file);
        RigidKey key;
        key.frame = k.number("frame", 0, true);
        key.translation = k.vec3("translation", {});
        int rotations = int(k.has("rotation_euler_deg")) + int(k.has("rotation_quat")) +
                        int(k.has("rotation_axis_angle_deg"));
        if (rotations > 1)
            k.fail(k.path(), "give one of rotation_euler_deg, rotation_quat, rotation_axis_angle_deg");
        if (k.has("rotation_euler_deg")) {
            Vec3d e = k.vec3("rotation_euler_deg", {});
            key.rotation = Quatd::fromEulerXYZ(e * (kPi / 180.0));
        } else if (k.has("rotation_quat")) {
            auto q = k.numbers("rotation_quat", 4);
            Quatd quat{q[0], q[1], q[2], q[3]};
            if (std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) < 1e-12)
                k.fail(k.keyPath("rotation_quat"), "is zero ([w, x, y, z], need not be unit)");
            key.rotation = quat.normalized();
        } else if (k.has("rotation_axis_angle_deg")) {
            auto a = k.numbers("rotation_axis_angle_deg", 4);
            key.rotation = Quatd::fromAxisAngle({a[0], a[1], a[2]}, a[3] * kPi / 180.0);
        }
        k.finish();
        if (!keys.empty() && !(key.frame > keys.back().frame))
            k.fail(k.keyPath("frame"), "keys must have strictly increasing frames");
        keys.push_back(key);
    }
    r.finish();
    return RigidMotion(std::move(keys), pivot);
}

struct SimFieldReader {
    ObjectReader& r;
    template <class T>
    void operator()(const char* name, T& value, const char* unit, double lo, double hi) const {
        if constexpr (std::is_same_v<T, Vec3d>) {
            value = r.vec3(name, value);
        } else if constexpr (std::is_same_v<T, bool>) {
            value = r.boolean(name, value);
        } else if constexpr (std::is_integral_v<T>) {
            value = T(r.integer(name, int(value)));
        } else {
            value = T(r.number(name, double(value)));
        }
    }
};

ColliderDesc readCollider(const json& j, const std::string& path, const fs::path& file) {
    ObjectReader r(j, path, file);
    ColliderDesc c;
    c.name = r.string("name", "");
    c.shape = r.choice("type", kColliderShapeNames, ColliderShape::Sphere, true);
    switch (c.shape) {
    case ColliderShape::Mesh:
        c.mesh = readMeshSource(r, "mesh", true);
        c.voxelSize = r.number("voxel_size", 0);
        if (r.get("voxel_size") && !(c.voxelSize > 0 && std::isfinite(c.voxelSize)))
            r.fail(r.keyPath("voxel_size"), "must be a positive number of scene units (leave it out for the "
                                            "automatic size)");
        break;
    case ColliderShape::Sphere:
        c.center = r.vec3("center", {}, true);
        c.radius = r.number("radius", 0, true);
        break;
    case ColliderShape::Capsule:
        c.a = r.vec3("a", {}, true);
        c.b = r.vec3("b", {}, true);
        c.radius = r.number("radius", 0, true);
        break;
    }
    if (c.shape != ColliderShape::Mesh && !(c.radius > 0))
        r.fail(r.keyPath("radius"), "must be positive (scene units)");
    c.attach = r.choice("attach", kColliderAttachNames, ColliderAttach::Head);
    if (const json* m = r.get("motion")) {
        if (c.attach != ColliderAttach::Own)
            r.fail(r.keyPath("motion"), "only a collider with \"attach\": \"own\" has its own motion");
        c.motion = readMotion(*m, r.keyPath("motion"), file);
    } else if (c.attach == ColliderAttach::Own) {
        r.fail(r.keyPath("motion"), "missing (required when \"attach\" is \"own\")");
    }
    if (c.attach == ColliderAttach::Deforming && c.shape != ColliderShape::Mesh)
        r.fail(r.keyPath("attach"), "\"deforming\" needs \"type\": \"mesh\" (a mesh sequence)");
    if (r.get("sequence")) {
        if (c.attach != ColliderAttach::Deforming)
            r.fail(r.keyPath("sequence"), "only a collider with \"attach\": \"deforming\" has a mesh sequence");
        c.sequence = r.filePath("sequence", true);
        const std::string name = c.sequence.filename().string();
        const size_t a = name.find('#');
        const size_t b = a == std::string::npos ? a : name.find_first_not_of('#', a);
        if (a == std::string::npos || (b != std::string::npos && name.find('#', b) != std::string::npos))
            r.fail(r.keyPath("sequence"), "the file name needs one run of '#' for the frame number (e.g. "
                                          "\"body/body.####.obj\"), got \"" + name + "\"");
    } else if (c.attach == ColliderAttach::Deforming) {
        r.fail(r.keyPath("sequence"), "missing (required when \"attach\" is \"deforming\": the per-frame "
                                      "meshes, e.g. \"body/body.####.obj\")");
    }
    r.finish();
    return c;
}

std::string tooLarge(const fs::path& file, uint64_t bytes) {
    return file.string() + ": " + std::to_string(bytes) + " bytes is too large for a scene file (at most " +
           std::to_string(kMaxSceneBytes >> 20) + " MiB; scenes refer to their data files, they do not hold them)";
}

/// Where the parser is, as a key path ("frames.fps", "colliders[1].radius"), kept up to date by
/// the parser callback so that a JSON error can name the key it happened in.
class KeyTracker {
public:
    bool event(int depth, json::parse_event_t ev, const json& parsed) {
        switch (ev) {
        case json::parse_event_t::object_start:
        case json::parse_event_t::array_start:
            if (depth >= kMaxSceneDepth) throw TooDeep();
            startElement();
            mStack.push_back({ev == json::parse_event_t::array_start, {}, 0});
            break;
        case json::parse_event_t::object_end:
        case json::parse_event_t::array_end:
            if (!mStack.empty()) mStack.pop_back();
            break;
        case json::parse_event_t::key:
            if (!mStack.empty()) mStack.back().key = parsed.is_string() ? parsed.get<std::string>() : "";
            break;
        case json::parse_event_t::value:
            startElement();
            break;
        }
        return true;
    }
    /// The key path of the value being parsed ("" at the top level).
    std::string path() const {
        std::string out;
        for (size_t i = 0; i < mStack.size(); ++i) {
            const Frame& f = mStack[i];
            if (f.array) {
                // The element in progress: a container child has been counted, a scalar not yet.
                const size_t index = i + 1 < mStack.size() ? f.count - 1 : f.count;
                out += "[" + std::to_string(index) + "]";
            } else if (!f.key.empty()) {
                out += (out.empty() ? "" : ".") + shortForMessage(f.key, 60);
            }
        }
        return out;
    }
    struct TooDeep {};

private:
    void startElement() {
        if (!mStack.empty() && mStack.back().array) ++mStack.back().count;
    }
    struct Frame {
        bool array;
        std::string key;
        size_t count;
    };
    std::vector<Frame> mStack;
};

/// nlohmann's message without its "[json.exception.xxx.NNN] " prefix, at most a short prefix
/// of it (it quotes the offending token, which can be megabytes long).
std::string jsonMessage(const json::exception& e) {
    std::string m = e.what();
    if (m.rfind("[json.exception.", 0) == 0) {
        const size_t close = m.find("] ");
        if (close != std::string::npos) m = m.substr(close + 2);
    }
    return shortForMessage(m, 200);
}

json parseJson(const std::string& text, const fs::path& file) {
    if (text.size() > kMaxSceneBytes) throw SceneError(tooLarge(file, text.size()));
    KeyTracker where;
    try {
        return json::parse(text, [&](int depth, json::parse_event_t ev, json& parsed) {
            return where.event(depth, ev, parsed);
        });
    } catch (const KeyTracker::TooDeep&) {
        throw SceneError(file.string() + ": " + (where.path().empty() ? "" : where.path() + ": ") +
                         "nested deeper than " + std::to_string(kMaxSceneDepth) +
                         " levels (not a scene file)");
    } catch (const json::out_of_range& e) {
        // e.g. "fps": 1e999 (number overflow): a value no double holds.
        throw SceneError(file.string() + ": " + (where.path().empty() ? "" : where.path() + ": ") +
                         jsonMessage(e) + " (numbers must be finite doubles)");
    } catch (const json::exception& e) {
        throw SceneError(file.string() + ": not valid JSON" +
                         (where.path().empty() ? "" : " (in " + where.path() + ")") + ": " +
                         jsonMessage(e));
    }
}

}  // namespace

SceneDesc parseScene(const std::string& text, const fs::path& fileIn) {
    const fs::path file = fileIn.empty() ? fs::path("scene.json") : fs::absolute(fileIn);
    const json root = parseJson(text, file);
    ObjectReader r(root, "", file);
    SceneDesc s;
    s.file = file;
    {
        const json* v = r.get("hairsr_scene");
        if (!v) r.fail("hairsr_scene", "missing: a scene file starts with \"hairsr_scene\": 1");
        if (!v->is_number_integer()) r.fail("hairsr_scene", std::string("expected an integer version, got ") + typeName(*v));
        if (v->dump() != std::to_string(kSceneVersion))
            r.fail("hairsr_scene", "version " + shortForMessage(v->dump(), 24) + " is not supported (this hairsr reads version " + std::to_string(kSceneVersion) + ")");
    }
    s.metresPerUnit = r.number("metres_per_unit", 1.0);
    if (!(s.metresPerUnit > 0)) r.fail("metres_per_unit", "must be positive");
    if (const json* f = r.get("frames")) {
        ObjectReader fr(*f, "frames", file);
        s.frameStart = fr.integer("start", 1);
        s.frameEnd = fr.integer("end", s.frameStart);
        s.fps = fr.number("fps", 24.0);
        fr.finish();
        if (s.frameEnd < s.frameStart) fr.fail("frames.end", "comes before frames.start");
        if (s.frameStart < -kMaxFrameNumber || s.frameEnd > kMaxFrameNumber)
            fr.fail("frames", "frame numbers must lie within +-" + std::to_string(kMaxFrameNumber));
        if (!(s.fps > 0) || s.fps > kMaxFps)
            fr.fail("frames.fps", "must be in (0, " + std::to_string(int(kMaxFps)) + "] frames per second");
    }
    if (const json* sc = r.get("scalp")) {
        ObjectReader sr(*sc, "scalp", file);
        s.scalp = readMeshSource(sr, "mesh", true);
        sr.finish();
    }
    {
        ObjectReader gr(r.require("groom"), "groom", file);
        s.groom.path = gr.filePath("file", true);
        s.groom.format = gr.string("format", "auto");
        static const std::set<std::string> formats{"auto", "hair", "data", "tfx", "obj", "abc"};
        if (!formats.count(s.groom.format))
            gr.fail("groom.format", "must be one of auto, hair, data, tfx, obj, abc; got " + quoteValue(s.groom.format));
        s.groom.unitScale = gr.number("unit_scale", 1.0);
        if (!(s.groom.unitScale > 0)) gr.fail("groom.unit_scale", "must be positive");
        int samples = gr.integer("samples", 0);
        if (samples != 0 && (samples < 2 || samples > 1024))
            gr.fail("groom.samples", "must be 0 (keep) or between 2 and 1024");
        s.samples = uint32_t(samples);
        gr.finish();
    }
    if (const json* g = r.get("guides")) {
        ObjectReader gr(*g, "guides", file);
        s.guideCache = gr.filePath("cache", false);
        if (gr.has("cache") && s.guideCache.empty()) gr.fail("guides.cache", "must not be empty");
        if (const json* n = gr.get("substeps")) {
            if (n->is_string() && n->get<std::string>() == "auto") {
                s.guideSubsteps = kGuideSubstepsAuto;
            } else if (n->is_number_integer() && n->get<long long>() >= 1 && n->get<long long>() <= 1000) {
                s.guideSubsteps = n->get<int>();
            } else {
                gr.fail("guides.substeps", std::string("must be \"auto\" or an integer in [1, 1000] (steps per frame), got ") +
                                               (n->is_number() ? n->dump() : typeName(*n)));
            }
        }
        gr.finish();
    }
    if (const json* c = r.get("colliders")) {
        if (!c->is_array()) r.fail("colliders", std::string("expected an array, got ") + typeName(*c));
        for (size_t i = 0; i < c->size(); ++i)
            s.colliders.push_back(readCollider((*c)[i], "colliders[" + std::to_string(i) + "]", file));
    }
    if (const json* m = r.get("head_motion")) s.headMotion = readMotion(*m, "head_motion", file);
    s.upAxis = r.choice("up_axis", kUpAxisNames, s.upAxis);
    // Gravity points down the up axis unless sim.gravity says otherwise.
    s.sim.gravity = defaultGravity(s.upAxis);
    if (const json* sim = r.get("sim")) {
        ObjectReader sr(*sim, "sim", file);
        s.sim.visitFields(SimFieldReader{sr});
        sr.finish();
        try {
            s.sim.validate();
        } catch (const ValueError& e) {
            throw ValueError(file.string() + ": " + e.what());
        }
    }
    if (const json* u = r.get("upres")) {
        ObjectReader ur(*u, "upres", file);
        UpresSettings& up = s.upres;
        up.groomRole = ur.choice("groom_role", kGroomRoleNames, up.groomRole);
        int dense = ur.integer("dense_count", int(up.denseCount));
        if (dense < 1 || dense > 50000000) ur.fail("upres.dense_count", "must be between 1 and 50,000,000");
        up.denseCount = uint32_t(dense);
        up.guideRatio = ur.number("guide_ratio", up.guideRatio);
        if (!(up.guideRatio > 0 && up.guideRatio <= 1)) ur.fail("upres.guide_ratio", "must be in (0, 1]");
        up.guideSelection = ur.choice("guide_selection", kGuideSelectionNames, up.guideSelection);
        up.grid = ur.choice("grid", kGridLayoutNames, up.grid);
        up.lrSize = ur.integer("lr_size", up.lrSize);
        up.hrSize = ur.integer("hr_size", up.hrSize);
        if (up.lrSize < 2 || up.lrSize > 1024) ur.fail("upres.lr_size", "must be between 2 and 1024 texels");
        if (up.hrSize != 2 * up.lrSize && up.hrSize != 4 * up.lrSize)
            ur.fail("upres.hr_size", "must be 2 or 4 times upres.lr_size (" + std::to_string(up.lrSize) + ")");
        up.method = ur.choice("method", kMethodNames, up.method);
        up.field = ur.choice("field", kFieldModeNames, up.field);
        up.model = ur.filePath("model", false);
        up.scalpRadius = ur.number("scalp_radius", up.scalpRadius);
        if (up.scalpRadius < 0) ur.fail("upres.scalp_radius", "must be >= 0 (scene units; 0 = automatic)");
        up.parameterization = ur.choice("parameterization", kParamMethodNames, up.parameterization);
        int seed = ur.integer("seed", int(up.seed));
        if (seed < 0) ur.fail("upres.seed", "must be >= 0");
        up.seed = uint64_t(seed);
        ur.finish();
    }
    s.output = r.filePath("output", false);
    r.finish();
    return s;
}

SceneDesc loadScene(const fs::path& file) {
    uint64_t size = 0;
    // A regular, readable file (a FIFO would block, a directory or a symlink loop would give
    // an unnamed error).
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> fp(openInputFile(file, "scene file", &size),
                                                        &std::fclose);
    if (size > kMaxSceneBytes) throw SceneError(tooLarge(file, size));
    std::string text(size_t(size), '\0');
    if (size > 0 && std::fread(text.data(), 1, text.size(), fp.get()) != text.size())
        throw IoError(file.string() + ": read failed (the scene file changed while it was read?)");
    return parseScene(text, file);
}

namespace {
std::string relPath(const fs::path& p, const fs::path& base) {
    if (p.empty()) return "";
    fs::path rel = p.lexically_relative(base);
    if (!rel.empty() && rel.native().rfind("..", 0) != 0) return rel.generic_string();
    return p.generic_string();
}
json vecJson(const Vec3d& v) { return json::array({v.x, v.y, v.z}); }
json motionJson(const RigidMotion& m) {
    json keys = json::array();
    for (const RigidKey& k : m.keys())
        keys.push_back({{"frame", k.frame},
                        {"translation", vecJson(k.translation)},
                        {"rotation_quat", json::array({k.rotation.w, k.rotation.x, k.rotation.y, k.rotation.z})}});
    return {{"pivot", vecJson(m.pivot())}, {"keys", keys}};
}
struct SimFieldWriter {
    json& j;
    template <class T>
    void operator()(const char* name, const T& value, const char*, double, double) const {
        if constexpr (std::is_same_v<T, Vec3d>) j[name] = vecJson(value);
        else j[name] = value;
    }
};
}  // namespace

std::string sceneToJson(const SceneDesc& s, const fs::path& base) {
    json j;
    j["hairsr_scene"] = kSceneVersion;
    j["metres_per_unit"] = s.metresPerUnit;
    j["frames"] = {{"start", s.frameStart}, {"end", s.frameEnd}, {"fps", s.fps}};
    if (!s.scalp.empty()) {
        j["scalp"] = {{"mesh", relPath(s.scalp.path, base)}};
        if (!s.scalp.object.empty()) j["scalp"]["object"] = s.scalp.object;
        if (s.scalp.unitScale != 1.0) j["scalp"]["unit_scale"] = s.scalp.unitScale;
    }
    j["groom"] = {{"file", relPath(s.groom.path, base)}, {"format", s.groom.format},
                  {"unit_scale", s.groom.unitScale}, {"samples", s.samples}};
    j["up_axis"] = enumName(kUpAxisNames, s.upAxis);
    j["guides"] = json::object();
    if (!s.guideCache.empty()) j["guides"]["cache"] = relPath(s.guideCache, base);
    if (s.guideSubsteps == kGuideSubstepsAuto) j["guides"]["substeps"] = "auto";
    else j["guides"]["substeps"] = s.guideSubsteps;
    json cols = json::array();
    for (const ColliderDesc& c : s.colliders) {
        json jc;
        if (!c.name.empty()) jc["name"] = c.name;
        switch (c.shape) {
        case ColliderShape::Mesh:
            jc["mesh"] = relPath(c.mesh.path, base);
            if (!c.mesh.object.empty()) jc["object"] = c.mesh.object;
            if (c.mesh.unitScale != 1.0) jc["unit_scale"] = c.mesh.unitScale;
            if (c.voxelSize > 0) jc["voxel_size"] = c.voxelSize;
            break;
        case ColliderShape::Sphere:
            jc["center"] = vecJson(c.center); jc["radius"] = c.radius;
            break;
        case ColliderShape::Capsule:
            jc["a"] = vecJson(c.a); jc["b"] = vecJson(c.b); jc["radius"] = c.radius;
            break;
        }
        jc["type"] = enumName(kColliderShapeNames, c.shape);
        jc["attach"] = enumName(kColliderAttachNames, c.attach);
        if (c.attach == ColliderAttach::Own) jc["motion"] = motionJson(c.motion);
        if (c.attach == ColliderAttach::Deforming) jc["sequence"] = relPath(c.sequence, base);
        cols.push_back(jc);
    }
    if (!cols.empty()) j["colliders"] = cols;
    if (!s.headMotion.empty()) j["head_motion"] = motionJson(s.headMotion);
    json sim = json::object();
    s.sim.visitFields(SimFieldWriter{sim});
    j["sim"] = sim;
    const UpresSettings& up = s.upres;
    j["upres"] = {{"groom_role", enumName(kGroomRoleNames, up.groomRole)},
                  {"dense_count", up.denseCount},
                  {"guide_ratio", up.guideRatio},
                  {"guide_selection", enumName(kGuideSelectionNames, up.guideSelection)},
                  {"grid", enumName(kGridLayoutNames, up.grid)},
                  {"lr_size", up.lrSize},
                  {"hr_size", up.hrSize},
                  {"method", enumName(kMethodNames, up.method)},
                  {"field", enumName(kFieldModeNames, up.field)},
                  {"scalp_radius", up.scalpRadius},
                  {"parameterization", enumName(kParamMethodNames, up.parameterization)},
                  {"seed", up.seed}};
    if (!up.model.empty()) j["upres"]["model"] = relPath(up.model, base);
    if (!s.output.empty()) j["output"] = relPath(s.output, base);
    return j.dump(2) + "\n";
}

void saveScene(const SceneDesc& scene, const fs::path& file) {
    const fs::path abs = fs::absolute(file);
    const std::string text = sceneToJson(scene, abs.parent_path());
    AtomicFile out(abs);
    {
        std::ofstream o(out.tempPath(), std::ios::binary);
        if (!o) throw IoError(file.string() + ": cannot create scene file");
        o << text;
        o.flush();
        if (!o) throw IoError(file.string() + ": write failed");
    }
    out.commit();
}

std::vector<std::string> missingSceneFiles(const SceneDesc& s) {
    std::vector<std::string> missing;
    auto check = [&](const std::string& key, const fs::path& p) {
        if (!p.empty() && !fs::exists(p)) missing.push_back(key + ": " + p.string());
    };
    check("scalp.mesh", s.scalp.path);
    check("groom.file", s.groom.path);
    check("guides.cache", s.guideCache);
    for (size_t i = 0; i < s.colliders.size(); ++i)
        if (s.colliders[i].shape == ColliderShape::Mesh)
            check("colliders[" + std::to_string(i) + "].mesh", s.colliders[i].mesh.path);
    return missing;
}

}  // namespace hairsr
