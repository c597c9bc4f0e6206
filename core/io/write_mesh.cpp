#include "io/write_mesh.h"

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include "error.h"
#include "io/load_mesh.h"

namespace meshoffset {
namespace {

namespace fs = std::filesystem;

struct DoubleTraits : OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;
    using Normal = OpenMesh::Vec3d;
};
using OmMesh = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;

void silence_openmesh()
{
    // OpenMesh prints complaints on its own streams; we report through exceptions.
    static const bool once = [] {
        omerr().disable();
        omout().disable();
        omlog().disable();
        return true;
    }();
    (void)once;
}

// Digits that make a double survive a text round trip.
constexpr std::streamsize kTextPrecision = 17;

//! A sibling of \p path that keeps its extension (OpenMesh picks the writer by extension).
std::string temporary_sibling(const std::string& path)
{
    static std::atomic<unsigned> counter{0};
    const fs::path p(path);
    std::string name = ".";
    name += p.stem().string();
    name += ".tmp" + std::to_string(getpid()) + "-" + std::to_string(counter++);
    name += p.extension().string();
    return (p.parent_path() / name).string();
}

void commit(const std::string& tmp, const std::string& path)
{
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw InputError(ExitCode::output_path, "cannot write " + path + ": rename failed");
    }
}

} // namespace

void check_output_path(const std::string& path, const std::string& input, const std::string& allowed_ext)
{
    if (path.empty()) throw InputError(ExitCode::output_path, "output path is empty");
    const std::string ext = file_extension(path);
    if (allowed_ext.empty() ? !is_mesh_extension(ext) : ext != allowed_ext)
        throw InputError(ExitCode::output_path,
                         "output " + path + " must end in " +
                             (allowed_ext.empty() ? std::string(".stl .obj .ply or .off") : "." + allowed_ext));
    std::error_code ec;
    if (!input.empty() && fs::exists(path, ec) && fs::equivalent(path, input, ec))
        throw InputError(ExitCode::output_path, "output " + path + " is the input file; refusing to overwrite it");
    if (!input.empty() && fs::weakly_canonical(path, ec) == fs::weakly_canonical(input, ec))
        throw InputError(ExitCode::output_path, "output " + path + " is the input file; refusing to overwrite it");
    if (fs::is_directory(path, ec)) throw InputError(ExitCode::output_path, "output " + path + " is a directory");
    fs::path dir = fs::path(path).parent_path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir, ec)) throw InputError(ExitCode::output_path, "output folder does not exist: " + dir.string());
    if (access(dir.c_str(), W_OK) != 0) throw InputError(ExitCode::output_path, "output folder is not writable: " + dir.string());
}

void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options)
{
    const std::string ext = file_extension(path);
    if (!is_mesh_extension(ext)) throw InputError(ExitCode::output_path, "unknown output format: " + path);
    silence_openmesh();
    OmMesh om;
    std::vector<OmMesh::VertexHandle> vh;
    vh.reserve(mesh.positions.size());
    for (const auto& p : mesh.positions) vh.push_back(om.add_vertex({p.x, p.y, p.z}));
    for (const auto& t : mesh.triangles) {
        auto f = om.add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
        if (!f.is_valid()) {
            // Only a defective mesh (written on request) gets here: keep its face on its own
            // vertices rather than lose it, as OpenMesh's own reader does.
            om.add_face(om.add_vertex(om.point(vh[t[0]])), om.add_vertex(om.point(vh[t[1]])),
                        om.add_vertex(om.point(vh[t[2]])));
        }
    }
    OpenMesh::IO::Options opt;
    if (options.binary && (ext == "stl" || ext == "ply")) opt += OpenMesh::IO::Options::Binary;
    const std::string tmp = temporary_sibling(path);
    bool ok = false;
    try {
        ok = OpenMesh::IO::write_mesh(om, tmp, opt, kTextPrecision);
    } catch (const std::exception&) {
        ok = false;
    }
    std::error_code ec;
    if (!ok) {
        fs::remove(tmp, ec);
        throw InputError(ExitCode::output_path, "cannot write " + path);
    }
    commit(tmp, path);
}

void write_bytes_atomic(const std::string& path, const void* data, size_t size)
{
    const std::string tmp = temporary_sibling(path);
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (out) out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
        if (!out) {
            std::error_code ec;
            fs::remove(tmp, ec);
            throw InputError(ExitCode::output_path, "cannot write " + path);
        }
    }
    commit(tmp, path);
}

void write_text_atomic(const std::string& path, const std::string& text)
{
    write_bytes_atomic(path, text.data(), text.size());
}

} // namespace meshoffset
