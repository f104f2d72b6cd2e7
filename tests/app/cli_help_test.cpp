// --help as a reference (issue 19, app/src/cli_help.cpp): every command, found by walking the
// "Subcommands:" of each help page from the root, shows one example whose flags are its own, and
// no flag with a unit in its name is shown as TEXT; flags the command requires say REQUIRED; a
// usage error is one line naming the flag, exit 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "run_cli.hpp"

namespace rigtwin::test {
namespace {

// (No std::regex: GCC 12's -O2 ASan build warns inside it, maybe-uninitialized, under -Werror.)
bool is_word(const std::string& w) {
  return !w.empty() && w[0] >= 'a' && w[0] <= 'z' &&
         std::all_of(w.begin(), w.end(), [](char c) { return (c >= 'a' && c <= 'z') || c == '-'; });
}

std::vector<std::string> subcommands(const std::string& help) {
  std::vector<std::string> out;
  const auto at = help.find("\nSubcommands:\n");
  if (at == std::string::npos) return out;
  std::istringstream in(help.substr(at + 14));
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("  ", 0) == 0 && l.size() > 2 && l[2] != ' ') {
      const std::string w = l.substr(2, l.find(' ', 2) - 2);
      if (is_word(w)) out.push_back(w);
    } else if (!l.empty() && l[0] != ' ') {
      break;
    }
  }
  return out;
}

/// A flag line shown as TEXT whose name carries a unit: "  --fill-height-mm TEXT ...".
bool untyped_unit_flag(const std::string& l) {
  if (l.rfind("  --", 0) != 0) return false;
  const auto sp = l.find(' ', 2);
  if (sp == std::string::npos || l.compare(sp + 1, 4, "TEXT") != 0) return false;
  std::istringstream words(l.substr(4, sp - 4));
  for (std::string w; std::getline(words, w, '-');) {
    for (const char* u : {"mm", "hz", "s", "g", "um", "pa", "rpm"})
      if (w == u) return true;
  }
  return false;
}

TEST(CliHelp, EveryCommandHasAnExampleOfItsOwnFlagsAndTypedValues) {
  std::vector<std::vector<std::string>> todo{{}};
  int seen = 0;
  while (!todo.empty()) {
    const std::vector<std::string> path = todo.back();
    todo.pop_back();
    const CliResult r = run_cli(with(path, {"--help"}));
    std::string name;
    for (const auto& w : path) name += (name.empty() ? "" : " ") + w;
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    ++seen;
    for (const std::string& sub : subcommands(r.out)) todo.push_back(with(path, {sub}));
    const auto ex = r.out.find("\nExample:\n  rigtwin" + std::string(name.empty() ? "" : " ") + name);
    ASSERT_NE(ex, std::string::npos) << "`rigtwin " << name << " --help` shows no example:\n" << r.out;
    const std::string example = r.out.substr(ex + 11, r.out.find('\n', ex + 11) - ex - 11);
    // The example's flags are flags of the command it runs (a group's example runs one of its
    // subcommands): the leading lower-case words after "rigtwin" name that command.
    std::istringstream words(example);
    std::vector<std::string> target, flags;
    bool in_path = true;
    std::string w;
    words >> w;  // "rigtwin"
    while (words >> w) {
      if (w == "#") break;
      if (in_path && is_word(w)) target.push_back(w);
      else in_path = false;
      if (w.rfind("--", 0) == 0) flags.push_back(w);
    }
    const CliResult target_help = run_cli(with(target, {"--help"}));
    ASSERT_EQ(target_help.exit_code, 0) << name << ": its example's command does not exist: " << example;
    for (const std::string& f : flags) {
      EXPECT_NE(target_help.out.find("  " + f + " "), std::string::npos)
          << name << ": example flag " << f << " is not a flag of its command: " << example;
    }
    std::istringstream lines(r.out);
    for (std::string l; std::getline(lines, l);) EXPECT_FALSE(untyped_unit_flag(l)) << name << ": " << l;
  }
  EXPECT_GE(seen, 39);  // the root, 13 commands and their subcommands (docs/install.md: man pages)
  const CliResult exp = run_cli({"experiment", "add", "--help"});
  EXPECT_NE(exp.out.find("--powder TEXT REQUIRED"), std::string::npos) << exp.out;
  EXPECT_NE(exp.out.find("--mass-g NUMBER REQUIRED"), std::string::npos) << exp.out;
}

TEST(CliHelp, UsageErrorsAreOneLineNamingTheFlag) {
  const CliResult missing = run_cli({"sweep", "--db", "/nonexistent/x.db"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--powder"), std::string::npos) << missing.err;
  EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1) << missing.err;
  const CliResult unknown = run_cli({"twin", "run", "--db", "/nonexistent/x.db", "--experiment", "1", "--no-such-flag"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("--no-such-flag"), std::string::npos) << unknown.err;
  EXPECT_EQ(std::count(unknown.err.begin(), unknown.err.end(), '\n'), 1) << unknown.err;
}

}  // namespace
}  // namespace rigtwin::test
