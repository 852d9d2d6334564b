#pragma once
// Subcommand registration. Each cli/<name>.cpp defines a static CommandRegistration whose setup
// function adds its subcommand to the app; main.cpp knows none of them by name.
//
// Exit codes: 0 success; 1 unexpected internal failure; 2 invalid input (bad option value, bad file,
// unknown option: the message names parameter, value and rule); 3 the analysis ran but its status
// is not ok (infeasible plan, no model identified): the result is still printed.
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "scanbound/probe.hpp"

namespace scanbound::cli {

inline constexpr int exit_ok = 0;
inline constexpr int exit_internal = 1;
inline constexpr int exit_input = 2;
inline constexpr int exit_status = 3;

struct GlobalOptions {
  std::string probe = "paper-table1";  // --probe NAME|FILE.toml
  bool json = false;                   // --json
  std::string output;                  // -o FILE (series as CSV, or a probe/plan file)
  std::string plot;                    // --plot FILE.svg|png|pdf
  bool keep_plot_script = false;       // --keep-plot-script
  unsigned threads = 0;                // --threads N: threads of sweeps and plans [1]; 0 = hardware concurrency
  int exit_code = exit_ok;             // set by a command whose status is not ok
  std::string command_line;            // the command as typed (recorded by `report`)

  Probe load_probe() const;
};

using CommandSetup = std::function<void(CLI::App& app, GlobalOptions& global)>;

struct CommandRegistration {
  // order: position in --help (lower first).
  CommandRegistration(int order, CommandSetup setup);
};

// Prints a JSON object on stdout (one line-terminated document), after check_json_finite.
void print_json(const nlohmann::json& j);
// print_json(j) with j[key] set to [element(0), ..., element(count - 1)], the same text to the byte,
// the elements converted and dumped on `threads` threads (0 = hardware) for a large array. j is an
// object; key names a top-level member (replaced if present).
void print_json_with_array(nlohmann::json j, const std::string& key, std::size_t count,
                           const std::function<nlohmann::json(std::size_t)>& element, unsigned threads);
// NonFiniteResult for a number in j that is not finite, named by its key path ("points[3].form_deviation_m").
void check_json_finite(const nlohmann::json& j);

// Adds an option that takes a quantity with units; the value is parsed (and checked) when the
// command runs via parse_quantity, so the message names the option.
// Example: double v = quantity(opt_text, Quantity::velocity, "--velocity");

}  // namespace scanbound::cli
