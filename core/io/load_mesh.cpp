#include "io/load_mesh.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "error.h"
#include "index/fibonacci_hash.h"
#include "io/read_formats.h"

namespace meshoffset {

std::string file_extension(const std::string& path)
{
    std::string ext = std::filesystem::path(path).extension().string();
    if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

bool is_mesh_extension(const std::string& ext)
{
    return ext == "stl" || ext == "obj" || ext == "ply" || ext == "off";
}

size_t weld_exact(Mesh& mesh, size_t* dropped_faces)
{
    // Each vertex's representative: the lowest index at the same position (-0 as +0; a NaN
    // coordinate makes a vertex its own), through a table of positions by open addressing.
    // A sort of the indices by position did the same in 23 ms of the golf stand-in's 40 ms
    // of reading.
    const size_t n = mesh.positions.size();
    std::vector<uint32_t> rep(n);
    size_t cap = 16;
    while (cap < 2 * n) cap *= 2;
    std::vector<uint32_t> slot(cap, kNone);
    const size_t mask = cap - 1;
    const int shift = 64 - std::countr_zero(cap);
    auto bits = [](double x) { return std::bit_cast<uint64_t>(x + 0.0); };
    for (uint32_t v = 0; v < n; ++v) {
        const glm::dvec3& p = mesh.positions[v];
        rep[v] = v;
        if (std::isnan(p.x) || std::isnan(p.y) || std::isnan(p.z)) continue;
        // The coordinates folded into one key by two odd multipliers, then the tables' rule.
        const uint64_t key = ((bits(p.x) * 0xC2B2AE3D27D4EB4Full) ^ bits(p.y)) * 0x165667B19E3779F9ull ^ bits(p.z);
        for (size_t s = fibonacci_slot(key, shift);; s = (s + 1) & mask) {
            if (slot[s] == kNone) {
                slot[s] = v;
                break;
            }
            if (mesh.positions[slot[s]] == p) {
                rep[v] = slot[s];
                break;
            }
        }
    }
    std::vector<std::array<uint32_t, 3>> tris;
    tris.reserve(mesh.triangles.size());
    size_t dropped = 0;
    for (auto t : mesh.triangles) {
        for (auto& v : t) v = rep[v];
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
            ++dropped;
            continue;
        }
        tris.push_back(t);
    }
    // Compact in first-use order so the numbering follows the file.
    std::vector<uint32_t> remap(n, kNone);
    std::vector<glm::dvec3> pos;
    size_t merged = 0;
    for (size_t v = 0; v < n; ++v) merged += rep[v] != v;
    for (auto& t : tris)
        for (auto& v : t) {
            if (remap[v] == kNone) {
                remap[v] = static_cast<uint32_t>(pos.size());
                pos.push_back(mesh.positions[v]);
            }
            v = remap[v];
        }
    mesh.positions = std::move(pos);
    mesh.triangles = std::move(tris);
    if (dropped_faces) *dropped_faces = dropped;
    return merged;
}

LoadResult load_mesh(const std::string& path)
{
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(ExitCode::input_missing, "input file not found: " + path);
    if (fs::is_directory(path, ec)) throw InputError(ExitCode::input_missing, "input is a directory: " + path);
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw InputError(ExitCode::input_missing, "cannot open input file: " + path);
    }
    const std::string ext = file_extension(path);
    if (!is_mesh_extension(ext))
        throw InputError(ExitCode::input_corrupt,
                         "unknown mesh format '." + ext + "' of " + path + " (supported: .stl .obj .ply .off)");
    if (fs::file_size(path, ec) == 0) throw InputError(ExitCode::input_corrupt, "input file is empty: " + path);

    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        if (in.bad()) throw InputError(ExitCode::input_missing, "cannot read input file: " + path);
    }
    LoadResult res = prepare_mesh(parse_mesh(bytes, ext, path), path);
    if (ext == "stl") res.welded_vertices = 0; // STL shares no corners: welding them is reading it, not a repair
    return res;
}

LoadResult prepare_mesh(Mesh mesh, const std::string& name)
{
    LoadResult res;
    res.mesh = std::move(mesh);
    // STL lists every corner of every triangle, and other writers split vertices along seams:
    // welding by exact position lets validation see the real topology.
    res.welded_vertices = weld_exact(res.mesh, &res.dropped_faces);
    if (res.mesh.triangles.empty()) throw InputError(ExitCode::input_corrupt, "all faces of " + name + " are degenerate");
    res.report = validate_mesh(res.mesh);
    const MeshReport& r = res.report;
    if (r.nonfinite_vertices == 0 && r.closed() && r.manifold() && r.oriented() && r.signed_volume < 0) {
        res.mesh = reversed(std::move(res.mesh));
        res.flipped = true;
        res.report = validate_mesh(res.mesh);
    }
    return res;
}

} // namespace meshoffset
