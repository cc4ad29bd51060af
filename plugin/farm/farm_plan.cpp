// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/farm/farm_plan.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "io/scene/scene_file.h"
#include "plugin/farm/process.h"

namespace hairsr::farm {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string sanitize(const std::string& s) {
    std::string out;
    for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-') ? c : '_';
    if (out.empty() || out[0] == '.' || out[0] == '-') out = "shot_" + out;
    return out;
}

/// Shot names from scene paths: the file's stem, or its folder's name for the common
/// `SHOT/scene.json` layout; duplicates get -2, -3, ...
std::vector<std::string> shotNames(const std::vector<fs::path>& scenes) {
    std::vector<std::string> names;
    std::set<std::string> used;
    for (const fs::path& p : scenes) {
        std::string base = p.stem().string();
        if ((base == "scene" || base == "shot") && !p.parent_path().filename().empty())
            base = p.parent_path().filename().string();
        base = sanitize(base);
        std::string name = base;
        for (int n = 2; used.count(name); ++n) name = base + "-" + std::to_string(n);
        used.insert(name);
        names.push_back(name);
    }
    return names;
}

std::string threeDigits(int i) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%03d", i);
    return buf;
}

json slurmJson(const SlurmSettings& s) {
    return {{"partition", s.partition}, {"account", s.account}, {"time", s.time}, {"mem", s.mem},
            {"sbatch_args", s.sbatchArgs}, {"env_script", s.envScript.string()}};
}

json stepJson(const Step& s) {
    return {{"index", s.index}, {"frames", {s.first, s.last}}, {"argv", s.argv},
            {"output", s.output.string()}, {"log", s.log.string()}, {"state", s.state.string()}};
}

/// Typed access to plan.json with errors that name the file and key.
struct Reader {
    std::string file;
    template <typename T>
    T get(const json& j, const char* key, const std::string& where) const {
        if (!j.is_object() || !j.contains(key))
            throw FormatError(file + ": " + where + key + ": missing (not a hairsr farm plan?)");
        try {
            return j.at(key).get<T>();
        } catch (const json::exception&) {
            throw FormatError(file + ": " + where + key + ": wrong type");
        }
    }
};

}  // namespace

const Stage* Shot::stage(const std::string& n) const {
    for (const Stage& s : stages)
        if (s.name == n) return &s;
    return nullptr;
}

const Shot* Plan::shot(const std::string& name) const {
    for (const Shot& s : shots)
        if (s.name == name) return &s;
    return nullptr;
}

const Step& Plan::step(const std::string& shotName, const std::string& stageName, int index) const {
    const Shot* s = shot(shotName);
    if (!s) throw ValueError(planFile().string() + ": no shot '" + shotName + "'");
    const Stage* st = s->stage(stageName);
    if (!st) throw ValueError(planFile().string() + ": shot " + shotName + " has no stage '" + stageName + "'");
    for (const Step& p : st->steps)
        if (p.index == index) return p;
    throw ValueError(planFile().string() + ": shot " + shotName + " stage " + stageName + " has no step " +
                     std::to_string(index));
}

fs::path Plan::scriptFile(const Shot& s, const Stage& st) const {
    return jobDir / "scripts" / (s.name + "." + st.name + ".sh");
}

std::string localTimeNow() {
    std::time_t t = std::time(nullptr);
    std::tm tm{};
    localtime_r(&t, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
    return buf;
}

std::string readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path.string() + ": cannot open for reading");
    std::stringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw IoError(path.string() + ": read failed");
    return ss.str();
}

void writeFileAtomic(const fs::path& path, const std::string& text) {
    AtomicFile out(path);
    {
        std::ofstream o(out.tempPath(), std::ios::binary);
        if (!o) throw IoError(path.string() + ": cannot create");
        o << text;
        o.flush();
        if (!o) throw IoError(path.string() + ": write failed");
    }
    out.commit();
}

std::vector<fs::path> readShotList(const fs::path& file) {
    std::istringstream in(readFile(file));
    std::vector<fs::path> out;
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
        ++n;
        const size_t a = line.find_first_not_of(" \t\r");
        if (a == std::string::npos || line[a] == '#') continue;
        const size_t b = line.find_last_not_of(" \t\r");
        fs::path p(line.substr(a, b - a + 1));
        if (p.is_relative()) p = fs::absolute(file).parent_path() / p;
        if (!fs::is_regular_file(p))
            throw IoError(file.string() + ": line " + std::to_string(n) + ": " + p.string() + ": no such scene file");
        out.push_back(p.lexically_normal());
    }
    if (out.empty()) throw ValueError(file.string() + ": the shot list names no scene");
    return out;
}

