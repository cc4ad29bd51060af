// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr export-npy CACHE -o DIR` and `hairsr import-npy DIR -o CACHE`: curve caches as plain
// NumPy files, for hosts that have numpy but cannot read HDF5 (official Blender builds bundle
// numpy, not h5py). The folder holds
//   positions.npy  float32 [frames x points x 3], C order, scene units (numpy memory-maps it)
//   curves.npy     int32 [curves], points of each curve (sums to points)
//   widths.npy     float32 [points], scene units (diameter); only when the cache has widths
//   meta.json      {"format": "hairsr-npy", "version": 1, "fps", "first_frame", "frames",
//                   "curves", "points", "has_widths", "source", "curves_name"}
// Each file is written to a temporary name and renamed; meta.json comes last, so a folder with
// a meta.json whose counts match the arrays is complete. import-npy reads such a folder (or
// positions.npy and curves.npy written by any NumPy program) into a cache through the
// ordinary cache writer.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "io/alembic/curve_cache.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/cli_util.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

namespace {

static_assert(sizeof(Vec3f) == 3 * sizeof(float), "Vec3f must be three packed floats");

bool littleEndian() {
    const uint16_t one = 1;
    uint8_t b = 0;
    std::memcpy(&b, &one, 1);
    return b == 1;
}

/// The NPY format 1.0 header for a C-order array: magic, version, length, the dict padded
/// with spaces so that the data starts at a multiple of 64 bytes.
std::string npyHeader(const std::string& descr, const std::vector<int64_t>& shape) {
    std::string dims;
    for (size_t i = 0; i < shape.size(); ++i)
        dims += std::to_string(shape[i]) + (shape.size() == 1 ? "," : i + 1 < shape.size() ? ", " : "");
    std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (" + dims + "), }";
    const size_t prefix = 10;  // magic (6) + version (2) + header length (2)
    size_t total = prefix + dict.size() + 1;
    const size_t padded = (total + 63) / 64 * 64;
    dict.append(padded - total, ' ');
    dict += '\n';
    if (dict.size() > 65535) throw ValueError("npy header too long");
    std::string h("\x93NUMPY\x01\x00", 8);
    h += char(dict.size() & 0xff);
    h += char((dict.size() >> 8) & 0xff);
    return h + dict;
}

/// Writes one .npy file through a temporary name.
class NpyFile {
public:
    NpyFile(const fs::path& path, const std::string& descr, const std::vector<int64_t>& shape)
        : mAtomic(path), mPath(path) {
        mOut.open(mAtomic.tempPath(), std::ios::binary | std::ios::trunc);
        if (!mOut) throw IoError(path.string() + ": cannot create");
        const std::string h = npyHeader(descr, shape);
        write(h.data(), h.size());
    }
    void write(const void* data, size_t bytes) {
        mOut.write(static_cast<const char*>(data), std::streamsize(bytes));
        if (!mOut) throw IoError(mPath.string() + ": write failed (disk full?)");
    }
    void commit() {
        mOut.close();
        if (!mOut) throw IoError(mPath.string() + ": write failed");
        mAtomic.commit();
    }

private:
    AtomicFile mAtomic;
    fs::path mPath;
    std::ofstream mOut;
};

void writeTextFile(const fs::path& path, const std::string& text) {
    AtomicFile atomic(path);
    {
        std::ofstream out(atomic.tempPath(), std::ios::binary | std::ios::trunc);
        if (!out) throw IoError(path.string() + ": cannot create");
        out << text;
        out.close();
        if (!out) throw IoError(path.string() + ": write failed");
    }
    atomic.commit();
}

struct ExportArgs {
    std::string cache, outDir, frames;
};

