#pragma once
// Mesh -> STL, OBJ, PLY or OFF bytes (doubles wherever the format allows), atomically: a temporary file in the target folder is
// written completely and then renamed over the target, so a failure never leaves a partial file.

#include <string>

#include "types/mesh.h"

namespace meshoffset {

struct WriteOptions {
    bool binary = true; // STL and PLY only; OBJ and OFF are always text
};

//! Throws InputError(output_path) unless \p path has a known mesh extension, its folder exists
//! and is writable, and it is not the same file as \p input (may be empty).
void check_output_path(const std::string& path, const std::string& input, const std::string& allowed_ext = "");

//! Write \p mesh to \p path atomically; the extension picks the format (stl, obj, ply, off).
//! \throw InputError(output_path) when the file cannot be written; nothing is left behind.
void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options = {});

//! Write \p text to \p path atomically (temporary in the same folder, then rename).
void write_text_atomic(const std::string& path, const std::string& text);
//! Write bytes to \p path atomically.
void write_bytes_atomic(const std::string& path, const void* data, size_t size);

} // namespace meshoffset
