// The plain data of the DRE sweep (riccati/dre_types.hpp): the paper's tracking weights, their
// validation (linalg/definiteness.hpp) and the names of subsystems and methods.
#include <vpflip/linalg/definiteness.hpp>
#include <vpflip/riccati/dre_types.hpp>

#include <string>

namespace vpflip {

TrackingWeights TrackingWeights::translation_paper() {
  // Section 6-1: Q_t = 10000 I, R_t = 0.1 I, F_t = I.
  TrackingWeights w;
  w.Q = 10000.0 * Mat3::Identity();
  w.R = 0.1 * Mat3::Identity();
  w.F = Mat3::Identity();
  return w;
}

TrackingWeights TrackingWeights::attitude_paper() {
  // Section 6-1: Q_o = 1000 I, R_o = 0.1 I, F_o = I.
  TrackingWeights w;
  w.Q = 1000.0 * Mat3::Identity();
  w.R = 0.1 * Mat3::Identity();
  w.F = Mat3::Identity();
  return w;
}

void TrackingWeights::validate(const char* which) const {
  // Q and R symmetric positive definite, F symmetric positive semi-definite (F = 0 allowed).
  const std::string w(which);
  require_symmetric_definite<3>((w + ".Q").c_str(), Q, Definiteness::kPositiveDefinite);
  require_symmetric_definite<3>((w + ".R").c_str(), R, Definiteness::kPositiveDefinite);
  require_symmetric_definite<3>((w + ".F").c_str(), F, Definiteness::kPositiveSemidefinite);
}

const char* to_string(DreSubsystem s) {
  switch (s) {
    case DreSubsystem::kTranslation: return "translation";
    case DreSubsystem::kAttitude: return "attitude";
    case DreSubsystem::kCustom: return "custom";
  }
  return "unknown";
}

const char* to_string(DreMethod m) {
  switch (m) {
    case DreMethod::kCvodesBdf: return "cvodes_bdf";
    case DreMethod::kRk4: return "rk4";
  }
  return "unknown";
}

}  // namespace vpflip
