// The shared settled bed (see bed.hpp; docs/twin.md "Settle once").
#include "rigtwin/twin/bed.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <exception>
#include <filesystem>
#include <thread>
#include <variant>

#include "rigtwin/db/schema.hpp"
#include "rigtwin/db/simulations.hpp"
#include "rigtwin/sim/build.hpp"
#include "rigtwin/twin/error.hpp"
#include "run_record.hpp"

namespace rigtwin::twin {

namespace fs = std::filesystem;
using detail::cNaN;

namespace {

/// A bed to settle: its scene text and content hash, and where its run writes.
struct BedJob {
  std::string text, hash;
  fs::path out;
};

/// The stored bed of this plan, if its checkpoint is there with the recorded hash; else the
/// job that settles it.
std::variant<SettledBedHandle, BedJob> find_bed(db::Connection& conn, const TwinContext& ctx, const TwinBed& bed,
                                                const TwinOptions& o) {
  SettledBedHandle h;
  h.bed = bed;
  const std::string text = scene_text(settle_scene(bed, o), ctx.base_dir);
  const std::string hash = db::content_hash({"settle", text, ctx.code_version});
  if (const std::optional<db::SettledBed> stored = db::find_settled_bed(conn, hash)) {
    const fs::path file = ctx.base_dir / stored->checkpoint_path;
    std::error_code ec;
    if (fs::exists(file, ec) && db::file_content_hash(file) == stored->checkpoint_hash) {
      h.checkpoint_path = stored->checkpoint_path;
      h.settle_simulation_id = stored->simulation_id.value_or(0);
      h.reused = true;
      spdlog::info("settled bed {} reused ({} particles, {})", hash, stored->particle_count, file.string());
      return h;
    }
    spdlog::warn("settled bed {}: checkpoint {} is missing or changed; settling again", hash, file.string());
  }
  return BedJob{text, hash, ctx.base_dir / "twin" / "beds" / hash};
}

/// The settle run itself: no database, so several run at once.
sim::RunReport settle(const TwinContext& ctx, const db::Powder& powder, const db::Container& container,
                      const TwinBed& bed, const BedJob& job) {
  spdlog::info("settling {} particles of '{}' in '{}' (scaled to {:.3f} mm) -> {}", bed.particle_count, powder.name,
               container.name, bed.diameter_m * 1e3, job.out.string());
  const sim::SceneSpec spec = sim::parse_scene(job.text, "settle.toml", ctx.base_dir);
  return sim::run_scene(spec, sim::RunOptions{job.out, ctx.threads, {}});
}

/// Records the settle run and its bed in one transaction.
SettledBedHandle record_bed(db::Connection& conn, const TwinContext& ctx, const db::Powder& powder,
                            const db::Container& container, const TwinBed& bed, const TwinOptions& o,
                            const BedJob& job, const sim::RunReport& rep) {
  SettledBedHandle h;
  h.bed = bed;
  const fs::path ckpt = job.out / "settled.ckpt";
  db::SimulationRecord r = detail::run_record(db::SimulationKind::settle, job.hash, job.text, ctx, o, rep, bed, job.out);
  r.series_name = "bed " + bed.bed_key;  // settle runs: the shared bed's key (plan_shared_bed)
  r.powder_id = powder.id;
  r.container_id = container.id;
  r.results.push_back({"real_fill_height_m", bed.real_fill_height_m, "m"});
  r.results.push_back({"packing_before", bed.packing_before, ""});
  db::SettledBed b;
  b.scene_hash = job.hash;
  b.powder_id = powder.id;
  b.container_id = container.id;
  b.checkpoint_path = detail::relative_path(ckpt, ctx.base_dir);
  b.checkpoint_hash = db::file_content_hash(ckpt);
  b.checkpoint_bytes = static_cast<std::int64_t>(fs::file_size(ckpt));
  b.particle_count = static_cast<std::int64_t>(rep.particles);
  {
    db::Transaction tx(conn);  // the settle run and its bed record together
    b.simulation_id = db::insert_simulation(conn, r);
    db::put_settled_bed(conn, b);
    tx.commit();
  }
  h.checkpoint_path = b.checkpoint_path;
  h.settle_simulation_id = *b.simulation_id;
  h.wall_s = rep.wall_time_s;
  spdlog::info("settled in {:.1f} s wall: {} particles, bulk (Eq. 8) {:.4f}", rep.wall_time_s, rep.particles,
               rep.measurements.bulk ? rep.measurements.bulk->packing_density : cNaN);
  return h;
}

}  // namespace

SettledBedHandle ensure_settled_bed(db::Connection& conn, const TwinContext& ctx, const db::Powder& powder,
                                    const db::Container& container, const TwinBed& bed, const TwinOptions& o) {
  auto found = find_bed(conn, ctx, bed, o);
  if (auto* h = std::get_if<SettledBedHandle>(&found)) return *h;
  const BedJob& job = std::get<BedJob>(found);
  return record_bed(conn, ctx, powder, container, bed, o, job, settle(ctx, powder, container, bed, job));
}

std::vector<SettledBedHandle> ensure_settled_beds(db::Connection& conn, const TwinContext& ctx,
                                                  const std::vector<BedRequest>& requests, int jobs) {
  std::vector<std::variant<SettledBedHandle, BedJob>> found;
  found.reserve(requests.size());
  std::vector<std::size_t> todo;
  // A bed asked for twice (two experiments of one powder and container) is settled once: the
  // later request waits for the first one's record.
  std::map<std::string, std::size_t> first_of_hash;
  std::vector<std::optional<std::size_t>> same_as(requests.size());
  for (std::size_t k = 0; k < requests.size(); ++k) {
    const BedRequest& r = requests[k];
    found.push_back(find_bed(conn, ctx, *r.bed, r.options));
    if (const auto* job = std::get_if<BedJob>(&found.back())) {
      const auto [it, fresh] = first_of_hash.emplace(job->hash, k);
      if (fresh) todo.push_back(k);
      else same_as[k] = it->second;
    }
  }
  // The settles at once (threads, each its own DEM run); the database only before and after.
  std::vector<std::optional<sim::RunReport>> reports(requests.size());
  std::vector<std::exception_ptr> errors(requests.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t q = next++; q < todo.size(); q = next++) {
      const std::size_t k = todo[q];
      try {
        reports[k] = settle(ctx, *requests[k].powder, *requests[k].container, *requests[k].bed,
                            std::get<BedJob>(found[k]));
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  };
  const int n = std::clamp(jobs, 1, static_cast<int>(std::max<std::size_t>(1, todo.size())));
  if (n == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int j = 0; j < n; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  // Every finished settle is recorded before the first error is rethrown: no work is lost.
  std::vector<std::optional<SettledBedHandle>> out(requests.size());
  std::exception_ptr first;
  for (std::size_t k = 0; k < requests.size(); ++k) {
    const BedRequest& r = requests[k];
    if (auto* h = std::get_if<SettledBedHandle>(&found[k])) {
      out[k] = *h;
    } else if (same_as[k]) {
      if (out[*same_as[k]]) {
        out[k] = *out[*same_as[k]];
        out[k]->reused = true;
        out[k]->bed = *r.bed;
      } else if (!first) {
        first = errors[*same_as[k]];
      }
    } else if (reports[k]) {
      out[k] = record_bed(conn, ctx, *r.powder, *r.container, *r.bed, r.options, std::get<BedJob>(found[k]), *reports[k]);
    } else if (!first) {
      first = errors[k];
    }
  }
  if (first) std::rethrow_exception(first);
  std::vector<SettledBedHandle> beds;
  beds.reserve(out.size());
  for (auto& h : out) beds.push_back(std::move(*h));
  return beds;
}

std::vector<SettledBedHandle> ensure_settled_beds(db::Connection& conn, const TwinContext& ctx,
                                                  const db::Powder& powder, const db::Container& container,
                                                  const TwinBed& bed, const std::vector<TwinOptions>& options,
                                                  int jobs) {
  std::vector<BedRequest> requests;
  requests.reserve(options.size());
  for (const TwinOptions& o : options) requests.push_back({&powder, &container, &bed, o});
  return ensure_settled_beds(conn, ctx, requests, jobs);
}

TwinBed plan_shared_bed(db::Connection& conn, const TwinContext& ctx, const db::Powder& powder,
                        const db::Container& container, const TwinOptions& o, std::optional<BedFill> fill) {
  std::string base_text;
  if (o.base) base_text = o.base->file.string();
  const std::string key = db::content_hash(
      {ctx.code_version, std::to_string(powder.id), std::to_string(container.id),
       fmt::format("{} {:.17g} {} {:.17g} {:.17g}", o.target_particles, o.dt_s, o.seed, o.settle_s, o.min_radii_across),
       base_text,
       fill ? fmt::format("{:.17g} {:.17g}", fill->height_m, fill->packing_density) : std::string("experiments")});
  std::optional<BedFill> state = fill;
  if (!state) {
    db::SimulationFilter f;
    f.kind = db::SimulationKind::settle;
    f.powder_id = powder.id;
    f.container_id = container.id;
    f.series_name = "bed " + key;
    const auto settled = db::list_simulations(conn, f);
    if (!settled.empty()) {
      const auto h = settled.back().result("real_fill_height_m");
      const auto rho = settled.back().result("packing_before");
      if (h && rho) state = BedFill{*h, *rho};
    }
  }
  if (!state) {
    double h = 0.0, rho = 0.0;
    int n = 0;
    for (const auto& e : db::list_experiments(conn)) {
      if (e.powder_id != powder.id || e.container_id != container.id || e.phases.empty()) continue;
      h += e.phases.front().density.mean_height_m;
      rho += e.phases.front().density.packing_density;
      ++n;
    }
    if (n == 0) {
      throw TwinError(Subject::fill, fmt::format("no experiment of powder '{}' in container '{}' gives the bed before "
                                                 "vibration (Eq. 8 heights); add one with rigtwin experiment add, or "
                                                 "give the fill height and initial density",
                                                 powder.name, container.name));
    }
    state = BedFill{h / n, rho / n};
  }
  TwinBed bed = plan_twin_bed(powder, container, state->height_m, state->packing_density, o);
  bed.bed_key = key;
  return bed;
}

}  // namespace rigtwin::twin
