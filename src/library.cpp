// What only the shared library holds (src/CMakeLists.txt, mdem_shared): the version it was
// built as, for a program that links it.
#include "mdem/version.hpp"

#include <string>

namespace mdem {

const char *library_version() {
    static const std::string text = std::string(version) + " (" + git_hash + ")";
    return text.c_str();
}

} // namespace mdem
