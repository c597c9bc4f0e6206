// Each part runs as a child `meshoffset offset` (and `meshoffset eval` with --eval) in its own
// process group, so a crash, a hung part or an allocation storm costs that part only. The
// children die with the batch (PR_SET_PDEATHSIG), so kill -9 of the batch leaves nothing
// running that could write behind a later --resume. Every file a part produces is written by
// rename, and a part's summary is written last: a part with a summary whose key matches is
// done, anything else is run again.
#include "batch.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <unordered_map>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "error.h"
#include "io/write_mesh.h"

namespace fs = std::filesystem;

namespace meshoffset::batch {
namespace {

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

std::string trim(const std::string& s)
{
    size_t b = 0, e = s.size();
    while (b < e && std::isspace((unsigned char)s[b])) ++b;
    while (e > b && std::isspace((unsigned char)s[e - 1])) --e;
    return s.substr(b, e - b);
}

//! Comma-separated fields; a field in double quotes may hold commas ("" is a quote).
std::vector<std::string> split_csv(const std::string& line, int number)
{
    std::vector<std::string> fields;
    std::string cur;
    bool quoted = false, was_quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cur += '"', ++i;
            else if (c == '"') quoted = false;
            else cur += c;
        } else if (c == '"' && trim(cur).empty()) {
            quoted = was_quoted = true, cur.clear();
        } else if (c == ',') {
            fields.push_back(was_quoted ? cur : trim(cur)), cur.clear(), was_quoted = false;
        } else {
            cur += c;
        }
    }
    if (quoted) throw InputError(ExitCode::usage, "manifest line " + std::to_string(number) + ": unterminated quote");
    fields.push_back(was_quoted ? cur : trim(cur));
    return fields;
}

bool is_mesh_extension(std::string ext)
{
    for (auto& c : ext) c = char(std::tolower((unsigned char)c));
    return ext == ".stl" || ext == ".obj" || ext == ".ply" || ext == ".off";
}

std::string read_all(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

uint64_t fnv1a(const std::string& bytes, uint64_t h = 1469598103934665603ull)
{
    for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
    return h;
}

//! What makes a part's result: the input's bytes and every option that changes the files.
std::string part_key(const Part& p, const Options& o)
{
    std::error_code ec;
    uint64_t h = fs::is_regular_file(p.input, ec) ? fnv1a(read_all(p.input)) : fnv1a("missing " + p.input);
    h = fnv1a(p.distance + "|" + p.tolerance + "|" + p.output + "|" + (o.eval ? "eval" : "") + "|" +
                  (o.render ? "render" : ""),
              h);
    char buf[20];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
    return buf;
}

//! The one-line error a failed child printed last ("meshoffset: ..."), without the prefix.
std::string last_error_line(const std::string& log)
{
    std::istringstream in(read_all(log));
    std::string line, last;
    while (std::getline(in, line))
        if (line.rfind("meshoffset: ", 0) == 0 && line.find("warning") == std::string::npos) last = line.substr(12);
    return last;
}

//! A number of a JSON object, or -1 where the text is no JSON or lacks the key.
double json_number(const std::string& json, const std::string& key)
{
    const auto j = nlohmann::json::parse(json, nullptr, false);
    return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : -1;
}

bool is_header(const std::vector<std::string>& fields)
{
    std::string f = fields.empty() ? "" : fields[0];
    for (auto& c : f) c = char(std::tolower((unsigned char)c));
    return f == "input";
}

struct Files {
    std::string output, render, summary, log, stats, eval;
};

Files files_of(const Part& p, const Options& o)
{
    const fs::path dir(o.out_dir), meta = fs::path(o.out_dir) / ".batch";
    Files f;
    f.output = (dir / p.output).string();
    f.render = o.render ? (dir / (fs::path(p.output).stem().string() + ".png")).string() : "";
    f.summary = (meta / (p.output + ".json")).string();
    f.log = (meta / (p.output + ".log")).string();
    f.stats = (meta / (p.output + ".stats.json")).string();
    f.eval = (meta / (p.output + ".eval.json")).string();
    return f;
}

//! Temporaries of an earlier, killed run (write_mesh's ".<stem>.tmp<pid>-<n><ext>").
void remove_stale_temporaries(const std::string& path)
{
    const fs::path p(path);
    std::string prefix = ".";
    prefix += p.stem().string();
    prefix += ".tmp";
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(p.parent_path(), ec))
        if (e.path().filename().string().rfind(prefix, 0) == 0) fs::remove(e.path(), ec);
}

