// libFuzzer target for the batch manifest (CSV) parser.

#include <cstdint>
#include <string_view>

#include "batch.h"
#include "error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    try {
        meshoffset::batch::parse_manifest(std::string_view(reinterpret_cast<const char*>(data), size), "/parts", "fuzz");
    } catch (const meshoffset::InputError&) {
    }
    return 0;
}
