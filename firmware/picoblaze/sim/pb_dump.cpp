// pretouch_pb_dump FILE... : assembles the files (concatenated in order, include
// files first) and prints the program as opbasm's .mem file does ("@00000000" then
// 1024 five-digit hex words), so the two assemblers can be compared with diff.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "picoblaze.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: pretouch_pb_dump FILE.psm... (files: at least one KCPSM3 source)\n");
    return 2;
  }
  try {
    const auto p = pretouch::picoblaze::assemble_files(std::vector<std::string>(argv + 1, argv + argc));
    std::printf("@00000000\n");
    for (uint32_t w : p.words) std::printf("%05X\n", w);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pretouch_pb_dump: %s\n", e.what());
    return 1;
  }
  return 0;
}
