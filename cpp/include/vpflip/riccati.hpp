#pragma once
/// @file riccati.hpp
/// Umbrella header of the Riccati solvers: the per-step CARE of eqs. 26-27
/// (riccati/care.hpp). The backward DRE sweep of section 5 is in dre.hpp (riccati/dre.hpp).

#include <vpflip/riccati/care.hpp>