Plan buildPlan(const PlanRequest& rq) {
    if (rq.scenes.empty()) throw ValueError("farm submit: no shot: give scene files or --shots FILE");
    if (rq.chunkFrames < 1)
        throw ValueError("farm submit: --chunk-frames " + std::to_string(rq.chunkFrames) + " must be >= 1");
    if (rq.retries < 0) throw ValueError("farm submit: --retries must be >= 0");
    if (rq.localJobs < 1) throw ValueError("farm submit: -j must be >= 1");
    if (rq.threadsPerTask < 0) throw ValueError("farm submit: --threads-per-task must be >= 0");
    if (rq.jobDir.empty()) throw ValueError("farm submit: no job folder");
    for (const fs::path& tool : {rq.hairsrTool, rq.bakeTool, rq.stepTool})
        if (tool.empty() || !tool.is_absolute())
            throw ValueError("farm submit: tool path '" + tool.string() + "' must be absolute");
    if (!rq.slurm.envScript.empty() && !fs::is_regular_file(rq.slurm.envScript))
        throw IoError(rq.slurm.envScript.string() + ": --env-script: no such file");

    Plan plan;
    plan.jobDir = fs::absolute(rq.jobDir).lexically_normal();
    plan.created = localTimeNow();
    plan.backend = rq.backend;
    plan.chunkFrames = rq.chunkFrames;
    plan.retries = rq.retries;
    plan.localJobs = rq.localJobs;
    const int cores = std::max(1, int(std::thread::hardware_concurrency()));
    plan.threadsPerTask = rq.threadsPerTask > 0 ? rq.threadsPerTask
                          : rq.backend == Backend::Slurm ? 1
                                                         : std::max(1, cores / rq.localJobs);
    plan.method = rq.method;
    plan.hairsrTool = rq.hairsrTool;
    plan.stepTool = rq.stepTool;
    plan.bakeTool = rq.bakeTool;
    plan.slurm = rq.slurm;
    if (!plan.slurm.envScript.empty()) plan.slurm.envScript = fs::absolute(plan.slurm.envScript);

    std::vector<fs::path> scenes;
    for (const fs::path& p : rq.scenes) scenes.push_back(fs::absolute(p).lexically_normal());
    const std::vector<std::string> names = shotNames(scenes);
    std::set<std::string> outputs;
    const std::string threads = std::to_string(plan.threadsPerTask);
    for (size_t i = 0; i < scenes.size(); ++i) {
        const SceneDesc desc = loadScene(scenes[i]);
        Shot shot;
        shot.name = names[i];
        shot.scene = scenes[i];
        shot.dir = plan.jobDir / "shots" / shot.name;
        shot.first = desc.frameStart;
        shot.last = desc.frameEnd;
        if (!rq.outputDir.empty())
            shot.output = fs::absolute(rq.outputDir).lexically_normal() / (shot.name + ".abc");
        else if (!desc.output.empty())
            shot.output = desc.output;
        else
            shot.output = shot.dir / (shot.name + ".abc");
        if (shot.output.extension() != ".abc")
            throw ValueError(scenes[i].string() + ": output " + shot.output.string() + " must be an .abc cache");
        if (!outputs.insert(shot.output.string()).second)
            throw ValueError(scenes[i].string() + ": output " + shot.output.string() +
                             " is also another shot's output (give --output-dir)");

        auto makeStep = [&](const std::string& stage, int index, int a, int b, fs::path output) {
            Step s;
            s.shot = shot.name;
            s.stage = stage;
            s.index = index;
            s.first = a;
            s.last = b;
            s.output = std::move(output);
            const std::string tag = shot.name + "." + stage + "." + threeDigits(index);
            s.log = plan.jobDir / "logs" / (tag + ".log");
            s.state = plan.jobDir / "state" / (tag + ".json");
            return s;
        };

        if (desc.guideCache.empty()) {
            shot.guides = shot.dir / "guides.abc";
            Stage g;
            g.name = "guides";
            Step s = makeStep("guides", 0, shot.first, shot.last, shot.guides);
            s.argv = {plan.hairsrTool.string(), "sim", shot.scene.string(), "--guides", "-o", shot.guides.string(),
                      "--threads", threads, "--progress", "json"};
            g.steps.push_back(std::move(s));
            shot.stages.push_back(std::move(g));
        } else {
            // The scene brings its own guide cache (a DCC's): nothing to simulate.
            shot.guides = desc.guideCache;
        }

        // A scene with rigid mesh colliders: their level sets (most of a chunk's set-up) are
        // built once per shot, beside the guides, into the shot's set-up cache that every chunk
        // reads (hairsr-bake --setup-cache, job/setup_cache.h). Deforming ones are rebuilt per
        // frame by every chunk and not cached.
        bool meshColliders = false;
        for (const ColliderDesc& c : desc.colliders)
            meshColliders |= c.shape == ColliderShape::Mesh && c.attach != ColliderAttach::Deforming;
        if (meshColliders) {
            shot.setupCache = shot.dir / "setup.vdb";
            Stage p;
            p.name = "prepare";
            Step s = makeStep("prepare", 0, shot.first, shot.last, shot.setupCache);
            s.argv = {plan.bakeTool.string(), shot.scene.string(), "--setup-cache", shot.setupCache.string(),
                      "--setup-only", "--threads", threads, "--progress", "json"};
            p.steps.push_back(std::move(s));
            shot.stages.push_back(std::move(p));
        }

        Stage chunks;
        chunks.name = "chunk";
        chunks.array = true;
        if (shot.stage("guides")) chunks.after.push_back("guides");
        if (shot.stage("prepare")) chunks.after.push_back("prepare");
        std::vector<fs::path> chunkFiles;
        int index = 0;
        for (int a = shot.first; a <= shot.last; a += plan.chunkFrames, ++index) {
            const int b = std::min(shot.last, a + plan.chunkFrames - 1);
            Step s = makeStep("chunk", index, a, b, shot.dir / "chunks" / ("chunk-" + threeDigits(index) + ".abc"));
            // Every chunk reads the shot's one guide cache (hairsr-bake --guides): its frames are
            // bit-identical to the same frames of a whole bake (tests/job, tests/plugin/farm).
            // --stats puts the chunk's set-up and frame times in its log.
            s.argv = {plan.bakeTool.string(), shot.scene.string(), "--frames",
                      std::to_string(a) + "-" + std::to_string(b), "--guides", shot.guides.string(), "-o",
                      s.output.string(), "--threads", threads, "--progress", "json", "--stats"};
            if (!plan.method.empty()) {
                s.argv.push_back("--method");
                s.argv.push_back(plan.method);
            }
            if (!shot.setupCache.empty()) {
                s.argv.push_back("--setup-cache");
                s.argv.push_back(shot.setupCache.string());
            }
            chunkFiles.push_back(s.output);
            chunks.steps.push_back(std::move(s));
        }
        shot.stages.push_back(std::move(chunks));

        Stage merge;
        merge.name = "merge";
        merge.after = {"chunk"};
        Step m = makeStep("merge", 0, shot.first, shot.last, shot.output);
        m.argv = {plan.hairsrTool.string(), "merge"};
        for (const fs::path& c : chunkFiles) m.argv.push_back(c.string());
        m.argv.push_back("-o");
        m.argv.push_back(shot.output.string());
        m.argv.insert(m.argv.end(), {"--frames", std::to_string(shot.first) + "-" + std::to_string(shot.last),
                                     "--progress", "json"});
        merge.steps.push_back(std::move(m));
        shot.stages.push_back(std::move(merge));
        plan.shots.push_back(std::move(shot));
    }
    return plan;
}

