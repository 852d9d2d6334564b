// scanbound convert IN OUT: profiles between CSV and X3P (docs/x3p.md). CSV -> X3P writes a profile
// (PRF); X3P -> CSV takes the profile (PRF) or a row/column of a surface (SUR); X3P -> X3P re-writes a
// profile, its missing points kept as missing.
#include <filesystem>

#include "common.hpp"
#include "scanbound/gaps.hpp"
#include "scanbound/surface.hpp"
#include "scanbound/x3p.hpp"

namespace scanbound::cli {
namespace {

struct ConvertOptions {
  std::string in, out, probing_system;
  ProfileFileFlags profile;
};

// A CSV of scanbound's simulation (`simulate -o`) names its columns z_true or z_indicated: its data is
// Software's; anything else is taken as measured by a contacting probe (--probing-system overrides).
std::string convert_probing_system(const ConvertOptions& o, const CsvTable& t) {
  if (!o.probing_system.empty()) return o.probing_system;
  return t.has("z_true") || t.has("z_indicated") ? "Software" : "Contacting";
}

void convert_csv_to_x3p(const ConvertOptions& o) {
  if (!o.profile.row.empty() || !o.profile.column.empty() || !o.profile.fill_gaps.empty() || !o.profile.max_gap.empty())
    throw InputError(!o.profile.row.empty() ? "--row" : !o.profile.column.empty() ? "--column" : "--fill-gaps",
                     o.in, "applies to an X3P input only: a CSV holds one profile without missing points");
  const CsvTable t = read_csv(o.in);
  const Surface s = with_option("IN", [&] { return load_surface_csv(o.in); });
  const SampledProfile& p = *s.sampled();
  X3PWriteOptions w;
  w.probing_system = convert_probing_system(o, t);
  w.comment = "converted by scanbound from " + std::filesystem::path(o.in).filename().string();
  const std::string bytes = with_fields({{"X3PWriteOptions.probing_system", "--probing-system"}, {"profile x", "IN x"}},
                                        [&] { return format_x3p_profile(p.x, p.z, w); });
  write_file_atomic(o.out, bytes);
  fmt::print("converted {} ({} points, {}) to {} (X3P profile, ProbingSystem {})\n", o.in, p.x.size(),
             format_quantity(s.length(), Quantity::length), o.out, w.probing_system);
}

void convert_x3p_to_csv(const ConvertOptions& o) {
  if (!o.probing_system.empty())
    throw InputError("--probing-system", o.probing_system, "applies to an X3P output only");
  const Surface s = load_surface_option(o.in, o.profile, "IN");
  const SampledProfile& p = *s.sampled();
  write_series_csv(o.out, {"x_m", "z_m"}, {&p.x, &p.z});
  fmt::print("converted {} to {} ({} points, {})\n", s.description(), o.out, p.x.size(),
             format_quantity(s.length(), Quantity::length));
}

// X3P -> X3P: the selected profile with its missing points as they were (trimmed at the ends only if
// --fill-gaps asks for interior bridging too: then the CSV path's handling applies).
void convert_x3p_to_x3p(const ConvertOptions& o) {
  const X3PReadOptions opt = x3p_read_options(o.profile);
  const X3PFile f = with_option("IN", [&] { return read_x3p(o.in); });
  const FieldFlags flags = {{"X3PProfileSelection.row", "--row", o.profile.row},
                            {"X3PProfileSelection.column", "--column", o.profile.column},
                            {"GapOptions.fill", "--fill-gaps"},
                            {"GapOptions.max_gap_m", "--max-gap", o.profile.max_gap},
                            {"X3PWriteOptions.probing_system", "--probing-system"}};
  X3PProfile p = with_fields(flags, [&] { return x3p_profile(f, opt.selection, o.in); });
  if (opt.gaps.fill != GapFill::none) {
    GapResult g = with_fields(flags, [&] { return close_gaps(p.x, p.z, opt.gaps, o.in); });
    p.x = std::move(g.x);
    p.z = std::move(g.z);
  }
  X3PWriteOptions w;
  w.probing_system = !o.probing_system.empty() ? o.probing_system
                     : f.probing_system.empty() ? std::string("Contacting") : f.probing_system;
  w.comment = "converted by scanbound from " + p.description;
  const std::string bytes = with_fields(flags, [&] { return format_x3p_profile(p.x, p.z, w); });
  write_file_atomic(o.out, bytes);
  fmt::print("converted {} to {} (X3P profile, {} points)\n", p.description, o.out, p.x.size());
}

void run_convert(const ConvertOptions& o) {
  const bool in_x3p = o.in.ends_with(".x3p"), out_x3p = o.out.ends_with(".x3p");
  if (!in_x3p && !o.in.ends_with(".csv"))
    throw InputError("IN", o.in, "has an unsupported extension: use .csv or .x3p");
  check_output_path(o.out, "OUT", {".csv", ".x3p"});
  if (std::filesystem::weakly_canonical(o.in) == std::filesystem::weakly_canonical(o.out))
    throw InputError("OUT", o.out, "is the input file: give another output file");
  if (!in_x3p && !out_x3p) throw InputError("OUT", o.out, "is a CSV like IN: convert between CSV and X3P");
  if (!in_x3p) convert_csv_to_x3p(o);
  else if (out_x3p) convert_x3p_to_x3p(o);
  else convert_x3p_to_csv(o);
}

const CommandRegistration reg_convert(85, [](CLI::App& app, GlobalOptions&) {
  auto o = std::make_shared<ConvertOptions>();
  auto* sub = app.add_subcommand("convert", "Convert a profile between CSV (x_mm,z_um ...) and X3P (ISO 25178-72)");
  sub->add_option("IN", o->in, "Input: FILE.csv (a profile) or FILE.x3p (a profile, or a surface with --row/--column)")
      ->required();
  sub->add_option("OUT", o->out, "Output: FILE.x3p or FILE.csv (x_m,z_m)")->required();
  add_profile_file_flags(sub, o->profile);
  sub->add_option("--probing-system", o->probing_system,
                  "X3P output: ProbingSystem Type, Software | Contacting | NonContacting (default: Software for "
                  "scanbound's own CSV output, else Contacting; an X3P input's own)");
  sub->callback([o] { run_convert(*o); });
});

}  // namespace
}  // namespace scanbound::cli
