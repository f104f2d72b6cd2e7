// The twin of one stored experiment (see experiment.hpp).
#include "rigtwin/twin/experiment.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "rigtwin/twin/error.hpp"
#include "rigtwin/twin/vibration.hpp"

namespace rigtwin::twin {

ExperimentTwin twin_experiment(db::Connection& conn, const TwinContext& ctx, std::int64_t experiment_id,
                               const TwinOptions& o, const TwinProgress& progress) {
  ExperimentTwin t;
  try {
    t.experiment = db::get_experiment(conn, experiment_id);
  } catch (const InputError& e) {
    if (e.where() != "experiment") throw;
    throw TwinError(Subject::experiment,
                    fmt::format("experiment {} not found (see `rigtwin experiment list`)", experiment_id));
  }
  const auto powder = db::find_powder(conn, std::to_string(t.experiment.powder_id));
  const auto container = db::find_container(conn, std::to_string(t.experiment.container_id));
  if (!powder || !container) {
    throw TwinError(Subject::experiment, fmt::format("experiment {}: its powder or container is gone", experiment_id));
  }
  t.powder = *powder;
  t.container = *container;
  if (t.experiment.phases.empty()) {
    throw TwinError(Subject::experiment, fmt::format("experiment {} has no bed heights before vibration; they set "
                                                     "the twin's particle count (Eq. 8)",
                                                     experiment_id));
  }
  const MeasuredVibration mv = measured_vibration(conn, t.experiment);
  t.sensor_run_id = mv.run_id;
  const std::vector<TwinAxis> axes = mv.twin_axes();
  const TwinBed plan = plan_shared_bed(conn, ctx, t.powder, t.container, o);
  for (const TwinAxis& a : axes) {
    spdlog::info("experiment {}: {} axis A = {:.4f} mm, f = {:.3f} Hz, phi = {:+.3f} rad (sensor run {})", experiment_id,
                 a.axis, a.amplitude_m * 1e3, a.frequency_hz, a.phase_rad, t.sensor_run_id);
  }
  t.bed = ensure_settled_bed(conn, ctx, t.powder, t.container, plan, o);
  TwinRunRequest q;
  q.kind = db::SimulationKind::twin;
  q.experiment_id = experiment_id;
  q.powder_id = t.powder.id;
  q.container_id = t.container.id;
  q.axes = axes;
  t.run = run_twin(conn, ctx, t.bed, o, q, progress);
  return t;
}

}  // namespace rigtwin::twin
