// `rigtwin psd sample|stats`: particle size distributions (seed paper Eq. 3-7). `sample` writes
// seeded diameters as CSV (`diameter_um`) or their statistics; `stats` gives the analytic
// moments and percentiles of the (truncated) distribution.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "commands.hpp"
#include "rigtwin/model/error.hpp"
#include "rigtwin/model/psd.hpp"

namespace rigtwin::app {

namespace {

constexpr double cUm = 1e-6;

struct PsdArgs {
  std::string distribution = "gaussian";
  std::string mean_um;
  std::string std_um;
  std::string geometric_std;
  std::string cut_sigmas = "3";
  std::string min_um;
  std::string max_um;
  std::string sizes_um;
  std::string cumulative_percent;
  std::string count;
  std::string seed;
  bool stats = false;
  bool json = false;
};

// Library field -> flag, so errors raised inside model/ still name what the user typed.
[[noreturn]] void rethrow_as_flag(const InputError& e) {
  static const std::pair<const char*, const char*> cMap[] = {
      {"min_m", "--min-um"},
      {"max_m", "--max-um"},
      {"cut_sigmas", "--cut-sigmas"},
      {"cumulative_percent", "--cumulative-percent"},
      {"diameter_m", "--sizes-um"},
  };
  const std::string& where = e.where();
  const std::string message = std::string(e.what()).substr(where.size() + 2);
  for (const auto& [field, flag] : cMap) {
    const std::string f(field);
    if (where.rfind(f, 0) == 0) throw InputError(flag + where.substr(f.size()), message);
  }
  throw e;
}

double required_positive(const std::string& text, const char* flag, const std::string& why) {
  if (text.empty()) throw InputError(flag, "required " + why);
  return require_positive(parse_number(text, flag), flag);
}

model::SizeDistribution make_distribution(const PsdArgs& a) {
  const std::string& kind = a.distribution;
  const double cut = require_positive(parse_number(a.cut_sigmas, "--cut-sigmas"), "--cut-sigmas");
  const bool bounded = !a.min_um.empty() || !a.max_um.empty();
  double lo = 0.0;
  double hi = 0.0;
  if (bounded) {
    if (a.min_um.empty() || a.max_um.empty()) {
      throw InputError(a.min_um.empty() ? "--min-um" : "--max-um", "give both --min-um and --max-um, or neither");
    }
    lo = require_non_negative(parse_number(a.min_um, "--min-um"), "--min-um") * cUm;
    hi = require_positive(parse_number(a.max_um, "--max-um"), "--max-um") * cUm;
  }
  try {
    if (kind == "mono") {
      const double d = required_positive(a.mean_um, "--mean-um", "for mono: the diameter (um)") * cUm;
      return bounded ? model::SizeDistribution(model::MonoSize{d}, lo, hi) : model::SizeDistribution::mono(d);
    }
    if (kind == "gaussian") {
      const double mean = required_positive(a.mean_um, "--mean-um", "for gaussian: the mean diameter (um)") * cUm;
      const double sd = required_positive(a.std_um, "--std-um", "for gaussian: the standard deviation (um)") * cUm;
      return bounded ? model::SizeDistribution(model::GaussianSize{mean, sd}, lo, hi)
                     : model::SizeDistribution::gaussian(mean, sd, cut);
    }
    if (kind == "lognormal") {
      const double dg =
          required_positive(a.mean_um, "--mean-um", "for lognormal: the geometric mean d_g = d50 (um)") * cUm;
      if (a.geometric_std.empty()) throw InputError("--geometric-std", "required for lognormal: sigma_g (> 1)");
      const double sg = parse_number(a.geometric_std, "--geometric-std");
      if (!(sg > 1.0)) throw InputError("--geometric-std", "must be > 1, got '" + a.geometric_std + "'");
      return bounded ? model::SizeDistribution(model::LogNormalSize{dg, sg}, lo, hi)
                     : model::SizeDistribution::lognormal(dg, sg, cut);
    }
    // measured
    if (a.sizes_um.empty()) throw InputError("--sizes-um", "required for measured: the table's sizes (um)");
    if (a.cumulative_percent.empty()) {
      throw InputError("--cumulative-percent", "required for measured: cumulative % passing per size");
    }
    auto sizes = parse_number_list(a.sizes_um, "--sizes-um");
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      const std::string flag = "--sizes-um[" + std::to_string(i) + "]";
      require_positive(sizes[i], flag);
      if (i > 0 && !(sizes[i] > sizes[i - 1])) {
        throw InputError(flag, fmt::format("sizes must increase strictly, got {} after {}", sizes[i], sizes[i - 1]));
      }
      sizes[i] *= cUm;
    }
    auto pct = parse_number_list(a.cumulative_percent, "--cumulative-percent");
    model::MeasuredSize table{std::move(sizes), std::move(pct)};
    return bounded ? model::SizeDistribution(std::move(table), lo, hi) : model::SizeDistribution(std::move(table));
  } catch (const InputError& e) {
    rethrow_as_flag(e);
  }
}

nlohmann::ordered_json stats_json(const model::SizeDistribution& dist, const model::SizeStats& s, bool sample) {
  nlohmann::ordered_json j;
  j["distribution"] = dist.name();
  j["source"] = sample ? "sample" : "analytic";
  j["count"] = s.count;
  j["mean_um"] = s.mean_m / cUm;
  j["std_um"] = s.std_m / cUm;
  j["skewness"] = s.skewness;
  j["d10_um"] = s.d10_m / cUm;
  j["d50_um"] = s.d50_m / cUm;
  j["d90_um"] = s.d90_m / cUm;
  j["min_um"] = s.min_m / cUm;
  j["max_um"] = s.max_m / cUm;
  return j;
}

void print_stats(const nlohmann::ordered_json& j, bool json) {
  if (json) {
    print_json(j);
    return;
  }
  for (const auto& [key, value] : j.items()) {
    if (value.is_string()) {
      fmt::print("{:<14} {}\n", key, value.get<std::string>());
    } else if (value.is_number_unsigned()) {
      fmt::print("{:<14} {}\n", key, value.get<std::uint64_t>());
    } else {
      fmt::print("{:<14} {:.10g}\n", key, value.get<double>());
    }
  }
}

std::size_t parse_count(const std::string& text) {
  if (text.empty()) throw InputError("--count", "required: how many diameters to draw");
  const double v = require_positive(parse_number(text, "--count"), "--count");
  if (v != std::floor(v) || v > 1e9) {
    throw InputError("--count", "expected a whole number in [1, 1e9], got '" + text + "'");
  }
  return static_cast<std::size_t>(v);
}

std::uint64_t parse_seed(const std::string& text) {
  if (text.empty()) throw InputError("--seed", "required: the random seed (an integer in [0, 2^64))");
  std::uint64_t seed = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), seed);
  if (ec != std::errc() || ptr != text.data() + text.size()) {
    throw InputError("--seed", "expected an integer in [0, 2^64), got '" + text + "'");
  }
  return seed;
}