int runExportNpy(const ExportArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    if (!littleEndian()) throw ValueError("export-npy writes little-endian float32; this machine is big-endian");
    CurveCacheReader reader(a.cache);
    const CurveCacheInfo& info = reader.info();
    int first = 0, last = info.frames - 1;
    if (!a.frames.empty()) {
        const FrameRange r = parseFrameRange(a.frames);
        first = r.first - info.firstFrame;
        last = r.last - info.firstFrame;
        if (first < 0 || last >= info.frames || first > last)
            throw ValueError(a.cache + ": --frames " + a.frames + " is outside the cache's frames " +
                             std::to_string(info.firstFrame) + "-" + std::to_string(info.firstFrame + info.frames - 1));
    }
    const int64_t frames = last - first + 1;
    const int64_t points = int64_t(info.pointCount());
    const int64_t curves = int64_t(info.nVertices.size());

    const fs::path dir(a.outDir);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) throw IoError(dir.string() + ": cannot create the folder");
    // A stale meta.json would describe the old arrays while the new ones are written.
    fs::remove(dir / "meta.json", ec);

    NpyFile counts(dir / "curves.npy", "<i4", {curves});
    counts.write(info.nVertices.data(), info.nVertices.size() * sizeof(int32_t));
    counts.commit();

    const std::vector<float> widths = info.hasWidths ? reader.widths() : std::vector<float>();
    const bool hasWidths = !widths.empty();
    if (hasWidths) {
        if (int64_t(widths.size()) != points)
            throw FormatError(a.cache + ": widths hold " + std::to_string(widths.size()) + " values for " +
                              std::to_string(points) + " points (only per-point widths are exported)");
        NpyFile w(dir / "widths.npy", "<f4", {points});
        w.write(widths.data(), widths.size() * sizeof(float));
        w.commit();
    } else {
        fs::remove(dir / "widths.npy", ec);
    }

    NpyFile pos(dir / "positions.npy", "<f4", {frames, points, 3});
    std::vector<Vec3f> p;
    for (int i = first; i <= last; ++i) {
        checkCancelled(&progress);
        reader.readPositions(i, p);
        pos.write(p.data(), p.size() * sizeof(Vec3f));
        progress.report("export", i - first + 1, frames);
    }
    pos.commit();

    std::string curvesName = info.curvesPath;
    if (auto slash = curvesName.rfind('/'); slash != std::string::npos) curvesName = curvesName.substr(slash + 1);
    nlohmann::json meta{{"format", "hairsr-npy"},
                        {"version", 1},
                        {"source", fs::path(a.cache).filename().string()},
                        {"curves_name", curvesName},
                        {"fps", info.fps},
                        {"first_frame", info.firstFrame + first},
                        {"frames", frames},
                        {"curves", curves},
                        {"points", points},
                        {"has_widths", hasWidths}};
    writeTextFile(dir / "meta.json", meta.dump(2) + "\n");
    progress.info("wrote " + dir.string() + ": " + std::to_string(frames) + " frames of " + std::to_string(curves) +
                  " curves, " + std::to_string(points) + " points");
    progress.finish(true, dir.string());
    return 0;
}

/// One .npy file's header, read and checked against the file's size.
struct NpyArray {
    std::string descr;
    std::vector<int64_t> shape;
    size_t dataOffset = 0;
    int64_t elements() const {
        int64_t n = 1;
        for (int64_t d : shape) n *= d;
        return n;
    }
};

