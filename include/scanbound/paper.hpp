#pragma once
// The paper reproduced (docs/paper.md): every quantitative claim of "Scanning Strategy of
// Deviation-Boundary Prediction Based on Probe Dynamics" next to the model's value, computed by the
// same library calls the CLI makes, with a verdict and the reason where they differ; and the paper's
// simulation figures 4a-d, 5a-b, 6a-b, 7a-b and 10 drawn with the built-in probes.
#include <string>
#include <vector>

#include "scanbound/plot.hpp"

namespace scanbound::paper {

enum class Verdict {
  agrees,       ///< the model gives the paper's value within its printed precision
  close,        ///< within a graph read-off / a few per cent; the reason says how far
  differs,      ///< the model gives another value; the reason says why (or that it is unexplained)
  paper_fault,  ///< the paper contradicts itself (units, constants); the reason shows the contradiction
};
[[nodiscard]] const char* to_string(Verdict v);

struct Claim {
  std::string id;             ///< stable key, e.g. "resonance-l2mm"
  std::string where;          ///< "Sec. III-A, Fig. 5b"
  std::string claim;          ///< what the paper states
  double paper_value = 0;     ///< in `unit`
  std::string paper_text;     ///< the value as printed ("0.32 m/s", "< 0.08 µm")
  std::string unit;           ///< display unit of paper_value and model_value ("m/s", "µm", "Hz")
  double model_value = 0;     ///< the model's value in `unit`
  double model_si = 0;        ///< the same in SI (what the CLI's --json reports at json_pointer)
  std::string how;            ///< the library call that computes it
  std::string cli;            ///< the equivalent CLI arguments ("" if none); run with --json
  std::string json_pointer;   ///< where the SI value is in that JSON (RFC 6901), "" if none
  Verdict verdict = Verdict::agrees;
  std::string reason;         ///< why it agrees / differs
};

/// Computes every claim (a few seconds: it simulates the accelerated scans and the arc strategies).
[[nodiscard]] std::vector<Claim> paper_claims();

struct PaperFigure {
  std::string id;             ///< "fig4a": the file name stem
  std::string caption;        ///< states the numbers the figure shows
  plot::Figure figure;
};
[[nodiscard]] std::vector<PaperFigure> paper_figures();

struct PaperOptions {
  bool keep_scripts = false;  ///< keep DIR/figNN.gp and .dat
};
struct PaperOutput {
  std::vector<Claim> claims;
  std::vector<std::string> files;  ///< written, index.html last
};
/// Writes DIR/figNN.svg for every figure and DIR/index.html (self-contained: figures inline, no
/// external resources) with the claims table. DIR must exist or be creatable (InputError otherwise).
[[nodiscard]] PaperOutput write_paper(const std::string& dir, const PaperOptions& opt = {});

/// The HTML page (used by write_paper; exposed for tests).
[[nodiscard]] std::string paper_index_html(const std::vector<Claim>& claims, const std::vector<PaperFigure>& figures,
                             const std::vector<std::string>& inline_svgs);

/// HTML escaping of text.
[[nodiscard]] std::string html_escape(const std::string& s);

}  // namespace scanbound::paper
