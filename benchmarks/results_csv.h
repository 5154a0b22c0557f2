#pragma once
// The benchmarks' CSV files, in benchmarks/results/ (made if missing).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

// The rows of `path` whose first column (the element count) is below
// `min_count`: benchmarks that add larger rows to a study keep the
// smaller ones of an earlier run.
inline std::vector<std::string> rows_below(const std::string& path, double min_count) {
  std::vector<std::string> kept;
  std::ifstream old(path);
  std::string line;
  std::getline(old, line);  // header
  while (std::getline(old, line))
    if (std::atof(line.c_str()) < min_count) kept.push_back(line);
  return kept;
}

// benchmarks/results/name opened for writing, its header line written, then
// (min_count > 0) the rows of the file already there below min_count.
inline std::ofstream results_csv(const std::string& name, const char* header, double min_count = 0) {
  std::filesystem::create_directories("benchmarks/results");
  const std::string path = "benchmarks/results/" + name;
  const std::vector<std::string> kept = min_count > 0 ? rows_below(path, min_count) : std::vector<std::string>{};
  std::ofstream csv(path);
  csv << header << "\n";
  for (const std::string& row : kept) csv << row << "\n";
  return csv;
}
