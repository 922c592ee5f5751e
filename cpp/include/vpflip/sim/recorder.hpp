#pragma once
/// @file sim/recorder.hpp
/// The sink of the standard runs: every record goes into the metrics, and into the log unless
/// the run keeps metrics only (SimConfig::record_log).

#include <vpflip/sim/config.hpp>
#include <vpflip/sim/log.hpp>
#include <vpflip/sim/metrics.hpp>
#include <vpflip/sim/step_record.hpp>

namespace vpflip::sim {

class Recorder {
 public:
  /// @param target the position final errors are measured from [m]
  /// @param mask the optional fields the run has (the reference of a tracking controller, the
  /// outputs of a plant with effects, a sensed state)
  Recorder(const SimConfig& cfg, const Vec3& target, FieldMask mask)
      : log_(cfg.record_log ? SimLog(cfg.steps() + 1, mask) : SimLog()),
        keep_log_(cfg.record_log),
        metrics_(target, mask, cfg.maneuver_axis) {}

  void record(const StepRecord& rec) {
    if (keep_log_) log_.append(rec);
    metrics_.add(rec);
  }

  SimLog& log() { return log_; }
  RunMetrics metrics() const { return metrics_.result(); }

 private:
  SimLog log_;
  bool keep_log_;
  MetricsAccumulator metrics_;
};

}  // namespace vpflip::sim
