// meshoffset batch: bad parts are recorded and skipped, a killed batch resumes to the same
// files, and shards add up to the whole.

#include <chrono>
#include <filesystem>
#include <regex>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include "support/test_util.h"

using namespace meshoffset::test;
namespace fs = std::filesystem;

namespace {

//! The summary line of the part written to \p output (null when there is none).
nlohmann::json summary_line(const std::string& summary_jsonl, const std::string& output)
{
    std::istringstream in(summary_jsonl);
    for (std::string line; std::getline(in, line);) {
        const auto j = nlohmann::json::parse(line);
        if (j.value("output", "") == output) return j;
    }
    return nullptr;
}

//! A summary line without the field that measures time.
nlohmann::json timeless(nlohmann::json line)
{
    if (line.is_object()) line.erase("seconds");
    return line;
}

void write_parts(const TempDir& dir)
{
    for (const char* shape : {"cube", "l-block", "staircase"})
        ASSERT_EQ(run_cli(std::string("shape ") + shape + " " + dir.path(std::string(shape) + ".off")).exit_code, 0);
}

TEST(Batch, BadPartsAreRecordedAndTheRestSucceed)
{
    TempDir dir;
    write_parts(dir);
    write_file(dir.path("corrupt.off"), "OFF\n8 12 0\n0 0 0\n1 0");
    write_file(dir.path("open.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    // The slow part: the bundled part at a 50x finer tolerance takes far longer than the limit.
    write_file(dir.path("m.csv"), "input, distance, tolerance, output\n"
                                  "cube.off, 5%\n"
                                  "l-block.off, 0.1, , l.stl\n"
                                  "# a comment\n"
                                  "missing.off, 5%\n"
                                  "corrupt.off, 5%\n"
                                  "open.off, 5%\n"
                                  "cube.off, 0, , zero.ply\n" +
                                      std::string(MESHOFFSET_SOURCE_DIR) + "/samples/part.off, 2%, 0.002%, slow.ply\n");
    const CliRun r = run_cli("batch " + dir.path("m.csv") + " --out-dir " + dir.path("out") + " --part-timeout 8");
    EXPECT_EQ(r.exit_code, 10) << r.err;
    const std::string s = read_file(dir.path("out/summary.jsonl"));
    EXPECT_EQ(summary_line(s, "cube-offset.ply").value("status", ""), "ok") << s;
    EXPECT_EQ(summary_line(s, "l.stl").value("status", ""), "ok") << s;
    EXPECT_TRUE(fs::file_size(dir.path("out/cube-offset.ply")) > 0);
    EXPECT_TRUE(fs::file_size(dir.path("out/l.stl")) > 0);
    EXPECT_NE(summary_line(s, "missing-offset.ply").value("reason", "").find("not found"), std::string::npos) << s;
    EXPECT_EQ(summary_line(s, "corrupt-offset.ply").value("exit_code", 0), 4) << s;
    EXPECT_NE(summary_line(s, "open-offset.ply").value("reason", "").find("bounds no solid"), std::string::npos) << s;
    EXPECT_EQ(summary_line(s, "zero.ply").value("exit_code", 0), 7) << s;
    EXPECT_NE(summary_line(s, "slow.ply").value("reason", "").find("time limit of 8 s exceeded"), std::string::npos) << s;
    for (const char* failed : {"missing-offset.ply", "corrupt-offset.ply", "open-offset.ply", "zero.ply", "slow.ply"})
        EXPECT_FALSE(fs::exists(dir.path(std::string("out/") + failed))) << failed;
    // Nothing half-written is left behind, the killed slow part's temporaries included.
    for (const auto& e : fs::directory_iterator(dir.path("out")))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(Batch, ManifestErrorsNameTheLine)
{
    TempDir dir;
    write_file(dir.path("m.csv"), "a.off, 1\nb/a.off, 2\n");
    const CliRun r = run_cli("batch " + dir.path("m.csv") + " --out-dir " + dir.path("out"));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;
    EXPECT_EQ(run_cli("batch " + dir.path("m.csv") + " --out-dir " + dir.path("out") + " --shard 3/3").exit_code, 2);
}

TEST(Batch, KilledBatchResumesToTheCleanRunsFilesAndShardsAddUp)
{
    TempDir dir;
    write_parts(dir);
    write_file(dir.path("m.csv"), "cube.off, 5%\nl-block.off, 5%\nstaircase.off, 4%\n");
    ASSERT_EQ(run_cli("batch " + dir.path("m.csv") + " --out-dir " + dir.path("clean") + " --eval").exit_code, 0);
    const std::string clean = read_file(dir.path("clean/summary.jsonl"));

    // Kill -9 the batch as soon as its first part is done, then resume.
    const std::string out = dir.path("resumed");
    std::vector<std::string> args = {MESHOFFSET_CLI, "batch", dir.path("m.csv"), "--out-dir", out, "--eval", "--quiet"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid;
    ASSERT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
    const auto t0 = std::chrono::steady_clock::now();
    while (!fs::exists(out + "/.batch/cube-offset.ply.json") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    EXPECT_FALSE(fs::exists(out + "/summary.jsonl")) << "the batch finished before it was killed";
    const CliRun resumed = run_cli("batch " + dir.path("m.csv") + " --out-dir " + out + " --eval --resume");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_NE(resumed.err.find("(1 resumed)"), std::string::npos) << resumed.err;
    const std::string again = read_file(out + "/summary.jsonl");

    for (int shard = 0; shard < 3; ++shard)
        ASSERT_EQ(run_cli("batch " + dir.path("m.csv") + " --out-dir " + dir.path("sharded") + " --eval --shard " +
                          std::to_string(shard) + "/3")
                      .exit_code,
                  0);
    std::string sharded;
    for (int shard = 0; shard < 3; ++shard) sharded += read_file(dir.path("sharded/summary." + std::to_string(shard) + "-of-3.jsonl"));

    for (const char* name : {"cube-offset.ply", "l-block-offset.ply", "staircase-offset.ply"}) {
        const std::string want = read_file(dir.path(std::string("clean/") + name));
        ASSERT_FALSE(want.empty()) << name;
        EXPECT_EQ(read_file(out + "/" + name), want) << name;
        EXPECT_EQ(read_file(dir.path(std::string("sharded/") + name)), want) << name;
        const nlohmann::json line = timeless(summary_line(clean, name));
        EXPECT_TRUE(line.contains("eval") && line["eval"].contains("hausdorff")) << line;
        EXPECT_EQ(timeless(summary_line(again, name)), line);
        EXPECT_EQ(timeless(summary_line(sharded, name)), line);
    }
    std::vector<std::string> a, b;
    for (const auto& e : fs::directory_iterator(dir.path("clean"))) a.push_back(e.path().filename().string());
    for (const auto& e : fs::directory_iterator(out)) b.push_back(e.path().filename().string());
    std::sort(a.begin(), a.end()), std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b);
}

} // namespace
