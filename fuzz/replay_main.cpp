// A driver for the fuzz targets without libFuzzer (the normal and sanitizer builds): runs the target
// on every file of the corpus folders given, then on deterministic mutants of each (bytes flipped,
// inserted, deleted; truncations; seeded), so `make test` runs a short smoke of every target.
// `make fuzz` links the same targets with libFuzzer instead (clang, fuzz/README.md).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

void run(const std::string& s) { LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()); }

std::string mutate(std::string s, std::mt19937_64& rng) {
  static const char alphabet[] = "0123456789.,;:=+-eE umsHzkgNrad/^*_#\n\r\t\"'[]{}xzt";
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int k = 0; k < edits; ++k) {
    const std::size_t pos = s.empty() ? 0 : rng() % (s.size() + 1);
    const char c = (rng() % 8 == 0) ? static_cast<char>(rng() % 256) : alphabet[rng() % (sizeof alphabet - 1)];
    switch (rng() % 5) {
      case 0: if (pos < s.size()) s[pos] = c; break;
      case 1: s.insert(s.begin() + static_cast<std::ptrdiff_t>(pos), c); break;
      case 2: if (pos < s.size()) s.erase(pos, 1 + rng() % 3); break;
      case 3: s.resize(pos); break;
      case 4: if (!s.empty()) s.insert(pos, s.substr(rng() % s.size(), 1 + rng() % 8)); break;
    }
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<std::string> inputs;
  for (int i = 1; i < argc; ++i) {
    std::vector<fs::path> files;
    if (fs::is_directory(argv[i]))
      for (const auto& e : fs::directory_iterator(argv[i])) files.push_back(e.path());
    else
      files.push_back(argv[i]);
    for (const auto& f : files) {
      std::ifstream in(f, std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      inputs.push_back(ss.str());
    }
  }
  std::mt19937_64 rng(20261216);
  std::size_t runs = 0;
  for (const auto& s : inputs) {
    run(s);
    ++runs;
    for (int m = 0; m < 300; ++m, ++runs) run(mutate(s, rng));
  }
  std::printf("%zu inputs, %zu runs, no defect\n", inputs.size(), runs);
  return inputs.empty() ? 1 : 0;
}
