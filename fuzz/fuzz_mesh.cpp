// libFuzzer target for one mesh reader (MESHOFFSET_FUZZ_FORMAT: "stl", "obj", "ply" or "off"):
// the bytes go through what load_mesh does with a file (parse, weld, validate). A clean
// InputError is the expected answer to garbage; a crash, a hang, a sanitizer report, an
// allocation beyond libFuzzer's -malloc_limit_mb, or a mesh that breaks its invariants is a finding.

#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "error.h"
#include "io/read_formats.h"
#include "io/load_mesh.h"
#include "input/validate_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    using namespace meshoffset;
    try {
        Mesh m = parse_mesh(std::string_view(reinterpret_cast<const char*>(data), size), MESHOFFSET_FUZZ_FORMAT, "fuzz");
        for (const auto& t : m.triangles)
            for (const uint32_t v : t)
                if (v >= m.positions.size()) std::abort(); // the reader promised valid indices
        for (const auto& p : m.positions)
            for (int k = 0; k < 3; ++k)
                if (!(std::abs(p[k]) <= kMaxCoordinate)) std::abort(); // and finite, bounded coordinates
        weld_exact(m);
        if (!m.triangles.empty()) validate_mesh(m);
    } catch (const InputError&) {
    }
    return 0;
}
