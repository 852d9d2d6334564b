// scanbound paper -o DIR: the paper's simulation figures and every quantitative claim against the
// model (src/paper.cpp), as DIR/index.html plus DIR/figNN.svg.
#include "common.hpp"
#include "scanbound/paper.hpp"
#include "scanbound/plot.hpp"

namespace scanbound::cli {
namespace {

const CommandRegistration reg_paper(90, [](CLI::App& app, GlobalOptions& g) {
  auto* sub = app.add_subcommand(
      "paper", "Reproduce the paper: figures 4a-d, 5a-b, 6a-b, 7a-b, 10 and a table of every claim (-o DIR)");
  sub->callback([&g, &app] {
    // The figures use the paper's own probes (Table 1, Eq. 10, the prototype): a --probe would be ignored.
    if (app.get_option("--probe")->count() > 0)
      throw InputError("--probe", g.probe,
                       "is not used by paper: its figures and claims use the paper's own probes (paper-table1, "
                       "paper-eq10, paper-prototype); leave --probe out, or run the other commands with it");
    if (g.output.empty())
      throw InputError("-o", "(missing)", "is required: give the folder to write index.html and the figures into");
    const auto out = paper::write_paper(g.output, {g.keep_plot_script});
    if (g.json) {
      nlohmann::json j;
      j["index"] = out.files.back();
      j["files"] = out.files;
      j["claims"] = nlohmann::json::array();
      for (const auto& c : out.claims)
        j["claims"].push_back({{"id", c.id},
                               {"where", c.where},
                               {"claim", c.claim},
                               {"paper_value", json_number(c.paper_value)},
                               {"unit", c.unit},
                               {"model_value", json_number(c.model_value)},
                               {"model_si", json_number(c.model_si)},
                               {"verdict", paper::to_string(c.verdict)},
                               {"reason", c.reason},
                               {"cli", c.cli},
                               {"json_pointer", c.json_pointer}});
      print_json(j);
      return;
    }
    fmt::print("the paper reproduced: {} claims, {} files in {}\n", out.claims.size(), out.files.size(), g.output);
    for (const auto& c : out.claims)
      fmt::print("  {:<28} paper {:<22} model {:>10.4g} {:<5} {}\n", c.id, c.paper_text, c.model_value, c.unit,
                 paper::to_string(c.verdict));
    fmt::print("open {}\n", out.files.back());
  });
});

}  // namespace
}  // namespace scanbound::cli