enum class Stage { offset, eval };

struct Running {
    size_t part;
    pid_t pid;
    Stage stage;
    std::chrono::steady_clock::time_point start;
    bool timed_out = false;
};

pid_t spawn(const std::vector<std::string>& args, const std::string& stdout_path, const std::string& stderr_path,
            double memory_mib)
{
    std::vector<char*> argv;
    for (const auto& s : args) argv.push_back(const_cast<char*>(s.c_str()));
    argv.push_back(nullptr);
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) throw InputError(ExitCode::internal, "fork failed");
    if (pid == 0) {
        setpgid(0, 0);
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent) _exit(127);
        signal(SIGINT, SIG_DFL), signal(SIGTERM, SIG_DFL);
        if (memory_mib > 0) {
            const rlim_t bytes = rlim_t(memory_mib * 1024 * 1024);
            const rlimit rl{bytes, bytes};
            setrlimit(RLIMIT_AS, &rl);
        }
        const int out = open(stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int err = stdout_path == stderr_path ? out : open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (out < 0 || err < 0) _exit(126);
        dup2(out, 1), dup2(err, 2);
        execv(argv[0], argv.data());
        _exit(127);
    }
    setpgid(pid, pid);
    return pid;
}

} // namespace

void parse_shard(const std::string& text, int& shard, int& shards)
{
    int i = -1, n = 0;
    char tail = 0;
    if (std::sscanf(text.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || i < 0 || i >= n)
        throw InputError(ExitCode::usage, "--shard must be I/N with 0 <= I < N, not '" + text + "'");
    shard = i, shards = n;
}

std::vector<Part> parse_manifest(std::string_view text, const std::string& base_dir, const std::string& name)
{
    const fs::path base(base_dir);
    std::vector<Part> parts;
    std::unordered_map<std::string, int> output_line;
    std::istringstream in{std::string(text)};
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const std::string t = trim(line);
        if (t.empty() || t[0] == '#') continue;
        std::vector<std::string> f = split_csv(line, number);
        if (parts.empty() && is_header(f)) continue;
        const std::string where = "manifest line " + std::to_string(number) + ": ";
        if (f.size() < 2 || f.size() > 4)
            throw InputError(ExitCode::usage, where + "expected input, distance[, tolerance[, output name]]");
        if (f[0].empty() || f[1].empty()) throw InputError(ExitCode::usage, where + "input and distance are required");
        Part p;
        p.line = number;
        p.input = fs::path(f[0]).is_absolute() ? f[0] : (base / f[0]).string();
        p.distance = f[1];
        p.tolerance = f.size() > 2 ? f[2] : "";
        p.output = f.size() > 3 && !f[3].empty() ? f[3] : fs::path(f[0]).stem().string() + "-offset.ply";
        if (p.output.find('/') != std::string::npos || p.output[0] == '.' || !is_mesh_extension(fs::path(p.output).extension()))
            throw InputError(ExitCode::usage, where + "output name '" + p.output +
                                                  "' must be a plain file name ending in .stl, .obj, .ply or .off");
        if (const auto [it, fresh] = output_line.emplace(p.output, number); !fresh)
            throw InputError(ExitCode::usage, where + "output " + p.output + " repeats line " + std::to_string(it->second) +
                                                  "; give the part an output name");
        parts.push_back(p);
    }
    if (parts.empty()) throw InputError(ExitCode::input_corrupt, "manifest " + name + " lists no parts");
    return parts;
}

std::vector<Part> read_manifest(const std::string& path)
{
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw InputError(ExitCode::input_missing, "manifest " + path + " not found");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(ExitCode::input_missing, "cannot read manifest " + path);
    return parse_manifest(read_all(path), fs::path(path).parent_path().string(), path);
}

