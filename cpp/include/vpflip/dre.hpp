#pragma once
/// @file dre.hpp
/// Umbrella header of the backward sweep of the SDDRE tracking controller (paper section 5,
/// eqs. 48-51): riccati/dre.hpp, with riccati/dre_types.hpp and riccati/gain_schedule.hpp.

#include <vpflip/riccati/dre.hpp>
