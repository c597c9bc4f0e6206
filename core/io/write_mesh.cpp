#include "io/write_mesh.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <glm/geometric.hpp>

#include "error.h"
#include "io/load_mesh.h"

namespace meshoffset {
namespace {

namespace fs = std::filesystem;

void put(std::string& out, const char* fmt, double a, double b, double c)
{
    char buf[96];
    out.append(buf, size_t(std::snprintf(buf, sizeof buf, fmt, a, b, c)));
}

template <typename T> void put_binary(std::string& out, T v)
{
    if constexpr (std::endian::native == std::endian::big) {
        char b[sizeof v];
        std::memcpy(b, &v, sizeof v);
        std::reverse(b, b + sizeof v);
        out.append(b, sizeof v);
    } else {
        out.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
}

//! The file's bytes. Text formats and PLY carry doubles (17 significant digits round-trip);
//! binary STL can hold only floats. Faces are written as they are, shared or not: a defective
//! mesh written on request keeps its topology.
std::string encode(const Mesh& m, const std::string& ext, bool binary)
{
    std::string out;
    const char* xyz = "%.17g %.17g %.17g";
    if (ext == "off" || ext == "obj") {
        if (ext == "off") out += "OFF\n" + std::to_string(m.positions.size()) + " " + std::to_string(m.triangles.size()) + " 0\n";
        for (const auto& p : m.positions) {
            if (ext == "obj") out += "v ";
            put(out, xyz, p.x, p.y, p.z);
            out += '\n';
        }
        for (const auto& t : m.triangles)
            out += ext == "off" ? "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n"
                                : "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " + std::to_string(t[2] + 1) + "\n";
        return out;
    }
    if (ext == "ply") {
        out = std::string("ply\nformat ") + (binary ? "binary_little_endian" : "ascii") +
              " 1.0\ncomment meshoffset\nelement vertex " + std::to_string(m.positions.size()) +
              "\nproperty double x\nproperty double y\nproperty double z\nelement face " + std::to_string(m.triangles.size()) +
              "\nproperty list uchar uint vertex_indices\nend_header\n";
        if (binary && std::endian::native == std::endian::little) {
            // The arrays' bytes as they lie (a face: its count byte, then three indices), into
            // a buffer sized once: 0.8 M appends of a few bytes each took 4-7 ms for the golf-ball
            // stand-in's offset.
            static_assert(sizeof(glm::dvec3) == 24 && sizeof(m.triangles[0]) == 12);
            const size_t head = out.size();
            out.resize(head + 24 * m.positions.size() + 13 * m.triangles.size());
            char* at = out.data() + head;
            if (!m.positions.empty()) std::memcpy(at, m.positions.data(), 24 * m.positions.size());
            at += 24 * m.positions.size();
            for (const auto& t : m.triangles) *at = 3, std::memcpy(at + 1, t.data(), 12), at += 13;
            return out;
        }
        for (const auto& p : m.positions) {
            if (binary) {
                put_binary(out, p.x), put_binary(out, p.y), put_binary(out, p.z);
            } else {
                put(out, xyz, p.x, p.y, p.z);
                out += '\n';
            }
        }
        for (const auto& t : m.triangles) {
            if (binary) {
                put_binary(out, uint8_t(3)), put_binary(out, t[0]), put_binary(out, t[1]), put_binary(out, t[2]);
            } else {
                out += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
            }
        }
        return out;
    }
    // STL: every triangle with its facet normal and its own three corners.
    auto normal = [&](const std::array<uint32_t, 3>& t) {
        const glm::dvec3 n = glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
        const double l = glm::length(n);
        return l > 0 ? n / l : glm::dvec3(0);
    };
    if (binary) {
        const std::string header = "binary STL, meshoffset"; // never "solid ...": that is ASCII STL's start
        out = header + std::string(80 - header.size(), ' ');
        put_binary(out, uint32_t(m.triangles.size()));
        for (const auto& t : m.triangles) {
            const glm::dvec3 n = normal(t);
            put_binary(out, float(n.x)), put_binary(out, float(n.y)), put_binary(out, float(n.z));
            for (const uint32_t v : t)
                put_binary(out, float(m.positions[v].x)), put_binary(out, float(m.positions[v].y)), put_binary(out, float(m.positions[v].z));
            put_binary(out, uint16_t(0));
        }
        return out;
    }
    out = "solid meshoffset\n";
    for (const auto& t : m.triangles) {
        const glm::dvec3 n = normal(t);
        put(out, "facet normal %.9g %.9g %.9g\n  outer loop\n", n.x, n.y, n.z);
        for (const uint32_t v : t) put(out, "    vertex %.17g %.17g %.17g\n", m.positions[v].x, m.positions[v].y, m.positions[v].z);
        out += "  endloop\nendfacet\n";
    }
    return out + "endsolid meshoffset\n";
}

//! A hidden sibling of \p path in the same folder (so that the rename is atomic).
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
    const std::string bytes = encode(mesh, ext, options.binary);
    write_bytes_atomic(path, bytes.data(), bytes.size());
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
