#pragma once
// A scene: everything one DEM run needs, read from a TOML file (docs/scenes.md lists every key,
// unit and range; examples in examples/scenes/). Parsing is strict: an unknown key is an error
// (a typo must not be silently ignored), and every error names the file, the line and the TOML
// key path (e.g. `stages[1].motion.z.frequency_hz`) and says what was expected. Paths in a scene
// (data files, motion series, checkpoints) are relative to the scene file's folder; they are
// only ever opened, never executed or shell-expanded.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rigtwin/model/measuring_positions.hpp"
#include "rigtwin/model/psd.hpp"
#include "rigtwin/sim/config.hpp"
#include "rigtwin/sim/motion.hpp"
#include "rigtwin/sim/psd_equal.hpp"
#include "rigtwin/sim/vec3.hpp"

namespace rigtwin::sim {

/// One particle given explicitly (validation scenes).
struct ExplicitParticle {
  std::int64_t id = -1;          ///< -1: numbered in order from 1
  std::uint32_t material = 0;    ///< index into SceneSpec::materials
  double diameter_m = 0.0;
  double density_kg_m3 = 0.0;    ///< 0: the material's density
  Vec3 position_m{}, velocity_m_s{}, angular_velocity_rad_s{};
  friend bool operator==(const ExplicitParticle&, const ExplicitParticle&) = default;
};

struct ContainerSpec {
  double diameter_m = 0.0;        ///< inner diameter
  double height_m = 0.0;          ///< side wall height (and lid height when `lid`)
  double floor_z_m = 0.0;
  bool lid = false;
  /// Which walls follow the motion: any of "side", "floor", "lid" (default: all: the rig moves
  /// the whole container). The peer S2 moves the floor alone.
  std::vector<std::string> moving_walls{"side", "floor", "lid"};
  friend bool operator==(const ContainerSpec&, const ContainerSpec&) = default;
};

struct InsertionSpec {
  enum class Method { random, explicit_list, data_file, checkpoint };
  Method method = Method::random;
  // random: the particle set (count or fill mass from the PSD) placed by random sequential
  // addition, no overlap, centres uniform in a cylinder region (as peers/gen_init.py).
  std::uint64_t seed = 12345;
  double clearance_m = 0.0;          ///< gap to the walls (default 0.05 d_mean, as gen_init.py)
  double region_radius_m = 0.0;      ///< 0: container radius
  double region_z_min_m = 0.0;       ///< above the floor; default 0
  double region_z_max_m = 0.0;       ///< 0: set from solid_fraction
  double solid_fraction = 0.30;      ///< fill fraction that sets the region height (gen_init.py)
  std::int64_t max_attempts = 20000; ///< per particle
  // explicit
  std::vector<ExplicitParticle> particles;
  // data_file / checkpoint (resolved against the scene's folder)
  std::filesystem::path path;
  /// data_file: material index per file type (file type k -> types[k-1]); default all 0.
  std::vector<std::uint32_t> type_materials;
  bool zero_velocities = false;      ///< checkpoint: start from positions only (peer S2)
  friend bool operator==(const InsertionSpec&, const InsertionSpec&) = default;
};

struct ParticlesSpec {
  std::uint32_t material = 0;                     ///< for random insertion
  std::optional<model::SizeDistribution> psd;     ///< random insertion
  std::int64_t count = 0;                         ///< or
  double fill_mass_kg = 0.0;                      ///< particles until this mass is reached
  double density_kg_m3 = 0.0;                     ///< 0: the material's density
  friend bool operator==(const ParticlesSpec&, const ParticlesSpec&) = default;
};

struct StageSpec {
  enum class Kind { settle, vibrate, rest };
  Kind kind = Kind::settle;
  std::string name;                 ///< default: the kind
  double max_time_s = 0.0;          ///< settle/rest: duration limit; vibrate: from cycles if 0
  double min_time_s = 0.0;
  /// settle: stop when the total kinetic energy falls below this (J); 0: run max_time_s.
  double kinetic_energy_below_j = 0.0;
  double check_interval_s = 1e-3;   ///< stop criteria and measurements are checked this often
  // vibrate
  ContainerMotion motion;           ///< times relative to the stage start
  double cycles = 0.0;              ///< number of periods of the lowest frequency; 0: max_time_s
  /// vibrate: stop early when the peer-region packing fraction changed by less than this over
  /// the last `density_window_cycles` cycles (0: never).
  double density_tolerance = 0.0;
  double density_window_cycles = 3.0;
  /// vibrate: stroboscopic measurement (issue 14; docs/twin.md "Stroboscopic series"): the bed
  /// is measured (measure_bed) at stage times strobe_first_s + n strobe_period_s, the same phase
  /// of every cycle, so the series is free of the bed's breathing within a cycle. 0: none.
  double strobe_period_s = 0.0;
  double strobe_first_s = 0.0;
  /// vibrate with a strobe: stop when the strobe series of the Eq. 8 bulk density has settled
  /// (model::compaction_settled: the means of the last two windows of `settle_window_cycles`
  /// readings differ by at most `settle_tolerance` times the readings' scatter), then fade the
  /// motion out over one strobe period (C1, so the walls come to rest without a jump).
  /// 0: vibrate until max_time_s.
  double settle_window_cycles = 0.0;
  double settle_tolerance = 0.0;
  bool zero_velocities = false;     ///< at the stage start (S2 starts from positions only)
  /// Write a checkpoint at the end of this stage (relative to the output folder).
  std::string checkpoint;
  friend bool operator==(const StageSpec&, const StageSpec&) = default;
};

struct MeasureSpec {
  /// The paper's A, B, C (model/measuring_positions.hpp).
  std::vector<double> slab_heights_m{model::cPaperPositionHeights_m.begin(), model::cPaperPositionHeights_m.end()};
  double slab_thickness_m = 0.0;     ///< 0: 3 mean diameters
  double wall_margin_m = 0.0;        ///< slabs exclude this band at the side wall; 0: 3 d
  bool peer_region = true;           ///< peers/phi.py region
  double peer_diameter_m = 0.0;      ///< 0: the mean diameter
  bool bulk_eq8 = true;
  double probe_radius_m = 0.0;       ///< Eq. 8 gauge radius; 0: one mean diameter
  double contact_gap_m = 0.0;        ///< coordination from positions: gap tolerance; 0: 1e-3 d
  friend bool operator==(const MeasureSpec&, const MeasureSpec&) = default;
};

/// VTK files for ParaView: XML PolyData (.vtp) with .pvd collections that carry the simulated
/// time (sim/vtk_xml.hpp), or the legacy text format (.vtk, no time axis) of earlier versions.
enum class VtkFormat { xml, legacy };

struct OutputSpec {
  double series_interval_s = 0.0;    ///< CSV time series interval; 0: each stage check
  double dump_interval_s = 0.0;      ///< LAMMPS dump interval; 0: final frame only
  double vtk_interval_s = 0.0;       ///< VTK interval; 0: final only
  bool series_csv = true;
  bool dump = true;
  bool vtk = true;
  VtkFormat vtk_format = VtkFormat::xml;  ///< key vtk_format = "xml" | "legacy"
  bool final_state_csv = false;      ///< per-particle final state (explicit scenes)
  friend bool operator==(const OutputSpec&, const OutputSpec&) = default;
};

/// operator== compares every field, `file` included (it names where the text came from: compare
/// specs parsed under the same file name, as parse_scene(write_scene(s, base), s.file, base)).
/// Paths compare as std::filesystem::path does, element by element ("a/./b" != "a/b").
struct SceneSpec {
  std::filesystem::path file;        ///< the scene file (for messages and relative paths)
  std::string name;
  std::string description;
  std::vector<MaterialProps> materials;   ///< particle types
  MaterialProps wall_material;
  MixingRules mixing{};
  ContactModelChoice contact{};
  TimeStepChoice time_step{};
  double skin_m = 0.0;
  Vec3 gravity_m_s2{0.0, 0.0, -cDefaultGravity_m_s2};
  int threads = 1;
  int reorder_every_steps = 2000;
  StabilityLimits stability{};
  ParticlesSpec particles;
  InsertionSpec insertion;
  ContainerSpec container;
  std::vector<StageSpec> stages;
  MeasureSpec measure;
  OutputSpec output;
  friend bool operator==(const SceneSpec&, const SceneSpec&) = default;
};

/// Parses and validates a scene. Throws rigtwin::InputError("file:line: key.path", what was
/// expected). `base_dir` resolves relative paths (normally the scene file's folder).
[[nodiscard]] SceneSpec parse_scene(std::string_view toml_text, const std::string& file_name,
                                    const std::filesystem::path& base_dir);
/// Reads and parses a scene file; relative paths resolve against its folder.
[[nodiscard]] SceneSpec load_scene(const std::filesystem::path& path);

[[nodiscard]] std::string_view to_string(StageSpec::Kind kind) noexcept;
[[nodiscard]] std::string_view to_string(InsertionSpec::Method method) noexcept;

}  // namespace rigtwin::sim