int run(const Options& o)
{
    const std::vector<Part> all = read_manifest(o.manifest);
    std::error_code ec;
    fs::create_directories(fs::path(o.out_dir) / ".batch", ec);
    if (ec || access(o.out_dir.c_str(), W_OK) != 0)
        throw InputError(ExitCode::output_path, "cannot write to the output folder " + o.out_dir);
    if (o.jobs < 1) throw InputError(ExitCode::usage, "--jobs must be at least 1");
    if (o.part_timeout < 0 || o.part_memory < 0)
        throw InputError(ExitCode::usage, "--part-timeout and --part-memory must not be negative");

    std::vector<size_t> mine;
    for (size_t i = 0; i < all.size(); ++i)
        if (int(i % size_t(o.shards)) == o.shard) mine.push_back(i);
    std::vector<std::string> keys(all.size()), summary(all.size());
    std::vector<char> ok(all.size(), 0);
    std::vector<size_t> queue;
    size_t resumed = 0;
    for (size_t i : mine) {
        keys[i] = part_key(all[i], o);
        const Files f = files_of(all[i], o);
        if (o.resume && fs::exists(f.output, ec) && fs::exists(f.summary, ec)) {
            std::string s = read_all(f.summary);
            while (!s.empty() && s.back() == '\n') s.pop_back();
            const auto j = nlohmann::json::parse(s, nullptr, false);
            if (j.is_object() && j.value("key", "") == keys[i] && j.value("status", "") == "ok") {
                summary[i] = s, ok[i] = 1, ++resumed;
                if (!o.quiet) std::printf("%s\n", s.c_str()), std::fflush(stdout);
                continue;
            }
        }
        queue.push_back(i);
    }
    std::reverse(queue.begin(), queue.end()); // pop_back takes them in manifest order

    const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
    const int threads = o.threads > 0 ? o.threads : std::max(1, cores / o.jobs);
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, nullptr), sigaction(SIGTERM, &sa, nullptr);

    auto offset_args = [&](const Part& p, const Files& f) {
        std::vector<std::string> a = {o.self, "offset", p.input, f.output, "--distance", p.distance,
                                      "--stats", f.stats, "--quiet", "--threads", std::to_string(threads)};
        if (!p.tolerance.empty()) a.insert(a.end(), {"--tolerance", p.tolerance});
        if (o.render) a.insert(a.end(), {"--render", f.render});
        return a;
    };
    auto eval_args = [&](const Part& p, const Files& f) {
        std::vector<std::string> a = {o.self, "eval", p.input, f.output, "--distance", p.distance, "--json",
                                      "--threads", std::to_string(threads)};
        if (!p.tolerance.empty()) a.insert(a.end(), {"--tolerance", p.tolerance});
        return a;
    };
    std::vector<Running> running;
    auto start = [&](size_t i, Stage stage, std::chrono::steady_clock::time_point t0) {
        const Files f = files_of(all[i], o);
        pid_t pid;
        if (stage == Stage::offset) {
            remove_stale_temporaries(f.output), remove_stale_temporaries(f.stats);
            if (o.render) remove_stale_temporaries(f.render);
            fs::remove(f.summary, ec), fs::remove(f.eval, ec);
            pid = spawn(offset_args(all[i], f), f.log, f.log, o.part_memory);
        } else {
            pid = spawn(eval_args(all[i], f), f.eval + ".part", f.log + ".eval", o.part_memory);
        }
        running.push_back({i, pid, stage, t0});
    };
    auto finish = [&](const Running& r, int status) {
        const size_t i = r.part;
        const Part& p = all[i];
        const Files f = files_of(p, o);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
        const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        if (code == 0 && r.stage == Stage::offset && o.eval) {
            start(i, Stage::eval, r.start);
            return;
        }
        std::string reason;
        if (r.timed_out) {
            char buf[64];
            std::snprintf(buf, sizeof buf, "time limit of %g s exceeded", o.part_timeout);
            reason = buf;
        }
        else if (WIFSIGNALED(status))
            reason = std::string("crashed (signal ") + std::to_string(WTERMSIG(status)) + ", " + strsignal(WTERMSIG(status)) + ")";
        else if (code != 0) {
            reason = last_error_line(r.stage == Stage::offset ? f.log : f.log + ".eval");
            if (o.part_memory > 0 && reason.find("bad_alloc") != std::string::npos)
                reason = "memory limit of " + std::to_string(int(o.part_memory)) + " MiB exceeded";
            if (reason.empty()) reason = "exited with code " + std::to_string(code);
            if (r.stage == Stage::eval) reason = "eval: " + reason;
        }
        const bool good = reason.empty();
        std::string stats = fs::exists(f.stats, ec) && good ? read_all(f.stats) : "";
        std::string eval;
        if (r.stage == Stage::eval && good) {
            eval = read_all(f.eval + ".part");
            while (!eval.empty() && (eval.back() == '\n' || eval.back() == ' ')) eval.pop_back();
            fs::rename(f.eval + ".part", f.eval, ec);
        }
        fs::remove(f.eval + ".part", ec);
        nlohmann::ordered_json js = {{"line", p.line}, {"input", p.input}, {"distance", p.distance},
                                     {"tolerance", p.tolerance}, {"output", p.output}, {"status", good ? "ok" : "failed"},
                                     {"exit_code", code}, {"reason", reason}, {"key", keys[i]}};
        if (good) js["triangles"] = (long long)json_number(stats, "triangles");
        js["seconds"] = s;
        if (!eval.empty()) js["eval"] = nlohmann::ordered_json::parse(eval, nullptr, false);
        summary[i] = js.dump(), ok[i] = good;
        write_text_atomic(f.summary, summary[i] + "\n");
        if (!o.quiet) std::printf("%s\n", summary[i].c_str()), std::fflush(stdout);
    };

    while (!queue.empty() || !running.empty()) {
        if (g_signal) {
            for (const Running& r : running) kill(-r.pid, SIGKILL);
            for (const Running& r : running) waitpid(r.pid, nullptr, 0);
            std::fprintf(stderr, "meshoffset: batch interrupted (signal %d); --resume continues it\n", int(g_signal));
            return 128 + g_signal;
        }
        while (int(running.size()) < o.jobs && !queue.empty()) {
            const size_t i = queue.back();
            queue.pop_back();
            start(i, Stage::offset, std::chrono::steady_clock::now());
        }
        int status = 0;
        for (pid_t pid; (pid = waitpid(-1, &status, WNOHANG)) > 0;) {
            auto it = std::find_if(running.begin(), running.end(), [&](const Running& r) { return r.pid == pid; });
            if (it == running.end()) continue;
            const Running r = *it;
            running.erase(it);
            finish(r, status);
        }
        const auto now = std::chrono::steady_clock::now();
        for (Running& r : running)
            if (o.part_timeout > 0 && !r.timed_out && std::chrono::duration<double>(now - r.start).count() > o.part_timeout) {
                r.timed_out = true;
                kill(-r.pid, SIGKILL);
            }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }

    std::string lines;
    size_t failed = 0;
    for (size_t i : mine) lines += summary[i] + "\n", failed += !ok[i];
    const std::string name = o.shards > 1 ? "summary." + std::to_string(o.shard) + "-of-" + std::to_string(o.shards) + ".jsonl"
                                          : "summary.jsonl";
    write_text_atomic((fs::path(o.out_dir) / name).string(), lines);
    if (!o.quiet) {
        std::fprintf(stderr, "\n%-6s %-32s %-7s %9s %10s  %s\n", "line", "output", "status", "seconds", "triangles", "reason");
        for (size_t i : mine) {
            const std::string& s = summary[i];
            std::fprintf(stderr, "%-6d %-32s %-7s %9.2f %10lld  %s\n", all[i].line, all[i].output.c_str(),
                         ok[i] ? "ok" : "FAILED", json_number(s, "seconds"), (long long)json_number(s, "triangles"),
                         ok[i] ? "" : nlohmann::json::parse(s).value("reason", "").c_str());
        }
        std::fprintf(stderr, "%zu parts: %zu ok (%zu resumed), %zu failed; summary in %s\n", mine.size(),
                     mine.size() - failed, resumed, failed, (fs::path(o.out_dir) / name).c_str());
    }
    return failed ? int(ExitCode::some_failed) : 0;
}

} // namespace meshoffset::batch
