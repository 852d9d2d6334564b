#pragma once
// The whole numerical library, scanbound::core (docs/library.md). The figure layer
// (scanbound::plot: plot.hpp, report.hpp, paper.hpp) is included separately.
#include "scanbound/deviation.hpp"
#include "scanbound/error.hpp"
#include "scanbound/filter.hpp"
#include "scanbound/identify.hpp"
#include "scanbound/io.hpp"
#include "scanbound/motion.hpp"
#include "scanbound/plan.hpp"
#include "scanbound/probe.hpp"
#include "scanbound/simulate.hpp"
#include "scanbound/spectrum.hpp"
#include "scanbound/surface.hpp"
#include "scanbound/units.hpp"
#include "scanbound/version.hpp"
