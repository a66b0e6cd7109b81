#pragma once
// A path for a test's scratch file: under $PRETOUCH_TEST_TMP (set by ctest to the test
// build folder), else /tmp.
#include <cstdlib>
#include <string>

inline std::string temp_path(const char* name) {
  const char* dir = std::getenv("PRETOUCH_TEST_TMP");
  return std::string(dir ? dir : "/tmp") + "/" + name;
}
