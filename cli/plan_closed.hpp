#pragma once
// `plan` for closed profiles (roundness, cli/plan_closed.cpp): plan.cpp dispatches here when --surface is
// a closed profile (roundness:... or a CSV with a theta column), and `roundness` shares --filter's parser.
#include <memory>
#include <optional>
#include <string>

#include "command.hpp"

namespace scanbound::cli {

struct PlanClosedOptions {
  std::string max_speed = "1000rpm";  // --max-speed: the machine's fastest rotation
  std::string acceleration;           // --acceleration: run-up from rest (angular, or tangential at the radius)
  std::string filter = "none";        // --filter: Gaussian cutoff [UPR] or none
  CLI::App* command = nullptr;        // plan's subcommand (to refuse options that do not apply)
};

// Adds plan's options for closed profiles to its subcommand.
std::shared_ptr<PlanClosedOptions> add_plan_closed_options(CLI::App& plan);
// True when `plan --surface SPEC` is a closed profile.
bool plan_surface_is_closed(const std::string& surface);
// plan for a closed profile: the fastest rotation speed whose RONt error stays within --tolerance.
void run_plan_closed(GlobalOptions& g, const PlanClosedOptions& o, const std::string& surface, const std::string& tolerance);
// --filter's value: 15, 50, 150 or 500 (UPR, "50upr" too), or none.
std::optional<int> roundness_filter_option(const std::string& text, const std::string& option = "--filter");

}  // namespace scanbound::cli
