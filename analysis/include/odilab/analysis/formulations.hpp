#pragma once

/// @file
/// All constraint formulations: each turns a ConstraintState into a RowBound hdd >= hdd_min.

#include "odilab/analysis/adaptive_odi_formulation.hpp"
#include "odilab/analysis/constraint_row.hpp"
#include "odilab/analysis/exponential_cbf_formulation.hpp"
#include "odilab/analysis/velocity_damper_formulation.hpp"
#include "odilab/analysis/velocity_odi_formulation.hpp"
#include "odilab/analysis/viability_formulation.hpp"
