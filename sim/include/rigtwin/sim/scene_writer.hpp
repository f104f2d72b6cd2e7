#pragma once
// Scene TOML from a SceneSpec: the inverse of parse_scene (scene.hpp), so that the twin builds a
// typed SceneSpec and never spells a key itself (issue 13). For every spec the parser produces,
// parse_scene(write_scene(s, base), s.file, base) == s, and the text is a fixed point
// (write_scene(parse_scene(text, ...), base) == text for a text write_scene wrote).
//
// Canonical form (docs/scenes.md, "Writing a scene"): every section and every field is written
// explicitly, in the order of docs/scenes.md, with three exceptions where writing a field would
// change its meaning or be refused:
//  - one of two exclusive keys: `fixed_s` or the automatic time-step keys; a vibrate stage's
//    `cycles` (when it gives max_time_s exactly) or `max_time_s`;
//  - "automatic" zeros (and the -1 of an explicit particle's id) that the parser expresses by
//    leaving the key out (`region_radius_m`, `region_z_max_m`, `linear_stiffness_n_m`,
//    particle `count`, `fill_mass_kg`, `density_kg_m3`);
//  - keys that belong to another stage kind or insertion method.
// Materials are written with all their values (no `catalogue`); motion series inline (times_s,
// displacement_m), whether they came from a file or not; the PSD's truncation as the shortest
// `cut_sigmas` that gives the same [min, max] bit for bit. Numbers: the shortest decimal that
// reads back as the same double (std::to_chars), so doubles round-trip exactly.
//
// Paths (insertion.path): SceneSpec holds them resolved against the base folder; they are
// written relative to inBaseDir when inBaseDir / relative gives back the same path, else as held
// (an absolute path stays absolute). Stage checkpoints are names in the output folder, as held.
//
// Values are not validated (parse_scene is the validator: the text of an invalid spec is
// refused there, naming the field). write_scene throws rigtwin::InputError(field, ...) only for
// what the text cannot express: a material index with no material, a seed above 2^63 - 1, a PSD
// truncation that no cut_sigmas gives.
#include <filesystem>
#include <string>

#include "rigtwin/sim/scene.hpp"

namespace rigtwin::sim {

[[nodiscard]] std::string write_scene(const SceneSpec& inScene, const std::filesystem::path& inBaseDir);

}  // namespace rigtwin::sim
