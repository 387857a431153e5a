// Where tests find data outside the repository.
#ifndef ARIADNE_TESTS_TEST_PATHS_H_
#define ARIADNE_TESTS_TEST_PATHS_H_

#include <cstdlib>
#include <filesystem>
#include <string>

namespace ariadne::testing {

// ../shared (maps, reference fixtures); the ARIADNE_SHARED_DIR environment
// variable overrides the folder chosen at configure time.
inline std::filesystem::path SharedDir() {
  const char* env = std::getenv("ARIADNE_SHARED_DIR");
  return env != nullptr ? env : ARIADNE_SHARED_DIR;
}

inline std::filesystem::path ReferenceDir() { return SharedDir() / "fixtures" / "reference"; }

// models/default.ariadne of this checkout.
inline std::string ShippedModelPath() { return ARIADNE_SHIPPED_MODEL; }

// Folder of the built executables (ariadne-explore, ariadne-mapgen).
inline std::filesystem::path BinDir() { return ARIADNE_BIN_DIR; }

}  // namespace ariadne::testing

#endif  // ARIADNE_TESTS_TEST_PATHS_H_
