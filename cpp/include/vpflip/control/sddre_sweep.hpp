#pragma once
/// @file control/sddre_sweep.hpp
/// The SDDRE tracker built from its backward sweeps (section 5): both Riccati sweeps of
/// eqs. 48-51 along the reference, then the tracker that holds them. Part of vpflip::core (the
/// sweeps integrate with CVODES); the tracker itself (control/sddre_tracker.hpp) needs only Eigen.

#include <vpflip/control/sddre_tracker.hpp>
#include <vpflip/params.hpp>
#include <vpflip/reference.hpp>

namespace vpflip::control {

/// Runs both backward sweeps (translation and attitude, eqs. 48-51) along `reference` with
/// config's weights and sweep options and returns the tracker holding them.
/// Throws InvalidArgument / SolverError as riccati_sweep does.
SddreTracker sweep_sddre_tracker(const QuadrotorParams& params, const ReferenceTrajectory& reference,
                                 const SddreTrackerConfig& config = {});

}  // namespace vpflip::control