NpyArray readNpyHeader(const fs::path& path, std::ifstream& in) {
    const std::string where = path.string();
    char magic[8];
    in.read(magic, 8);
    if (!in || std::memcmp(magic, "\x93NUMPY", 6) != 0) throw FormatError(where + ": not a .npy file (bad magic)");
    const int major = uint8_t(magic[6]);
    size_t headerLen = 0;
    if (major == 1) {
        unsigned char b[2];
        in.read(reinterpret_cast<char*>(b), 2);
        headerLen = size_t(b[0]) | (size_t(b[1]) << 8);
    } else if (major == 2 || major == 3) {
        unsigned char b[4];
        in.read(reinterpret_cast<char*>(b), 4);
        headerLen = size_t(b[0]) | (size_t(b[1]) << 8) | (size_t(b[2]) << 16) | (size_t(b[3]) << 24);
    } else {
        throw FormatError(where + ": .npy version " + std::to_string(major) + " is not supported");
    }
    if (!in || headerLen > (1u << 20)) throw FormatError(where + ": truncated or oversized .npy header");
    std::string h(headerLen, '\0');
    in.read(h.data(), std::streamsize(headerLen));
    if (!in) throw FormatError(where + ": truncated .npy header");
    NpyArray a;
    a.dataOffset = size_t(in.tellg());

    auto valueOf = [&](const std::string& key) -> std::string {
        const size_t k = h.find("'" + key + "'");
        if (k == std::string::npos) throw FormatError(where + ": .npy header has no '" + key + "'");
        size_t c = h.find(':', k);
        if (c == std::string::npos) throw FormatError(where + ": bad .npy header");
        ++c;
        while (c < h.size() && h[c] == ' ') ++c;
        return h.substr(c);
    };
    std::string d = valueOf("descr");
    if (d.empty() || (d[0] != '\'' && d[0] != '"')) throw FormatError(where + ": bad 'descr' in .npy header");
    const size_t end = d.find(d[0], 1);
    if (end == std::string::npos) throw FormatError(where + ": bad 'descr' in .npy header");
    a.descr = d.substr(1, end - 1);
    const std::string fo = valueOf("fortran_order");
    if (fo.rfind("False", 0) != 0)
        throw FormatError(where + ": Fortran-order arrays are not supported (save with numpy.ascontiguousarray)");
    const std::string s = valueOf("shape");
    if (s.empty() || s[0] != '(') throw FormatError(where + ": bad 'shape' in .npy header");
    const size_t close = s.find(')');
    if (close == std::string::npos) throw FormatError(where + ": bad 'shape' in .npy header");
    std::stringstream dims(s.substr(1, close - 1));
    std::string item;
    while (std::getline(dims, item, ',')) {
        item.erase(std::remove(item.begin(), item.end(), ' '), item.end());
        if (item.empty()) continue;
        size_t used = 0;
        long long v = -1;
        try {
            v = std::stoll(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != item.size() || v < 0) throw FormatError(where + ": bad dimension '" + item + "' in .npy shape");
        a.shape.push_back(v);
    }
    return a;
}

size_t itemSize(const std::string& descr) {
    if (descr == "<f4" || descr == "<i4") return 4;
    if (descr == "<f8" || descr == "<i8") return 8;
    return 0;
}

/// Opens a .npy file, checks its dtype is one of `descrs` and its data fits the file.
NpyArray openNpy(const fs::path& path, std::ifstream& in, const std::vector<std::string>& descrs) {
    in.open(path, std::ios::binary);
    if (!in) throw IoError(path.string() + ": cannot open");
    NpyArray a = readNpyHeader(path, in);
    if (std::find(descrs.begin(), descrs.end(), a.descr) == descrs.end()) {
        std::string want;
        for (auto& d : descrs) want += (want.empty() ? "" : " or ") + d;
        throw FormatError(path.string() + ": dtype '" + a.descr + "', expected " + want);
    }
    const uintmax_t size = fs::file_size(path);
    const uintmax_t need = uintmax_t(a.elements()) * itemSize(a.descr);
    if (size < a.dataOffset || size - a.dataOffset < need)
        throw FormatError(path.string() + ": truncated: the header announces " + std::to_string(need) +
                          " data bytes, the file holds " + std::to_string(size - std::min<uintmax_t>(size, a.dataOffset)));
    return a;
}

struct ImportArgs {
    std::string inDir, out, name = "guides";
    double fps = 0;
    int firstFrame = 0;
    bool firstFrameSet = false;
};

int runImportNpy(const ImportArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    if (!littleEndian()) throw ValueError("import-npy reads little-endian arrays; this machine is big-endian");
    const fs::path dir(a.inDir);
    double fps = 24;
    int firstFrame = 1;
    if (fs::exists(dir / "meta.json")) {
        std::ifstream m(dir / "meta.json");
        nlohmann::json meta;
        try {
            m >> meta;
        } catch (const nlohmann::json::exception& e) {
            throw FormatError((dir / "meta.json").string() + ": not valid JSON: " + e.what());
        }
        if (meta.contains("fps")) {
            if (!meta["fps"].is_number()) throw FormatError((dir / "meta.json").string() + ": fps: expected a number");
            fps = meta["fps"].get<double>();
        }
        if (meta.contains("first_frame")) {
            if (!meta["first_frame"].is_number_integer())
                throw FormatError((dir / "meta.json").string() + ": first_frame: expected an integer");
            firstFrame = meta["first_frame"].get<int>();
        }
    }
    if (a.fps > 0) fps = a.fps;
    if (a.firstFrameSet) firstFrame = a.firstFrame;
    if (!(fps > 0)) throw ValueError("fps must be positive");

    std::ifstream cin_, pin, win;
    const fs::path cpath = dir / "curves.npy", ppath = dir / "positions.npy", wpath = dir / "widths.npy";
    NpyArray ca = openNpy(cpath, cin_, {"<i4", "<i8"});
    if (ca.shape.size() != 1) throw FormatError(cpath.string() + ": expected shape (curves,)");
    std::vector<int32_t> nVertices(static_cast<size_t>(ca.shape[0]));
    int64_t points = 0;
    for (size_t i = 0; i < nVertices.size(); ++i) {
        int64_t v = 0;
        if (ca.descr == "<i4") {
            int32_t x;
            cin_.read(reinterpret_cast<char*>(&x), 4);
            v = x;
        } else {
            cin_.read(reinterpret_cast<char*>(&v), 8);
        }
        if (v < 1 || v > (int64_t(1) << 30))
            throw ValueError(cpath.string() + ": curve " + std::to_string(i) + " has " + std::to_string(v) +
                             " points (needs at least 1)");
        nVertices[i] = int32_t(v);
        points += v;
    }
    NpyArray pa = openNpy(ppath, pin, {"<f4"});
    if (pa.shape.size() != 3 || pa.shape[2] != 3)
        throw FormatError(ppath.string() + ": expected shape (frames, points, 3)");
    if (pa.shape[1] != points)
        throw ValueError(ppath.string() + ": holds " + std::to_string(pa.shape[1]) + " points per frame, curves.npy adds up to " +
                         std::to_string(points));
    if (pa.shape[0] < 1) throw ValueError(ppath.string() + ": holds no frame");
    std::vector<float> widths;
    if (fs::exists(wpath)) {
        NpyArray wa = openNpy(wpath, win, {"<f4"});
        if (wa.shape.size() != 1 || wa.shape[0] != points)
            throw ValueError(wpath.string() + ": expected shape (" + std::to_string(points) + ",), one width per point");
        widths.resize(size_t(points));
        win.read(reinterpret_cast<char*>(widths.data()), std::streamsize(widths.size() * sizeof(float)));
        if (!win) throw IoError(wpath.string() + ": read failed");
    }

    CurveCacheOptions opt;
    opt.fps = fps;
    opt.firstFrame = firstFrame;
    opt.curvesName = a.name;
    opt.description = "imported from " + ppath.filename().string();
    CurveCacheWriter writer(a.out, nVertices, widths, opt);
    std::vector<Vec3f> p(static_cast<size_t>(points));
    const int64_t frames = pa.shape[0];
    for (int64_t f = 0; f < frames; ++f) {
        checkCancelled(&progress);
        pin.read(reinterpret_cast<char*>(p.data()), std::streamsize(p.size() * sizeof(Vec3f)));
        if (!pin) throw IoError(ppath.string() + ": read failed at frame " + std::to_string(firstFrame + f));
        try {
            writer.writeFrame(p.data(), nullptr);
        } catch (const ValueError& e) {
            throw ValueError(ppath.string() + ": " + e.what());
        }
        progress.report("import", f + 1, frames);
    }
    writer.finish();
    progress.info("wrote " + a.out + ": " + std::to_string(frames) + " frames of " + std::to_string(nVertices.size()) +
                  " curves");
    progress.finish(true, a.out);
    return 0;
}

}  // namespace

