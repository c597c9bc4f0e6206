#pragma once
// Helpers shared by the tests: a temporary folder, running the CLI, listing files.

#include <string>
#include <vector>

#include "types/mesh.h"

namespace meshoffset::test {

//! A fresh folder under the system temp dir, removed with everything in it on destruction.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    std::string path(const std::string& name) const { return dir_ + "/" + name; }
    const std::string& dir() const { return dir_; }
    //! Names of the files in the folder, sorted (hidden temporaries included).
    std::vector<std::string> files() const;

private:
    std::string dir_;
};

struct CliRun {
    int exit_code = -1;
    std::string out, err;
};

//! Run the meshoffset executable with \p args (shell-quoted here), capturing both streams.
CliRun run_cli(const std::string& args);

void write_file(const std::string& path, const std::string& bytes);

//! The triangles of \p a and \p b in one mesh, b's vertices after a's (nothing welded).
Mesh joined(const Mesh& a, const Mesh& b);
std::string read_file(const std::string& path);

} // namespace meshoffset::test
