// meshoffset: positive offsets of closed triangle meshes (interior ball pivoting).
// The only place that catches errors, prints one line and picks the exit code.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "cli_options.h"
#include "error.h"
#include "load_mesh.h"
#include "shapes.h"
#include "validate_mesh.h"
#include "vk_context.h"
#include "write_mesh.h"

using namespace meshoffset;

namespace {

struct Args {
    std::string input, output, distance, tolerance, stats;
    double resolution = 0;
    int threads = 0;
    uint64_t seed = 1;
    bool json = false, force = false, no_prefilter = false, quiet = false, keep_defective = false;
    std::string shape;
};

void print_warning(const std::string& msg) { std::fprintf(stderr, "meshoffset: warning: %s\n", msg.c_str()); }

int run_info(const Args& a)
{
    LoadResult in = load_mesh(a.input);
    if (a.json) {
        std::string j = report_json(in.report);
        j.pop_back();
        j += ", \"welded_vertices\": " + std::to_string(in.welded_vertices) +
             ", \"dropped_faces\": " + std::to_string(in.dropped_faces) +
             ", \"flipped\": " + (in.flipped ? "true" : "false") + "}";
        std::printf("%s\n", j.c_str());
    } else {
        std::printf("file:                  %s\n%s", a.input.c_str(), format_report(in.report).c_str());
        if (in.welded_vertices) std::printf("welded vertices:       %zu\n", in.welded_vertices);
        if (in.dropped_faces) std::printf("dropped faces:         %zu (collapsed after welding)\n", in.dropped_faces);
        if (in.flipped) std::printf("orientation:           was inverted; reported after flipping outward\n");
    }
    return 0;
}

int run_offset(const Args& a)
{
    const auto dist_arg = cli::parse_distance(a.distance, "--distance");
    LoadResult in = load_mesh(a.input);
    require_closed_manifold(in.report);
    if (in.flipped) print_warning("input was inverted (negative volume); flipped it outward");
    const double diag = in.report.box.diagonal();
    const double d = cli::resolve_distance(dist_arg, diag, a.force, "--distance");
    if (!a.tolerance.empty()) cli::resolve_distance(cli::parse_distance(a.tolerance, "--tolerance"), diag, false, "--tolerance");
    check_output_path(a.output, a.input);
    (void)d;
    throw InputError(ExitCode::internal, "the offset pipeline is not implemented yet; input and options are valid");
}

int run_shape(const Args& a)
{
    check_output_path(a.output, "");
    write_mesh(shapes::by_name(a.shape), a.output);
    return 0;
}

int run_device(const Args& a)
{
    const auto probe = render::probe_vulkan();
    if (!probe.ok) throw InputError(ExitCode::internal, "Vulkan: " + probe.error);
    if (a.json)
        std::printf("{\"name\": \"%s\", \"type\": \"%s\", \"api\": \"%s\", \"gpu\": %s}\n", probe.device.name.c_str(),
                    probe.device.type.c_str(), probe.device.api_version.c_str(), probe.device.is_gpu ? "true" : "false");
    else
        std::printf("%s (%s, Vulkan %s)\n", probe.device.name.c_str(), probe.device.type.c_str(),
                    probe.device.api_version.c_str());
    return 0;
}

} // namespace

int main(int argc, char** argv)
{
    CLI::App app{"meshoffset: the positive offset of a closed triangle mesh at distance d, with sharp concave\n"
                 "creases kept. Samples the offset sheets, trims them exactly, and triangulates the cloud by\n"
                 "rolling a ball inside the offset solid (interior ball pivoting).",
                 "meshoffset"};
    app.footer(cli::kExitCodes);
    app.require_subcommand(1);
    Args a;

    auto* info = app.add_subcommand("info", "Print the validation report of a mesh (.stl .obj .ply .off)");
    info->add_option("IN", a.input, "input mesh")->required();
    info->add_flag("--json", a.json, "print JSON instead of text");

    auto* off = app.add_subcommand("offset", "Offset a closed mesh outward by a distance");
    off->add_option("IN", a.input, "input mesh: closed, 2-manifold (.stl .obj .ply .off)")->required();
    off->add_option("OUT", a.output, "output mesh; the extension picks the format")->required();
    off->add_option("-d,--distance", a.distance, "offset distance, absolute or as a percentage of the bbox diagonal (\"2%\")")
        ->required();
    off->add_option("-t,--tolerance", a.tolerance, "accuracy promise (Hausdorff to the true offset), absolute or \"0.1%\"; "
                                                   "default 0.1% of the bbox diagonal");
    off->add_option("--resolution", a.resolution, "point spacing r in world units (overrides the one from the tolerance)");
    off->add_option("--threads", a.threads, "worker threads (default: all cores); output does not depend on it");
    off->add_option("--seed", a.seed, "seed of the randomised stages; same seed, same output");
    off->add_option("--stats", a.stats, "write per-stage statistics as JSON to this file");
    off->add_flag("--no-prefilter", a.no_prefilter, "skip the Vulkan surfel prefilter; trim every point exactly");
    off->add_flag("--force", a.force, "accept a distance larger than 10x the bbox diagonal");
    off->add_flag("-q,--quiet", a.quiet, "no progress lines");
    off->add_flag("--keep-defective", a.keep_defective, "write the result even if it fails the watertight checks");

    auto* shape = app.add_subcommand("shape", "Write one of the built-in test shapes");
    std::string shape_names;
    for (const auto& n : shapes::names()) shape_names += (shape_names.empty() ? "" : ", ") + n;
    shape->add_option("NAME", a.shape, "one of: " + shape_names)->required();
    shape->add_option("OUT", a.output, "output mesh")->required();

    auto* device = app.add_subcommand("device", "Print the Vulkan device the prefilter and renders use");
    device->add_flag("--json", a.json, "print JSON");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::cout << app.help();
        return 0;
    } catch (const CLI::CallForAllHelp&) {
        std::cout << app.help("", CLI::AppFormatMode::All);
        return 0;
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "meshoffset: %s (see meshoffset --help)\n", e.what());
        return int(ExitCode::usage);
    }

    try {
        if (info->parsed()) return run_info(a);
        if (off->parsed()) return run_offset(a);
        if (shape->parsed()) return run_shape(a);
        if (device->parsed()) return run_device(a);
    } catch (const InputError& e) {
        std::fprintf(stderr, "meshoffset: %s\n", e.what());
        return int(e.code());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "meshoffset: internal error: %s\n", e.what());
        return int(ExitCode::internal);
    }
    return int(ExitCode::usage);
}