std::string jobScript(const Plan& plan, const Shot& shot, const Stage& stage) {
    std::string s = "#!/bin/sh\n";
    s += "# hairsr farm job script (generated by `hairsr farm submit`): shot " + shot.name + ", stage " +
         stage.name + ".\n";
    s += "# It runs one step of " + plan.planFile().string() + (stage.array ? "; the array task id is the step index" : "") +
         ": the step's command, its retries, its log and state file are in the plan.\n";
    if (!plan.slurm.envScript.empty()) s += ". " + shellQuote(plan.slurm.envScript.string()) + "\n";
    s += "exec " + shellQuote(plan.stepTool.string()) + " " + shellQuote(plan.jobDir.string()) + " " +
         shellQuote(shot.name) + " " + shellQuote(stage.name) + " " +
         (stage.array ? std::string("\"${SLURM_ARRAY_TASK_ID:-0}\"") : std::string("0")) + "\n";
    return s;
}

std::string planToJson(const Plan& p) {
    json shots = json::array();
    for (const Shot& s : p.shots) {
        json stages = json::array();
        for (const Stage& st : s.stages) {
            json steps = json::array();
            for (const Step& x : st.steps) steps.push_back(stepJson(x));
            stages.push_back({{"name", st.name}, {"after", st.after}, {"array", st.array}, {"steps", steps}});
        }
        shots.push_back({{"name", s.name}, {"scene", s.scene.string()},
                         {"guides", s.guides.string()}, {"setup_cache", s.setupCache.string()},
                         {"output", s.output.string()}, {"dir", s.dir.string()},
                         {"frames", {s.first, s.last}}, {"stages", stages}});
    }
    json j = {{"hairsr_farm_plan", Plan::kVersion},
              {"job_dir", p.jobDir.string()},
              {"created", p.created},
              {"backend", p.backend == Backend::Slurm ? "slurm" : "local"},
              {"chunk_frames", p.chunkFrames},
              {"retries", p.retries},
              {"threads_per_task", p.threadsPerTask},
              {"local_jobs", p.localJobs},
              {"method", p.method},
              {"tools", {{"hairsr", p.hairsrTool.string()}, {"bake", p.bakeTool.string()}, {"step", p.stepTool.string()}}},
              {"slurm", slurmJson(p.slurm)},
              {"shots", shots}};
    return j.dump(2) + "\n";
}

