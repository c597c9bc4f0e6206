// Bad input -> one line on stderr, a distinct documented exit code, the input untouched, and
// no output (or temporary) file left behind.

#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "error.h"
#include "shapes.h"
#include "support/test_util.h"
#include "io/load_mesh.h"
#include "io/write_mesh.h"

using namespace meshoffset;

namespace {

int lines(const std::string& s)
{
    int n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

class CliBadInput : public ::testing::Test {
protected:
    void SetUp() override
    {
        write_mesh(shapes::cube(), dir.path("cube.off"));
        // An open sheet bounds no solid (a cube missing a face would: its hole is closed).
        test::write_file(dir.path("open.off"), "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
        test::write_file(dir.path("nonmanifold.off"),
                         "OFF\n5 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 -1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n3 0 2 3\n");
        test::write_file(dir.path("nan.off"), "OFF\n4 4 0\n0 0 0\n1 0 0\nnan 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n");
        test::write_file(dir.path("empty.stl"), "");
        test::write_file(dir.path("corrupt.off"), "OFF\n8 12 0\n0 0 0\n1 zero 0\n");
        test::write_file(dir.path("model.xyz"), "0 0 0\n");
        // A binary STL with a NaN corner: binary files carry NaN where text parsers give up.
        std::string stl(84 + 50, '\0');
        const uint32_t one = 1;
        std::memcpy(&stl[80], &one, 4);
        const float v[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, std::numeric_limits<float>::quiet_NaN(), 1, 0};
        std::memcpy(&stl[84], v, sizeof v);
        test::write_file(dir.path("nan.stl"), stl);
        before = dir.files();
        cube_bytes = test::read_file(dir.path("cube.off"));
    }

    void expect_failure(const std::string& args, ExitCode code)
    {
        SCOPED_TRACE(args);
        const test::CliRun r = test::run_cli(args);
        EXPECT_EQ(r.exit_code, int(code)) << r.err;
        EXPECT_EQ(lines(r.err), 1) << r.err;
        EXPECT_EQ(r.err.rfind("meshoffset: ", 0), 0u) << r.err;
        EXPECT_EQ(dir.files(), before) << "a file was created or removed";
        EXPECT_EQ(test::read_file(dir.path("cube.off")), cube_bytes) << "the input changed";
    }

    std::string p(const std::string& name) { return dir.path(name); }

    test::TempDir dir;
    std::vector<std::string> before;
    std::string cube_bytes;
};

TEST_F(CliBadInput, EachCaseHasItsExitCode)
{
    const std::string out = " " + p("out.off");
    expect_failure("offset " + p("missing.off") + out + " -d 0.1", ExitCode::input_missing);
    expect_failure("offset " + p("empty.stl") + out + " -d 0.1", ExitCode::input_corrupt);
    expect_failure("offset " + p("corrupt.off") + out + " -d 0.1", ExitCode::input_corrupt);
    expect_failure("offset " + p("model.xyz") + out + " -d 0.1", ExitCode::input_corrupt);
    expect_failure("offset " + p("nan.stl") + out + " -d 0.1", ExitCode::input_nonfinite);
    expect_failure("offset " + p("open.off") + out + " -d 0.1", ExitCode::input_topology);
    expect_failure("offset " + p("nonmanifold.off") + out + " -d 0.1", ExitCode::input_topology);
    expect_failure("offset " + p("cube.off") + out + " -d 0", ExitCode::bad_distance);
    expect_failure("offset " + p("cube.off") + out + " -d -1", ExitCode::bad_distance);
    expect_failure("offset " + p("cube.off") + out + " -d nan", ExitCode::bad_distance);
    expect_failure("offset " + p("cube.off") + out + " -d inf", ExitCode::bad_distance);
    expect_failure("offset " + p("cube.off") + out + " -d 0.1x", ExitCode::bad_distance);
    expect_failure("offset " + p("cube.off") + out + " -d 100", ExitCode::bad_distance);
    expect_failure("offset " + p("cube.off") + out + " -d 0.1 -t 0", ExitCode::bad_distance);
    expect_failure("offset " + p("cube.off") + " " + p("cube.off") + " -d 0.1", ExitCode::output_path);
    expect_failure("offset " + p("cube.off") + " " + p("nodir/out.off") + " -d 0.1", ExitCode::output_path);
    expect_failure("offset " + p("cube.off") + " " + p("out.png") + " -d 0.1", ExitCode::output_path);
    expect_failure("offset " + p("cube.off") + out, ExitCode::usage);
    expect_failure("offset " + p("cube.off") + out + " -d 0.1 --render " + p("o.png") + " --view sideways", ExitCode::usage);
    expect_failure("render " + p("cube.off") + " " + p("o.png") + " --size 0x5", ExitCode::usage);
    expect_failure("offset " + p("cube.off") + out + " -d 0.1 --render " + p("o.jpg"), ExitCode::output_path);
    expect_failure("frobnicate", ExitCode::usage);
}

TEST_F(CliBadInput, EveryInputErrorNamesTheFile)
{
    // In a batch the one line is all the user sees: which file it was is part of it. A sheet
    // with no inside and a mesh whose every face is degenerate are found after reading.
    test::write_file(p("degenerate.off"), "OFF\n4 2 0\n0 0 0\n1 0 0\n2 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n");
    before = dir.files();
    for (const std::string name : {"missing.off", "empty.stl", "corrupt.off", "nan.stl", "open.off", "nonmanifold.off", "degenerate.off"}) {
        const test::CliRun r = test::run_cli("offset " + p(name) + " " + p("out.off") + " -d 0.1");
        EXPECT_NE(r.exit_code, 0) << name;
        EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
        EXPECT_EQ(lines(r.err), 1) << r.err;
    }
    EXPECT_EQ(dir.files(), before);
}

TEST_F(CliBadInput, NanInTextIsReported)
{
    // Text readers may reject "nan" as unparsable or read it as NaN; either way the user is told.
    const test::CliRun r = test::run_cli("offset " + p("nan.off") + " " + p("out.off") + " -d 0.1");
    EXPECT_TRUE(r.exit_code == int(ExitCode::input_nonfinite) || r.exit_code == int(ExitCode::input_corrupt)) << r.err;
    EXPECT_EQ(lines(r.err), 1);
}

TEST_F(CliBadInput, AnOffsetThatMissesItsToleranceIsNotWritten)
{
    // A spacing far too coarse for the tolerance, which three repair rounds cannot make up for.
    const std::string args = "offset " + p("cube.off") + " " + p("out.ply") + " -d 0.1 -t 1e-5 --resolution 0.05";
    expect_failure(args, ExitCode::defective_result);
    const test::CliRun r = test::run_cli(args);
    EXPECT_NE(r.err.find("misses its tolerance"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("deviation"), std::string::npos) << r.err;
    const test::CliRun kept = test::run_cli(args + " --keep-defective");
    EXPECT_EQ(kept.exit_code, int(ExitCode::defective_result)) << kept.err;
    EXPECT_TRUE(std::filesystem::exists(p("out.ply")));
    std::filesystem::remove(p("out.ply"));
    const test::CliRun unchecked = test::run_cli(args + " --no-check");
    EXPECT_EQ(unchecked.exit_code, 0) << unchecked.err;
    EXPECT_NE(unchecked.err.find("not checked"), std::string::npos) << unchecked.err;
}

TEST(Cli, HelpListsSubcommandsAndExitCodes)
{
    const test::CliRun r = test::run_cli("--help");
    EXPECT_EQ(r.exit_code, 0);
    for (const char* word : {"info", "offset", "Exit codes", "input is open"})
        EXPECT_NE(r.out.find(word), std::string::npos) << word;
    const test::CliRun o = test::run_cli("offset --help");
    for (const char* word : {"--distance", "--tolerance", "--seed", "--stats", "--no-prefilter", "--threads", "--no-check"})
        EXPECT_NE(o.out.find(word), std::string::npos) << word;
}

TEST(Cli, InfoReportsTheTestShapes)
{
    test::TempDir dir;
    for (const std::string name : {"torus", "box-with-cavity"}) {
        ASSERT_EQ(test::run_cli("shape " + name + " " + dir.path(name + ".ply")).exit_code, 0);
        const test::CliRun r = test::run_cli("info --json " + dir.path(name + ".ply"));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_TRUE(j.at("closed_manifold").get<bool>()) << r.out;
        EXPECT_EQ(j.at(name == "torus" ? "genus" : "components").get<int>(), name == "torus" ? 1 : 2) << r.out;
    }
}

TEST(Cli, InfoOnTheBundledSample)
{
    const test::CliRun r = test::run_cli(std::string("info ") + MESHOFFSET_SOURCE_DIR + "/samples/part.off");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("closed manifold:       yes"), std::string::npos) << r.out;
}

} // namespace

namespace {

TEST(Cli, EvalReportsAnOutputTurnedInsideOutAsWritten)
{
    // The reader turns an inverted closed input outward (and says so); eval measures the
    // output as it was written, so an inside-out offset is reported inside out.
    test::TempDir dir;
    ASSERT_EQ(test::run_cli("shape cube " + dir.path("cube.off")).exit_code, 0);
    const test::CliRun off = test::run_cli("offset -q " + dir.path("cube.off") + " " + dir.path("out.ply") + " -d 0.1");
    ASSERT_EQ(off.exit_code, 0) << off.err;
    const LoadResult good = load_mesh(dir.path("out.ply"));
    write_mesh(reversed(good.mesh), dir.path("inverted.ply"));
    for (const std::string name : {"out.ply", "inverted.ply"}) {
        const test::CliRun r = test::run_cli("eval --json " + dir.path("cube.off") + " " + dir.path(name) + " -d 0.1");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_EQ(nlohmann::json::parse(r.out).at("outward").get<bool>(), name == "out.ply") << name << " " << r.out;
    }
}

} // namespace
