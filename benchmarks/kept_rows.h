#pragma once
// Benchmarks that add larger rows to a study keep the smaller ones of an
// earlier run: the rows of `path` whose first column (the element count)
// is below `min_count`.
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

inline std::vector<std::string> rows_below(const std::string& path, double min_count) {
  std::vector<std::string> kept;
  std::ifstream old(path);
  std::string line;
  std::getline(old, line);  // header
  while (std::getline(old, line))
    if (std::atof(line.c_str()) < min_count) kept.push_back(line);
  return kept;
}