Plan loadPlan(const fs::path& jobDir) {
    const fs::path file = jobDir / "plan.json";
    if (!fs::is_regular_file(file))
        throw IoError(file.string() + ": no plan here (is " + jobDir.string() + " a hairsr farm job folder?)");
    json j;
    try {
        j = json::parse(readFile(file));
    } catch (const json::exception& e) {
        throw FormatError(file.string() + ": not JSON: " + e.what());
    }
    Reader r{file.string()};
    const int version = r.get<int>(j, "hairsr_farm_plan", "");
    if (version != Plan::kVersion)
        throw FormatError(file.string() + ": plan version " + std::to_string(version) + " (this hairsr reads " +
                          std::to_string(Plan::kVersion) + ")");
    Plan p;
    p.jobDir = r.get<std::string>(j, "job_dir", "");
    p.created = r.get<std::string>(j, "created", "");
    p.backend = r.get<std::string>(j, "backend", "") == "local" ? Backend::Local : Backend::Slurm;
    p.chunkFrames = r.get<int>(j, "chunk_frames", "");
    p.retries = r.get<int>(j, "retries", "");
    p.threadsPerTask = r.get<int>(j, "threads_per_task", "");
    p.localJobs = r.get<int>(j, "local_jobs", "");
    p.method = r.get<std::string>(j, "method", "");
    const json& tools = j.at("tools");
    p.hairsrTool = r.get<std::string>(tools, "hairsr", "tools.");
    p.bakeTool = r.get<std::string>(tools, "bake", "tools.");
    p.stepTool = r.get<std::string>(tools, "step", "tools.");
    const json& sl = j.at("slurm");
    p.slurm.partition = r.get<std::string>(sl, "partition", "slurm.");
    p.slurm.account = r.get<std::string>(sl, "account", "slurm.");
    p.slurm.time = r.get<std::string>(sl, "time", "slurm.");
    p.slurm.mem = r.get<std::string>(sl, "mem", "slurm.");
    p.slurm.sbatchArgs = r.get<std::vector<std::string>>(sl, "sbatch_args", "slurm.");
    p.slurm.envScript = r.get<std::string>(sl, "env_script", "slurm.");
    for (const json& js : r.get<json>(j, "shots", "")) {
        Shot s;
        s.name = r.get<std::string>(js, "name", "shots[].");
        const std::string w = "shots[" + s.name + "].";
        s.scene = r.get<std::string>(js, "scene", w);
        s.guides = r.get<std::string>(js, "guides", w);
        if (js.contains("setup_cache")) s.setupCache = r.get<std::string>(js, "setup_cache", w);
        s.output = r.get<std::string>(js, "output", w);
        s.dir = r.get<std::string>(js, "dir", w);
        auto fr = r.get<std::vector<int>>(js, "frames", w);
        if (fr.size() != 2) throw FormatError(file.string() + ": " + w + "frames: expected [first, last]");
        s.first = fr[0];
        s.last = fr[1];
        for (const json& jst : r.get<json>(js, "stages", w)) {
            Stage st;
            st.name = r.get<std::string>(jst, "name", w + "stages[].");
            const std::string ws = w + "stages[" + st.name + "].";
            st.after = r.get<std::vector<std::string>>(jst, "after", ws);
            st.array = r.get<bool>(jst, "array", ws);
            for (const json& jx : r.get<json>(jst, "steps", ws)) {
                Step x;
                x.shot = s.name;
                x.stage = st.name;
                x.index = r.get<int>(jx, "index", ws + "steps[].");
                auto f = r.get<std::vector<int>>(jx, "frames", ws + "steps[].");
                if (f.size() != 2) throw FormatError(file.string() + ": " + ws + "steps[].frames: expected [a, b]");
                x.first = f[0];
                x.last = f[1];
                x.argv = r.get<std::vector<std::string>>(jx, "argv", ws + "steps[].");
                if (x.argv.empty()) throw FormatError(file.string() + ": " + ws + "steps[].argv: empty");
                x.output = r.get<std::string>(jx, "output", ws + "steps[].");
                x.log = r.get<std::string>(jx, "log", ws + "steps[].");
                x.state = r.get<std::string>(jx, "state", ws + "steps[].");
                st.steps.push_back(std::move(x));
            }
            s.stages.push_back(std::move(st));
        }
        p.shots.push_back(std::move(s));
    }
    return p;
}