void registerExportNpy(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand(
        "export-npy", "Write a curve cache as NumPy files (positions [frames x points x 3] float32, curve counts, "
                      "widths, meta.json) for hosts without HDF5");
    auto a = std::make_shared<ExportArgs>();
    cmd->add_option("CACHE", a->cache, "the curve cache (.abc)")->required()->check(CLI::ExistingFile);
    cmd->add_option("-o,--output", a->outDir, "output folder (created)")->required();
    cmd->add_option("--frames", a->frames, "frames A-B or A (default: all)");
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g] { g.run = [a, &g] { return runExportNpy(*a, g); }; });
}

void registerImportNpy(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand(
        "import-npy", "Write a curve cache from NumPy files (positions.npy, curves.npy, optional widths.npy and "
                      "meta.json), e.g. guides simulated in a DCC");
    auto a = std::make_shared<ImportArgs>();
    cmd->add_option("DIR", a->inDir, "folder with positions.npy and curves.npy")->required()->check(CLI::ExistingDirectory);
    cmd->add_option("-o,--output", a->out, "output cache (.abc)")->required();
    cmd->add_option("--fps", a->fps, "frames per second (default: meta.json's, else 24)");
    cmd->add_option("--first-frame", a->firstFrame, "frame number of the first sample (default: meta.json's, else 1)")
        ->each([a](const std::string&) { a->firstFrameSet = true; });
    cmd->add_option("--name", a->name, "name of the curves object in the cache")->capture_default_str();
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g] { g.run = [a, &g] { return runImportNpy(*a, g); }; });
}

}  // namespace hairsr::cli
