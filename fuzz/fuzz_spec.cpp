// Fuzz target: surface and motion specs ("sine:amplitude=40um,spacing=2mm", "trapezoid:..."). A
// spec that names a file (a path, plan:/log: tables, .csv/.x3p) is left out: the target reads no
// files, and CSV content has its own target.
#include "fuzz_target.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/surface.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace scanbound;
  const std::string text = fuzz::text_of(data, size);
  for (const char* file_like : {"/", ".csv", ".CSV", ".x3p", ".X3P", "plan:", "log:", "table:"})
    if (text.find(file_like) != std::string::npos) return 0;
  if (text.find('.') != std::string::npos && text.find(':') == std::string::npos && text.find('=') == std::string::npos)
    return 0;  // a bare name with a dot is read as a file name
  fuzz::expect_only_input_errors([&] {
    const Surface s = parse_surface_spec(text);
    (void)s.height(s.start());
    (void)s.description();
  });
  fuzz::expect_only_input_errors([&] {
    const Motion m = parse_motion_spec(text, 0.01);
    (void)m.position(0.001);
    (void)m.description();
  });
  return 0;
}