void writeJobFolder(const Plan& plan) {
    std::error_code ec;
    if (fs::exists(plan.jobDir, ec))
        throw IoError(plan.jobDir.string() + ": the job folder exists already (resume it with `hairsr farm resume`, "
                      "or choose another --job-dir)");
    fs::create_directories(plan.jobDir / "logs" / "slurm", ec);
    if (ec) throw IoError(plan.jobDir.string() + ": cannot create the job folder: " + ec.message());
    for (const char* d : {"state", "scripts"}) fs::create_directories(plan.jobDir / d);
    for (const Shot& s : plan.shots) {
        fs::create_directories(s.dir / "chunks");
        if (!fs::is_directory(s.output.parent_path()))
            fs::create_directories(s.output.parent_path(), ec);
        if (ec) throw IoError(s.output.string() + ": cannot create the output folder: " + ec.message());
        if (plan.backend == Backend::Slurm)
            for (const Stage& st : s.stages) {
                const fs::path script = plan.scriptFile(s, st);
                writeFileAtomic(script, jobScript(plan, s, st));
                ::chmod(script.c_str(), 0755);
            }
    }
    writeFileAtomic(plan.planFile(), planToJson(plan));
}

std::string describePlan(const Plan& p) {
    std::ostringstream o;
    o << "job folder " << p.jobDir.string() << " (" << (p.backend == Backend::Slurm ? "slurm" : "local") << ", "
      << p.shots.size() << " shot(s), " << p.chunkFrames << " frames per chunk, " << p.retries
      << " retr" << (p.retries == 1 ? "y" : "ies") << " per step, " << p.threadsPerTask << " thread(s) per task)\n";
    for (const Shot& s : p.shots) {
        o << "shot " << s.name << ": frames " << s.first << "-" << s.last << " of " << s.scene.string() << " -> "
          << s.output.string() << "\n";
        for (const Stage& st : s.stages) {
            o << "  " << st.name << (st.array ? " (array of " + std::to_string(st.steps.size()) + ")" : "");
            if (!st.after.empty()) {
                o << " after";
                for (auto& a : st.after) o << " " << a;
            }
            o << ":\n";
            for (const Step& x : st.steps)
                o << "    [" << x.index << "] frames " << x.first << "-" << x.last << ": " << commandLine(x.argv) << "\n";
        }
    }
    return o.str();
}

}  // namespace hairsr::farm