void run_sample(const PsdArgs& a) {
  const auto dist = make_distribution(a);
  const std::size_t n = parse_count(a.count);
  const std::uint64_t seed = parse_seed(a.seed);
  spdlog::debug("psd sample: {} diameters from {} on [{}, {}] um, seed {}", n, dist.name(), dist.min_m() / cUm,
                dist.max_m() / cUm, seed);
  const auto d = dist.sample(n, seed);
  if (a.stats) {
    auto j = stats_json(dist, model::sample_stats(d), true);
    j["seed"] = seed;
    j["geometric_std"] = model::geometric_std(d);
    print_stats(j, a.json);
    return;
  }
  if (a.json) {
    nlohmann::ordered_json j;
    j["distribution"] = dist.name();
    j["seed"] = seed;
    j["count"] = n;
    std::vector<double> um(d.size());
    for (std::size_t i = 0; i < d.size(); ++i) um[i] = d[i] / cUm;
    j["diameters_um"] = um;
    print_json(j);
    return;
  }
  // Shortest round-trip text of each diameter in um: the CSV reproduces the doubles exactly.
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "diameter_um\n");
  for (double x : d) fmt::format_to(std::back_inserter(out), "{}\n", x / cUm);
  std::fwrite(out.data(), 1, out.size(), stdout);
}

void add_distribution_options(CLI::App& cmd, PsdArgs& a) {
  cmd.add_option("--distribution", a.distribution, "mono|gaussian|lognormal|measured")
      ->check(CLI::IsMember({"mono", "gaussian", "lognormal", "measured"}))
      ->capture_default_str();
  cmd.add_option("--mean-um", a.mean_um,
                 "mean diameter (gaussian), the diameter (mono), or the geometric mean d_g = d50 (lognormal), um");
  cmd.add_option("--std-um", a.std_um, "standard deviation (gaussian), um");
  cmd.add_option("--geometric-std", a.geometric_std, "geometric standard deviation sigma_g > 1 (lognormal)");
  cmd.add_option("--cut-sigmas", a.cut_sigmas, "truncate at mean +- k sigma (gaussian) or d_g sigma_g^+-k")
      ->capture_default_str();
  cmd.add_option("--min-um", a.min_um, "explicit lower truncation bound (um), with --max-um");
  cmd.add_option("--max-um", a.max_um, "explicit upper truncation bound (um), with --min-um");
  cmd.add_option("--sizes-um", a.sizes_um, "measured: table sizes, increasing (um)");
  cmd.add_option("--cumulative-percent", a.cumulative_percent, "measured: cumulative % passing per size, 0 ... 100");
  cmd.add_flag("--json", a.json, "print JSON");
}

}  // namespace

void add_psd_command(CLI::App& root) {
  CLI::App* psd = root.add_subcommand("psd", "particle size distributions (Eq. 3-7): sample and statistics");
  psd->require_subcommand(1);

  auto sa = std::make_shared<PsdArgs>();
  CLI::App* sample = psd->add_subcommand("sample", "draw seeded diameters; CSV `diameter_um` on stdout");
  add_distribution_options(*sample, *sa);
  sample->add_option("--count", sa->count, "number of diameters");
  sample->add_option("--seed", sa->seed, "random seed (same seed, same diameters)");
  sample->add_flag("--stats", sa->stats, "print the sample's statistics instead of the diameters");
  sample->callback([sa] { run_sample(*sa); });

  auto st = std::make_shared<PsdArgs>();
  CLI::App* stats = psd->add_subcommand("stats", "analytic moments and d10/d50/d90 of the truncated distribution");
  add_distribution_options(*stats, *st);
  stats->callback([st] {
    const auto dist = make_distribution(*st);
    print_stats(stats_json(dist, dist.stats(), false), st->json);
  });
}

}  // namespace rigtwin::app
