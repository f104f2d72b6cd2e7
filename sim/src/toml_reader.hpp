#pragma once
// Strict reading of a TOML table for the scene parser: every getter marks its key as used, and
// finish() rejects whatever key was not used (so a typo is an error, not a silent default).
// Every error is InputError("file:line: key.path", what was expected, what was found).
#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "rigtwin/model/error.hpp"
#include "rigtwin/sim/vec3.hpp"

namespace rigtwin::sim::detail {

class TomlReader {
 public:
  TomlReader(const toml::table& table, std::string path, const std::string& file)
      : mTable(&table), mPath(std::move(path)), mFile(&file) {}

  [[nodiscard]] const std::string& path() const noexcept { return mPath; }
  [[nodiscard]] std::string key_path(std::string_view key) const {
    return mPath.empty() ? std::string(key) : mPath + "." + std::string(key);
  }
  [[nodiscard]] std::string where(std::string_view key) const {
    const toml::node* n = mTable->get(key);
    const auto& src = n ? n->source() : mTable->source();
    return *mFile + ":" + std::to_string(src.begin.line) + ": " + key_path(key);
  }
  [[nodiscard]] std::string where_self() const {
    return *mFile + ":" + std::to_string(mTable->source().begin.line) + ": " + (mPath.empty() ? "(top level)" : mPath);
  }
  [[noreturn]] void fail(std::string_view key, const std::string& msg) const { throw InputError(where(key), msg); }
  [[noreturn]] void fail_self(const std::string& msg) const { throw InputError(where_self(), msg); }

  [[nodiscard]] bool has(std::string_view key) const { return mTable->contains(key); }

  /// A number (TOML integer or float), finite. `expect` describes the unit and range for messages.
  std::optional<double> number(std::string_view key, std::string_view expect) {
    const toml::node* n = take(key);
    if (!n) return std::nullopt;
    double v = 0.0;
    if (const auto* f = n->as_floating_point()) v = f->get();
    else if (const auto* i = n->as_integer()) v = static_cast<double>(i->get());
    else fail(key, "expected a number (" + std::string(expect) + "), got " + type_name(*n));
    if (!std::isfinite(v)) fail(key, "expected a finite number (" + std::string(expect) + ")");
    return v;
  }
  double number_or(std::string_view key, double def, std::string_view expect) {
    return number(key, expect).value_or(def);
  }
  /// > 0 (or >= 0 with allow_zero).
  std::optional<double> positive(std::string_view key, std::string_view expect, bool allow_zero = false) {
    auto v = number(key, expect);
    if (v && (allow_zero ? *v < 0.0 : *v <= 0.0)) {
      fail(key, std::string("expected a number ") + (allow_zero ? ">= 0" : "> 0") + " (" + std::string(expect) +
                    "), got " + fmt(*v));
    }
    return v;
  }
  std::optional<double> in_range(std::string_view key, double lo, double hi, std::string_view expect) {
    auto v = number(key, expect);
    if (v && !(*v >= lo && *v <= hi)) {
      fail(key, "expected a number in [" + fmt(lo) + ", " + fmt(hi) + "] (" + std::string(expect) + "), got " + fmt(*v));
    }
    return v;
  }
  std::optional<std::int64_t> integer(std::string_view key, std::int64_t lo, std::string_view expect) {
    const toml::node* n = take(key);
    if (!n) return std::nullopt;
    const auto* i = n->as_integer();
    if (!i) fail(key, "expected an integer (" + std::string(expect) + "), got " + type_name(*n));
    if (i->get() < lo) fail(key, "expected an integer >= " + std::to_string(lo) + " (" + std::string(expect) + "), got " + std::to_string(i->get()));
    return i->get();
  }
  std::optional<std::string> string(std::string_view key) {
    const toml::node* n = take(key);
    if (!n) return std::nullopt;
    const auto* s = n->as_string();
    if (!s) fail(key, "expected a string, got " + type_name(*n));
    return s->get();
  }
  std::optional<bool> boolean(std::string_view key) {
    const toml::node* n = take(key);
    if (!n) return std::nullopt;
    const auto* b = n->as_boolean();
    if (!b) fail(key, "expected true or false, got " + type_name(*n));
    return b->get();
  }
  std::optional<std::vector<double>> numbers(std::string_view key, std::string_view expect) {
    const toml::node* n = take(key);
    if (!n) return std::nullopt;
    const auto* a = n->as_array();
    if (!a) fail(key, "expected an array of numbers (" + std::string(expect) + "), got " + type_name(*n));
    std::vector<double> out;
    for (std::size_t k = 0; k < a->size(); ++k) {
      const toml::node& e = *a->get(k);
      double v = 0.0;
      if (const auto* f = e.as_floating_point()) v = f->get();
      else if (const auto* i = e.as_integer()) v = static_cast<double>(i->get());
      else fail(key, "element [" + std::to_string(k) + "]: expected a number (" + std::string(expect) + "), got " + type_name(e));
      if (!std::isfinite(v)) fail(key, "element [" + std::to_string(k) + "] is not finite");
      out.push_back(v);
    }
    return out;
  }
  std::optional<Vec3> vec3(std::string_view key, std::string_view expect) {
    auto v = numbers(key, expect);
    if (!v) return std::nullopt;
    if (v->size() != 3) fail(key, "expected 3 numbers [x, y, z] (" + std::string(expect) + "), got " + std::to_string(v->size()));
    return Vec3{(*v)[0], (*v)[1], (*v)[2]};
  }
  std::optional<std::vector<std::string>> strings(std::string_view key) {
    const toml::node* n = take(key);
    if (!n) return std::nullopt;
    const auto* a = n->as_array();
    if (!a) fail(key, "expected an array of strings, got " + type_name(*n));
    std::vector<std::string> out;
    for (std::size_t k = 0; k < a->size(); ++k) {
      const auto* s = a->get(k)->as_string();
      if (!s) fail(key, "element [" + std::to_string(k) + "]: expected a string");
      out.push_back(s->get());
    }
    return out;
  }
  std::optional<TomlReader> table(std::string_view key) {
    const toml::node* n = take(key);
    if (!n) return std::nullopt;
    const auto* t = n->as_table();
    if (!t) fail(key, "expected a table, got " + type_name(*n));
    return TomlReader(*t, key_path(key), *mFile);
  }
  /// An array of tables ([[key]] or key = [{...}, ...]); element paths are key[i].
  std::vector<TomlReader> tables(std::string_view key) {
    std::vector<TomlReader> out;
    const toml::node* n = take(key);
    if (!n) return out;
    const auto* a = n->as_array();
    if (!a) fail(key, "expected an array of tables ([[" + std::string(key) + "]]), got " + type_name(*n));
    for (std::size_t k = 0; k < a->size(); ++k) {
      const auto* t = a->get(k)->as_table();
      if (!t) fail(key, "element [" + std::to_string(k) + "]: expected a table");
      out.emplace_back(*t, key_path(key) + "[" + std::to_string(k) + "]", *mFile);
    }
    return out;
  }
  /// Throws for the first key that no getter asked for; `context` (e.g. "for method 'random'")
  /// is added to the message.
  void finish(const std::string& context = "") const {
    for (const auto& [k, v] : *mTable) {
      if (!mUsed.count(std::string(k.str()))) {
        throw InputError(*mFile + ":" + std::to_string(v.source().begin.line) + ": " + key_path(k.str()),
                         "unknown key" + (context.empty() ? std::string() : " " + context) +
                             " (check the spelling; docs/scenes.md lists every key of [" +
                             (mPath.empty() ? std::string("top level") : mPath) + "])");
      }
    }
  }

 private:
  const toml::node* take(std::string_view key) {
    mUsed.insert(std::string(key));
    return mTable->get(key);
  }
  static std::string type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a float";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      default: return "a date/time";
    }
  }
  static std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
  }

  const toml::table* mTable;
  std::string mPath;
  const std::string* mFile;
  std::set<std::string> mUsed;
};

}  // namespace rigtwin::sim::detail
